"""DAgger's data: the planner labels the states a learner visits; a dataset keeps each once.

:func:`label_episode` labels an episode the learner drove (its states from the reset, its
actions between them) with the planner from each state
(:class:`~vine_mujoco.rl.state_search.StatePlanner`, the steps left in the episode as its
budget). :func:`aggregate` adds such labels to a dataset.

Identity: a state is its scene index and its action history from the reset
(:meth:`~vine_mujoco.rl.labels.LabelSet.state_keys`): the dynamics are deterministic, so
one history is one state (its numbers can differ in the last bits between replays, see
there); a label is its state and its goal to the bit
(:meth:`~vine_mujoco.rl.labels.LabelSet.label_keys`). Two histories that end in the same
vine (steering then growing, or growing then steering, in free space) are two states:
they differ in their last rates, which every observation holds. A state or label already
in the dataset is not added again (the dataset's copy is kept, its label too); a new
state's parent is mapped onto the dataset's copy of that parent.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.scene import Scene
from vine_mujoco.envs.states import pack_state
from vine_mujoco.rl.labels import LabelSet, build_labels, concat
from vine_mujoco.rl.state_search import StatePlanner


def label_episode(
    planner: StatePlanner,
    scene: int,
    states: Sequence[tuple],
    actions: Sequence[int],
    goal: tuple[float, float],
    max_steps: int,
    stop_unreachable: bool = False,
) -> LabelSet:
    """The planner's labels at each state of one episode.

    With ``stop_unreachable`` the labels end at the first state from which the goal is
    out of reach (that state labelled by its closest approach): such a query searches
    every node in reach, the costly case, and the states after it are the learner's
    own dead end.

    Args:
        planner: A planner of the episode's task (its scene's obstacles).
        scene: The scene's index in the dataset; the set's ``scenes`` entry holds the
            planner's obstacles (``scene``).
        states: ``save_state()`` after the reset and after each action (MuJoCo).
        actions: The learner's actions between them (``len(states) - 1``).
        goal: The episode's goal (x, y), m, world frame.
        max_steps: The episode limit: state ``t`` is searched ``max_steps - t`` deep
            (at least 0).
        stop_unreachable: End the labels at the first unreachable state (above).

    Raises:
        ValueError: For mismatched lengths, a bad ``max_steps`` or a state that does not
            pack (:func:`~vine_mujoco.envs.states.pack_state`).
    """
    check_int_at_least("max_steps", max_steps, 1)
    if len(states) != len(actions) + 1:
        raise ValueError(
            f"states and actions: give one state more than actions, got {len(states)} "
            f"and {len(actions)}"
        )
    entry = {"scene": Scene(tuple(planner.config.obstacles)).to_mapping(), "source": "dagger"}
    rows = [pack_state(s) for s in states]
    meta = [(scene, t - 1, int(actions[t - 1]) if t else -1, t) for t in range(len(states))]
    g = (float(goal[0]), float(goal[1]))
    labels = []
    for t, s in enumerate(states):
        plan = planner.plan(s, g, max(0, max_steps - t))
        labels.append((t, g, plan.action, plan.steps, plan.reachable))
        if stop_unreachable and not plan.reachable:
            break
    return build_labels({scene: entry}, rows, meta, labels)


def aggregate(dataset: LabelSet, new: LabelSet) -> tuple[LabelSet, int]:
    """``dataset`` with the labels of ``new`` it does not hold (module docstring).

    Returns:
        The aggregated set (``dataset``'s states and labels first, in order) and the
        number of labels added.

    Raises:
        ValueError: If the two sets give one scene index different scenes.
    """
    both = concat([dataset, new])  # checks the scenes; new's rows follow dataset's
    n0 = dataset.n_states
    keys = both.state_keys()
    first: dict[bytes, int] = {}
    for i, k in enumerate(keys):
        first.setdefault(k, i)
    where = np.array([first[k] for k in keys], dtype=np.int64)  # each row -> its first copy
    keep = [i for i in range(n0, both.n_states) if where[i] == i]
    rows = np.arange(n0).tolist() + keep
    index = np.full(both.n_states, -1, dtype=np.int64)
    index[rows] = np.arange(len(rows))
    remap = index[where]  # every row -> its kept copy's new index
    parent = both.state_parent[rows]
    parent = np.where(parent >= 0, remap[np.maximum(parent, 0)], -1)

    label_keys = both.label_keys()
    seen = set(label_keys[: dataset.n_labels])
    take = list(range(dataset.n_labels))
    for j in range(dataset.n_labels, both.n_labels):
        if label_keys[j] not in seen:
            seen.add(label_keys[j])
            take.append(j)
    out = LabelSet(
        scenes=both.scenes,
        states=both.states[rows],
        state_scene=both.state_scene[rows],
        state_parent=parent,
        state_action=both.state_action[rows],
        state_step=both.state_step[rows],
        label_state=remap[both.label_state[take]],
        goal=both.goal[take],
        action=both.action[take],
        steps_left=both.steps_left[take],
        reachable=both.reachable[take],
    )
    return out, len(take) - dataset.n_labels


__all__ = ["aggregate", "label_episode"]
