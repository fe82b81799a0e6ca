"""Nothing passes through anything: blocked growth, sliding, no jumps, on both backends."""

import math

import numpy as np
import pytest

from vine_mujoco.config import PAPER_OBSTACLE, as_obstacles
from vine_mujoco.core.sliding import slide, stalled
from vine_mujoco.core.zones import first_touch, safe_zones, swept_depth
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.interaction import InteractionModel
from vine_mujoco.reference.vine import AnalyticVine
from vine_mujoco.validation.stress import random_obstacles

GAP = [(2.5, 0.52, 0.5), (2.5, -0.52, 0.5)]
"""Two obstacles leaving a 4 cm gap; the vine is 10 cm wide."""
BACKENDS = ("mujoco", "analytic")


def _deepest(points, obstacles, rr=0.05):
    return max(float(np.max(r + rr - np.hypot(*(points - (x, y)).T))) for x, y, r in obstacles)


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_vine_stalls_before_a_gap_narrower_than_itself(backend):
    env = VineNavEnv(backend=backend, obstacles=GAP, goal=(9.0, 9.0))
    env.reset(seed=0)
    for _ in range(40):  # "grow straight"
        obs, _, _, _, info = env.step(3)
        assert _deepest(env.backbone(), GAP) <= 1e-3
        assert info["settled"]
    assert info["blocked"] and info["tip"][0] < 2.5
    # the wedge where the two safe circles meet: x = 2.5 - sqrt(0.55^2 - 0.52^2)
    assert info["tip"][0] == pytest.approx(2.5 - math.sqrt(0.55**2 - 0.52**2), abs=2e-3)
    # the observation holds the length actually grown, and no growth rate
    assert obs[0] == pytest.approx(env.length) and obs[0] < 2.4
    assert obs[2] == 0.0


def test_both_backends_stall_at_the_same_place_before_the_gap():
    tips, lengths, bodies = [], [], []
    for backend in BACKENDS:
        env = VineNavEnv(backend=backend, obstacles=GAP, goal=(9.0, 9.0))
        env.reset(seed=0)
        for _ in range(20):
            info = env.step(3)[4]
        tips.append(info["tip"])
        lengths.append(env.length)
        bodies.append(env.backbone())
    assert np.hypot(*(tips[0] - tips[1])) < 1e-3
    # Wedged, the vine grows only as far as the tip first jams (grow_step's halving):
    # no length beyond it for the body to bow with. Before 0.12 the optimiser's last
    # increment went 1.4 mm past, and its body bowed 35 mm sideways (MuJoCo's 2 mm).
    wedge = 2.5 - math.sqrt(0.55**2 - 0.52**2)
    assert lengths == pytest.approx([wedge, wedge], abs=1e-4)
    assert bodies[0].shape == bodies[1].shape
    assert np.max(np.hypot(*(bodies[0] - bodies[1]).T)) < 1e-4
    assert np.max(np.abs(bodies[1][:, 1])) < 3e-3


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_head_on_obstacle_stops_the_tip_where_it_touches(backend):
    obstacles = [(3.0, 0.0, 0.3)]
    env = VineNavEnv(backend=backend, obstacles=obstacles, goal=(9.0, 9.0), kappa0=0.0)
    env.reset(seed=0)
    for _ in range(30):
        info = env.step(3)[4]
    assert info["blocked"]
    assert info["tip"][0] == pytest.approx(3.0 - 0.35, abs=1e-3)  # touching, not inside
    assert abs(info["tip"][1]) < 1e-6 and env.length == pytest.approx(2.65, abs=1e-3)


@pytest.mark.parametrize("backend", BACKENDS)
def test_an_oblique_contact_slides_along_the_surface(backend):
    obstacles = [(2.0, 0.3, 0.3)]  # the straight tip meets it 50 degrees off its normal
    env = VineNavEnv(backend=backend, obstacles=obstacles, goal=(9.0, 9.0), kappa0=0.0)
    env.reset(seed=0)
    touched = False
    for _ in range(25):
        info = env.step(3)[4]
        touched = touched or bool(info["contacts"])
        assert not info["blocked"]
        assert _deepest(env.backbone(), obstacles) <= 1e-3
    assert touched and env.length == pytest.approx(3.5)
    assert info["tip"][1] < -0.05  # deflected away from the obstacle, past it
    assert info["tip"][0] > 2.3


