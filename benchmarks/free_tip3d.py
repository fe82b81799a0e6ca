"""The free MuJoCo vine's tip against the closed form (Eq. 1-2), over lengths and curvatures.

The chain's segments keep their lengths ``delta`` while their ends are laid on the free
arc's chords, each ``delta^3 kappa^2 / 24`` shorter, so the tip lies ``(delta kappa)^2 / 24``
of the base-to-tip distance ``2 |sin(kappa s / 2)| / kappa`` beyond the arc's: at most
``delta^2 kappa / 12`` (half a turn). For each ``kappa`` the largest error over lengths
``--lengths`` (0.1 to 5 m in 1 cm steps by default) and that bound. One process:

    .venv/bin/python benchmarks/free_tip3d.py

Prints JSON: per kappa (1/m) the largest tip error (m), the length where it occurs, and
``delta^2 kappa / 12`` (m).
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.reference.kinematics3d import arc_points

KAPPAS = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 5.0)
"""The curvatures swept (1/m); ``VineNav3D-v0``'s ``kappa_max`` is 2."""


def sweep(kappas: tuple[float, ...], lengths: np.ndarray, phi: float) -> list[dict]:
    """The largest free-tip error per curvature over ``lengths`` (one sim, reset per case)."""
    sim = VineSim3D(length=1.0)
    delta = sim.vine.segment_length
    rows = []
    for kappa in kappas:
        k = (kappa * math.cos(phi), kappa * math.sin(phi))
        worst, where = 0.0, 0.0
        for s in lengths:
            sim.reset(float(s), k)
            err = float(np.linalg.norm(sim.tip() - arc_points(float(s), k)))
            if err > worst:
                worst, where = err, float(s)
        rows.append(
            {
                "kappa": kappa,
                "max_tip_error_m": worst,
                "at_length_m": where,
                "bound_m": delta**2 * kappa / 12.0,
            }
        )
    return rows


def main() -> None:
    """Run the sweep and print the JSON (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--phi", type=float, default=0.7, help="the bending plane (rad)")
    p.add_argument("--step", type=float, default=0.01, help="length step (m)")
    args = p.parse_args()
    lengths = np.arange(0.1, 5.0 + 1e-9, args.step)
    print(json.dumps({"phi": args.phi, "free_tip": sweep(KAPPAS, lengths, args.phi)}, indent=2))


if __name__ == "__main__":
    main()
