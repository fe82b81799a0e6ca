"""``vine-mujoco train`` (one agent from a preset) and ``sweep`` (Optuna and seed studies).

Both stop on Ctrl-C after a checkpoint with exit code 130 and say how to continue.
"""

from __future__ import annotations

import argparse
import json

from vine_mujoco.cli.common import (
    BACKEND_CHOICES,
    add_command,
    add_no_progress,
    count,
    finite,
    interrupted,
    path,
    seed,
    with_run_warnings,
)
from vine_mujoco.rl.presets import list_presets, load_clone_preset


def _preset_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--preset",
        required=True,
        help=f"a shipped preset ({', '.join(list_presets())}) or a YAML file of your own",
    )


def _threads_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--num-threads",
        type=count,
        default=None,
        metavar="N",
        help="torch's CPU threads for the networks (default 1: the presets' small networks "
        "learn fastest on one, and several times slower when threads outnumber free cores; "
        "docs/benchmarks.md; a clone chain's fits take its preset's threads instead)",
    )


def _set_threads(n: int | None) -> None:
    import torch

    torch.set_num_threads(1 if n is None else n)


def register_train(sub: argparse._SubParsersAction) -> None:
    """Add ``train`` to the subparsers ``sub``."""
    tr = add_command(
        sub,
        "train",
        run_train,
        help="train an agent (DQN, SAC, TD3, DDPG, TQC) from a preset",
        description="Trains an SB3 agent on VineNav from a YAML preset (paper-fixed-goal, "
        "paper-varying-goal, paper-obstacle: the paper's DQN settings; fixed-goal, "
        "varying-goal, obstacle: our DQN; clutter-1, clutter-2, clutter: the three stages of "
        "our DQN on random cluttered scenes with the scene observation, each from the last "
        "one's model, clutter-surfaces clutter-1 with the nearest surfaces; sac-, "
        "td3-, ddpg-, tqc-varying-goal: the continuous algorithms on the continuous actions; "
        "sac-, td3-, ddpg-obstacle: three of them with the obstacle; continuous-varying-goal-1, "
        "continuous-varying-goal, continuous-obstacle, continuous-precise: the shipped "
        "continuous agents; algorithm.her_goals adds hindsight relabelling; 3d-varying-goal, "
        "3d-obstacle: the 3D agents, behaviour cloning of the 3D planner with DAgger "
        "rounds, docs/env3d.md, of the overrides only --seed and --learning-rate; generalist: "
        "a clone chain, set labels of the lattice planner over random scenes with DAgger "
        "rounds, docs/training.md, of the overrides only --seed and --n-envs, its labelling "
        "processes, default 2). Writes "
        "monitor.csv, progress.csv, "
        "TensorBoard events, eval.csv, best_model.zip, final_model.zip, checkpoints/ and "
        "summary.json under --out; a 3D preset writes config.json, best_model.zip, "
        "final_model.zip, checkpoints/ and summary.json, shows a bar per round and prints "
        "one JSON line per round (3d-varying-goal about 12 min on 2 cores, 3d-obstacle about "
        "26 min; the first run more while the planner's table is searched and cached); a "
        "clone chain writes config.json, stages/ (a label shard per scene), rounds/ (a clone "
        "per round), model.zip (the last) and summary.json, with a bar per stage. An --out "
        "that holds a run is refused unless --resume (continue it) or --overwrite (replace "
        "it); Ctrl-C stops after a checkpoint (exit code 130; a 3D run within one episode, "
        "dropping its unfinished round), --resume continues.",
    )
    _preset_arg(tr)
    tr.add_argument(
        "--backend",
        choices=BACKEND_CHOICES,
        default=None,
        help="simulator backend (default: the preset's env.backend)",
    )
    tr.add_argument(
        "--timesteps",
        type=count,
        default=None,
        help="environment steps of the whole run (SB3 ends on a whole rollout of train_freq "
        "x n_envs steps, so up to that many - 1 more)",
    )
    tr.add_argument("--n-envs", type=count, default=None, help="parallel environments")
    tr.add_argument("--seed", type=seed, default=None, help="the run's seed (the preset's seed)")
    tr.add_argument(
        "--learning-rate",
        type=finite,
        default=None,
        help="the algorithm's learning rate (the preset's algorithm.kwargs.learning_rate)",
    )
    tr.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="obstacles from a scene file (YAML) or a shipped scene's name, replacing the "
        "scenario's (the preset key scene:)",
    )
    tr.add_argument("--out", type=path, default=None, help="output folder (runs/PRESET)")
    again = tr.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true", help="continue the run in --out")
    again.add_argument(
        "--overwrite", action="store_true", help="replace the run in --out (its files removed)"
    )
    _threads_arg(tr)
    add_no_progress(tr)