def test_the_backends_agree_while_sliding():
    tips = []
    for backend in BACKENDS:
        env = VineNavEnv(backend=backend, obstacles=[(2.0, 0.3, 0.3)], goal=(9, 9), kappa0=0.0)
        env.reset(seed=0)
        for _ in range(25):
            info = env.step(3)[4]
        tips.append(info["tip"])
    assert np.hypot(*(tips[0] - tips[1])) < 5e-3


def test_the_analytic_vine_does_not_jump_across_obstacles_when_growth_meets_one():
    # The stress test's first episode (seed 1): at step 18 the optimiser, warm-started
    # with the tip inside an obstacle, used to put the tip 0.57 m away, across a channel
    # between two obstacles; now both backends stall at its mouth.
    rng = np.random.default_rng(1)
    obstacles = random_obstacles(rng, 3, 1.0, 0.05)
    actions = [int(a) for a in rng.integers(6, size=100)][:19]
    tips = {}
    for backend in BACKENDS:
        env = VineNavEnv(backend=backend, obstacles=obstacles, goal=(9.0, 9.0))
        env.reset(seed=1)
        last = env.backbone()[-1]
        for a in actions:
            info = env.step(a)[4]
            tip = env.backbone()[-1]
            assert np.hypot(*(tip - last)) < 0.1 + 0.02 * env.length**2 / 2 + 0.01
            last = tip
        tips[backend] = (last, info["blocked"])
    assert tips["mujoco"][1] and tips["analytic"][1]
    assert np.hypot(*(tips["mujoco"][0] - tips["analytic"][0])) < 2e-3


def test_an_optimiser_stopped_short_restarts_from_where_it_stopped_and_converges():
    # SLSQP stopped short once in the seed-11 stress run of 0.10 (episode 422, step 49:
    # status 8 after 38 iterations, a segment end 0.06 mm inside an obstacle); with the
    # laid arcs of 0.11 that step converges at once, so the restart is provoked here: the
    # paper's obstacle needs 48 iterations from the straight vine, and a limit of 30 stops
    # the first run short.
    model = InteractionModel(3.0, 38, [PAPER_OBSTACLE], contact="ends")
    straight = np.zeros(38)
    full = model.solve(1.0, x0=straight, free_shortcut=False)
    assert full.success and full.iterations == 48
    short = model.solve(1.0, x0=straight, maxiter=30, free_shortcut=False)
    assert short.success and 30 < short.iterations <= 60
    np.testing.assert_allclose(short.points, full.points, rtol=0, atol=1e-6)
    assert model.constraint_values(short.kappas).min() >= -1e-6
    never = model.solve(1.0, x0=straight, maxiter=10, free_shortcut=False)  # twice 10: short
    assert not never.success


def test_a_wedged_settle_stops_at_once_instead_of_at_the_substep_limit():
    sim = VineSim(obstacles=GAP, length=1.0, kappa=0.01)
    for _ in range(13):
        sim.step(0.1, 0.0)
    sim.grow(0.0222)  # straight into the wedge: no configuration resolves both contacts
    info = sim.settle()
    assert not info.converged and info.substeps < 10


def test_first_touch_along_a_path():
    centers, reach = np.array([[1.0, 0.0]]), np.array([0.25])
    path = np.array([[0.0, 0.0], [0.5, 0.0], [2.0, 0.0]])
    assert first_touch(path, centers, reach) == pytest.approx(0.75)
    assert first_touch(path, centers, reach, skip=(0,)) == math.inf
    away = np.array([[0.75, 0.0], [0.0, 0.0]])  # starting on the circle, heading out
    assert first_touch(away, centers, reach) == math.inf
    assert first_touch(away[::-1], centers, reach) == pytest.approx(0.75)


