"""A base pose places the vine's frame in the world; at the default nothing moves."""

import math

import numpy as np
import pytest

from vine_mujoco.config import BasePose, Obstacle, Scene, Wall
from vine_mujoco.config.scene import load_scene, write_scene
from vine_mujoco.core.frames import obstacles_to_vine, to_vine, to_world
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.vine import AnalyticVine

POSE = BasePose(1.5, -0.7, 2.1)
LOCAL = (Obstacle(1.0, 0.6, 0.3), Wall(2.0, -1.0, 2.6, 0.8, 0.05))
"""A circle and a wall in the vine's frame: a vine bending left meets the circle."""


def _world(obstacles, base):
    """The vine-frame ``obstacles`` placed in the world by ``base``."""
    out = []
    for ob in obstacles:
        if isinstance(ob, Wall):
            (x1, y1), (x2, y2) = to_world(np.array([ob.axis[:2], ob.axis[2:]]), base).tolist()
            out.append(Wall(x1, y1, x2, y2, ob.half_thickness))
        else:
            ((x, y),) = to_world(np.array([ob.center]), base).tolist()
            out.append(Obstacle(x, y, ob.radius))
    return tuple(out)


def test_the_frame_maps_are_inverse_and_the_identity_returns_its_input():
    p = np.random.default_rng(0).normal(size=(7, 2))
    np.testing.assert_allclose(to_vine(to_world(p, POSE), POSE), p, atol=1e-12)
    assert to_world(p, BasePose()) is p and to_vine(p, BasePose()) is p
    assert obstacles_to_vine(LOCAL, BasePose()) is LOCAL
    # the base itself is the vine frame's origin, its heading the frame's +x
    np.testing.assert_allclose(to_world(np.array([0.0, 0.0]), POSE), [1.5, -0.7])
    np.testing.assert_allclose(
        to_world(np.array([1.0, 0.0]), POSE) - [1.5, -0.7], [math.cos(2.1), math.sin(2.1)]
    )


@pytest.mark.parametrize("model", [VineSim, AnalyticVine])
def test_a_posed_vine_among_moved_obstacles_is_the_default_vine_moved(model):
    default = model(obstacles=LOCAL, length=1.0, kappa=0.0)
    posed = model(obstacles=_world(LOCAL, POSE), length=1.0, kappa=0.0, base=POSE)
    for _ in range(25):  # bend left and grow into the circle
        a, b = default.step(ds=0.08, dkappa=0.06), posed.step(ds=0.08, dkappa=0.06)
        assert a.blocked == b.blocked and a.grown == pytest.approx(b.grown, abs=1e-6)
        # equal to float rounding of the moved obstacles, carried through the contact solve
        np.testing.assert_allclose(posed.points(), default.points(), atol=1e-6)
    np.testing.assert_allclose(posed.world_points(), to_world(default.points(), POSE), atol=1e-6)
    np.testing.assert_allclose(posed.world_tip(), to_world(default.tip(), POSE), atol=1e-6)
    assert posed.world_tip_heading() == pytest.approx(default.tip_heading() + 2.1, abs=1e-6)


def test_the_posed_vines_touch_what_they_were_steered_into():
    sim = VineSim(obstacles=_world(LOCAL, POSE), length=1.0, kappa=0.0, base=POSE)
    for _ in range(25):
        sim.step(ds=0.08, dkappa=0.06)
    assert [c["obstacle"] for c in sim.contacts()] and all(
        c["obstacle"] == 0 for c in sim.contacts()
    )


def test_the_base_check_is_made_at_the_posed_base():
    over_base = Obstacle(POSE.x + 0.1, POSE.y, 0.2)
    with pytest.raises(ValueError, match=r"obstacles\[0\] covers the base: .* from the base"):
        VineSim(obstacles=[over_base], base=POSE)
    # over the world's origin, far from the posed base (and clear of its start): fine
    sim = VineSim(obstacles=[Obstacle(0.0, 0.0, 0.2)], base=(3.0, 3.0, 0.0))
    assert sim.world_tip() == pytest.approx([4.0, 3.0])
    with pytest.raises(ValueError, match="base must lie within"):
        BasePose(11.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="base heading must be a finite number"):
        BasePose(0.0, 0.0, math.nan)


def test_a_scene_file_holds_a_base_pose(tmp_path):
    scene = Scene(LOCAL, (1.0, 2.0, 0.5))
    path = write_scene(tmp_path / "s.yaml", scene)
    assert "base:" in path.read_text() and load_scene(path) == scene
    plain = write_scene(tmp_path / "p.yaml", Scene(LOCAL))
    assert "base" not in plain.read_text() and load_scene(plain).base.identity
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles: []\nbase: [1, 2]\n")
    with pytest.raises(ValueError, match=r"bad.yaml: base must be \[x, y, heading\]"):
        load_scene(bad)
    bad.write_text("obstacles: []\nbase: [1, 2, .nan]\n")
    with pytest.raises(ValueError, match=r"bad.yaml: base\[2\] must be a finite number"):
        load_scene(bad)
