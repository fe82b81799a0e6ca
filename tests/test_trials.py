"""Trials as data: the Trial fields, the DiffVine and npz files, the length estimate."""

import dataclasses
import math

import numpy as np
import pytest

from vine_mujoco.config.trial import Trial
from vine_mujoco.config.trial_files import (
    FORMAT_VERSION,
    read_diffvine,
    read_trial,
    read_trials,
    to_file_frame,
    write_diffvine,
    write_trial,
)
from vine_mujoco.validation.trials import (
    estimate_lengths,
    isotonic_fit,
    measured_lengths,
    median_filter,
    synthetic_trial,
)

UNIT = 1.0 / 150.0


@pytest.fixture(scope="module")
def synthetic():
    """The default synthetic trial: 150 frames growing 0.2 -> 1.67 m into a slanted wall."""
    return synthetic_trial(jitter=0.3, seed=1, base=(12.0, -7.0, 0.4))


def _one_line(exc_info) -> str:
    text = str(exc_info.value)
    assert "\n" not in text
    return text


# --- the Trial dataclass ------------------------------------------------------------------


def test_a_trial_refuses_bad_fields_naming_them():
    pts = np.array([[0.0, 0.0], [1.0, 0.0]])
    good = {"name": "t", "frames": (pts, pts), "times": (0.0, 1.0)}
    Trial(**good)
    cases = [
        ({"times": (1.0, 1.0)}, "times must be strictly increasing"),
        ({"times": (0.0,)}, "times must have shape (2,)"),
        ({"frames": (pts,), "times": (0.0,)}, "frames must hold at least 2 frames"),
        ({"frames": (pts, pts[:1])}, "frames[1] must have shape (n, 2) with n >= 2"),
        ({"frames": (pts, np.array([[0.0, 0.0], [np.nan, 1.0]]))}, "frames[1] point 1"),
        ({"walls": ((1.0, 1.0, 1.0, 1.0),)}, "walls[0] must have non-zero length"),
        ({"circles": ((1.0, 1.0, 0.0),)}, "circles[0] radius must be > 0"),
        ({"unit": -1.0}, "unit must be None or a finite number > 0"),
        ({"base": (0.0, 0.0)}, "base must be 3 finite numbers"),
        ({"time_unit": "ms"}, "time_unit must be one of"),
    ]
    for change, message in cases:
        with pytest.raises(ValueError) as exc:
            Trial(**{**good, **change})
        assert message in _one_line(exc), change


def test_a_trials_arrays_are_read_only_copies():
    pts = np.array([[0.0, 0.0], [1.0, 0.0]])
    trial = Trial("t", (pts, pts), (0.0, 1.0))
    pts[1, 0] = 5.0
    assert trial.frames[0][1, 0] == 1.0
    with pytest.raises(ValueError):
        trial.frames[0][0, 0] = 2.0


# --- files ---------------------------------------------------------------------------------


def test_npz_round_trip_keeps_every_field(tmp_path, synthetic):
    trial = dataclasses.replace(
        synthetic,
        name="run7",
        circles=((100.0, 50.0, 8.0),),
        times=np.arange(synthetic.n_frames) * 0.04,
        time_unit="s",
    )
    path = write_trial(tmp_path / "run7.npz", trial)
    back = read_trial(path)
    assert back == trial
    no_scale = dataclasses.replace(trial, unit=None)
    assert read_trial(write_trial(tmp_path / "run7.npz", no_scale)) == no_scale
    assert [t.name for t in read_trials(tmp_path, "npz")] == ["run7"]