def test_the_tip_slides_outside_its_friction_cone_and_stalls_inside_it():
    n = np.array([[-1.0, 0.0]])  # the surface faces -x
    assert np.allclose(slide(np.array([1.0, 0.0]), n), 0.0)
    assert np.allclose(slide(np.array([0.6, 0.8]), n), [0.0, 0.8])
    tip, centers = np.array([0.0, 0.0]), np.array([[1.0, 0.0]])
    for degrees, expect in ((10.0, True), (20.0, False), (60.0, False)):  # mu = 0.3: 16.7 deg
        assert stalled(tip, math.radians(degrees), centers, 0.3, (0,)) is expect
    wedge = np.array([[-0.6, 0.8], [-0.6, -0.8]])  # two surfaces meeting ahead of the tip
    assert np.allclose(slide(np.array([1.0, 0.0]), wedge), 0.0)


def test_the_swept_check_tells_a_slide_from_a_pass_through():
    centers, reach = np.array([[0.0, 0.0]]), np.array([0.5])
    a = np.array([[0.5 * math.cos(0.2), 0.5 * math.sin(0.2)]])
    b = np.array([[0.5 * math.cos(-0.2), 0.5 * math.sin(-0.2)]])
    assert swept_depth(a, b, centers, reach, 0.05) <= 1e-12  # along the surface
    assert swept_depth(np.array([[-0.6, 0.0]]), np.array([[0.6, 0.0]]), centers, reach, 0.05) > 0.4


def test_a_contact_that_flickers_on_and_off_ends_the_settle_instead_of_cycling():
    # From the stress test (1-6 circles, seed 11, episode 692): the tip rests on an
    # obstacle; a substep with the contact pushes it just clear, the next without it
    # moves it back in (cut back to land), and so on. It used to run to the substep limit.
    obstacles = [
        (2.940710401438301, 2.3151297958749026, 0.35217539242077534),
        (1.9832759447702584, -0.02091611803536564, 0.268427193701259),
        (1.4553094087441054, -0.03765114875018982, 0.28476846587968463),
    ]
    env = VineNavEnv(backend="mujoco", obstacles=obstacles, goal=(9.0, 9.0))
    env.reset(seed=703)
    for a in [4, 1, 5, 5, 3, 0, 0, 4]:
        info = env.step(a)[4]
        assert info["settled"] and info["substeps"] < 50
        assert _deepest(env.backbone(), obstacles) <= 1e-3


@pytest.mark.parametrize("angle_deg, stalls", [(16.0, True), (17.4, False)])
def test_both_backends_judge_the_friction_cone_by_the_tangent_at_the_tip(angle_deg, stalls):
    # A curved vine whose tip touches a circle met at angle_deg from the inward normal,
    # on the side where the tip chord of the MuJoCo chain (it lags the tangent by
    # kappa e / 2 = 1.1 degrees) lies inside the cone (atan 0.3 = 16.7 degrees) at 17.4.
    s, kappa, rr, r_o = 2.0, 0.5, 0.05, 0.3
    tangent = kappa * s  # Eq. 1: the free arc's heading at the tip
    grown = []
    for sim_cls in (VineSim, AnalyticVine):
        probe = sim_cls(length=s, kappa=kappa)
        assert probe.push_heading() == pytest.approx(tangent, abs=1e-9)
        a = tangent - math.radians(angle_deg)
        centre = probe.tip() + (r_o + rr + 5e-4) * np.array([math.cos(a), math.sin(a)])
        vine = sim_cls(obstacles=[(*centre, r_o)], length=s, kappa=kappa)
        step = vine.step(ds=0.1)
        assert step.blocked  # sliding turns the tip into the cone within 0.1 m
        grown.append(step.grown)
    if stalls:
        assert grown == [0.0, 0.0]
    else:  # the tip slid before it stalled, the same length on both
        assert min(grown) > 0.02 and abs(grown[0] - grown[1]) < 1e-9


@pytest.mark.parametrize("sim_cls", [VineSim, AnalyticVine])
def test_both_backends_refuse_a_start_through_an_obstacle_and_bad_lengths(sim_cls):
    with pytest.raises(ValueError, match=r"obstacles\[0\]: the initial vine .* intersects it"):
        sim_cls(obstacles=[(0.5, 0.5, 0.1)], length=1.0, kappa=2.0)
    for length, match in ((-1.0, "length must be > 0"), (10.0, "max_length")):
        with pytest.raises(ValueError, match=match):
            sim_cls(length=length)
    vine = sim_cls(length=1.0)
    for ds, match in (
        (-0.1, "ds must be >= 0"),
        (float("nan"), "ds must be"),
        (10.0, "max_length"),
    ):
        with pytest.raises(ValueError, match=match):
            vine.step(ds=ds)
    with pytest.raises(ValueError, match="dkappa"):
        vine.step(ds=0.1, dkappa=float("inf"))


