"""Physics fidelity: the MuJoCo vine against the paper's analytic models.

The studies, all with the same quasi-static protocol on both sides
(:func:`vine_mujoco.validation.shape.solve_shape`):

* ``free`` -- no obstacle: MuJoCo's tip against the closed-form arc of Eq. 2 over a
  sweep of lengths and curvatures at the default segment length;
* ``convergence`` -- the same error as the segment count grows (3 m vine);
* ``step`` -- the wall time of one warm control step of a 50-segment vine in contact;
* ``contact`` -- MuJoCo against the interaction optimiser (Eq. 3-4) on one- and
  two-obstacle cases, both bending directions, light and heavy contact, with the
  paper's constraint form (``"ends"``: every segment end keeps ``r_o + r_r``), which
  MuJoCo implements with a sphere of radius ``r_r`` at each segment end;
* ``walls`` -- the same against walls (:func:`wall_cases`): walls alone and with
  circles, both bending directions, light and heavy.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import (
    Obstacle,
    SceneObstacle,
    ShapeQuery,
    VineConfig,
    Wall,
    segments_for_length,
)
from vine_mujoco.config.obstacles import obstacle_values
from vine_mujoco.config.outputs import atomic_path, write_json
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.validation.shape import ShapeResult, solve_shape

FREE_LENGTHS = (1.0, 2.0, 3.0, 4.0, 5.0)
FREE_CURVATURES = (-2.0, -1.3, -0.7, -0.3, 0.0, 0.3, 0.7, 1.3, 2.0)
CONVERGENCE_SEGMENTS = (10, 15, 20, 30, 40, 60, 80, 120)
CONVERGENCE_CASE = (3.0, 1.3)  # (length m, curvature 1/m): the worst case of the sweep


@dataclass(frozen=True)
class ContactCase:
    """One contact comparison: the protocol inputs."""

    name: str
    length: float
    kappa: float
    obstacles: tuple[SceneObstacle, ...]


def _directions(base: list, quick: bool) -> list[ContactCase]:
    """Each base case in both bending directions, or with ``quick`` in one, alternating."""
    cases = []
    for k, (name, length, kappa, obstacles) in enumerate(base):
        if not quick or k % 2 == 0:
            cases.append(ContactCase(f"{name} (+y)", length, kappa, obstacles))
        if not quick or k % 2 == 1:
            cases.append(ContactCase(f"{name} (-y)", length, -kappa, _mirrored(obstacles)))
    return cases


def contact_cases(quick: bool = False) -> list[ContactCase]:
    """The contact sweep: 30 cases, mirrored for both bending directions.

    "Light" cases end shortly after first contact, "heavy" ones far past it; in the
    "two" scenes the vine rests on one of two obstacles, in the "both" scenes on both.
    With ``quick``, 15: each scene in one direction, alternating.
    """
    one = (Obstacle(1.0, 2.0, 0.5),)
    two = (Obstacle(2.0, 2.0, 0.4), Obstacle(3.5, 1.0, 0.3))
    pinch = (Obstacle(1.8, 0.9, 0.3), Obstacle(1.6, 2.4, 0.4))  # the vine rests on both
    base = [
        ("paper light", 3.0, 0.9, one),
        ("paper medium", 3.0, 1.2, one),
        ("paper heavy", 3.0, 1.4, one),
        ("paper 4 m light", 4.0, 0.75, one),
        ("paper 4 m heavy", 4.0, 1.0, one),
        ("paper 5 m", 5.0, 0.8, one),
        ("paper 5 m heavy", 5.0, 1.0, one),
        ("two light", 4.5, 0.45, two),
        ("two medium", 4.5, 0.6, two),
        ("two heavy", 4.5, 0.75, two),
        ("two 5 m", 5.0, 0.5, two),
        ("two 5 m heavy", 5.0, 0.65, two),
        ("both light", 4.0, 0.8, pinch),
        ("both medium", 4.5, 1.0, pinch),
        ("both heavy", 5.0, 1.2, pinch),
    ]
    return _directions(base, quick)


def wall_cases(quick: bool = False) -> list[ContactCase]:
    """The wall sweep: 24 cases, mirrored for both bending directions.

    Walls alone (along the vine's path, slanted, thick, the vine resting on a wall's
    round end), and resting on two (walls with circles, two walls), light and heavy, both
    bending directions. With ``quick``, 12: each scene in one direction, alternating.
    """
    above = (Wall(0.5, 1.0, 3.5, 1.0, 0.05),)
    slanted = (Wall(1.5, 0.6, 3.5, 2.2, 0.05),)
    with_circle = (Wall(1.0, 0.45, 2.2, 0.75, 0.05), Obstacle(2.0, 2.3, 0.35))
    base = [
        ("wall light", 3.0, 0.9, above),
        ("wall heavy", 3.0, 1.4, above),
        ("wall 4 m", 4.0, 1.0, (Wall(0.5, 1.2, 4.0, 1.2, 0.05),)),
        ("slanted wall light", 4.0, 0.6, slanted),
        ("slanted wall heavy", 4.0, 0.9, slanted),
        ("thick wall", 3.5, 1.0, (Wall(0.8, 1.3, 3.5, 1.3, 0.2),)),
        ("wall end", 3.0, 1.2, (Wall(2.0, 0.3, 2.0, 3.0, 0.05),)),
        ("thick wall end", 3.0, 1.2, (Wall(2.0, 0.45, 2.0, 3.0, 0.2),)),
        ("wall and circle", 4.5, 0.8, with_circle),
        ("circle and wall", 5.0, 1.2, (Obstacle(1.8, 0.9, 0.3), Wall(0.8, 2.4, 1.8, 2.8, 0.05))),
        ("two walls", 4.5, 0.9, (Wall(1.2, 0.55, 2.2, 0.85, 0.05), Wall(1.2, 2.0, 2.0, 2.6, 0.05))),
        ("wall pinch", 4.5, 1.0, (Wall(1.4, 0.75, 2.4, 0.95, 0.05), Obstacle(1.6, 2.4, 0.4))),
    ]
    return _directions(base, quick)


def _mirrored(obstacles: tuple[SceneObstacle, ...]) -> tuple[SceneObstacle, ...]:
    """``obstacles`` mirrored in the x axis."""
    return tuple(
        Wall(o.x1, -o.y1, o.x2, -o.y2, o.half_thickness)
        if isinstance(o, Wall)
        else Obstacle(o.x, -o.y, o.radius)
        for o in obstacles
    )


def _stats(values: list[float]) -> dict:
    arr = np.asarray(values, dtype=float)
    return {"median": float(np.median(arr)), "max": float(np.max(arr))}


def free_study(vine: VineConfig, progress: Callable[[], None] | None = None) -> dict:
    """MuJoCo against the closed-form arc over :data:`FREE_LENGTHS` x :data:`FREE_CURVATURES`."""
    errors, rows = [], []
    for length in FREE_LENGTHS:
        for kappa in FREE_CURVATURES:
            res = solve_shape(ShapeQuery(length, kappa, (), vine=vine), "mujoco")
            err = float(np.linalg.norm(res.tip - planar_tip(length, kappa)))
            errors.append(err)
            rows.append({"length_m": length, "kappa": kappa, "tip_error_m": err})
            if progress:
                progress()
    at3 = [r["tip_error_m"] for r in rows if r["length_m"] == 3.0]
    return {
        "cases": len(rows),
        "segment_length_m": vine.segment_length,
        "tip_error_m": _stats(errors),
        "tip_error_3m_m": _stats(at3),
        "rows": rows,
    }


def convergence_study(vine: VineConfig, progress: Callable[[], None] | None = None) -> list[dict]:
    """Free-tip error of the 3 m vine at kappa = 1.3 1/m as the segment count grows."""
    length, kappa = CONVERGENCE_CASE
    out = []
    for n in CONVERGENCE_SEGMENTS:
        res = solve_shape(ShapeQuery(length, kappa, (), segments=n, vine=vine), "mujoco")
        err = float(np.linalg.norm(res.tip - planar_tip(length, kappa)))
        out.append({"segments": n, "tip_error_m": err})
        if progress:
            progress()
    return out


def contact_study(
    vine: VineConfig,
    progress: Callable[[], None] | None = None,
    cases: list[ContactCase] | None = None,
) -> tuple[dict, list[tuple[ContactCase, ShapeResult, ShapeResult]]]:
    """MuJoCo against the optimiser on ``cases`` (:func:`contact_cases`), same parameters and N."""
    tips, shapes, t_mj, t_ref, t_build, rows, pairs = [], [], [], [], [], [], []
    for case in contact_cases() if cases is None else cases:
        n = segments_for_length(case.length, vine.segment_length)
        query = ShapeQuery(case.length, case.kappa, case.obstacles, segments=n, vine=vine)
        ref = solve_shape(query, "reference")
        mj = solve_shape(query, "mujoco")
        tip_err = float(np.linalg.norm(mj.tip - ref.tip))
        shape_err = float(np.max(np.linalg.norm(mj.points - ref.points, axis=1)))
        tips.append(tip_err)
        shapes.append(shape_err)
        t_mj.append(mj.seconds)
        t_ref.append(ref.seconds)
        t_build.append(mj.build_seconds)
        rows.append(
            {
                "name": case.name,
                "length_m": case.length,
                "kappa": case.kappa,
                "obstacles": [obstacle_values(o) for o in case.obstacles],
                "segments": n,
                "contacts_mujoco": len(mj.contacts),
                "contacts_reference": len(ref.contacts),
                "obstacles_touched_mujoco": len({c["obstacle"] for c in mj.contacts}),
                "obstacles_touched_reference": len({c["obstacle"] for c in ref.contacts}),
                "tip_error_m": tip_err,
                "shape_error_m": shape_err,
            }
        )
        pairs.append((case, mj, ref))
        if progress:
            progress()
    s_mj, s_ref = float(np.mean(t_mj)), float(np.mean(t_ref))
    summary = {
        "cases": len(rows),
        "constraint": "ends",
        "tip_error_m": _stats(tips),
        "shape_error_m": _stats(shapes),
        "seconds_per_solve": {"mujoco": s_mj, "reference": s_ref},
        "speedup": s_ref / s_mj,
        "mujoco_build_seconds": float(np.mean(t_build)),
        "rows": rows,
    }
    return summary, pairs


def step_study(vine: VineConfig, steps: int = 300, seed: int = 0) -> dict:
    """Wall time of warm quasi-static control steps of a 50-segment vine in contact.

    A vine of 50 default segments is bent onto the paper's obstacle, then steered by
    +-0.02 1/m (the size of one control step) at random, kept inside the curvature
    band where it stays in contact; only steps that end in contact are timed.
    """
    from vine_mujoco.physics.sim import VineSim

    n = 50
    length = n * vine.segment_length
    sim = VineSim(replace(vine, max_length=length), [Obstacle(1.0, 2.0, 0.5)], length=length)
    k_lo, k_hi = 0.75, 1.0
    sim.ramp_target_curvature(0.5 * (k_lo + k_hi))
    rng = np.random.default_rng(seed)
    times, substeps = [], []
    for _ in range(steps):
        dk = float(rng.choice([-0.02, 0.02]))
        if not k_lo <= sim.target_curvature + dk <= k_hi:
            dk = -dk
        t0 = time.perf_counter()
        sim.steer(dk)
        info = sim.settle()
        elapsed = time.perf_counter() - t0
        if sim.contacts():
            times.append(elapsed)
            substeps.append(info.substeps)
    arr = np.asarray(times) * 1e3
    return {
        "segments": sim.n_segments,
        "steps_in_contact": len(times),
        "ms": {
            "median": float(np.median(arr)),
            "p90": float(np.percentile(arr, 90)),
            "mean": float(np.mean(arr)),
        },
        "substeps_median": float(np.median(substeps)),
        "warnings": sim.warnings(),
    }


def run_fidelity(
    json_path: str | Path | None = None,
    figure_path: str | Path | None = "media/fidelity.png",
    vine: VineConfig | None = None,
    show_progress: bool = True,
    quick: bool = False,
) -> dict:
    """Run the three studies, write the JSON and the figure, and return the report.

    ``quick``: the contact and wall sweeps in one bending direction per scene,
    alternating (:func:`contact_cases`), about half the time; the report says
    ``"quick": true``. The full sweep is the reference the docs quote.
    """
    vine = vine if vine is not None else VineConfig()
    contacts, walls_cases = contact_cases(quick), wall_cases(quick)
    total = len(FREE_LENGTHS) * len(FREE_CURVATURES) + len(CONVERGENCE_SEGMENTS)
    total += len(contacts) + len(walls_cases) + 1
    bar = None
    if show_progress:
        from tqdm import tqdm

        bar = tqdm(total=total, desc="fidelity", unit="case", leave=False)
    tick = bar.update if bar is not None else None
    free = free_study(vine, tick)
    conv = convergence_study(vine, tick)
    contact, pairs = contact_study(vine, tick, contacts)
    walls, wall_pairs = contact_study(vine, tick, walls_cases)
    step = step_study(vine)
    if bar is not None:
        bar.update(1)
        bar.close()
    report = {"quick": quick, "free": free, "convergence": conv, "contact": contact}
    report["walls"] = walls
    report["step"] = step
    if json_path is not None:
        write_json(json_path, report, name="--json")
    if figure_path is not None:
        plot_fidelity(report, pairs + wall_pairs, figure_path)
    return report


def outline(ob: SceneObstacle, extra: float = 0.0, pieces: int = 64) -> NDArray[np.float64]:
    """Closed outline (M, 2) of a circle or a wall grown by ``extra`` (m), for figures."""
    r = ob.radius + extra
    x1, y1, x2, y2 = ob.axis
    a = math.atan2(y2 - y1, x2 - x1) if isinstance(ob, Wall) else 0.0
    t = np.linspace(-0.5 * np.pi, 0.5 * np.pi, pieces // 2)
    end2 = np.column_stack([x2 + r * np.cos(a + t), y2 + r * np.sin(a + t)])
    end1 = np.column_stack([x1 + r * np.cos(a + np.pi + t), y1 + r * np.sin(a + np.pi + t)])
    return np.vstack([end2, end1, end2[:1]])


def plot_fidelity(
    report: dict,
    pairs: list[tuple[ContactCase, ShapeResult, ShapeResult]],
    path: str | Path,
) -> Path:
    """Write :func:`fidelity_figure` to ``path`` atomically; returns the path."""
    return write_figure(fidelity_figure(report, pairs), path)


def convergence_panel(bx, rows: list[dict], label: str, xlabel: str) -> None:
    """Draw the tip error (mm) of ``rows`` (``segments``, ``tip_error_m``) against N on ``bx``.

    Log-log, with the ``O(N^-2)`` line through the first point, a grid and a legend.
    """
    segs = np.array([r["segments"] for r in rows])
    errs = np.array([r["tip_error_m"] for r in rows])
    bx.loglog(segs, errs * 1e3, "o-", label=label)
    bx.loglog(segs, errs[0] * 1e3 * (segs[0] / segs) ** 2, "k:", label="O(N^-2)")
    bx.set_xlabel(xlabel)
    bx.set_ylabel("tip error (mm)")
    bx.grid(True, which="both", alpha=0.3)
    bx.legend(fontsize=8)


def write_figure(fig, path: str | Path) -> Path:
    """Save the matplotlib figure ``fig`` atomically to ``path`` (110 dpi), then close it."""
    import matplotlib.pyplot as plt

    path = Path(path)
    try:
        with atomic_path(path, name="--figure") as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        plt.close(fig)
    return path


def fidelity_figure(report: dict, pairs: list[tuple[ContactCase, ShapeResult, ShapeResult]]):
    """Shapes of a few contact cases overlaid (left) and the convergence curve (right).

    The shapes' legend sits below their panels, outside every axes, so that it hides no
    vine and no obstacle. Returns the matplotlib figure.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(15, 5.6))
    grid = fig.add_gridspec(2, 5)
    names = (
        "paper medium (+y)",
        "paper 5 m heavy (+y)",
        "wall heavy (+y)",
        "two heavy (-y)",
        "both medium (+y)",
        "two walls (-y)",
    )
    shown = sorted((p for p in pairs if p[0].name in names), key=lambda p: names.index(p[0].name))
    for k, (case, mj, ref) in enumerate(shown):
        ax = fig.add_subplot(grid[k // 3, k % 3])
        for o in case.obstacles:
            ax.fill(*outline(o).T, color="0.7", zorder=0, lw=0)
            ax.plot(*outline(o, 0.05).T, ls=":", color="0.4", lw=0.8)
        ax.plot(*ref.points.T, "-", color="tab:blue", lw=4, alpha=0.35, label="optimiser")
        ax.plot(*mj.points.T, ".-", color="tab:red", lw=1, ms=2.5, label="MuJoCo")
        err = float(np.linalg.norm(mj.tip - ref.tip)) * 1e3
        ax.set_title(
            f"{case.name}: L={case.length:g} m, K={case.kappa:g}\ntip gap {err:.2f} mm", fontsize=8
        )
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
        if k == 0:
            handles, labels = ax.get_legend_handles_labels()
    bx = fig.add_subplot(grid[:, 3:])
    c, w = report["contact"], report["walls"]
    convergence_panel(
        bx,
        report["convergence"],
        "MuJoCo free tip vs closed-form arc (Eq. 2)",
        "segments N (3 m vine, kappa = 1.3 1/m)",
    )
    bx.set_title(
        f"tip gap to the optimiser: {c['cases']} circle cases median "
        f"{c['tip_error_m']['median'] * 1e3:.2f} mm, max {c['tip_error_m']['max'] * 1e3:.2f} mm;"
        f"\n{w['cases']} wall cases median {w['tip_error_m']['median'] * 1e3:.2f} mm, "
        f"max {w['tip_error_m']['max'] * 1e3:.2f} mm",
        fontsize=9,
    )
    fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))  # room for the shapes' legend below them
    if shown:
        fig.legend(
            handles, labels, loc="lower center", bbox_to_anchor=(0.3, 0.0), ncol=2, fontsize=8
        )
    return fig
