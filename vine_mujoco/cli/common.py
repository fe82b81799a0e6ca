"""What the ``vine-mujoco`` commands share: the parser, argument types, option groups, output.

Every command module (``vine_mujoco.cli.<name>``) has a ``register_<command>(sub)`` per
command, which adds its parser to the subparsers ``sub`` with :func:`add_command`; its
handler takes the parsed ``argparse.Namespace`` and returns the exit code. A
``ValueError`` from a handler is the command's one-line error (exit code 2);
:func:`name_options` rewrites the library's parameter names in it as the options the
user typed.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import signal
import sys
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vine_mujoco.config import VineConfig
from vine_mujoco.config.outputs import check_output_file, write_text
from vine_mujoco.config.physical import BACKEND_ALIASES, BACKENDS

BACKEND_CHOICES = (*BACKENDS, *BACKEND_ALIASES)
"""The ``--backend`` values: the backends and their aliases (``reference``)."""
GOALS_PER_SCENE = 20
"""Default ``--goals-per-scene`` (``evaluate --scenes``, ``render --scenes``)."""
INTERRUPTED = 130
"""Exit code of a command stopped by SIGINT (training: after its last checkpoint)."""

Handler = Callable[[argparse.Namespace], int]


class CliParser(argparse.ArgumentParser):
    """argparse with one-line errors: ``vine-mujoco CMD: error: ...`` and exit code 2."""

    def error(self, message: str) -> None:  # noqa: D102
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def add_command(
    sub: argparse._SubParsersAction,
    name: str,
    handler: Handler,
    aliases: Callable[[argparse.Namespace], dict[str, str]] | None = None,
    **kwargs: Any,
) -> argparse.ArgumentParser:
    """Add the subcommand ``name`` run by ``handler``; returns its parser.

    Args:
        sub: The top-level parser's subparsers.
        name: The subcommand.
        handler: Runs the parsed arguments; returns the exit code.
        aliases: Extra library names to option names for :func:`name_options`, from the
            parsed arguments (e.g. ``{"policy": "--model"}``).
        **kwargs: ``help`` and ``description`` of the subcommand.
    """
    parser = sub.add_parser(name, allow_abbrev=False, **kwargs)  # --goals is no --goals-per-scene
    parser.set_defaults(handler=handler, aliases=aliases, command_parser=parser)
    return parser


def int_at_least(minimum: int) -> Callable[[str], int]:
    """An argparse type: an integer >= ``minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = minimum - 1
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {text!r}")
        return value

    return parse


seed = int_at_least(0)
"""An argparse type: a seed, an integer >= 0."""
count = int_at_least(1)
"""An argparse type: a count, an integer >= 1."""


def path(text: str) -> Path:
    """A path argument; an empty one is refused (``Path("")`` would be the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must name a file or folder, got {text!r}")
    return Path(text)


def finite(text: str) -> float:
    """An argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive(text: str) -> float:
    """An argparse type: a finite number > 0."""
    value = finite(text)
    if value <= 0.0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def obstacle_count(text: str) -> int | tuple[int, int]:
    """``K`` or ``LO-HI`` (0 <= LO <= HI <= 12) for ``stress --obstacles`` and ``--walls``."""
    parts = text.split("-")
    try:
        values = [int(p) for p in parts]
    except ValueError:
        values = []
    if (
        len(values) not in (1, 2)
        or not all(0 <= v <= 12 for v in values)
        or values != sorted(values)
    ):
        raise argparse.ArgumentTypeError(
            f"must be an integer K or a range LO-HI with 0 <= LO <= HI <= 12, got {text!r}"
        )
    return values[0] if len(values) == 1 else (values[0], values[1])


def scene_set(text: str) -> int | Path:
    """An argparse type for ``--scenes``: a count N >= 1 or a scene list file."""
    if re.fullmatch(r"\s*[-+]?\d+\s*", text):
        value = int(text)
        if value < 1:
            raise argparse.ArgumentTypeError(
                f"expected a count >= 1 or a scene list file, got {text!r}"
            )
        return value
    return path(text)


def add_scene_set_args(p: argparse.ArgumentParser, scenes_help: str) -> None:
    """``--scenes N|FILE``, ``--scene-preset PRESET`` and ``--goals-per-scene K``."""
    p.add_argument("--scenes", type=scene_set, default=None, metavar="N|FILE", help=scenes_help)
    p.add_argument(
        "--scene-preset",
        default=None,
        metavar="PRESET",
        help="with --scenes N: the preset whose random scenes are drawn (default clutter)",
    )
    p.add_argument(
        "--goals-per-scene",
        type=count,
        default=None,
        metavar="K",
        help="with --scenes: uniform goals per scene, outside its obstacles, scene i's from "
        f"--seed + i (default {GOALS_PER_SCENE})",
    )


def add_json_out(p: argparse.ArgumentParser) -> None:
    """``--json PATH``: where the command writes its JSON document."""
    p.add_argument("--json", type=path, default=None, metavar="PATH", help="write JSON here")


