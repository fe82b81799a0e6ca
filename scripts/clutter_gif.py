"""A GIF of a policy in random scenes it never saw (walls drawn), one episode per scene.

Scene i and its goals are those of ``scripts/clutter_eval.py`` with the same ``--seed``
(the preset's random-scene generator from ``seed + i``, uniform goals outside every
obstacle), the first ``--scenes`` of them that hold a wall; each episode takes the first
goal of its scene that the optimal planner reaches, so every clip shows a goal some
policy can reach.

    python scripts/clutter_gif.py --policy models/agents/clutter.zip --scenes 3 \\
        --seed 9000 --out media/agent_clutter.gif
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
from clutter_eval import clear_goals, scenes

from vine_mujoco.config import Wall
from vine_mujoco.config.outputs import atomic_path, check_output_file
from vine_mujoco.render import record_rollouts
from vine_mujoco.rl.evaluate import evaluate
from vine_mujoco.rl.policies import make_policy, policy_env_options


def main() -> None:
    """The command line (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", required=True, help="zip, greedy or planner")
    p.add_argument("--preset", default="clutter", help="whose random_scene draws the scenes")
    p.add_argument("--scenes", type=int, default=3)
    p.add_argument("--goals", type=int, default=20, help="uniform goals per scene")
    p.add_argument("--seed", type=int, default=9000, help="scene i and its goals: seed + i")
    p.add_argument("--max-steps", type=int, default=120)
    p.add_argument("--width", type=int, default=400)
    p.add_argument("--height", type=int, default=300)
    p.add_argument("--fps", type=int, default=10)
    p.add_argument("--out", type=Path, required=True, help=".gif")
    args = p.parse_args()
    out = check_output_file(args.out, "--out", (".gif",))
    options = policy_env_options(args.policy)
    frames, rows = [], []
    with tempfile.TemporaryDirectory() as tmp:
        drawn = list(enumerate(scenes(args.preset, 20 * args.scenes, args.seed)))
        walled = [(i, o) for i, o in drawn if any(isinstance(w, Wall) for w in o)]
        for i, obstacles in walled[: args.scenes]:
            goals = clear_goals(obstacles, args.goals, args.seed + i)
            plans = evaluate(
                "planner",
                scenario=None,
                obstacles=obstacles,
                goals=goals,
                max_steps=200,
                seed=args.seed + i,
                progress=False,
                keep_trajectories=False,
            )["planner_episodes"]
            k = next(j for j, q in enumerate(plans) if q["success"])
            clip = Path(tmp) / f"scene{i}.gif"
            res = record_rollouts(
                make_policy(args.policy, seed=args.seed + i),
                clip,
                episodes=1,
                seed=args.seed + i,
                max_steps=args.max_steps,
                fps=args.fps,
                width=args.width,
                height=args.height,
                progress=False,
                obstacles=obstacles,
                goal=tuple(float(v) for v in goals[k]),
                **options,
            )
            frames += list(imageio.mimread(clip))
            rows.append({"scene": i, "goal": goals[k].tolist(), **res["episodes"][0]})
    with atomic_path(out, name="--out") as tmp_out:
        imageio.mimsave(tmp_out, np.asarray(frames), duration=1000 / args.fps, loop=0)
    print(json.dumps({"out": str(out), "episodes": rows}))


if __name__ == "__main__":
    main()
