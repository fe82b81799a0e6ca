"""The ``vine-mujoco`` command line.

Subcommands: ``shape`` (one equilibrium), ``fidelity`` (MuJoCo against the analytic
models), ``train`` (DQN, SAC, TD3, DDPG or TQC from a preset), ``evaluate`` (a policy
beside the optimal planner), ``report`` (the paper's figures), ``render`` (rollout
videos), ``bench`` (environment throughput), ``stress`` (random episodes against the
physics invariants), ``sweep`` (Optuna studies and seed studies), ``export-model``
(standalone MJCF for MuJoCo's viewer).
Bad input is a one-line error with exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from vine_mujoco.config import PAPER_OBSTACLE, ShapeQuery, VineConfig
from vine_mujoco.config.checks import check_positive
from vine_mujoco.config.outputs import check_output_dir, check_output_file, write_text
from vine_mujoco.config.physical import BACKEND_ALIASES, BACKENDS, CONTACT_FORMS
from vine_mujoco.config.task import POLICIES, SCENARIOS
from vine_mujoco.rl.presets import list_presets

BENCH_MIN_STEPS = 50
"""Fewest ``bench --steps``: each obstacle run must time some steps in contact."""
INTERRUPTED = 130
"""Exit code of a command stopped by SIGINT (training: after its last checkpoint)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``vine-mujoco CMD: error: ...`` and exit code 2."""

    def error(self, message: str) -> None:  # noqa: D102
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _int_at_least(minimum: int):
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


_seed = _int_at_least(0)
_count = _int_at_least(1)


def _path(text: str) -> Path:
    """A path argument; an empty one is refused (``Path("")`` would be the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must name a file or folder, got {text!r}")
    return Path(text)


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _vine_args(p: argparse.ArgumentParser) -> None:
    d = VineConfig()
    p.add_argument("--gamma1", type=_finite, default=d.gamma1, help="bending weight gamma1 (J m)")
    p.add_argument(
        "--gamma2", type=_finite, default=d.gamma2, help="smoothness weight gamma2 (J m^3)"
    )
    p.add_argument(
        "--robot-radius", type=_finite, default=d.robot_radius, help="robot radius r_r (m)"
    )


def _obstacle_arg(p: argparse.ArgumentParser, scenario: bool = True) -> None:
    p.add_argument(
        "--obstacle",
        type=_finite,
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
        + (
            "there are no obstacles, but for --scenario obstacle: a scene agent too acts in "
            "an empty plane)"
            if scenario
            else "there are no obstacles: a scene agent too acts in an empty plane)"
        ),
    )


def _obstacles_from(args: argparse.Namespace) -> tuple:
    """The obstacles of ``--scene`` (first) and ``--obstacle`` (refused: ``ValueError``)."""
    from vine_mujoco.config.scene import as_scene

    scene = as_scene(args.scene).obstacles if args.scene is not None else ()
    return (*scene, *(tuple(o) for o in args.obstacle))


def _vine_from(args: argparse.Namespace, **extra: float) -> VineConfig:
    return VineConfig(
        gamma1=args.gamma1, gamma2=args.gamma2, robot_radius=args.robot_radius, **extra
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``vine-mujoco``."""
    parser = _Parser(
        prog="vine-mujoco",
        description="Soft growing (vine) robots in MuJoCo, validated against the paper's models.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    backends = (*BACKENDS, *BACKEND_ALIASES)

    shape = sub.add_parser(
        "shape",
        help="equilibrium shape of one configuration",
        description="Straight vine of --length, target curvature ramped 0 -> --kappa at fixed "
        "length, settled after each increment; prints the final equilibrium.",
    )
    shape.add_argument("--length", type=_finite, required=True, help="vine length L (m)")
    shape.add_argument("--kappa", type=_finite, required=True, help="final curvature K (1/m)")
    _obstacle_arg(shape)
    shape.add_argument("--segments", type=int, default=None, help="sub-segment count N")
    shape.add_argument("--ramp-steps", type=int, default=20, help="curvature increments")
    shape.add_argument(
        "--backend",
        choices=backends,
        default="mujoco",
        help="mujoco, or analytic (the reference optimiser; 'reference' is read as it)",
    )
    shape.add_argument(
        "--contact",
        choices=CONTACT_FORMS,
        default="ends",
        help="constraint form: segment ends (paper Eq. 4) or closest points of chords",
    )
    shape.add_argument("--json", action="store_true", help="print JSON (default: a summary)")
    _vine_args(shape)

    fid = sub.add_parser(
        "fidelity",
        help="MuJoCo against the closed-form arc and the interaction optimiser",
        description="Free-vine sweep, segment convergence and contact sweep; writes JSON and "
        "the fidelity figure.",
    )
    fid.add_argument("--json", type=_path, default=None, metavar="PATH", help="write JSON here")
    fid.add_argument(
        "--figure",
        type=_path,
        default=Path("runs/fidelity.png"),
        metavar="PNG",
        help="the figure (default runs/fidelity.png; media/fidelity.png is the README's)",
    )
    fid.add_argument("--no-progress", action="store_true", help="hide the progress bar")

    ren = sub.add_parser(
        "render",
        help="record rollouts of a policy as a video",
        description="Runs --episodes rollouts of the policy in VineNav and writes one video.",
    )
    ren.add_argument(
        "--policy",
        default="greedy",
        help=f"{', '.join(POLICIES)} (optimal search, one-step look-ahead, uniform), a shipped "
        "agent's name (obstacle, clutter, ...) or PATH.zip",
    )
    ren.add_argument("--goal", type=_finite, nargs=2, metavar=("X", "Y"), default=None)
    _obstacle_arg(ren, scenario=False)
    ren.add_argument("--episodes", type=_count, default=1)
    ren.add_argument("--max-steps", type=_count, default=200)
    ren.add_argument("--seed", type=_seed, default=0, help="episode k resets with seed + k")
    ren.add_argument("--backend", choices=backends, default="mujoco")
    ren.add_argument(
        "--success-radius",
        type=_finite,
        default=None,
        metavar="R",
        help="success radius (the env's d_max, default 0.1 m): episodes end within R",
    )
    ren.add_argument("--fps", type=_count, default=10)
    ren.add_argument("--width", type=int, default=640)
    ren.add_argument("--height", type=int, default=480)
    ren.add_argument("--out", type=_path, default=Path("runs/rollout.mp4"), help=".mp4 or .gif")
    ren.add_argument("--no-progress", action="store_true", help="hide the progress bar")

    bench = sub.add_parser(
        "bench",
        help="environment throughput (steps/s) on both backends",
        description="Steps VineNav on both backends, with and without the paper's obstacle "
        "(in contact), and compares the MuJoCo env step with bare mj_step. The top-level "
        "mj_step_us and overhead_ratio are the paper obstacle's; with --scene, the scene's "
        "are in details.mujoco_scene (steps_per_s_in_contact, contact_fraction, "
        "overhead_ratio).",
    )
    bench.add_argument("--json", type=_path, default=None, metavar="PATH", help="write JSON here")
    bench.add_argument(
        "--steps",
        type=int,
        default=2000,
        help=f"steps per configuration (>= {BENCH_MIN_STEPS})",
    )
    bench.add_argument("--seed", type=_seed, default=0)
    bench.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="also step the MuJoCo env in this scene (YAML or a shipped name), seeking "
        "contact: env_steps_per_s.mujoco_scene, details.mujoco_scene",
    )
    bench.add_argument("--no-progress", action="store_true", help="hide the progress bar")

    st = sub.add_parser(
        "stress",
        help="the physics' invariants under random actions among random obstacles",
        description="Random-action episodes among K random circles (and W walls), the same "
        "actions on "
        "both backends; prints JSON: per backend worst_penetration_m, unconverged_settles, "
        "nonfinite_steps, mujoco_warnings, jumps, releases, snaps, pass_throughs, blocked_steps, "
        "and tip_disagreement_m (p50, p99, max).",
    )
    st.add_argument("--episodes", type=_count, default=100)
    st.add_argument(
        "--obstacles",
        type=_obstacle_count,
        default=3,
        metavar="K|LO-HI",
        help="random circles per episode, or a range drawn per episode (e.g. 1-6)",
    )
    st.add_argument(
        "--walls",
        type=_obstacle_count,
        default=0,
        metavar="K|LO-HI",
        help="random walls per episode, or a range drawn per episode (default 0)",
    )
    st.add_argument("--seed", type=_seed, default=0)
    st.add_argument(
        "--backend", choices=backends, default=None, help="one backend only (default: both)"
    )
    st.add_argument(
        "--self-contact",
        action="store_true",
        help="the vine collides with itself too (NavConfig.self_contact); its own overlap "
        "counts as penetration and its passes through itself as pass-throughs",
    )
    st.add_argument("--json", type=_path, default=None, metavar="PATH", help="write JSON here")
    st.add_argument("--no-progress", action="store_true", help="hide the progress bar")

    tr = sub.add_parser(
        "train",
        help="train an agent (DQN, SAC, TD3, DDPG, TQC) from a preset",
        description="Trains an SB3 agent on VineNav from a YAML preset (paper-fixed-goal, "
        "paper-varying-goal, paper-obstacle: the paper's DQN settings; fixed-goal, "
        "varying-goal, obstacle: our DQN; clutter-1, clutter-2, clutter: the three stages of "
        "our DQN on random cluttered scenes with the scene observation, each from the last "
        "one's model, clutter-surfaces clutter-1 with the nearest surfaces; sac-, "
        "td3-, ddpg-, tqc-varying-goal: the continuous algorithms on the continuous actions; "
        "sac-, td3-, ddpg-obstacle: three of them with the obstacle; continuous-varying-goal-1, "
        "continuous-varying-goal, continuous-obstacle, continuous-precise: the shipped "
        "continuous agents; algorithm.her_goals adds hindsight relabelling). Writes "
        "monitor.csv, progress.csv, "
        "TensorBoard events, eval.csv, best_model.zip, final_model.zip, checkpoints/ and "
        "summary.json under --out. An --out "
        "that holds a run is refused unless --resume (continue it) or --overwrite (replace "
        "it); Ctrl-C stops after a checkpoint (exit code 130), --resume continues.",
    )
    tr.add_argument(
        "--preset",
        required=True,
        help=f"a shipped preset ({', '.join(list_presets())}) or a YAML file of your own",
    )
    tr.add_argument("--backend", choices=backends, default=None)
    tr.add_argument(
        "--timesteps",
        type=_count,
        default=None,
        help="environment steps of the whole run (SB3 ends on a whole rollout of train_freq "
        "x n_envs steps, so up to that many - 1 more)",
    )
    tr.add_argument("--n-envs", type=_count, default=None, help="parallel environments")
    tr.add_argument("--seed", type=_seed, default=None)
    tr.add_argument("--learning-rate", type=_finite, default=None)
    tr.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="obstacles from a scene file (YAML) or a shipped scene's name, replacing the "
        "scenario's (the preset key scene:)",
    )
    tr.add_argument("--out", type=_path, default=None, help="output folder (runs/PRESET)")
    again = tr.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true", help="continue the run in --out")
    again.add_argument(
        "--overwrite", action="store_true", help="replace the run in --out (its files removed)"
    )
    tr.add_argument("--no-progress", action="store_true", help="hide the progress bar")

    ev = sub.add_parser(
        "evaluate",
        help="evaluate a policy beside the optimal planner",
        description="Runs deterministic episodes (goals held, 200-step limit; --backend, "
        "default mujoco) and prints JSON: for the policy and for the planner on the same "
        "goals at the same --success-radius, success_rate, success_rate_reachable, steps "
        "(median, p90), return (median), final_distance_m (median) and "
        "step_ratio_to_planner; without obstacles also each episode's lower_bound_steps (the "
        "fewest steps any policy within the rate limits needs), step_ratio_to_lower_bound "
        "and success_rate_arc_reachable.",
    )
    src = ev.add_mutually_exclusive_group(required=True)
    src.add_argument(
        "--model",
        type=_path,
        default=None,
        help="a saved agent .zip (DQN, SAC, TD3, DDPG, TQC) or a shipped agent's name "
        "(obstacle, varying-goal, clutter, continuous-obstacle, ...)",
    )
    src.add_argument("--policy", choices=POLICIES, default=None)
    ev.add_argument("--scenario", choices=tuple(SCENARIOS), default=None)
    goals = ev.add_mutually_exclusive_group()
    goals.add_argument("--goal", type=_finite, nargs=2, metavar=("X", "Y"), default=None)
    goals.add_argument("--goals", type=_path, default=None, help="CSV, one x,y per line")
    _obstacle_arg(ev)
    ev.add_argument(
        "--episodes",
        type=_count,
        default=None,
        help="episodes: uniform goals from --seed (default 100), or the fixed goal (default 1)",
    )
    ev.add_argument("--max-steps", type=_count, default=200)
    ev.add_argument(
        "--success-radius",
        type=_finite,
        default=None,
        metavar="R",
        help="success radius (the env's d_max, default 0.1 m), for the planner too",
    )
    ev.add_argument(
        "--self-contact",
        action="store_true",
        help="the vine collides with itself (NavConfig.self_contact), for the planner too",
    )
    ev.add_argument(
        "--seed", type=_seed, default=0, help="goal sample and resets (episode i: seed + i)"
    )
    ev.add_argument("--backend", choices=backends, default="mujoco")
    ev.add_argument("--json", type=_path, default=None, metavar="PATH", help="write JSON here")
    ev.add_argument("--no-progress", action="store_true", help="hide the progress bar")

    sw = sub.add_parser(
        "sweep",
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
    sw.add_argument(
        "--preset",
        required=True,
        help=f"a shipped preset ({', '.join(list_presets())}) or a YAML file of your own",
    )
    sw.add_argument("--study", required=True, help="the study's name (joined if it exists)")
    sw.add_argument("--storage", default=None, help="RDB URL or PATH.log (OUT/optuna.log)")
    trials = sw.add_mutually_exclusive_group(required=True)
    trials.add_argument("--n-trials", type=_count, default=None, help="trials this worker runs")
    trials.add_argument("--seeds", type=_count, default=None, help="a seed study: seeds 0..K-1")
    sw.add_argument("--timesteps", type=_count, default=None, help="each trial's budget")
    sw.add_argument("--space", type=_path, default=None, help="a search-space YAML file")
    sw.add_argument("--out", type=_path, default=None, help="output folder (runs/sweeps/STUDY)")
    sw.add_argument("--no-progress", action="store_true", help="hide the progress bars")

    rep = sub.add_parser(
        "report",
        help="the paper's figures from training runs and evaluations",
        description="Writes PNGs to --out-dir: learning curves (steps and return per "
        "episode), fixed-goal distance decay and actions, final-error heatmap, histograms "
        "of steps and returns, and trajectory snapshots with the obstacle.",
    )
    rep.add_argument("--runs", type=_path, nargs="*", default=[], help="training run folders")
    rep.add_argument("--fixed-goal", type=_path, default=None, help="evaluate JSON, fixed goal")
    rep.add_argument("--heatmap", type=_path, default=None, help="evaluate JSON over a grid")
    rep.add_argument("--histogram", type=_path, default=None, help="evaluate JSON, 100 trials")
    rep.add_argument("--snapshots", type=_path, default=None, help="a model .zip (obstacle)")
    rep.add_argument("--snapshot-goal", type=_finite, nargs=2, default=(0.5, 3.0))
    rep.add_argument("--out-dir", type=_path, default=Path("media"))

    exp = sub.add_parser(
        "export-model",
        help="write standalone MJCF files for MuJoCo's viewer",
        description="Writes vine_free.xml (3 m, kappa 0.5 1/m) and vine_obstacle.xml (3 m, "
        "kappa 1.0 1/m against the paper's obstacle (1, 2, 0.5)), each at its settled "
        "equilibrium (keyframe 'current').",
    )
    exp.add_argument("--out-dir", type=_path, default=Path("models"), help="output folder")
    return parser


def _cmd_shape(args: argparse.Namespace) -> int:
    from vine_mujoco.validation.shape import solve_shape

    query = ShapeQuery(
        length=args.length,
        kappa=args.kappa,
        obstacles=_obstacles_from(args),
        segments=args.segments,
        vine=_vine_from(args),
        ramp_steps=args.ramp_steps,
    )
    result = solve_shape(query, backend=args.backend, contact=args.contact)
    doc = result.to_json()
    if args.json:
        print(json.dumps(doc))
    else:
        x, y = doc["tip"]
        print(
            f"{doc['backend']}: tip ({x:.4f}, {y:.4f}) m, {len(doc['points']) - 1} segments, "
            f"{len(doc['contacts'])} contacts, {result.seconds * 1e3:.1f} ms"
        )
    return 0


def _cmd_fidelity(args: argparse.Namespace) -> int:
    from vine_mujoco.validation.fidelity import run_fidelity

    if args.json is not None:
        check_output_file(args.json, "--json")
    check_output_file(args.figure, "--figure", (".png", ".pdf", ".svg"))
    report = run_fidelity(args.json, args.figure, show_progress=not args.no_progress)
    summary = {
        "free": {k: report["free"][k] for k in ("cases", "tip_error_m", "tip_error_3m_m")},
        "convergence": report["convergence"],
        "contact": {k: v for k, v in report["contact"].items() if k != "rows"},
        "step": report["step"],
    }
    print(json.dumps(summary, indent=2))
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    from vine_mujoco.render import record_rollouts
    from vine_mujoco.rl.evaluate import resolve_policy
    from vine_mujoco.rl.policies import policy_env_options

    check_output_file(args.out, "--out", (".mp4", ".gif"))
    if args.success_radius is not None:  # NavConfig's check of d_max, before the policy loads
        check_positive("success_radius", args.success_radius)
    obstacles = _obstacles_from(args)
    policy = resolve_policy(
        args.policy,
        args.seed,
        obstacles=obstacles,
        max_steps=args.max_steps,
        backend=args.backend,
        progress=not args.no_progress,
    )
    summary = record_rollouts(
        policy,
        args.out,
        episodes=args.episodes,
        seed=args.seed,
        max_steps=args.max_steps,
        fps=args.fps,
        width=args.width,
        height=args.height,
        progress=not args.no_progress,
        backend=args.backend,
        goal=tuple(args.goal) if args.goal else None,
        obstacles=obstacles,
        **policy_env_options(args.policy),
        **({} if args.success_radius is None else {"d_max": args.success_radius}),
    )
    print(json.dumps(summary))
    return 0


def _write_json(doc: dict, path: Path | None) -> str:
    text = json.dumps(doc, indent=2)
    if path is not None:
        write_text(path, text + "\n", name="--json")
    return text


def _interrupted(message: str) -> int:
    """Say how to continue after Ctrl-C; the exit code :data:`INTERRUPTED`."""
    print(message, file=sys.stderr)
    # everything is saved: a further Ctrl-C while Python shuts down changes nothing
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return INTERRUPTED


def _with_run_warnings(command: str, call: Callable[[], Any]) -> Any:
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


def _cmd_train(args: argparse.Namespace) -> int:
    from vine_mujoco.rl.train import train

    summary = _with_run_warnings(
        "train",
        lambda: train(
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
        ),
    )
    print(json.dumps(summary, indent=2))
    if summary["interrupted"]:
        return _interrupted(
            f"vine-mujoco train: interrupted at {summary['timesteps']} timesteps; checkpoint in "
            f"{summary['out']}/checkpoints, continue with --resume"
        )
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from vine_mujoco.rl.evaluate import evaluate, read_goal_lines

    if args.json is not None:
        check_output_file(args.json, "--json")
    policy = str(args.model) if args.model is not None else args.policy
    goal_set = read_goal_lines(args.goals) if args.goals is not None else None
    scenario = args.scenario
    if scenario is None and args.goal is None and args.goals is None:
        scenario = "varying-goal"
    result = evaluate(
        policy,
        scenario=scenario,
        goal=tuple(args.goal) if args.goal else None,
        obstacles=_obstacles_from(args) if args.obstacle or args.scene else None,
        goals=goal_set[0] if goal_set else None,
        goal_labels=goal_set[1] if goal_set else None,
        episodes=args.episodes,
        max_steps=args.max_steps,
        seed=args.seed,
        backend=args.backend,
        success_radius=args.success_radius,
        progress=not args.no_progress,
        self_contact=args.self_contact,
    )
    result["scene"] = args.scene  # the scene's file or name as given (its obstacles listed)
    _write_json(result, args.json)
    short = {k: v for k, v in result.items() if k not in ("episodes", "planner_episodes")}
    print(json.dumps(short, indent=2))
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from vine_mujoco.rl.tuning import sweep

    doc = _with_run_warnings(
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
        return _interrupted(
            f"vine-mujoco sweep: interrupted; {what}: continue with the same --study and --storage"
        )
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from vine_mujoco.report import make_report

    check_output_dir(args.out_dir, "--out-dir")
    written = make_report(
        runs=args.runs,
        fixed_goal=args.fixed_goal,
        heatmap=args.heatmap,
        histogram=args.histogram,
        snapshots=args.snapshots,
        snapshot_goal=tuple(args.snapshot_goal),
        out_dir=args.out_dir,
    )
    print(json.dumps({"figures": [str(p) for p in written]}, indent=2))
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from vine_mujoco.validation.bench import run_bench

    if args.steps < BENCH_MIN_STEPS:
        raise ValueError(
            f"--steps must be an integer >= {BENCH_MIN_STEPS} (the obstacle runs reach the "
            f"obstacle after about 30 steps), got {args.steps}"
        )
    if args.json is not None:
        check_output_file(args.json, "--json")
    scene = ()
    if args.scene is not None:
        from vine_mujoco.config.physical import VineConfig, check_obstacles
        from vine_mujoco.config.scene import as_scene

        scene = check_obstacles(as_scene(args.scene).obstacles, VineConfig().robot_radius)
        if not scene:
            raise ValueError(f"--scene {args.scene}: the scene has no obstacles")
    report = run_bench(args.steps, args.seed, progress=not args.no_progress, scene=scene)
    print(_write_json(report, args.json))
    if scene and report["details"]["mujoco_scene"]["contact_fraction"] == 0.0:
        print(
            f"vine-mujoco bench: warning: the vine touched no obstacle of --scene "
            f"{args.scene} in {args.steps} steps, so nothing was timed in contact "
            "(steps_per_s_in_contact is null)",
            file=sys.stderr,
        )
    return 0


def _obstacle_count(text: str) -> int | tuple[int, int]:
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


def _cmd_stress(args: argparse.Namespace) -> int:
    from vine_mujoco.validation.stress import run_stress

    if args.json is not None:
        check_output_file(args.json, "--json")
    backends = (args.backend,) if args.backend else BACKENDS
    report = run_stress(
        args.episodes,
        args.obstacles,
        args.seed,
        backends,
        progress=not args.no_progress,
        self_contact=args.self_contact,
        walls=args.walls,
    )
    print(_write_json(report, args.json))
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from vine_mujoco.physics.sim import VineSim

    out = check_output_dir(args.out_dir, "--out-dir")
    free = VineSim(length=3.0, kappa=0.0)
    free.ramp_target_curvature(0.5)
    print(free.export(str(out / "vine_free.xml")))
    obst = VineSim(obstacles=[PAPER_OBSTACLE], length=3.0, kappa=0.0)
    obst.ramp_target_curvature(1.0)
    print(obst.export(str(out / "vine_obstacle.xml")))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``vine-mujoco``; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    handlers = {
        "shape": _cmd_shape,
        "fidelity": _cmd_fidelity,
        "train": _cmd_train,
        "evaluate": _cmd_evaluate,
        "report": _cmd_report,
        "render": _cmd_render,
        "bench": _cmd_bench,
        "stress": _cmd_stress,
        "sweep": _cmd_sweep,
        "export-model": _cmd_export,
    }
    try:
        return handlers[args.command](args)
    except ValueError as exc:
        message = " ".join(str(exc).split())  # one line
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