def test_the_deepest_point_by_blocks_equals_every_point_against_every_zone():
    """deepest() skips blocks of points far from a zone; the maximum must be the same."""
    from vine_mujoco.core.geometry import as_axes, axis_distance, deepest

    rng = np.random.default_rng(5)
    for _ in range(300):
        n, k = int(rng.integers(1, 70)), int(rng.integers(1, 10))
        points = np.cumsum(rng.normal(0.0, 0.08, (n, 2)), axis=0) + rng.uniform(-1, 1, 2)
        ends = rng.uniform(-3.0, 3.0, (k, 2))
        axes = np.hstack([ends, ends + rng.normal(0.0, 0.5, (k, 2)) * (rng.random((k, 1)) < 0.4)])
        reach = rng.uniform(0.1, 0.8, k)
        brute = float(np.max(reach[None, :] - axis_distance(points, as_axes(axes))))
        assert deepest(points, axes, reach) == brute


def test_the_backends_agree_within_a_millimetre_along_the_golden_obstacle_trajectory():
    # the action rule of tests/golden/make_golden.py: bend left and grow until the vine
    # touches the paper's obstacle, then random actions mostly bending left (the golden
    # analytic trajectory's 80 steps, 18 of them in contact)
    tips, contact_steps = {}, {}
    for backend in BACKENDS:
        env = VineNavEnv(backend=backend, obstacles=[(1.0, 2.0, 0.5)], goal=(0.5, 3.0))
        env.reset(seed=0)
        rng = np.random.default_rng(7)
        touched, rows = False, []
        for _ in range(80):
            p = [0.35, 0.25, 0.1, 0.1, 0.1, 0.1]
            obs, _, term, _, info = env.step(int(rng.choice(6, p=p)) if touched else 1)
            touched = touched or bool(info["contacts"])
            rows.append((info["tip"].copy(), bool(info["contacts"])))
            if term or obs[0] >= 5.0 - 1e-6:
                env.reset(seed=len(rows))
                touched = False
        tips[backend] = np.array([t for t, _ in rows])
        contact_steps[backend] = sum(c for _, c in rows)
    assert contact_steps["mujoco"] == contact_steps["analytic"] == 18
    gap = np.hypot(*(tips["mujoco"] - tips["analytic"]).T)
    assert gap.max() < 1e-3  # 0.64 mm (7.6 mm with the paper's equal arcs, 0.10)


@pytest.mark.parametrize(
    "obstacle",
    [
        (4.2, 0.26, 0.02),
        (4.3, 0.25, 0.002),
        (4.25, 0.3, 0.01),
        (4.2, 0.24, 4.2, 0.30, 0.005),  # a short thin wall
    ],
)
def test_a_swinging_body_does_not_sweep_over_a_small_post(obstacle):
    # Found in a new user's trial of 0.11: a 4.5 m vine steered by 0.02 1/m a step swings
    # its end segments about 0.2 m, further than a small post's safe circle is wide, and
    # the optimiser's answer lay across the post with a swept check that took the path
    # for a slide. MuJoCo stops against the post; so must the optimiser.
    tips = {}
    for cls in (AnalyticVine, VineSim):
        vine = cls(obstacles=[obstacle], length=4.5, kappa=0.0)
        before = vine.points().copy()
        for _ in range(6):
            vine.step(0.0, 0.02)
            after = vine.points()
            zones = safe_zones(as_obstacles([obstacle]), 0.05)
            assert swept_depth(before, after, *zones, 0.05, strict=True) < 1e-3, cls.__name__
            before = after.copy()
        tips[cls.__name__] = vine.points()[-1]
    assert np.hypot(*(tips["AnalyticVine"] - tips["VineSim"])) < 1e-3
    assert tips["VineSim"][1] < 0.5  # held by the post (the free tip swings on to y = 1.2 m)
