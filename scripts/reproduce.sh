#!/usr/bin/env bash
# Reproduce the README's results: train the shipped agents and the paper's baselines,
# evaluate every policy beside the planner (MuJoCo backend), draw the figures.
# About 5.5 hours on a 2-core machine; run from the repository root after `make install`.
# `scripts/reproduce.sh --eval-only` skips the training (evaluates the shipped agents and
# the runs already in runs/). Training refuses run folders that already hold a run;
# `scripts/reproduce.sh --overwrite` replaces them. It copies the agents it trains over the
# shipped ones in vine_mujoco/agents/ (the next stages start from them); `git restore
# vine_mujoco/agents` brings the shipped ones back.
set -euo pipefail
export OMP_NUM_THREADS=1 MUJOCO_GL=${MUJOCO_GL:-egl}
V=.venv/bin/vine-mujoco
mkdir -p runs/eval
OVERWRITE=""
[ "${1:-}" = "--overwrite" ] && OVERWRITE="--overwrite"

if [ "${1:-}" != "--eval-only" ]; then
# Our agents (the seed in each preset; see its description) and the paper's settings.
$V train --preset fixed-goal --out runs/fixed-goal --no-progress $OVERWRITE
$V train --preset varying-goal --out runs/varying-goal --no-progress $OVERWRITE
# the obstacle preset starts from the varying-goal agent (init_model)
mkdir -p vine_mujoco/agents && cp runs/varying-goal/best_model.zip vine_mujoco/agents/varying-goal.zip
$V train --preset obstacle --out runs/obstacle --no-progress $OVERWRITE
# the generalist of random cluttered scenes: three stages, each starting from the last
# one's best model (init_model: vine_mujoco/agents/stages/), the first from the varying-goal agent
mkdir -p vine_mujoco/agents/stages
$V train --preset clutter-1 --out runs/clutter-1 --no-progress $OVERWRITE
cp runs/clutter-1/best_model.zip vine_mujoco/agents/stages/clutter-1.zip
$V train --preset clutter-2 --out runs/clutter-2 --no-progress $OVERWRITE
cp runs/clutter-2/best_model.zip vine_mujoco/agents/stages/clutter-2.zip
$V train --preset clutter --out runs/clutter --no-progress $OVERWRITE
$V train --preset paper-fixed-goal --out runs/paper-fixed-goal --no-progress $OVERWRITE
$V train --preset paper-varying-goal --out runs/paper-varying-goal --no-progress $OVERWRITE
$V train --preset paper-obstacle --out runs/paper-obstacle-lr0.001 --no-progress $OVERWRITE
$V train --preset paper-obstacle --learning-rate 0.01 --out runs/paper-obstacle-lr0.01 --no-progress $OVERWRITE
# the continuous agents: TD3's varying goal in two stages and its precise agent; DDPG's
# obstacle agent from DDPG's varying-goal agent
$V train --preset continuous-varying-goal-1 --out runs/continuous-varying-goal-1 --no-progress $OVERWRITE
cp runs/continuous-varying-goal-1/best_model.zip vine_mujoco/agents/stages/continuous-varying-goal-1.zip
$V train --preset continuous-varying-goal --out runs/continuous-varying-goal --no-progress $OVERWRITE
$V train --preset ddpg-varying-goal --out runs/ddpg-varying-goal --no-progress $OVERWRITE
cp runs/ddpg-varying-goal/best_model.zip vine_mujoco/agents/stages/ddpg-varying-goal.zip
$V train --preset continuous-obstacle --out runs/continuous-obstacle --no-progress $OVERWRITE
$V train --preset continuous-precise --out runs/continuous-precise --no-progress $OVERWRITE
# the 3D agents: behaviour cloning of the 3D planner with DAgger (~12 and ~26 min);
# 3d-obstacle starts from the shipped 3d-varying-goal (its init)
$V train --preset 3d-varying-goal --out runs/3d-varying-goal --no-progress $OVERWRITE
cp runs/3d-varying-goal/best_model.zip vine_mujoco/agents/3d-varying-goal.zip
$V train --preset 3d-obstacle --out runs/3d-obstacle --no-progress $OVERWRITE
mkdir -p vine_mujoco/agents
for s in fixed-goal varying-goal obstacle clutter continuous-varying-goal continuous-obstacle \
    continuous-precise 3d-varying-goal 3d-obstacle; do
  cp runs/$s/best_model.zip vine_mujoco/agents/$s.zip
