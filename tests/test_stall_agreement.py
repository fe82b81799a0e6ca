"""The two backends take the same stall and slide decisions where a decision sat on an edge.

Each case is one circle of an episode of ``vine-mujoco stress --episodes 200 --obstacles
1-6 --walls 0-3 --seed 11`` that parted the backends before (episodes 193 and 71; the
other obstacles of those episodes are never touched in these steps).
"""

import numpy as np

from vine_mujoco.config.obstacles import Obstacle
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.physics.depths import chain_points
from vine_mujoco.physics.substep import CUT_BACK, check_substep


def tips(obstacle, actions):
    out = {}
    for backend in ("mujoco", "analytic"):
        env = VineNavEnv(backend=backend, obstacles=[obstacle], goal=(9.0, 9.0))
        env.reset(seed=0)
        for a in actions:
            *_, info = env.step(a)
        out[backend] = (info["tip"], info["blocked"], info["contacts"])
    return out


def test_a_tip_grown_onto_a_circle_while_steering_is_held_there_on_both_backends():
    # the last step grows 14.7 mm to the first touch and steers left in the same settle;
    # MuJoCo's settle let the tip, landed on the surface to the last bit, go 2.4 mm in
    # (its contact did not exist yet, and the near test took the point as held): undone,
    # it stalled 22 mm from the analytic tip
    circle = Obstacle(1.8089083822605887, 0.14804639638215367, 0.2546650600425811)
    out = tips(circle, [0, 3, 5, 4, 4, 0, 0, 0, 1, 1, 3, 1])
    (tm, bm, _), (ta, ba, _) = out["mujoco"], out["analytic"]
    assert bm and ba  # both stall against it
    assert np.hypot(*(tm - ta)) < 1e-4


def test_a_tip_resting_on_a_circle_stays_on_it_when_steered_on_both_backends():
    # the last step steers a stalled tip (resting on the circle within the optimiser's
    # 1e-6 m) by +0.02 1/m; the analytic model took the warm start as free of contact
    # and returned the free arc, 6.4 mm off the circle and 106 mm from MuJoCo's tip,
    # where continuation in 16 sub-steps stays on it (as MuJoCo does)
    circle = Obstacle(3.916894538336862, 0.2540760890531102, 0.4402034488885319)
    actions = [4, 4, 1, 1, 1, 3, 3, 4, 0, 2, 5, 2, 5, 1, 4, 0, 5, 2, 2, 0, 5, 3, 1, 1]
    actions += [1, 1, 3, 3, 5, 0, 0, 2, 5, 5, 2, 2, 5, 0, 5, 0, 5, 2, 3, 4, 0, 3, 1]
    out = tips(circle, actions)
    (tm, _, cm), (ta, _, ca) = out["mujoco"], out["analytic"]
    assert cm and ca  # both still touch it
    assert np.hypot(*(tm - ta)) < 2e-3  # the two models' contact shapes, 1 mm apart


def test_a_point_landed_exactly_on_a_surface_is_still_checked_for_tunnelling():
    # two segments along +x; the tip lies on the safe circle to the last bit (start 0),
    # where MuJoCo holds no contact; the substep swings it 10 mm into the circle
    edges = np.array([0.5, 0.5])
    axes = np.array([[1.0, 0.3, 1.0, 0.3]])
    reach = np.array([0.3])
    q_start = np.zeros(2)
    qpos = np.array([0.01, 0.0])
    p = np.empty((2, 2))
    chain_points(q_start, 0, edges, 0, p)
    assert np.hypot(*(p[-1] - axes[0, :2])) - reach[0] == 0.0
    status = check_substep(
        q_start,
        qpos,
        np.zeros(2),
        0,
        edges,
        np.array([0.0, 0.5]),
        np.array([0.5, 1.0]),
        axes,
        reach,
        3e-4,
        False,
        0,
        0.0,
        3,
        np.empty((4, 2)),
        np.empty((4, 2)),
        np.zeros(3, dtype=np.int64),
    )
    assert status == CUT_BACK
    chain_points(qpos, 0, edges, False, p)
    assert -3e-4 <= np.hypot(*(p[-1] - axes[0, :2])) - reach[0] <= 0.0  # landed just inside
