"""3D obstacles, the 3D base pose and 3D scene files: values, errors, geometry."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from vine_mujoco.config import load_scene
from vine_mujoco.config.obstacles import BasePose, Obstacle, Wall
from vine_mujoco.config.obstacles3d import (
    BasePose3D,
    Box,
    Cylinder,
    Sphere,
    as_obstacles3d,
    check_obstacles3d,
)
from vine_mujoco.config.scene3d import Scene3D, load_scene3d, write_scene3d
from vine_mujoco.core.geometry3d import (
    box_distance,
    chord_parameters,
    clearance_constraints,
    surface_distances,
)

DOC = """\
dimension: 3
obstacles:
  - sphere: [1.0, 1.5, 0.5, 0.4]
  - cylinder: [2.0, -1.0, -1.0, 2.0, -1.0, 1.0, 0.3]
  - box: [3.0, 0.0, 0.0, 0.5, 0.2, 1.0]
  - box: [3.0, 2.0, 0.0, 0.5, 0.2, 1.0, 0.3]
base: [0.0, 0.0, 0.5, 0.0, 0.0, 2.0]
"""


def test_the_yaml_form_parses_to_golden_obstacles_and_base():
    scene = Scene3D.from_mapping(yaml.safe_load(DOC))
    assert scene.obstacles == (
        Sphere(1.0, 1.5, 0.5, 0.4),
        Cylinder(2.0, -1.0, -1.0, 2.0, -1.0, 1.0, 0.3),
        Box(3.0, 0.0, 0.0, 0.5, 0.2, 1.0),
        Box(3.0, 2.0, 0.0, 0.5, 0.2, 1.0, 0.3),
    )
    assert scene.base == BasePose3D(0.0, 0.0, 0.5, heading=(0.0, 0.0, 1.0))
    assert Scene3D.from_mapping(scene.to_mapping()) == scene
    assert Scene3D.from_mapping({"dimension": 3, "obstacles": []}) == Scene3D()


def test_a_scene_file_round_trips_and_file_errors_name_the_path(tmp_path: Path):
    scene = Scene3D.from_mapping(yaml.safe_load(DOC))
    path = write_scene3d(tmp_path / "s.yaml", scene)
    assert load_scene3d(path) == scene
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    with pytest.raises(ValueError, match=r"empty.yaml: the scene file is empty"):
        load_scene3d(empty)
    with pytest.raises(ValueError, match=r"nope.yaml: cannot read the scene file"):
        load_scene3d(tmp_path / "nope.yaml")


BAD = [
    ({"obstacles": []}, r"no 'dimension: 3'"),
    ({"dimension": 2, "obstacles": []}, r"dimension must be 3 in a 3D scene file, got 2"),
    ({"dimension": True, "obstacles": []}, r"dimension must be 3"),
    ({"dimension": 3}, r"no obstacles list"),
    ({"dimension": 3, "obstacles": {}}, r"obstacles must be a list"),
    ({"dimension": 3, "obstacles": [], "goal": 1}, r"goal: unknown key"),
    (
        {"dimension": 3, "obstacles": [{"circle": [1, 2, 0.5]}]},
        r"obstacles\[0\]: circle is a planar entry; in a 3D scene write a vertical cylinder, "
        r"cylinder: \[x, y, z1, x, y, z2, r\]",
    ),
    (
        {"dimension": 3, "obstacles": [{"wall": [0, 1, 2, 1, 0.05]}]},
        r"obstacles\[0\]: wall is a planar entry; in a 3D scene write a box, box: \[cx, cy, cz",
    ),
    ({"dimension": 3, "obstacles": [{"cone": [1]}]}, r"obstacles\[0\] must be a mapping"),
    ({"dimension": 3, "obstacles": [[1, 2, 3, 4]]}, r"obstacles\[0\] must be a mapping"),
    (
        {"dimension": 3, "obstacles": [{"sphere": [1, 2, 3]}]},
        r"obstacles\[0\]: sphere must be \[x, y, z, r\], got \[1, 2, 3\]",
    ),
    (
        {"dimension": 3, "obstacles": [{"box": [1, 2, 3, 1, 1]}]},
        r"box must be \[cx, cy, cz, hx, hy, hz\[, yaw\]\]",
    ),
    (
        {"dimension": 3, "obstacles": [{"cylinder": [0, 0, 0, 0, 0, 1]}]},
        r"cylinder must be \[x1, y1, z1, x2, y2, z2, r\]",
    ),
    (
        {"dimension": 3, "obstacles": [{"sphere": [1, "a", 3, 1]}]},
        r"obstacles\[0\].sphere\[1\] must be a finite number, got 'a'",
    ),
    (
        {"dimension": 3, "obstacles": [{"sphere": [1, 2, 3, 0]}]},
        r"obstacles\[0\].sphere\[3\]: r must be > 0, got 0",
    ),
    (
        {"dimension": 3, "obstacles": [{"box": [1, 2, 3, 1, -1, 1]}]},
        r"obstacles\[0\].box\[4\]: hy must be > 0, got -1",
    ),
    (
        {"dimension": 3, "obstacles": [{"sphere": [1, 2, 3, 1e-6]}]},
        r"obstacles\[0\].sphere: sphere r must be >= 0.0001 m",
    ),
    (
        {"dimension": 3, "obstacles": [{"cylinder": [1, 2, 3, 1, 2, 3, 0.5]}]},
        r"cylinder ends must differ \(a cylinder of length 0 is a sphere: use sphere\)",
    ),
    ({"dimension": 3, "obstacles": [], "base": [0, 0, 0]}, r"base must be \[x, y, z, dx, dy, dz\]"),
    (
        {"dimension": 3, "obstacles": [], "base": [0, 0, 0, 0, 0, 0]},
        r": base heading must be a direction \(dx, dy, dz\) other than 0",
    ),
    ({"dimension": 3, "obstacles": [], "base": [0, 0, 11, 1, 0, 0]}, r"base must lie within"),
]


@pytest.mark.parametrize("data, message", BAD)
def test_every_bad_entry_gets_one_line_naming_the_source_and_key(data, message):
    with pytest.raises(ValueError, match=message) as info:
        Scene3D.from_mapping(data, source="s.yaml")
    text = str(info.value)
    assert text.startswith("s.yaml: ") and "\n" not in text


def test_planar_obstacles_are_refused_with_their_3d_form():
    with pytest.raises(ValueError, match=r"obstacles\[1\]: a circle is a planar entry.*cylinder"):
        as_obstacles3d([Sphere(1, 1, 1, 0.2), Obstacle(1.0, 2.0, 0.5)])
    with pytest.raises(ValueError, match=r"obstacles\[0\]: a wall is a planar entry.*box"):
        Scene3D((Wall(0, 1, 2, 1, 0.05),))


def test_the_3d_base_frame_extends_the_planar_base_pose():
    assert BasePose3D().identity
    np.testing.assert_array_equal(BasePose3D().rotation, np.eye(3))
    for heading in (0.0, 0.7, 2.5, -2.0):
        pose3 = BasePose3D(1.0, -2.0, 0.3, heading=(np.cos(heading), np.sin(heading), 0.0))
        c, s = np.cos(heading), np.sin(heading)
        assert BasePose(1.0, -2.0, heading).heading == heading
        np.testing.assert_allclose(pose3.rotation[:2, :2], [[c, -s], [s, c]], atol=1e-15)
        np.testing.assert_allclose(pose3.rotation[:, 2], [0, 0, 1], atol=1e-15)
    for h in ((0.0, 0.0, 1.0), (0.0, 0.0, -3.0), (0.3, -0.2, 0.9)):
        r = BasePose3D(heading=h).rotation
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-15)
        assert np.linalg.det(r) == pytest.approx(1.0)
        np.testing.assert_allclose(r[:, 0], np.array(h) / np.linalg.norm(h), atol=1e-15)
        assert abs(r[2, 1]) < 1e-15  # n1 horizontal
    with pytest.raises(ValueError, match=r"base heading\[1\] must be a finite number"):
        BasePose3D(heading=(1.0, float("nan"), 0.0))


def test_the_obstacle_checks_name_bounds_and_a_covered_base():
    with pytest.raises(ValueError, match=r"obstacles\[0\] centre must lie within"):
        check_obstacles3d([Sphere(0.0, 0.0, 12.0, 0.5)], 0.05)
    with pytest.raises(ValueError, match=r"obstacles\[0\] ends must lie within"):
        check_obstacles3d([Cylinder(1, 1, -11, 1, 1, 1, 0.2)], 0.05)
    with pytest.raises(ValueError, match=r"obstacles\[1\] covers the base: its surface must be"):
        check_obstacles3d([Sphere(2, 0, 0, 0.5), Box(0.5, 0, 0, 0.46, 1, 1)], 0.05)
    base = BasePose3D(0.0, 0.0, 3.0)
    check_obstacles3d([Box(0.5, 0, 0, 0.46, 1, 1)], 0.05, base)  # the base is above it
    with pytest.raises(ValueError, match=r"box yaw must be a finite number"):
        Box(0, 0, 0, 1, 1, 1, float("inf"))


def _random_points(n: int = 200, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-2.0, 2.0, size=(n, 3))


OBSTACLES = (
    Sphere(0.2, -0.3, 0.1, 0.5),
    Cylinder(-1.0, 0.5, -1.0, 1.0, 0.2, 1.5, 0.3),
    Cylinder(0.5, 0.5, -3.0, 0.5, 0.5, 3.0, 0.4),
    Box(0.1, 0.2, -0.3, 0.8, 0.4, 0.6, 0.7),
)


def test_array_distances_agree_with_the_obstacles_own_and_their_normals_are_gradients():
    pts = _random_points()
    dist, normal = surface_distances(pts, OBSTACLES)
    for k, ob in enumerate(OBSTACLES):
        own = [ob.surface_distance(p) for p in pts]
        np.testing.assert_allclose(dist[k], own, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=2), 1.0, atol=1e-14)
    h = 1e-7
    for axis in range(3):
        e = np.zeros(3)
        e[axis] = h
        num = surface_distances(pts + e, OBSTACLES)[0] - surface_distances(pts - e, OBSTACLES)[0]
        # away from a box's inner ridges, the distance is smooth
        np.testing.assert_allclose(num / (2 * h), normal[..., axis], atol=2e-5)


def test_box_distance_golden_values():
    box = Box(0.0, 0.0, 0.0, 1.0, 0.5, 0.25, np.pi / 2)  # turned: its x along world y
    dist, normal = box_distance(np.array([[0.0, 2.0, 0.0], [1.0, 0.0, 0.0], [0, 0, 0.1]]), box)
    np.testing.assert_allclose(dist, [1.0, 0.5, -0.15], atol=1e-15)
    np.testing.assert_allclose(normal, [[0, 1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    corner = box_distance(np.array([[0.5 + 3.0, 1.0 + 4.0, 0.0]]), box)[0]
    assert corner[0] == pytest.approx(5.0)


def test_the_clearance_constraints_vanish_at_the_safe_distance_with_their_gradients():
    r_r = 0.05
    pts = _random_points(seed=4)
    vals, grads = clearance_constraints(pts, OBSTACLES, r_r)
    dist = surface_distances(pts, OBSTACLES)[0]
    assert np.array_equal(vals >= 0.0, dist >= r_r - 1e-15)
    h = 1e-7
    for axis in range(3):
        e = np.zeros(3)
        e[axis] = h
        num = clearance_constraints(pts + e, OBSTACLES, r_r)[0]
        num -= clearance_constraints(pts - e, OBSTACLES, r_r)[0]
        np.testing.assert_allclose(num / (2 * h), grads[..., axis], atol=1e-4)


def test_the_planar_loader_sends_a_3d_file_to_the_3d_loader(tmp_path: Path):
    path = tmp_path / "s3.yaml"
    path.write_text(DOC)
    with pytest.raises(ValueError, match=r"s3.yaml: dimension: a 3D scene file, read by"):
        load_scene(path)
    assert load_scene3d(path).obstacles[0] == Sphere(1.0, 1.5, 0.5, 0.4)


def test_a_chords_nearest_point_to_each_obstacle_beats_a_fine_sampling():
    rng = np.random.default_rng(8)
    a = rng.uniform(-2.0, 2.0, size=(60, 3))
    b = a + rng.normal(0.0, 0.6, size=(60, 3))
    t = chord_parameters(a, b, OBSTACLES)
    assert np.all((t >= 0.0) & (t <= 1.0))
    samples = np.linspace(0.0, 1.0, 4001)
    for k, ob in enumerate(OBSTACLES):
        for i in range(0, 60, 3):
            line = a[i] + samples[:, None] * (b[i] - a[i])
            best = clearance_constraints(line, (ob,), 0.05)[0][0].min()
            at = clearance_constraints((a[i] + t[k, i] * (b[i] - a[i]))[None], (ob,), 0.05)[0]
            assert at[0, 0] <= best + 1e-12
