"""A training run's folder: what it holds, refusing to overwrite it, and resuming it.

A folder that holds a run (:data:`RUN_FILES`) is never overwritten unless told; a
resume is checked against the run's ``config.json`` (the preset it trained, and the
scene's obstacles) and its checkpoint before any work. A run is *finished* when its
``summary.json`` describes its latest checkpoint and says it was not interrupted
(:func:`finished_summary`); a resume of a finished run needs a larger budget, while
one whose last segment was interrupted after its training ended (during its final
evaluation or its last files) is completed by a resume with the same budget.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from vine_mujoco.config.outputs import check_output_dir, write_json
from vine_mujoco.config.scene import Scene
from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.rl.checkpoints import AVERAGE_FILE, read_state
from vine_mujoco.rl.presets import preset_to_mapping

RUN_FILES = (
    "config.json",
    "summary.json",
    "eval.csv",
    "progress.csv",
    "best_model.zip",
    "final_model.zip",
    "checkpoints/latest.zip",
    "checkpoints/latest_replay.pkl",
    f"checkpoints/{AVERAGE_FILE}",
    "checkpoints/latest_state.json",
    "checkpoints/clone3d_state.json",
    "checkpoints/clone3d_labels.npz",
    "model.zip",
    "stages/*/scene-*.npz",
    "rounds/*.zip",
    "rounds/*.json",
    "*monitor.csv",
    "events.out.tfevents.*",
)
"""What a run writes into its folder (``overwrite`` removes exactly these, and
``checkpoints/``, ``stages/`` and ``rounds/`` where that leaves them empty; other files
stay)."""


LOCK_FILE = ".running"
"""The file (the process id) that marks a folder a live run is writing."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


@contextlib.contextmanager
def run_lock(out: Path) -> Iterator[None]:
    """Hold ``out/.running`` (this process's id) while a run writes ``out``.

    A lock whose process still lives is refused; one left by a process that died is
    replaced. On leaving, the lock goes, and ``out`` too if this call made it and the
    run left nothing there.

    Raises:
        ValueError: ``out: ... is in use by another run (process N)``.
    """
    check_output_dir(out)
    lock = out / LOCK_FILE
    try:
        pid = int(lock.read_text().strip() or 0)
    except (OSError, ValueError):
        pid = 0
    if pid and pid != os.getpid() and _alive(pid):
        raise ValueError(
            f"out: {str(out)!r} is in use by another run (process {pid}); wait for it to "
            f"end or stop it (a stale {LOCK_FILE} of a dead process is replaced)"
        )
    made = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
        lock.write_text(f"{os.getpid()}\n")
    except OSError as exc:
        raise ValueError(f"out: {str(out)!r} cannot be written ({exc.strerror})") from None
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            lock.unlink()
        if made and out.is_dir() and not run_files(out):
            remove_failed_start(out, created=True)


def run_files(out: Path) -> list[Path]:
    """The files of a run in ``out`` (:data:`RUN_FILES`)."""
    if not out.is_dir():
        return []
    return sorted({p for pattern in RUN_FILES for p in out.glob(pattern)})


def refuse_existing_run(out: Path, existing: list[Path]) -> None:
    """Raise the ``out: ... holds a run`` error when ``existing`` (its run files) is not empty."""
    if existing:
        names = ", ".join(str(p.relative_to(out)) for p in existing[:3])
        names += ", ..." if len(existing) > 3 else ""
        raise ValueError(
            f"out: {str(out)!r} holds a run ({names}); pass --resume to continue it or "
            "--overwrite to replace it"
        )


def remove_run(out: Path, existing: list[Path]) -> None:
    """Remove a run's files (``existing``) and the run's folders that leaves empty."""
    for path in existing:
        path.unlink()
    stages = sorted((out / "stages").glob("*/")) if (out / "stages").is_dir() else []
    for folder in [out / "checkpoints", *stages, out / "stages", out / "rounds"]:
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()


def remove_failed_start(out: Path, created: bool) -> None:
    """Remove what a start that failed wrote, so the folder can be reused.

    Its run files go; the folders it made too when this start ``created`` ``out``.
    """
    for path in run_files(out):
        path.unlink()
    if created:
        for folder in sorted((p for p in out.rglob("*") if p.is_dir()), reverse=True):
            if not any(folder.iterdir()):
                folder.rmdir()
        if not any(out.iterdir()):
            out.rmdir()


def obstacles_doc(cfg: TrainingConfig) -> list:
    """The training task's obstacles as they are now, in the scene file's form (JSON).

    Kept in ``config.json``: a run names its scene by file or name, and a resume checks
    that the file still holds the same obstacles. Empty for random scenes.
    """
    return json.loads(json.dumps(Scene(cfg.obstacles).to_mapping()["obstacles"]))


