"""Planar clone presets: :class:`CloneChainConfig`, the planner distilled by set labels and DAgger.

A preset with ``kind: clone`` is parsed into this frozen dataclass
(:func:`vine_mujoco.config.schema.parse`; an unknown key, a wrong type or a value out of
range is a one-line ``ValueError`` starting with its key path)::

    description: ...
    kind: clone
    observation: scene          # what the clone sees: scene, surfaces or obstacles
    seed: 0                     # the weights and batches of every round
    max_steps: 200              # the planner's depth and the episode limit
    epochs: 10                  # passes over the labels in every round
    threads: 2                  # torch threads of a round's fit (a round's threads: its own)
    steps:                      # run in order; each names its output
      - {name: train, seed: 100000, scenes: 54}           # set labels of 54 new scenes
      - {name: r0, train: [train], features: arc}         # a round: a clone fitted on them
      - {name: d1, seed: 100054, scenes: 24, model: r0}   # DAgger: r0 drives new scenes
      - {name: d2, seed: 100054, scenes: 24, model: r1, reuse: d1}  # on d1's searches

With ``scenario`` (``varying-goal`` or ``obstacle``: the paper's scene, ``observation:
paper``) the chain distils the planner into a continuous agent: every stage labels that
one scene (``scenes: 1``; ``seed`` draws its goals), every round fits the actor of the
round before (the first: of ``init``, a continuous agent on the paper's observation) by
:func:`vine_mujoco.rl.actor_clone.fit_actor`, and a DAgger stage drives with the discrete
action nearest the actor's; a ``reuse`` stage may then take other goals than the stage it
reuses; its rounds take no ``features`` or ``net_arch`` (the agent's network is kept). A
round's ``epochs`` and ``learning_rate`` (0: the chain's ``epochs``, and 1e-3 for a
discrete clone, 3e-4 for an actor) may differ per round; no round takes a stage's keys
(``seed``, ``goals``, ``near``, ``slack``, ``approach``).

A *stage* (a step with ``scenes``) labels the random scenes ``seed .. seed + scenes - 1``
of the test distribution (``rl.distill.DISTILL_SCENES``) with their goals: the optimal
action sets on the planner's paths to ``goals`` goals and at the ``near`` nearest nodes
within ``slack`` steps (``rl.tie_labels.scene_set_labels``). With ``model`` (an earlier
round) it adds the sets of the states that round's clone drives to; with ``reuse`` (an
earlier stage of the same scenes) it drives on that stage's searches and adds these
states only. A *round* (a step with ``train``) fits a new clone on the stages it lists,
with the ``features`` of :class:`~vine_mujoco.rl.cloning.CloneSpec`. The last step must
be a round: the run's model.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from vine_mujoco.config.checks import check_int_at_least

CLONE_FEATURES = ("arc", "steps", "lattice")
"""The derived inputs a clone may add (``CloneSpec.features``, a round's ``features``)."""

CLONE_OBSERVATIONS = ("scene", "surfaces", "obstacles")
"""The observations a clone may see (``NavConfig.observation``, a chain's ``observation``)."""

CLONE_SCENARIOS = ("varying-goal", "obstacle")
"""The paper's scenes a chain may distil into a continuous agent (a chain's ``scenario``)."""


@dataclass(frozen=True)
class CloneStep:
    """One step of a chain: a stage (``scenes`` >= 1) or a round (``train`` given).

    Attributes:
        name: Its output's name (letters, digits, ``-`` and ``_``), unique in the chain.
        seed: A stage's first scene seed (>= 0); its goals are ``clear_goals(.., seed)``.
        scenes: A stage's scene count (>= 1); 0 for a round.
        goals: A stage's goals per scene (>= 1).
        near: Nearest off-path nodes labelled per goal (>= 0).
        slack: Their step slack over the planner's cost (>= 0).
        model: A stage's driving round (an earlier round's name), "" for none.
        reuse: An earlier stage of the same seeds and scenes whose searches a stage
            drives on ("" for none; needs ``model``).
        train: A round's stages (earlier stages' names).
        features: A round's clone features, one of :data:`CLONE_FEATURES`.
        threads: A round's torch threads (>= 1), 0 for the chain's ``threads``.
        net_arch: A round's hidden layers (each >= 1; an actor round keeps its agent's).
        approach: A DAgger stage labels its episodes past the states the goal is out of
            reach from (and the goals out of reach) with the moves that keep the closest
            approach in reach (``rl.tie_labels.rollout_set_labels``); needs ``model``.
        epochs: A round's passes over its labels (>= 0; 0: the chain's).
        learning_rate: A round's step size (>= 0; 0: the fit's default).
    """

    name: str = ""
    seed: int = 0
    scenes: int = 0
    goals: int = 60
    near: int = 40
    slack: int = 4
    model: str = ""
    reuse: str = ""
    train: tuple[str, ...] = ()
    features: str = "steps"
    threads: int = 0
    net_arch: tuple[int, ...] = (256, 256)
    approach: bool = False
    epochs: int = 0
    learning_rate: float = 0.0

    def changed(self, *keys: str) -> list[str]:
        """Those of ``keys`` whose value is not the field's default, in order."""
        defaults = {f.name: f.default for f in fields(self)}
        return [k for k in keys if getattr(self, k) != defaults[k]]

    @property
    def is_round(self) -> bool:
        """Whether the step fits a clone (else it labels scenes)."""
        return bool(self.train)

    def __post_init__(self) -> None:
        if not self.name or not all(c.isalnum() or c in "-_" for c in self.name):
            raise ValueError(f"name must be letters, digits, '-' or '_', got {self.name!r}")
        for key in ("seed", "near", "slack", "scenes", "threads", "epochs"):
            check_int_at_least(key, getattr(self, key), 0)
        lr = self.learning_rate
        if isinstance(lr, bool) or not isinstance(lr, int | float) or not 0 <= lr < float("inf"):
            raise ValueError(f"learning_rate must be a number >= 0, got {lr!r}")
        if (self.epochs or lr) and not self.train:
            raise ValueError(
                f"epochs, learning_rate: step {self.name!r} is a stage; they are a round's"
            )
        check_int_at_least("goals", self.goals, 1)
        if self.features not in CLONE_FEATURES:
            raise ValueError(
                f"features must be one of {list(CLONE_FEATURES)}, got {self.features!r}"
            )
        if self.train and (self.scenes or self.model or self.reuse):
            raise ValueError(
                f"train: step {self.name!r} is a round; it takes no scenes, model or reuse"
            )
        given = self.changed("seed", "goals", "near", "slack", "approach")
        if self.train and given:
            raise ValueError(
                f"{given[0]}: step {self.name!r} is a round; {', '.join(given)} are a stage's"
            )
        if not self.net_arch or any(isinstance(u, bool) or u < 1 for u in self.net_arch):
            raise ValueError(f"net_arch must be integers >= 1, got {list(self.net_arch)!r}")
        if self.threads and not self.train:
            raise ValueError(f"threads: step {self.name!r} is a stage; threads are a round's")
        if not self.train and self.scenes < 1:
            raise ValueError(
                f"scenes must be an integer >= 1 for a stage (a round needs a non-empty "
                f"train), got {self.scenes}"
            )
        if self.approach and not self.model:
            raise ValueError(
                f"approach: step {self.name!r} labels the states a round drives to; give model"
            )
        if self.reuse and not self.model:
            raise ValueError(
                f"reuse: step {self.name!r} drives on {self.reuse!r}'s searches; give model"
            )


@dataclass(frozen=True)
class CloneChainConfig:
    """A planar clone preset (module docstring); every field is checked on construction."""

    name: str = "clone"
    description: str = ""
    kind: str = "clone"
    observation: str = "scene"
    seed: int = 0
    max_steps: int = 200
    epochs: int = 10
    threads: int = 1
    scenario: str = ""
    init: str = ""
    steps: tuple[CloneStep, ...] = ()

    def __post_init__(self) -> None:
        if self.kind != "clone":
            raise ValueError(f"kind must be 'clone', got {self.kind!r}")
        if self.scenario:
            if self.scenario not in CLONE_SCENARIOS:
                raise ValueError(
                    f"scenario must be one of {list(CLONE_SCENARIOS)} (or none), "
                    f"got {self.scenario!r}"
                )
            if self.observation != "paper":
                raise ValueError(
                    f"observation: a scenario chain's agent sees the paper's state; give "
                    f"paper, got {self.observation!r}"
                )
            if not self.init:
                raise ValueError("init: a scenario chain fits a continuous agent's actor; name it")
        else:
            if self.init:
                raise ValueError("init: only a scenario chain starts from an agent")
            if self.observation not in CLONE_OBSERVATIONS:
                raise ValueError(
                    f"observation must be one of {list(CLONE_OBSERVATIONS)}, "
                    f"got {self.observation!r}"
                )
        check_int_at_least("seed", self.seed, 0)
        for key in ("max_steps", "epochs", "threads"):
            check_int_at_least(key, getattr(self, key), 1)
        if not self.steps or not self.steps[-1].is_round:
            raise ValueError("steps: the last step must be a round (a step with train)")
        seen: dict[str, CloneStep] = {}
        for i, step in enumerate(self.steps):
            where = f"steps[{i}]"
            network = step.changed("features", "net_arch")
            if self.scenario and step.is_round and network:
                raise ValueError(
                    f"{where}.{network[0]}: an actor round fits init's network as it is; "
                    f"drop {network[0]}"
                )
            if self.scenario and not step.is_round and step.scenes != 1:
                raise ValueError(
                    f"{where}.scenes: a scenario chain labels its one scene; give 1, "
                    f"got {step.scenes}"
                )
            if step.name in seen or step.name == "model":
                raise ValueError(f"{where}.name: {step.name!r} is taken")
            for ref in step.train:
                if ref not in seen or seen[ref].is_round:
                    raise ValueError(f"{where}.train: {ref!r} is no earlier stage")
            if step.model and (step.model not in seen or not seen[step.model].is_round):
                raise ValueError(f"{where}.model: {step.model!r} is no earlier round")
            if step.reuse:
                old = seen.get(step.reuse)
                if old is None or old.is_round or old.reuse:
                    raise ValueError(f"{where}.reuse: {step.reuse!r} is no earlier searching stage")
                same = (old.seed, old.scenes, old.goals) == (step.seed, step.scenes, step.goals)
                if not same and not self.scenario:
                    raise ValueError(
                        f"{where}.reuse: {step.reuse!r} labels seeds {old.seed}.."
                        f"{old.seed + old.scenes - 1} with {old.goals} goals; give the same"
                    )
            seen[step.name] = step

    @property
    def stages(self) -> tuple[CloneStep, ...]:
        """The steps that label scenes, in order."""
        return tuple(s for s in self.steps if not s.is_round)


def is_clone_preset(data: object) -> bool:
    """Whether a preset mapping is a planar clone chain (``kind: clone``)."""
    return isinstance(data, dict) and data.get("kind") == "clone"


__all__ = [
    "CLONE_FEATURES",
    "CLONE_OBSERVATIONS",
    "CLONE_SCENARIOS",
    "CloneChainConfig",
    "CloneStep",
    "is_clone_preset",
]
