"""Helpers shared by the tests."""

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(sys.executable).parent / "vine-mujoco"


def run_cli(*args, timeout=120):
    """Run the installed ``vine-mujoco`` script; returns the CompletedProcess."""
    return subprocess.run(
        [str(SCRIPT), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def cli(args, capsys):
    """Run ``vine-mujoco ARGS`` in this process: (exit code, stderr)."""
    from vine_mujoco.cli import main

    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse's errors
        code = exc.code
    return code, capsys.readouterr().err


def cli_out(args, capsys):
    """Run ``vine-mujoco ARGS`` in this process: (exit code, stdout, stderr)."""
    from vine_mujoco.cli import main

    capsys.readouterr()
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse's errors
        code = exc.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err