done
fi

# Evaluations: 100 goals from seed 0 (fixed goal: one deterministic episode), 200 steps.
$V evaluate --model fixed-goal --scenario fixed-goal --episodes 1 --json runs/eval/fixed-goal.json --no-progress
$V evaluate --model varying-goal --scenario varying-goal --json runs/eval/varying-goal.json --no-progress
$V evaluate --model obstacle --scenario obstacle --json runs/eval/obstacle.json --no-progress
$V evaluate --model continuous-varying-goal --scenario varying-goal --json runs/eval/continuous-varying-goal.json --no-progress
$V evaluate --model continuous-obstacle --scenario obstacle --json runs/eval/continuous-obstacle.json --no-progress
$V evaluate --model continuous-precise --scenario varying-goal --success-radius 0.02 --json runs/eval/continuous-precise.json --no-progress
# the 3D agents beside the 3D planner: 200 goals of seed 2026 (never used to train or choose)
for s in 3d-varying-goal 3d-obstacle; do
  $V evaluate --model $s --scenario $s --episodes 200 --seed 2026 --json runs/eval/$s.json --no-progress
done
for s in fixed-goal varying-goal obstacle; do
  n=100; [ $s = fixed-goal ] && n=1
  $V evaluate --policy greedy --scenario $s --episodes $n --json runs/eval/greedy-$s.json --no-progress
done
$V evaluate --model runs/paper-fixed-goal/best_model.zip --scenario fixed-goal --episodes 1 --json runs/eval/paper-fixed-goal.json --no-progress
$V evaluate --model runs/paper-varying-goal/best_model.zip --scenario varying-goal --json runs/eval/paper-varying-goal.json --no-progress
for lr in 0.001 0.01; do
  $V evaluate --model runs/paper-obstacle-lr$lr/best_model.zip --scenario obstacle --json runs/eval/paper-obstacle-lr$lr.json --no-progress
done
# the heatmap's goals: a 0.25 m grid over x in [0, 4], y in [-4, 4]
$V evaluate --model varying-goal --goal-grid 0.25 --json runs/eval/grid.json --no-progress

# Figures.
$V report --runs runs/paper-obstacle-lr0.01 runs/paper-obstacle-lr0.001 runs/obstacle \
  --fixed-goal runs/eval/fixed-goal.json --heatmap runs/eval/grid.json \
  --histogram runs/eval/obstacle.json --snapshots obstacle --out-dir media
$V render --policy obstacle --obstacle 1 2 0.5 --episodes 3 --seed 3 \
  --width 400 --height 300 --max-steps 80 --out media/agent_obstacle.gif --no-progress
$V report --table runs/eval --table-out runs/results.md
# The generalist on 20 random scenes it never saw (test scenes: --seed 9000; the
# validation scenes are --seed 5000's), the greedy rule and the varying-goal agent beside
# it, and its GIF in the first three of them that hold a wall.
$V evaluate --model clutter --scenes 20 --goals-per-scene 20 --seed 9000 \
  --json runs/eval/clutter-test.json --no-progress
$V evaluate --policy greedy --scenes 20 --goals-per-scene 20 --seed 9000 \
  --json runs/eval/clutter-test-greedy.json --no-progress
$V evaluate --model varying-goal --scenes 20 --goals-per-scene 20 \
  --seed 9000 --json runs/eval/clutter-test-varying-goal.json --no-progress
$V render --policy clutter --scenes 3 --walled --seed 9000 \
  --max-steps 120 --width 400 --height 300 --out media/agent_clutter.gif --no-progress
