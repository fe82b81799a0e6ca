"""Random 3D scenes: the seeded generator, its clearances, and its scene files."""

import itertools
import math

import numpy as np
import pytest

from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, Sphere, check_obstacles3d
from vine_mujoco.config.scene3d import RandomScene3D, load_scene3d, write_scene3d
from vine_mujoco.core.geometry3d import segment_gap
from vine_mujoco.core.scenes3d import sample_scene3d, start_line

RR = 0.05
SPEC = RandomScene3D(spheres=(2, 4), posts=(1, 2), boxes=(1, 2), z_range=(-1.0, 1.0))


def surface_points(ob, n=9):
    """Points on the obstacle's surface: a grid on each box face, or along a sphere/post."""
    if isinstance(ob, Box):
        c, h = np.array(ob.center), np.array(ob.half)
        cy, sy = math.cos(ob.yaw), math.sin(ob.yaw)
        rot = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        g = np.linspace(-1, 1, n)
        pts = []
        for axis, sign in itertools.product(range(3), (-1, 1)):
            for u, v in itertools.product(g, g):
                local = np.empty(3)
                local[axis] = sign
                local[[a for a in range(3) if a != axis]] = (u, v)
                pts.append(c + rot @ (local * h))
        return np.array(pts)
    rng = np.random.default_rng(0)
    axis = np.array(ob.axis)
    t = rng.uniform(size=(200, 1))
    d = rng.normal(size=(200, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return axis[:3] + t * (axis[3:] - axis[:3]) + ob.radius * d


def line_points(start, n=400):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return start[0] + t * (start[1] - start[0])


def test_the_same_seed_gives_the_same_scene_and_seeds_differ():
    start = start_line(1.0)
    scenes = [sample_scene3d(SPEC, np.random.default_rng(s), start, RR) for s in range(10)]
    again = [sample_scene3d(SPEC, np.random.default_rng(s), start, RR) for s in range(10)]
    assert scenes == again
    assert len(set(scenes)) == 10
    for scene in scenes:
        kinds = [type(o) for o in scene.obstacles]
        assert 2 <= kinds.count(Sphere) <= 4 and 1 <= kinds.count(Cylinder) <= 2
        assert 1 <= kinds.count(Box) <= 2
        assert kinds == sorted(kinds, key=[Sphere, Cylinder, Box].index)  # spheres first


def test_no_obstacle_covers_the_base_or_the_start_vine_and_passages_stay_open():
    start = start_line(1.0)
    for seed in range(10):
        scene = sample_scene3d(SPEC, np.random.default_rng(seed), start, RR)
        check_obstacles3d(scene.obstacles, RR)  # raises for one that covers the base
        for ob in scene.obstacles:
            assert ob.surface_distance((0.0, 0.0, 0.0)) - RR > SPEC.start_clearance
            gaps = [ob.surface_distance(p) for p in line_points(start)]
            assert min(gaps) - RR > SPEC.start_clearance
            if isinstance(ob, Cylinder):
                assert ob.x1 == ob.x2 and ob.y1 == ob.y2  # a vertical post
                assert 1.0 <= ob.length <= 3.0 and 0.2 <= ob.radius <= 0.5
            if isinstance(ob, Box):
                assert all(0.1 <= h <= 0.5 for h in ob.half) and 0.0 <= ob.yaw < math.pi
            centre = ob.center if isinstance(ob, Box) else np.mean(np.reshape(ob.axis, (-1, 3)), 0)
            assert 0.6 <= centre[0] <= 4.0 and -3.0 <= centre[1] <= 3.0
            assert -1.0 <= centre[2] <= 1.0
        for a, b in itertools.combinations(scene.obstacles, 2):
            if isinstance(a, Box) or isinstance(b, Box):
                box, other = (a, b) if isinstance(a, Box) else (b, a)
                gap = min(other.surface_distance(p) for p in surface_points(box))
            else:
                ax, bx = np.array(a.axis), np.array(b.axis)
                gap = segment_gap(ax[:3], ax[3:], bx[:3], bx[3:]) - a.radius - b.radius
            assert gap >= SPEC.passage - 1e-9


def test_a_turned_base_keeps_its_own_start_vine_and_goals_clear():
    base = BasePose3D(1.0, -1.0, 0.5, heading=(0.0, 1.0, 1.0))
    start = start_line(1.5, base)
    np.testing.assert_allclose(start[1], [1.0, -1.0 + 1.5 / math.sqrt(2), 0.5 + 1.5 / math.sqrt(2)])
    goal = (2.0, 0.5, 1.0)
    for seed in range(5):
        rng = np.random.default_rng(seed)
        scene = sample_scene3d(SPEC, rng, start, RR, base=base, keep_clear=(goal,))
        assert scene.base == base
        check_obstacles3d(scene.obstacles, RR, base)
        for ob in scene.obstacles:
            assert min(ob.surface_distance(p) for p in line_points(start)) - RR > 0.05
            assert ob.surface_distance(goal) > RR


def test_a_random_scene_writes_as_a_3d_scene_file_and_reads_back(tmp_path):
    scene = sample_scene3d(SPEC, np.random.default_rng(3), start_line(1.0), RR)
    path = write_scene3d(tmp_path / "random.yaml", scene)
    assert path.read_text().startswith("dimension: 3\n")
    assert load_scene3d(path) == scene


def test_a_scene_that_cannot_be_placed_is_a_clear_error():
    crowded = RandomScene3D(spheres=(12, 12), radius=(0.5, 0.5), x_range=(1, 2), y_range=(0, 1))
    with pytest.raises(ValueError, match="cannot place sphere"):
        sample_scene3d(crowded, np.random.default_rng(0), start_line(1.0), RR)
    with pytest.raises(ValueError, match=r"start must be a polyline of shape \(P >= 2, 3\)"):
        sample_scene3d(SPEC, np.random.default_rng(0), np.zeros((2, 2)), RR)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"spheres": (3, 1)}, "spheres must be"),
        ({"boxes": (0, 13)}, "boxes must be"),
        ({"posts": (0.5, 1)}, "posts must be integers"),
        ({"radius": (0.0, 0.5)}, "radius must be"),
        ({"half_size": (0.1, float("nan"))}, r"half_size\[1\] must be a finite number"),
        ({"post_height": (-1.0, 1.0)}, "post_height must be"),
        ({"z_range": (0.0, 12.0)}, "z_range must be"),
        ({"passage": -0.1}, "passage must be a finite number >= 0"),
        ({"start_clearance": True}, "start_clearance must be a finite number"),
    ],
)
def test_bad_random_scene3d_parameters_are_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        RandomScene3D(**kwargs)