def test_diffvine_round_trip_negates_y_and_keeps_the_base_in_its_marker(tmp_path, synthetic):
    folder = write_diffvine(tmp_path / "vid3", synthetic)
    raw = np.load(folder / "points.npy")
    assert raw.shape == (synthetic.n_frames, 1 + max(len(f) for f in synthetic.frames), 2)
    n = int(raw[-1, 0, 0])
    assert n == len(synthetic.frames[-1]) and raw[-1, 0, 1] == 0.0
    # the file holds y negated: the points overlay it through to_file_frame
    assert np.array_equal(raw[-1, 1 : 1 + n], to_file_frame(synthetic.frames[-1], "diffvine"))
    walls = np.load(folder / "tf_walls.npy")
    assert walls.shape == (1 + len(synthetic.walls), 2, 2)
    assert walls[0, 1].tolist() == [12.0, -7.0]  # the marker ends at the base
    back = read_diffvine(folder)
    assert back.name == "vid3" and back.unit is None and back.time_unit == "frame"
    assert np.array_equal(back.times, np.arange(synthetic.n_frames))
    assert all(np.array_equal(a, b) for a, b in zip(back.frames, synthetic.frames, strict=True))
    assert back.walls == synthetic.walls
    assert back.base[:2] == (12.0, -7.0)
    assert math.isclose(back.base[2], 0.4, abs_tol=1e-12)
    # the folder itself, or the folder above it
    assert read_trials(folder, "diffvine")[0] == back
    assert read_trials(tmp_path, "diffvine")[0] == back


def test_diffvine_refuses_circles(tmp_path, synthetic):
    with pytest.raises(ValueError, match="holds no circles"):
        write_diffvine(tmp_path / "v", dataclasses.replace(synthetic, circles=((1.0, 1.0, 1.0),)))


def _diffvine(tmp_path, points=None, walls=None):
    folder = tmp_path / "vid"
    folder.mkdir(exist_ok=True)
    if points is None:
        points = np.zeros((3, 4, 2))
        for t in range(3):
            points[t, 0, 0] = 3
            points[t, 1:4] = [[1.0, 0.0], [2.0, 0.0], [3.0 + t, 0.0]]
    if walls is None:
        walls = np.array([[[-20, 0], [0, 0]], [[10, -5], [10, 5]]], dtype=np.int32)
    np.save(folder / "points.npy", points)
    np.save(folder / "tf_walls.npy", walls)
    return folder


def test_malformed_diffvine_files_are_one_line_errors_naming_the_file(tmp_path):
    good = _diffvine(tmp_path)
    assert read_diffvine(good).n_frames == 3
    points = np.load(good / "points.npy")
    walls = np.load(good / "tf_walls.npy")
    too_many = points.copy()
    too_many[1, 0, 0] = 4
    nan = points.copy()
    nan[2, 2, 1] = np.nan
    half = points.copy()
    half[0, 0, 0] = 2.5
    marker = walls.copy()
    marker[0, 0] = marker[0, 1]
    cases = [
        ({"points": points[:, :, :1]}, "points.npy: must have shape (T, 1 + M, 2)"),
        ({"points": too_many}, "points.npy: frame 1: count 4 is larger than the row's 3 points"),
        ({"points": nan}, "points.npy: frame 2: point 1 is not finite"),
        ({"points": half}, "points.npy: frame 0: header row must be (n, 0)"),
        ({"walls": walls[:, :1]}, "tf_walls.npy: must have shape (W, 2, 2)"),
        ({"walls": marker}, "tf_walls.npy: the marker wall 0 has length 0"),
    ]
    for change, message in cases:
        folder = _diffvine(tmp_path, **change)
        with pytest.raises(ValueError) as exc:
            read_diffvine(folder)
        assert message in _one_line(exc), message
        assert str(folder) in str(exc.value)
    (folder / "tf_walls.npy").unlink()
    with pytest.raises(ValueError) as exc:
        read_diffvine(folder)
    assert _one_line(exc).endswith("tf_walls.npy: no such file")
    (folder / "points.npy").write_bytes(b"not an array")
    with pytest.raises(ValueError, match=r"points.npy: not a .npy file \(numpy.save's format\)"):
        read_diffvine(folder)


