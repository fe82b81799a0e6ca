"""Measures the spatial MuJoCo vine's fidelity: free shape, convergence, contact, reduction.

Quoted in docs/physics3d.md.

    .venv/bin/python benchmarks/fidelity3d.py            # everything, about 1 minute
    .venv/bin/python benchmarks/fidelity3d.py --skip-reduction

Prints JSON (``vine_mujoco.validation.fidelity3d``):

* ``free``: MuJoCo's free tip against Eq. 1-2 over 5 lengths, 4 curvatures and 5 planes;
* ``convergence``: that error at 10 to 120 segments (3 m, kappa 1.3, phi 0.7);
* ``contact``: MuJoCo against the 3D optimiser on ``contact_cases3d`` (38 cases): per
  case the largest and median distance between corresponding segment ends, the contacts
  on each side, the depth, whether the optimiser's path jumped, and the wall times;
* ``reduction``: ``phi = 0`` among vertical posts against the planar MuJoCo vine on the
  planar contact cases (30);
* ``step``: the wall time of a warm steering step of a 3 m vine in contact (200 steps).
  Public APIs only; one process.
"""

from __future__ import annotations

import argparse
import json

from vine_mujoco.validation.fidelity3d import (
    contact_study3d,
    convergence_study3d,
    free_study3d,
    reduction_study3d,
    step_study3d,
)

# (`vine-mujoco fidelity --3d --json P` writes the same document, with "quick")


def main() -> None:
    """Run the studies and print the JSON (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--skip-reduction", action="store_true", help="leave out the reduction")
    args = p.parse_args()
    doc = {
        "free": free_study3d(),
        "convergence": convergence_study3d(),
        "contact": contact_study3d(),
    }
    if not args.skip_reduction:
        doc["reduction"] = reduction_study3d()
    doc["step"] = step_study3d()
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
