"""A distill run: its folder, a process pool over its scenes, resume, the summary.

A run folder holds ``distill.json`` (the settings and the dynamics' key, written before
any work), one shard per scene (``scene-SEED.npz``: the :class:`~vine_mujoco.rl.labels.
LabelSet` of :func:`~vine_mujoco.rl.distill.label_scene`, whose scene entry holds its
goals, search nodes and timings, written atomically by the process that labelled it) and
``summary.json``. A finished shard is never redone: after Ctrl-C (or any crash)
``resume`` labels the missing scenes only, and the shards are the same as one
uninterrupted run's (each scene is labelled independently and deterministically, in
whichever process).
"""

from __future__ import annotations

import json
import signal
import time
from collections.abc import Callable
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.outputs import check_output_dir, write_json
from vine_mujoco.config.scene import Scene
from vine_mujoco.envs.goals import clear_goals
from vine_mujoco.rl.distill import DistillSpec, draw_scene, label_scene, warm_up
from vine_mujoco.rl.labels import SHARD_GLOB, LabelSet

MANIFEST = "distill.json"
"""The run folder's settings file."""


def shard_path(out: Path, index: int) -> Path:
    """The shard of scene ``index`` (its seed) in the run folder ``out``."""
    return out / f"scene-{index:07d}.npz"


def _label_shard(spec: DistillSpec, out: Path, index: int, scene: Scene) -> dict[str, Any]:
    """Label ``scene`` (scene ``index`` of ``spec``) and write its shard; its scene entry."""
    goals = clear_goals(scene.obstacles, spec.goals_per_scene, index)
    labels = label_scene(scene, goals, spec.max_steps, index, f"{spec.source}:{index}")
    labels.save(shard_path(out, index), name=f"shard of scene {index}")
    return _entry(labels, index)


def _entry(labels: LabelSet, index: int) -> dict[str, Any]:
    entry = dict(labels.scenes[index])
    entry.update(index=index, labels=labels.n_labels, states=labels.n_states)
    return entry


def prepare_run(spec: DistillSpec, out: str | Path, resume: bool, overwrite: bool) -> Path:
    """Check the run folder and write its settings; the folder.

    Raises:
        ValueError: For a folder that cannot be written, one that holds another run (or
            anything else) without ``resume`` or ``overwrite``, ``resume`` where there is
            no run or a run of other settings, or both flags.
    """
    if resume and overwrite:
        raise ValueError("resume and overwrite: give one of them")
    out = check_output_dir(out)
    manifest = out / MANIFEST
    settings = spec.settings()
    if manifest.is_file() and resume:
        try:
            old = json.loads(manifest.read_text())
        except (OSError, ValueError) as exc:
            raise ValueError(f"resume: cannot read {str(manifest)!r} ({exc})") from None
        diff = [k for k in settings if old.get(k) != settings[k]]
        if diff:
            raise ValueError(
                f"resume: {str(out)!r} is a distill run of other settings ({diff[0]}: "
                f"{old.get(diff[0])!r} there, {settings[diff[0]]!r} now); pass --overwrite "
                "to start again"
            )
        for tmp in out.glob(".scene-*.tmp.npz"):  # left by a killed process
            tmp.unlink(missing_ok=True)
        return out
    if resume:
        raise ValueError(f"resume: {str(out)!r} holds no distill run ({MANIFEST})")
    if out.is_dir() and any(out.iterdir()):
        if not manifest.is_file():
            raise ValueError(f"out: {str(out)!r} is not empty and holds no distill run")
        if not overwrite:
            raise ValueError(
                f"out: {str(out)!r} holds a distill run; pass --resume to continue it or "
                "--overwrite to replace it"
            )
        for p in [*out.glob(SHARD_GLOB), *out.glob(".scene-*.tmp.npz"), out / "summary.json"]:
            p.unlink(missing_ok=True)
    write_json(manifest, settings, name="out")
    return out


def finished(spec: DistillSpec, out: Path) -> dict[int, dict[str, Any]]:
    """The scenes of ``spec`` whose shard in ``out`` reads back: index -> scene entry.

    A shard that does not read (truncated by a crash of the file system) is left out, to
    be labelled again.
    """
    done = {}
    for i in range(spec.scenes):
        index = spec.seed + i
        path = shard_path(out, index)
        if path.is_file():
            try:
                done[index] = _entry(LabelSet.read(path), index)
            except (ValueError, KeyError):
                continue
    return done


