"""Scene files: the YAML form of circles and walls, its round trip, shipped scenes, errors."""

import os
import re
from pathlib import Path

import pytest
import yaml

from vine_mujoco.config import Scene, as_scene, load_scene
from vine_mujoco.config.obstacles import PAPER_OBSTACLE, Obstacle, Wall
from vine_mujoco.config.scene import SHIPPED_SCENES, scene_file, write_scene

DOC = """\
obstacles:
  - circle: [1.0, 2.0, 0.5]             # centre x, y and radius
  - wall: [2.0, -1.0, 3.0, 1.0, 0.05]   # from (x1, y1) to (x2, y2), half-thickness
"""


def _write(tmp_path: Path, text: str, name: str = "scene.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_yaml_form_parses_to_golden_circle_and_wall():
    scene = Scene.from_mapping(yaml.safe_load(DOC))
    assert scene.obstacles == (
        Obstacle(1.0, 2.0, 0.5),
        Wall(2.0, -1.0, 3.0, 1.0, 0.05),
    )
    assert scene.circles == (Obstacle(1.0, 2.0, 0.5),)
    assert scene.walls == (Wall(2.0, -1.0, 3.0, 1.0, 0.05),)
    assert all(type(v) is float for v in scene.obstacles[1].axis)


def test_integers_are_numbers_and_become_floats():
    scene = Scene.from_mapping({"obstacles": [{"circle": [1, 2, 1]}]})
    assert scene.obstacles == (Obstacle(1.0, 2.0, 1.0),)
    assert type(scene.obstacles[0].x) is float


def test_an_empty_list_is_an_empty_scene_and_a_missing_one_is_refused(tmp_path):
    assert Scene.from_mapping({"obstacles": []}) == Scene()
    assert load_scene(_write(tmp_path, "obstacles: []\n")) == Scene()
    assert Scene().circles == () and Scene().walls == ()
    for data in ({}, {"obstacles": None}):
        with pytest.raises(ValueError, match=r"no obstacles list \(write 'obstacles: \[\]'"):
            Scene.from_mapping(data)
    for text in ("", "# only a comment\n", "obstacles:\n", "{}\n"):
        with pytest.raises(ValueError, match="obstacles: \\[\\]"):
            load_scene(_write(tmp_path, text))


def test_a_list_of_obstacles_becomes_a_tuple():
    scene = Scene([Obstacle(1.0, 2.0, 0.5), (2.0, -1.0, 3.0, 1.0, 0.05)])
    assert isinstance(scene.obstacles, tuple)
    assert scene.obstacles[1] == Wall(2.0, -1.0, 3.0, 1.0, 0.05)


def test_to_mapping_gives_back_the_yaml_form_in_floats():
    scene = Scene((Obstacle(1, 2, 1), Wall(2, -1, 3, 1, 0.05)))
    data = scene.to_mapping()
    assert data == {
        "obstacles": [{"circle": [1.0, 2.0, 1.0]}, {"wall": [2.0, -1.0, 3.0, 1.0, 0.05]}]
    }
    assert all(type(v) is float for entry in data["obstacles"] for v in next(iter(entry.values())))
    assert Scene.from_mapping(data) == scene


def test_write_scene_then_load_scene_round_trips_and_overwrites(tmp_path):
    scene = Scene((Wall(0.1, 0.2, 0.3, 0.4, 1e-3), Obstacle(-1.0 / 3.0, 2.5, 0.1)))
    path = tmp_path / "sub" / "scene.yaml"
    assert write_scene(path, scene) == path
    assert load_scene(path) == scene
    assert load_scene(str(path)) == scene
    assert as_scene(path) == scene
    # an existing file is replaced atomically (no temporary file left beside it)
    write_scene(path, Scene())
    assert load_scene(path) == Scene()
    assert sorted(p.name for p in path.parent.iterdir()) == ["scene.yaml"]


def test_shipped_paper_scene_is_the_paper_obstacle():
    assert "paper" in SHIPPED_SCENES
    path = scene_file("paper")
    assert isinstance(path, Path) and path.is_file()
    assert load_scene(path).obstacles == (PAPER_OBSTACLE,)
    assert as_scene("paper").obstacles == (PAPER_OBSTACLE,)
    assert as_scene(Path("paper")).obstacles == (PAPER_OBSTACLE,)
    header = path.read_text().splitlines()[:2]
    assert all(line.startswith("#") for line in header)
    assert "third experiment" in header[0]


def test_every_shipped_scene_loads():
    for name in SHIPPED_SCENES:
        assert isinstance(as_scene(name), Scene), name


def test_as_scene_accepts_scene_mapping_none_and_file_path(tmp_path):
    scene = Scene((PAPER_OBSTACLE,))
    assert as_scene(scene) is scene
    assert as_scene({"obstacles": [{"circle": [1.0, 2.0, 0.5]}]}) == scene
    assert as_scene(None) == Scene()
    path = _write(tmp_path, DOC)
    assert as_scene(str(path)).walls == (Wall(2.0, -1.0, 3.0, 1.0, 0.05),)
    # a name with a .yaml suffix is a file path, not a shipped name
    cwd = os.getcwd()
    try:
        os.chdir(tmp_path)
        assert as_scene("scene.yaml") == as_scene(path)
    finally:
        os.chdir(cwd)


def test_unknown_bare_name_lists_the_shipped_names():
    with pytest.raises(ValueError, match=r"one of \[.*'paper'.*\].*'no-such-scene'"):
        as_scene("no-such-scene")
    with pytest.raises(ValueError, match="'paper'"):
        scene_file("no-such-scene")


def test_as_scene_refuses_another_type_naming_it():
    with pytest.raises(ValueError, match="got int 3"):
        as_scene(3)
    with pytest.raises(ValueError, match="got list"):
        as_scene([PAPER_OBSTACLE])


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"obstacle": []}, "scene.yaml: obstacle: unknown key; known keys: ['obstacles', 'base']"),
        ([{"circle": [1, 2, 0.5]}], "scene.yaml: must be a mapping"),
        ({"obstacles": 3}, "scene.yaml: obstacles must be a list, got 3"),
        ({"obstacles": {"circle": [1, 2, 3]}}, "scene.yaml: obstacles must be a list"),
        (
            {"obstacles": [{"circle": [1, 2, 0.5]}, {"circle": [1, 2, 0.5], "wall": [0] * 5}]},
            "scene.yaml: obstacles[1] must be a mapping with one key, 'circle' or 'wall'",
        ),
        (
            {"obstacles": [{"square": [1, 2, 3]}]},
            "scene.yaml: obstacles[0] must be a mapping with one key",
        ),
        ({"obstacles": [[1, 2, 3]]}, "scene.yaml: obstacles[0] must be a mapping with one key"),
        (
            {"obstacles": [{"circle": [1, 2]}]},
            "scene.yaml: obstacles[0]: circle must be [x, y, radius], got [1, 2]",
        ),
        (
            {"obstacles": [{"circle": [1, 2, 0.5]}, {"wall": [1, 2, 3, 4]}]},
            "scene.yaml: obstacles[1]: wall must be [x1, y1, x2, y2, half_thickness], "
            "got [1, 2, 3, 4]",
        ),
        (
            {"obstacles": [{"wall": 5}]},
            "scene.yaml: obstacles[0]: wall must be [x1, y1, x2, y2, half_thickness], got 5",
        ),
        (
            {"obstacles": [{"circle": [1, 2, -0.5]}]},
            "scene.yaml: obstacles[0].circle[2]: radius must be > 0, got -0.5",
        ),
        (
            {"obstacles": [{"wall": [0, 1, 2, 1, 0]}]},
            "scene.yaml: obstacles[0].wall[4]: half_thickness must be > 0, got 0",
        ),
        (
            {"obstacles": [{"wall": [0, 1, float("inf"), 1, 0.1]}]},
            "scene.yaml: obstacles[0].wall[2] must be a finite number, got inf",
        ),
        (
            {"obstacles": [{"circle": [1, float("nan"), 0.5]}]},
            "scene.yaml: obstacles[0].circle[1] must be a finite number, got nan",
        ),
        (
            {"obstacles": [{"circle": [True, 1, 1]}]},
            "scene.yaml: obstacles[0].circle[0] must be a finite number, got True",
        ),
        (
            {"obstacles": [{"circle": ["1", 1, 1]}]},
            "scene.yaml: obstacles[0].circle[0] must be a finite number, got '1'",
        ),
    ],
)
def test_malformed_mapping_is_a_value_error_naming_source_and_key_path(data, message):
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        Scene.from_mapping(data, "scene.yaml")