def add_no_progress(p: argparse.ArgumentParser, what: str = "the progress bar") -> None:
    """``--no-progress``: hide the progress bar(s)."""
    p.add_argument("--no-progress", action="store_true", help=f"hide {what}")


def add_vine_args(p: argparse.ArgumentParser) -> None:
    """``--gamma1``, ``--gamma2`` and ``--robot-radius`` (:class:`VineConfig`'s defaults)."""
    d = VineConfig()
    p.add_argument("--gamma1", type=finite, default=d.gamma1, help="bending weight gamma1 (J m)")
    p.add_argument(
        "--gamma2", type=finite, default=d.gamma2, help="smoothness weight gamma2 (J m^3)"
    )
    p.add_argument(
        "--robot-radius", type=finite, default=d.robot_radius, help="robot radius r_r (m)"
    )


def vine_from(args: argparse.Namespace, **extra: float) -> VineConfig:
    """The :class:`VineConfig` of :func:`add_vine_args`' options."""
    return VineConfig(
        gamma1=args.gamma1, gamma2=args.gamma2, robot_radius=args.robot_radius, **extra
    )


def add_obstacle_args(p: argparse.ArgumentParser, without: str | None = None) -> None:
    """``--obstacle X Y R`` (repeatable) and ``--scene FILE``.

    Args:
        p: The command's parser.
        without: What the command does with neither option, ending the ``--scene`` help
            (default: there are no obstacles).
    """
    p.add_argument(
        "--obstacle",
        type=finite,
        nargs=3,
        action="append",
        default=[],
        metavar=("X", "Y", "R"),
        help="circular obstacle (m); repeat for several",
    )
    p.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="obstacles from a scene file (YAML: circles and walls) or a shipped scene's "
        "name (paper, clutter); --obstacle circles are added after them (with neither "
        + (without or "there are no obstacles: a scene agent too acts in an empty plane)"),
    )


def obstacles_from(args: argparse.Namespace) -> tuple:
    """The obstacles of ``--scene`` (first) and ``--obstacle`` (refused: ``ValueError``)."""
    from vine_mujoco.config.scene import as_scene

    scene = as_scene(args.scene).obstacles if args.scene is not None else ()
    return (*scene, *(tuple(o) for o in args.obstacle))


def base_from(args: argparse.Namespace) -> tuple[float, float, float] | None:
    """The base pose ``(x, y, heading)`` of ``--scene``'s file (None: none, or the default)."""
    from vine_mujoco.config.scene import as_scene

    if args.scene is None:
        return None
    base = as_scene(args.scene).base
    return None if base.identity else (base.x, base.y, base.heading)


def refuse_base(args: argparse.Namespace, command: str) -> None:
    """Refuse a ``--scene`` with a base pose in a command that does not take one.

    Raises:
        ValueError: ``--scene 'FILE': COMMAND takes no base pose ...``.
    """
    base = base_from(args)
    if base is not None:
        raise ValueError(
            f"--scene {str(args.scene)!r}: {command} takes no base pose (the scene's base is "
            f"{list(base)}); use a scene without base"
        )


def refuse_with(args: argparse.Namespace, option: str, others: Mapping[str, Any]) -> None:
    """Refuse each of ``others`` (option: parsed value) that is set beside ``option``.

    Raises:
        ValueError: ``OPTION: OTHER is not allowed with it`` for the first one set.
    """
    for name, value in others.items():
        if value not in (None, False, []):
            raise ValueError(f"{option}: {name} is not allowed with it")


def need(option: str, others: Mapping[str, Any]) -> None:
    """Refuse each of ``others`` (option: parsed value) that is set without ``option``.

    Raises:
        ValueError: ``OTHER: only with OPTION`` for the first one set.
    """
    for name, value in others.items():
        if value not in (None, False, []):
            raise ValueError(f"{name}: only with {option}")


def write_json_doc(doc: dict, out: Path | None) -> str:
    """``doc`` as indented JSON, also written atomically to ``out`` (``--json``) if given."""
    text = json.dumps(doc, indent=2)
    if out is not None:
        write_text(out, text + "\n", name="--json")
    return text


def interrupted(message: str) -> int:
    """Say how to continue after Ctrl-C; the exit code :data:`INTERRUPTED`."""
    print(message, file=sys.stderr)
    # everything is saved: a further Ctrl-C while Python shuts down changes nothing
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return INTERRUPTED