def run_distill(
    spec: DistillSpec,
    out: str | Path,
    workers: int = 2,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    on_scene: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Label ``spec``'s scenes into ``out`` with ``workers`` processes (module docstring).

    Args:
        spec: The scenes and goals.
        out: The run folder (created; checked first).
        workers: Processes (>= 1; 1 labels in this process).
        resume: Continue the run in ``out`` (its settings must be ``spec``'s).
        overwrite: Replace the run in ``out``.
        progress: Show a progress bar over the scenes (stderr).
        on_scene: Called with each scene entry as its shard is written.

    Returns:
        The summary (:func:`summarise`), ``interrupted`` True where Ctrl-C stopped it.

    Raises:
        ValueError: As :func:`prepare_run`, for a bad ``workers``, a generator that cannot
            place a scene's obstacles (every scene is drawn before any work), or a failed
            worker.
    """
    check_int_at_least("workers", workers, 1)
    check_output_dir(out)
    drawn = {spec.seed + i: draw_scene(spec.generator, spec.seed + i) for i in range(spec.scenes)}
    out = prepare_run(spec, out, resume, overwrite)
    done = finished(spec, out)
    scenes = {i: sc for i, sc in drawn.items() if i not in done}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=spec.scenes, initial=len(done), desc="distill", unit="scene")
    fresh: list[dict[str, Any]] = []

    def finish(entry: dict[str, Any]) -> None:
        fresh.append(entry)
        if bar is not None:
            bar.update(1)
            bar.set_postfix(labels=sum(e["labels"] for e in fresh))
        if on_scene is not None:
            on_scene(entry)

    start, interrupted = time.perf_counter(), False
    try:
        if workers == 1 or len(scenes) <= 1:
            if scenes:
                warm_up()
            for i, sc in scenes.items():
                finish(_label_shard(spec, out, i, sc))
        else:
            interrupted = _pool(spec, out, scenes, workers, finish)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - start
    entries = {**done, **{e["index"]: e for e in fresh}}
    summary = summarise(spec, list(entries.values()), fresh, seconds, workers)
    summary.update(out=str(out), interrupted=interrupted)
    if not interrupted:
        write_json(out / "summary.json", summary, name="out")
    return summary


def _worker_start() -> None:  # pragma: no cover - runs in a worker process
    """A worker ignores Ctrl-C (the parent stops the pool) and loads the kernels."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_up()


def _label_item(item: tuple[DistillSpec, Path, int, Scene]) -> dict[str, Any]:
    return _label_shard(*item)


def _pool(
    spec: DistillSpec,
    out: Path,
    scenes: dict[int, Scene],
    workers: int,
    finish: Callable[[dict[str, Any]], None],
) -> bool:
    """Label ``scenes`` in a pool of ``workers`` processes; whether Ctrl-C stopped it."""
    items = [(spec, out, i, sc) for i, sc in scenes.items()]
    return run_pool(_label_item, items, workers, finish, out)


def run_pool(
    fn: Callable[[Any], dict[str, Any]],
    items: list[Any],
    workers: int,
    finish: Callable[[dict[str, Any]], None],
    out: Path,
) -> bool:
    """``fn`` over ``items`` in a pool of ``workers`` processes; whether Ctrl-C stopped it.

    ``fn`` (a module-level function) writes one shard into ``out`` per item and returns
    its entry, which ``finish`` receives in this process as each ends. On Ctrl-C the
    workers are stopped at once: the shards they were writing are lost (their temporary
    files ``out/.scene-*.tmp.npz`` removed), every finished one is on disk.
    """
    pool = get_context("spawn").Pool(workers, initializer=_worker_start)
    try:
        for entry in pool.imap_unordered(fn, items):
            finish(entry)
        pool.close()
    except KeyboardInterrupt:
        pool.terminate()
        pool.join()
        for tmp in out.glob(".scene-*.tmp.npz"):
            tmp.unlink(missing_ok=True)
        return True
    except BaseException:
        pool.terminate()
        pool.join()
        raise
    pool.join()
    return False


def summarise(
    spec: DistillSpec,
    entries: list[dict[str, Any]],
    fresh: list[dict[str, Any]],
    seconds: float,
    workers: int,
) -> dict[str, Any]:
    """The run's JSON summary over every finished shard (``entries``).

    ``plans_per_second`` and ``labels_per_second`` are over the shards labelled now
    (``fresh``), per second of wall time of this call; ``by_obstacles`` and
    ``by_circles`` give per obstacle count (circles and walls; circles) the scenes, the
    mean search nodes, search and replay seconds per scene (in its worker) and labels.
    """
    goals_now = sum(len(e["goals"]) for e in fresh)

    def groups(key: Callable[[dict[str, Any]], int]) -> list[dict[str, Any]]:
        rows = []
        for n in sorted({key(e) for e in entries}):
            es = [e for e in entries if key(e) == n]
            cost = sum(e["search_seconds"] + e["replay_seconds"] for e in es)
            labels = sum(e["labels"] for e in es)
            rows.append(
                {
                    "count": n,
                    "scenes": len(es),
                    "nodes_mean": float(np.mean([e["nodes"] for e in es])),
                    "search_seconds_mean": float(np.mean([e["search_seconds"] for e in es])),
                    "replay_seconds_mean": float(np.mean([e["replay_seconds"] for e in es])),
                    "labels_mean": labels / len(es),
                    "ms_per_label": 1e3 * cost / labels if labels else None,
                }
            )
        return rows

    return {
        "scenes": spec.scenes,
        "shards": len(entries),
        "labelled_now": len(fresh),
        "goals": sum(len(e["goals"]) for e in entries),
        "reachable_goals": sum(sum(s >= 0 for s in e["goal_steps"]) for e in entries),
        "replay_failures": sum(len(e["replay_failures"]) for e in entries),
        "labels": sum(e["labels"] for e in entries),
        "states": sum(e["states"] for e in entries),
        "workers": workers,
        "seconds": seconds,
        "plans_per_second": goals_now / seconds if fresh else None,
        "labels_per_second": sum(e["labels"] for e in fresh) / seconds if fresh else None,
        "by_obstacles": groups(lambda e: e["circles"] + e["walls"]),
        "by_circles": groups(lambda e: e["circles"]),
        "settings": spec.settings(),
    }


__all__ = [
    "MANIFEST",
    "finished",
    "prepare_run",
    "run_distill",
    "run_pool",
    "shard_path",
    "summarise",
]