def test_errors_in_a_file_start_with_its_path(tmp_path):
    path = _write(tmp_path, "obstacles:\n  - circle: [1.0, 2.0, 0.5]\n  - wall: [1, 2]\n")
    with pytest.raises(ValueError, match="^" + re.escape(f"{path}: obstacles[1]: wall must be")):
        load_scene(path)
    path = _write(tmp_path, "obstacles:\n  - circle: [true, 1, 1]\n", "bool.yaml")
    with pytest.raises(ValueError, match=re.escape(f"{path}: obstacles[0].circle[0]")):
        as_scene(path)
    path = _write(tmp_path, "obstacles:\n  - circle: [1, 1, .inf]\n", "inf.yaml")
    with pytest.raises(ValueError, match=re.escape(f"{path}: obstacles[0].circle[2]")):
        load_scene(path)


def test_default_source_is_scene():
    with pytest.raises(ValueError, match=r"^scene: extra: unknown key"):
        Scene.from_mapping({"extra": 1})


def test_missing_file_is_a_value_error_naming_the_path(tmp_path):
    path = tmp_path / "absent.yaml"
    with pytest.raises(ValueError, match=re.escape(str(path))) as info:
        load_scene(path)
    assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match=re.escape(str(path))):
        as_scene(str(path))