def register_sweep(sub: argparse._SubParsersAction) -> None:
    """Add ``sweep`` to the subparsers ``sub``."""
    sw = add_command(
        sub,
        "sweep",
        run_sweep,
        help="an Optuna study over a preset (or a seed study), shareable by many workers",
        description="Runs --n-trials trials of a preset: each samples its search space "
        "(TPE; presets/spaces/ALGO.yaml, the algorithm in lower case, or --space), trains "
        "with train's outputs under "
        "OUT/trial_NNNN and reports its periodic evaluations (median pruning); the value is "
        "the best evaluation's success rate. --seeds K reruns the preset unchanged with seeds "
        "0..K-1 and reports mean, min and max. The study lives in --storage (default "
        "OUT/optuna.log, a journal file): an RDB URL (postgresql+psycopg://, mysql+pymysql://, "
        "sqlite:///) or a path ending in .log; workers on several machines join one study through "
        "one storage. Writes OUT/sweep.json and, for a search, OUT/best.yaml (the best trial "
        "as a preset, with the trials' --timesteps). An interrupted trial stays in the study "
        "as FAIL and its parameters are queued again as a new trial. "
        "Ctrl-C ends the running trial after a checkpoint (exit code 130); the next sweep of "
        "the study resumes it.",
    )
    _preset_arg(sw)
    sw.add_argument("--study", required=True, help="the study's name (joined if it exists)")
    sw.add_argument("--storage", default=None, help="RDB URL or PATH.log (OUT/optuna.log)")
    trials = sw.add_mutually_exclusive_group(required=True)
    trials.add_argument("--n-trials", type=count, default=None, help="trials this worker runs")
    trials.add_argument("--seeds", type=count, default=None, help="a seed study: seeds 0..K-1")
    sw.add_argument("--timesteps", type=count, default=None, help="each trial's budget")
    sw.add_argument("--space", type=path, default=None, help="a search-space YAML file")
    sw.add_argument("--out", type=path, default=None, help="output folder (runs/sweeps/STUDY)")
    _threads_arg(sw)
    add_no_progress(sw, "the progress bars")


def run_train(args: argparse.Namespace) -> int:
    """Train; print the summary (exit code 130 after Ctrl-C, with how to continue)."""
    from vine_mujoco.rl.train import train

    _set_threads(args.num_threads)

    def run() -> dict:
        if args.num_threads is not None and load_clone_preset(args.preset) is not None:
            raise ValueError(
                "num_threads: not an option of a clone preset (its threads: key sets its fits')"
            )
        return train(
            args.preset,
            out=args.out,
            timesteps=args.timesteps,
            n_envs=args.n_envs,
            seed=args.seed,
            backend=args.backend,
            learning_rate=args.learning_rate,
            scene=args.scene,
            resume=args.resume,
            overwrite=args.overwrite,
            progress=not args.no_progress,
        )

    summary = with_run_warnings("train", run)
    print(json.dumps(summary, indent=2))
    if summary["interrupted"]:
        if summary.get("kind") == "clone":
            return interrupted(
                f"vine-mujoco train: interrupted before step {summary['resume_from']} was "
                f"done (finished shards and rounds kept in {summary['out']}); continue with "
                "--resume"
            )
        if summary.get("dimension") == 3 and summary["rounds_done"] == 0:
            return interrupted(
                "vine-mujoco train: interrupted before the first round ended; --resume "
                "starts it again"
            )
        if summary.get("dimension") == 3:
            return interrupted(
                f"vine-mujoco train: interrupted after round {summary['rounds_done'] - 1} "
                f"({summary['timesteps']} environment steps; the unfinished round is dropped); "
                f"checkpoint in {summary['out']}/checkpoints, continue with --resume"
            )
        return interrupted(
            f"vine-mujoco train: interrupted at {summary['timesteps']} timesteps; checkpoint in "
            f"{summary['out']}/checkpoints, continue with --resume"
        )
    return 0


def run_sweep(args: argparse.Namespace) -> int:
    """Run this worker's trials; print the study (exit code 130 after Ctrl-C)."""
    from vine_mujoco.rl.tuning import sweep

    _set_threads(args.num_threads)
    doc = with_run_warnings(
        "sweep",
        lambda: sweep(
            args.preset,
            args.study,
            storage=args.storage,
            n_trials=args.n_trials,
            timesteps=args.timesteps,
            out=args.out,
            seeds=args.seeds,
            space=args.space,
            progress=not args.no_progress,
        ),
    )
    short = {k: v for k, v in doc.items() if k != "trials"}
    print(json.dumps(short, indent=2))
    if doc["interrupted"]:
        what = (  # the interrupted trial is this worker's last
            "the trial's run is kept and queued again"
            if doc["this_worker"][-1]["kept"]
            else "the trial had no checkpoint yet and is queued again (it starts afresh)"
        )
        return interrupted(
            f"vine-mujoco sweep: interrupted; {what}: continue with the same --study and --storage"
        )
    return 0
