"""The ``vine-mujoco`` command line.

Subcommands: ``shape`` (one equilibrium), ``fidelity`` (MuJoCo against the analytic
models), ``render`` (rollout videos), ``bench`` (environment throughput), ``stress``
(random episodes against the physics invariants), ``replay`` (recorded vine trials
replayed in the simulator), ``calibrate`` (the replay's shared physical parameters
fitted to recorded trials), ``train`` (DQN, SAC, TD3, DDPG or TQC
from a preset), ``evaluate`` (a policy beside the optimal planner, in one scene or many),
``distill`` (planner labels over random scenes), ``sweep`` (Optuna studies and seed
studies), ``report`` (the paper's figures, the results table), ``compare`` (the
algorithm comparison), ``export-model`` (standalone MJCF for MuJoCo's viewer). Each
lives in a module of this package with its parser; :mod:`~vine_mujoco.cli.common` holds
what they share.

Bad input is a one-line error with exit code 2, naming options as typed
(``--success-radius``), before any work.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Callable, Sequence

from vine_mujoco.cli.calibrate import register_calibrate
from vine_mujoco.cli.common import (
    INTERRUPTED,
    CliParser,
    name_options,
    name_scene,
    option_names,
)
from vine_mujoco.cli.distill import register_distill
from vine_mujoco.cli.evaluate import register_evaluate
from vine_mujoco.cli.render import register_render
from vine_mujoco.cli.replay import register_replay
from vine_mujoco.cli.report import register_compare, register_report
from vine_mujoco.cli.shape import register_export, register_shape
from vine_mujoco.cli.training import register_sweep, register_train
from vine_mujoco.cli.validation import register_bench, register_fidelity, register_stress

__all__ = ["INTERRUPTED", "build_parser", "main"]

COMMANDS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (
    register_shape,
    register_fidelity,
    register_render,
    register_bench,
    register_stress,
    register_replay,
    register_calibrate,
    register_train,
    register_evaluate,
    register_distill,
    register_sweep,
    register_report,
    register_compare,
    register_export,
)
"""Each subcommand's registration, in the order ``vine-mujoco --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``vine-mujoco``, every subcommand registered."""
    parser = CliParser(
        prog="vine-mujoco",
        description="Soft growing (vine) robots in MuJoCo, validated against the paper's models.",
    )
    import vine_mujoco

    parser.add_argument(
        "--version", action="version", version=f"vine-mujoco {vine_mujoco.__version__}"
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=CliParser)
    for register in COMMANDS:
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``vine-mujoco``; returns the exit code."""
    args, unknown = build_parser().parse_known_args(argv)
    if unknown:  # told by the subcommand's parser, which names its own --help
        args.command_parser.error(f"unrecognized arguments: {' '.join(unknown)}")
    try:
        return args.handler(args)
    except ValueError as exc:
        message = name_options(" ".join(str(exc).split()), option_names(args))  # one line
        message = name_scene(message, args)
        print(f"vine-mujoco {args.command}: error: {message}", file=sys.stderr)
        return 2
    except MemoryError as exc:  # e.g. a replay buffer larger than the machine
        detail = " ".join(str(exc).split()) or "out of memory"
        print(
            f"vine-mujoco {args.command}: error: not enough memory ({detail}); "
            "ask for less (e.g. a smaller algorithm.kwargs.buffer_size)",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        print(f"vine-mujoco {args.command}: interrupted", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:  # the reader of stdout left (``... | head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