def base_doc(cfg: TrainingConfig) -> list[float]:
    """The training task's base pose ``[x, y, heading]`` (``TrainingConfig.base``).

    Kept in ``config.json``: a resume checks that the scene's file still holds it.
    """
    b = cfg.base
    return [b.x, b.y, b.heading]


def write_config(out: Path, cfg: TrainingConfig, resume: bool, overwrite: bool) -> None:
    """Write ``config.json``: the resolved preset, the command and the scene's obstacles."""
    doc = {
        "preset": preset_to_mapping(cfg),
        "command": {"resume": resume, "overwrite": overwrite, "out": str(out)},
        "obstacles": obstacles_doc(cfg),
        "base": base_doc(cfg),
    }
    write_json(out / "config.json", doc, name="config.json")


def finished_summary(out: Path) -> dict[str, Any] | None:
    """The ``summary.json`` of a finished run in ``out``, or None.

    Finished: the summary was not interrupted and has the timesteps of the latest
    checkpoint (so it describes the run as the checkpoint holds it).
    """
    try:
        summary = json.loads((Path(out) / "summary.json").read_text())
        state = read_state(out)
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or summary.get("interrupted", False):
        return None
    return summary if summary.get("timesteps") == state["timesteps"] else None


_MISSING = object()


def _lookup(doc: Any, path: str) -> Any:
    """The value at a dotted key path of nested mappings (``algorithm.kwargs.gamma``)."""
    for key in path.split("."):
        doc = doc.get(key, _MISSING) if isinstance(doc, dict) else _MISSING
    return None if doc is _MISSING else doc


def _first_difference(a: Any, b: Any, path: str = "") -> str | None:
    """The first key path at which two nested mappings differ, or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            sub = f"{path}.{key}" if path else key
            if key not in a or key not in b:
                return sub
            found = _first_difference(a[key], b[key], sub)
            if found is not None:
                return found
        return None
    return None if a == b else path


def _with_defaults(saved: Any, defaults: Any) -> Any:
    """``saved`` with the keys it lacks taken from ``defaults`` (nested mappings).

    A run saved by an older version has the defaults of the keys it did not know.
    """
    if not (isinstance(saved, dict) and isinstance(defaults, dict)):
        return saved
    out = {k: _with_defaults(v, defaults.get(k)) for k, v in saved.items()}
    for key, value in defaults.items():
        out.setdefault(key, value)
    return out


def check_resume(cfg: TrainingConfig, out: Path) -> dict[str, Any]:
    """The checkpoint state of the run in ``out``, after checking it fits ``cfg``.

    Raises:
        ValueError: ``resume: ...`` for a missing checkpoint, a preset or scene that
            differs from the run's ``config.json``, or a finished run whose timesteps
            already reach the budget.
    """
    ckpt = out / "checkpoints" / "latest.zip"
    if not ckpt.is_file():
        raise ValueError(f"resume: no checkpoint at {str(ckpt)!r}")
    state = read_state(out)
    saved_path = out / "config.json"
    if saved_path.is_file():
        saved_doc = json.loads(saved_path.read_text())
        saved = saved_doc.get("preset", {})
        now = json.loads(json.dumps(preset_to_mapping(cfg)))  # tuples as JSON lists
        defaults = json.loads(json.dumps(preset_to_mapping(TrainingConfig(cfg.scenario))))
        saved = _with_defaults(saved, defaults)
        saved.pop("timesteps", None)
        now.pop("timesteps", None)
        path = _first_difference(saved, now)
        if path is not None:
            there, here = _lookup(saved, path), _lookup(now, path)
            hint = {"seed": f"--seed {there}", "n_envs": f"--n-envs {there}"}.get(
                path, "the run's preset and options"
            )
            raise ValueError(
                f"resume: the preset's {path} differs from the run's config.json "
                f"({there!r} there, {here!r} now); resume with {hint}"
            )
        obstacles = saved_doc.get("obstacles")  # absent in runs of 0.8 and before
        if obstacles is not None and obstacles != obstacles_doc(cfg):
            where = f"scene {cfg.scene!r}: its file changed?" if cfg.scene else "the scenario's"
            raise ValueError(
                f"resume: the training scene's obstacles differ from the run's config.json "
                f"({where}); restore the scene the run trained in, or train a new run"
            )
        base = saved_doc.get("base")  # absent in runs before the base pose
        if base is not None and base != base_doc(cfg):
            raise ValueError(
                f"resume: the training task's base pose {base_doc(cfg)} differs from the "
                f"run's config.json ({base} there); restore the scene the run trained in, "
                "or train a new run"
            )
    if state["timesteps"] >= cfg.timesteps and finished_summary(out) is not None:
        raise ValueError(
            f"resume: the run already has {state['timesteps']} timesteps, the budget is "
            f"{cfg.timesteps}; pass a larger --timesteps to extend it"
        )
    return state
