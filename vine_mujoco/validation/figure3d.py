"""The 3D fidelity figure: contact shapes in space and the free tip's convergence.

Four contact cases of :func:`vine_mujoco.validation.fidelity3d.contact_cases3d` drawn in
perspective (the optimiser's backbone thick and blue, MuJoCo's segment ends red, the
obstacles grey), and the free-tip error against the segment count (log-log, with
``N^-2``). The shapes are solved again here (a few seconds); the numbers in the titles
come from the report. Lengths in m.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles3d import Box, Cylinder, SceneObstacle3D
from vine_mujoco.config.shape3d import ShapeQuery3D
from vine_mujoco.reference.interaction3d import quasi_static_shape3d
from vine_mujoco.validation.fidelity import convergence_panel, write_figure
from vine_mujoco.validation.fidelity3d import RAMP_STEPS, contact_cases3d, mujoco_shape3d

FIGURE_CASES = ("slanted post 0", "box 1 yaw -0.7", "post and sphere 2", "slab above")
"""The contact cases the figure draws."""


def _sphere_mesh(centre: NDArray, r: float, n: int = 16) -> tuple[NDArray, NDArray, NDArray]:
    u, v = np.meshgrid(np.linspace(0.0, 2.0 * np.pi, n), np.linspace(0.0, np.pi, n // 2))
    return (
        centre[0] + r * np.cos(u) * np.sin(v),
        centre[1] + r * np.sin(u) * np.sin(v),
        centre[2] + r * np.cos(v),
    )


def _tube_mesh(a: NDArray, b: NDArray, r: float, n: int = 16) -> tuple[NDArray, NDArray, NDArray]:
    axis = b - a
    t = axis / np.linalg.norm(axis)
    side = np.cross(t, [0.0, 0.0, 1.0] if abs(t[2]) < 0.9 else [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    up = np.cross(t, side)
    u, s = np.meshgrid(np.linspace(0.0, 2.0 * np.pi, n), np.linspace(0.0, 1.0, 2))
    pts = [a[i] + s * axis[i] + r * (np.cos(u) * side[i] + np.sin(u) * up[i]) for i in range(3)]
    return pts[0], pts[1], pts[2]


def _box_edges(box: Box) -> list[NDArray]:
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
    world = (corners * np.array(box.half)) @ rot.T + np.array(box.center)
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8)]
    return [world[[a, b]] for a, b in pairs if np.sum(corners[a] != corners[b]) == 1]


def draw_obstacle(ax, ob: SceneObstacle3D) -> None:
    """Draw one obstacle on the 3D axes ``ax`` (a surface, or a box's edges)."""
    style = {"color": "0.6", "alpha": 0.35, "linewidth": 0}
    if isinstance(ob, Box):
        for edge in _box_edges(ob):
            ax.plot(*edge.T, color="0.4", lw=1.0)
        return
    axis = np.array(ob.axis)
    ax.plot_surface(*_sphere_mesh(axis[:3], ob.radius), **style)
    if isinstance(ob, Cylinder):
        ax.plot_surface(*_sphere_mesh(axis[3:], ob.radius), **style)
        ax.plot_surface(*_tube_mesh(axis[:3], axis[3:], ob.radius), **style)


def fidelity3d_figure(report: dict):
    """The figure of :func:`plot_fidelity3d` (a matplotlib figure)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = {c.name: c for c in contact_cases3d()}
    rows = {r["case"]: r for r in report["contact"]["rows"] if "max_m" in r}
    fig = plt.figure(figsize=(15, 7.5))
    for k, name in enumerate(FIGURE_CASES):
        case = cases[name]
        ref, _ = quasi_static_shape3d(
            ShapeQuery3D(case.length, case.kappa, case.phi, case.obstacles, ramp_steps=RAMP_STEPS)
        )
        sim, _ = mujoco_shape3d(case.length, case.kappa, case.phi, case.obstacles)
        ax = fig.add_subplot(2, 3, (1, 2, 4, 5)[k], projection="3d")
        for ob in case.obstacles:
            draw_obstacle(ax, ob)
        ax.plot(*ref.points.T, "-", color="tab:blue", lw=4, alpha=0.4, label="optimiser")
        ax.plot(*sim.points().T, ".", color="tab:red", ms=3, label="MuJoCo")
        pts = np.vstack([ref.points, sim.points()])
        lo, hi = pts.min(axis=0) - 0.3, pts.max(axis=0) + 0.3
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(tuple(hi - lo))
        ax.tick_params(labelsize=6)
        # the study's number; a case the run left out (--quick): the same distance, drawn
        gap = rows.get(name, {}).get(
            "max_m", np.linalg.norm(sim.points() - ref.points, axis=1).max()
        )
        gap *= 1e3
        ax.set_title(
            f"{name}: L={case.length:g} m, kappa={case.kappa:g}, phi={case.phi:.2f}\n"
            f"largest gap {gap:.2f} mm",
            fontsize=8,
        )
        if k == 0:
            ax.legend(fontsize=7, loc="upper left")
    bx = fig.add_subplot(1, 3, 3)
    conv = report["convergence"]
    convergence_panel(
        bx,
        conv["rows"],
        "MuJoCo free tip vs Eq. 1-2",
        f"segments N ({conv['length']:g} m, kappa {conv['kappa']:g}, phi {conv['phi']:g})",
    )
    c = report["contact"]["max_m_without_jumps"]
    free = report["free"]["tip_error_m"]
    bx.set_title(
        f"free tip: {free['cases']} cases, median {free['median'] * 1e3:.2f} mm, max "
        f"{free['max'] * 1e3:.2f} mm\ncontact: {c['cases']} cases (no jump), largest gap median "
        f"{c['median'] * 1e3:.2f} mm, max {c['max'] * 1e3:.2f} mm",
        fontsize=8,
    )
    fig.tight_layout()
    return fig


def plot_fidelity3d(report: dict, path: str | Path) -> Path:
    """Write the 3D fidelity figure of ``report`` (``run_fidelity3d``'s) atomically to ``path``."""
    return write_figure(fidelity3d_figure(report), path)


__all__ = ["FIGURE_CASES", "draw_obstacle", "fidelity3d_figure", "plot_fidelity3d"]