def test_malformed_npz_files_are_one_line_errors_naming_the_file(tmp_path, synthetic):
    path = write_trial(tmp_path / "t.npz", synthetic)
    arrays = dict(np.load(path))

    made = []

    def broken(**change):
        made.append(len(made))
        bad = tmp_path / f"bad-{len(made)}.npz"
        np.savez(bad, **{**arrays, **change})
        return bad

    no_counts = {k: v for k, v in arrays.items() if k != "counts"}
    np.savez(tmp_path / "missing.npz", **no_counts)
    counts = arrays["counts"].copy()
    counts[0] += 1
    pts = arrays["points"].copy()
    pts[5, 0] = np.nan
    cases = [
        (broken(format_version=np.array(2)), f"format_version must be {FORMAT_VERSION}, got 2"),
        (tmp_path / "missing.npz", "missing array 'counts'"),
        (broken(counts=counts), "'counts' must be >= 0 and add up to the"),
        (broken(points=arrays["points"][:, :1]), "'points' must have shape (N, 2)"),
        (broken(points=pts), "frames[0] point 5 is not finite"),
        (broken(extra=np.zeros(2)), "unknown arrays ['extra']"),
        (broken(time_unit=np.array("hours")), "time_unit must be one of"),
    ]
    for bad, message in cases:
        with pytest.raises(ValueError) as exc:
            read_trial(bad)
        text = _one_line(exc)
        assert message in text and text.startswith(str(bad)), text
    with pytest.raises(ValueError, match="no such file"):
        read_trial(tmp_path / "none.npz")
    (tmp_path / "text.npz").write_text("not numpy")  # numpy would offer to unpickle it
    with pytest.raises(ValueError, match=r"text.npz: not an .npz file \(a zip of .npy arrays"):
        read_trial(tmp_path / "text.npz")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match=r"no npz trial \(no \*.npz file\)"):
        read_trials(tmp_path / "empty", "npz")
    with pytest.raises(ValueError, match="format must be one of"):
        read_trials(tmp_path, "csv")


# --- the length estimate ------------------------------------------------------------------


def test_median_and_isotonic_steps_on_small_sequences():
    # the window shrinks symmetrically at the ends: a trend is not shifted there
    assert median_filter(np.array([1.0, 5, 2, 3, 9, 4]), 5).tolist() == [1, 2, 3, 4, 4, 4]
    assert median_filter(np.arange(6.0), 5).tolist() == list(range(6))
    assert isotonic_fit(np.array([1.0, 3, 2, 4, 0, 8])).tolist() == [1, 2.25, 2.25, 2.25, 2.25, 8]
    with pytest.raises(ValueError, match="window must be odd"):
        median_filter(np.zeros(3), 4)


def test_length_estimate_recovers_the_schedule_from_noisy_occluded_frames(synthetic):
    true = (0.2 + np.arange(150) * (1.67 - 0.2) / 149) / UNIT  # units; the tip slides, no stall
    frames = list(synthetic.frames)
    for t in range(7, 150, 10):  # every 10th frame loses 10 points at the tip (about 10 units)
        frames[t] = frames[t][:-10]
    occluded = dataclasses.replace(synthetic, frames=tuple(frames))
    raw = measured_lengths(occluded)
    assert np.sum(np.diff(raw) < -5.0) == 15  # the measured lengths jump back
    # the polyline through every jittered point overestimates (about n sigma^2 / spacing)
    assert measured_lengths(synthetic, stride=1)[-1] - true[-1] > 10.0
    est = estimate_lengths(occluded)
    assert np.all(np.diff(est) >= 0.0)
    # within 1% of the final 250 units: an outlier in the median's window shifts it by up
    # to a frame's growth (1.48 units) on a steady trend
    assert np.max(np.abs(est - true)) < 2.5
    assert np.median(np.abs(est - true)) < 0.5
    assert abs(est[-1] - true[-1]) < 1.0