def with_run_warnings(command: str, call: Callable[[], Any]) -> Any:
    """``call()``, its runs' own warnings printed as one line each, others as they came."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.filterwarnings("always", message="train: no gradient step")
        result = call()
    for w in caught:
        if str(w.message).startswith("train: "):
            text = str(w.message).replace("train: ", "", 1)
            print(f"vine-mujoco {command}: warning: {text}", file=sys.stderr)
        else:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    return result


_NAME = r"[a-z][a-z0-9]*(?:[_-][a-z0-9]+)*"
_HEAD = re.compile(rf"{_NAME}(?:(?: and |, ){_NAME})*(?=: | must )")
"""The subject of a library error: names before ``: `` or `` must ``
(``success_radius must be > 0``, ``episodes and goals: ...``)."""


def option_names(args: argparse.Namespace) -> dict[str, str]:
    """Library parameter names to the options of ``args``' command that set them.

    A destination ``out_dir`` is ``--out-dir`` (written ``out_dir`` or ``out-dir`` in
    the library). Options whose default (None) defers to a preset or a library default
    count only when given: ``timesteps must be ...`` about a preset's key stays as it is
    unless ``--timesteps`` was typed. The command's ``aliases`` are added last.
    """
    parser = args.command_parser
    names = {}
    for dest, value in vars(args).items():
        if dest in ("command", "handler", "aliases", "command_parser"):
            continue
        if value is None and parser.get_default(dest) is None:
            continue
        option = "--" + dest.replace("_", "-")
        names[dest] = names[dest.replace("_", "-")] = option
    if args.aliases is not None:
        names.update(args.aliases(args))
    return names


def name_options(message: str, names: Mapping[str, str]) -> str:
    """``message`` with the parameter names of its subject replaced by ``names``' options.

    Only a leading subject of bare names is rewritten (``success_radius must be > 0`` ->
    ``--success-radius must be > 0``, ``out: cannot write`` -> ``--out: cannot write``);
    key paths (``env.vine.gamma1``), indexed names (``obstacles[0]``), file paths and
    names already written as options stay as they are.
    """
    head = _HEAD.match(message)
    if head is None:
        return message
    subject = re.sub(_NAME, lambda m: names.get(m.group(0), m.group(0)), head.group(0))
    return subject + message[head.end() :]


def name_scene(message: str, args: argparse.Namespace) -> str:
    """``message`` about ``obstacles[k]`` told in the command's own terms.

    ``--scene``'s obstacles come first in the command's list, then ``--obstacle``'s: an
    entry of the file gets the prefix ``--scene 'FILE': ``, an ``--obstacle`` is named by
    its numbers (``--obstacle 0 0 0.3 covers the base``).
    """
    head = re.match(r"obstacles\[(\d+)\]", message)
    if head is None:
        return message
    k, count = int(head.group(1)), 0
    scene = getattr(args, "scene", None)
    if scene is not None:
        from vine_mujoco.config.scene import as_scene

        try:
            count = len(as_scene(scene).obstacles)
        except ValueError:
            return message
        if k < count:
            return f"--scene {str(scene)!r}: {message}"
    given = getattr(args, "obstacle", None) or []
    if k - count < len(given):
        numbers = " ".join(f"{v:g}" for v in given[k - count])
        return f"--obstacle {numbers}{message[head.end() :]}"
    return message


def check_output_files(
    outputs: Mapping[str, tuple[Path | None, tuple[str, ...]]],
    taken: Mapping[Path, str] | None = None,
) -> None:
    """Check a command's named output files before any work, and that no two are one file.

    Args:
        outputs: Per option (``--json``), its path (None: not given) and allowed suffixes.
        taken: Files some other option already uses (resolved path -> option).

    Raises:
        ValueError: Naming the option, for a path :func:`check_output_file` refuses or one
            that another option also names.
    """
    seen = dict(taken or {})
    for option, (value, suffixes) in outputs.items():
        if value is None:
            continue
        check_output_file(value, option, suffixes)
        key = value.resolve()
        if key in seen:
            raise ValueError(f"{option}: {str(value)!r} is also {seen[key]}'s file")
        seen[key] = option


def refuse_3d_agent(model: str, option: str, fix: str) -> None:
    """A shipped 3D agent given to a planar command: a one-line error before any work.

    Args:
        model: The ``--model``/``--policy`` value (a path to a file is left alone).
        option: The option's name, first in the message.
        fix: What to do, before the 3D scenarios' names.

    Raises:
        ValueError: ``OPTION: 'NAME' is a 3D shipped agent; FIX (--scenario ...)``.
    """
    from vine_mujoco.config.task3d import SCENARIOS3D
    from vine_mujoco.rl.agents import shipped_agent_name

    if Path(model).is_file():
        return
    name = shipped_agent_name(model)
    if name is not None and name.startswith("3d-"):
        raise ValueError(
            f"{option}: {name!r} is a 3D shipped agent; {fix} "
            f"(--scenario {' or '.join(sorted(SCENARIOS3D))})"
        )


SPATIAL_AGENT = re.compile(r"acts in (Discrete\((18|26)\)|Box\([^)]*\(3,\))")
"""A model's action space named in a space mismatch that is VineNav3D-v0's (26 discrete
actions, or the unit-rate 18 of them, or the 3-vector of its continuous space)."""


@contextmanager
def hint_3d_agent(fix: str = "add --3d") -> Iterator[None]:
    """Add ``trained on VineNav3D? FIX`` to an action-space mismatch of a 3D agent.

    Raises:
        ValueError: The one raised inside, with the hint when the model acts in
            VineNav3D-v0's action space (:data:`SPATIAL_AGENT`).
    """
    try:
        yield
    except ValueError as exc:
        if SPATIAL_AGENT.search(str(exc)):
            raise ValueError(f"{exc} (trained on VineNav3D? {fix})") from None
        raise