def test_unreadable_path_is_a_value_error_naming_it(tmp_path):
    with pytest.raises(ValueError, match=re.escape(str(tmp_path))) as info:
        load_scene(tmp_path)  # a directory
    assert "\n" not in str(info.value)


def test_invalid_yaml_is_a_one_line_value_error_naming_the_path(tmp_path):
    path = _write(tmp_path, "obstacles:\n  - circle: [1.0, 2.0\n  - wall: ]\n", "bad.yaml")
    with pytest.raises(ValueError, match="^" + re.escape(f"{path}: invalid YAML")) as info:
        load_scene(path)
    assert "\n" not in str(info.value)
    assert "line " in str(info.value)


def test_write_scene_to_a_directory_is_a_value_error_naming_it(tmp_path):
    with pytest.raises(ValueError, match=re.escape(str(tmp_path))):
        write_scene(tmp_path, Scene())


def test_scene_construction_refuses_malformed_entries_naming_the_index():
    with pytest.raises(ValueError, match=r"obstacles\[1\]"):
        Scene((PAPER_OBSTACLE, (1.0, 2.0)))


def test_exponent_numbers_without_a_dot_are_numbers_and_duplicate_keys_are_refused(tmp_path):
    """YAML 1.1 reads 1e-3 as a string and keeps the last of two equal keys: not here."""
    path = _write(tmp_path, "obstacles:\n  - circle: [1e0, 2E0, 5e-1]\n")
    assert load_scene(path) == Scene((Obstacle(1.0, 2.0, 0.5),))
    twice = _write(tmp_path, "obstacles: []\nobstacles:\n  - circle: [1, 2, 0.5]\n", "two.yaml")
    with pytest.raises(ValueError, match="key 'obstacles' given twice"):
        load_scene(twice)
    assert yaml.safe_load("a: 1e-3") == {"a": "1e-3"}  # PyYAML's own loader is left alone


@pytest.mark.parametrize(
    "entry, message",
    [
        ({"circle": [1.0, 2.0, 1e-5]}, "obstacle radius must be >= 0.0001 m"),
        ({"wall": [2.0, -1.0, 3.0, 1.0, 1e-7]}, "wall half_thickness must be >= 0.0001 m"),
    ],
)
def test_obstacles_too_small_for_mujoco_are_refused_before_any_model(entry, message):
    with pytest.raises(ValueError, match=message):
        Scene.from_mapping({"obstacles": [entry]})
    Scene.from_mapping({"obstacles": [{k: [*v[:-1], 1e-4] for k, v in entry.items()}]})
