"""The network's input: the observation scaled, with optional features (Eq. 1-2)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from vine_mujoco.config.task import NavConfig
from vine_mujoco.config.training import FEATURES
from vine_mujoco.envs.actions import ACTIONS

EXTRACTOR_FEATURES = (*FEATURES, "steps", "lattice")
"""The inputs :class:`ObservationFeatures` builds: the training presets' :data:`FEATURES`,
and ``steps`` and ``lattice``, which need the task's ``dt`` (and ``lattice`` its ``d_max``;
the clones of :class:`~vine_mujoco.rl.cloning.CloneSpec` pass them)."""
STEP_CLIP = 10.0
"""Steps at which ``features="steps"``' step counts saturate (they lie in [-1, 1] after
division by it)."""


def _arc_tip(s: torch.Tensor, k: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Tip of the free constant-curvature arc of length ``s``, curvature ``k`` (Eq. 1-2)."""
    a = k * s
    small = a.abs() < 1e-4
    safe = torch.where(small, torch.ones_like(a), a)
    sinc = torch.where(small, 1 - a * a / 6, torch.sin(safe) / safe)
    cosc = torch.where(small, a / 2, (1 - torch.cos(safe)) / safe)
    return s * sinc, s * cosc


def free_lattice_costs(
    s: torch.Tensor,
    k: torch.Tensor,
    goal: torch.Tensor,
    steps: tuple[float, float],
    limits: tuple[float, float],
    d_max: float,
    horizon: int,
) -> torch.Tensor:
    """Free-space lattice moves to the goal, after each action and from now: (B, 7).

    For a state ``(s, k)`` (m, 1/m; batch B) and a goal (B, 2) (m, the base's frame), the
    fewest moves of the lattice (a growth step ``steps[0]`` m and a steering step
    ``steps[1]`` 1/m, both in one move) to a node whose free arc's tip (Eq. 1-2) lies
    within ``d_max`` of the goal: ``max(i, |j|)`` over the nodes ``(s + i ds, k + j dk)``,
    ``0 <= i, |j| <= horizon``, within ``s <= limits[0]`` and ``|k| <= limits[1]``;
    ``horizon + 1`` when none is. Columns 0-5: one plus that count after each of the six
    actions (the env's order, growth and curvature clipped to the limits); column 6:
    the count from ``(s, k)`` itself. Obstacles are not seen: this is the planner's
    cost-to-go in an empty scene, on the free arc.
    """
    ds, dk = steps
    s_max, k_max = limits
    i = torch.arange(horizon + 1, dtype=s.dtype, device=s.device)
    j = torch.arange(-horizon, horizon + 1, dtype=s.dtype, device=s.device)
    cost = torch.maximum(i[:, None], j.abs()[None, :])  # (I, J)
    big = torch.full_like(cost, float(horizon + 1))

    def count(s0: torch.Tensor, k0: torch.Tensor) -> torch.Tensor:
        ss = s0[:, None, None] + i[None, :, None] * ds
        kk = k0[:, None, None] + j[None, None, :] * dk
        ok = (ss <= s_max + 1e-6) & (kk.abs() <= k_max + 1e-6)
        tx, ty = _arc_tip(ss, kk)
        dx, dy = tx - goal[:, 0, None, None], ty - goal[:, 1, None, None]
        hit = ok & (dx * dx + dy * dy < d_max * d_max)
        return torch.where(hit, cost, big).amin(dim=(1, 2))

    cols = []
    for steer, grow in ACTIONS:
        s1 = torch.clamp(s + grow * ds, max=s_max)
        k1 = torch.clamp(k + steer * dk, -k_max, k_max)
        cols.append(1.0 + count(s1, k1))
    cols.append(count(s, k))
    return torch.stack(cols, dim=1)


def paper_observation(obs: dict[str, torch.Tensor]) -> torch.Tensor:
    """The paper's 9-D observation from a goal-conditioned one (``GoalVineNavEnv``)."""
    o, tip, goal = obs["observation"], obs["achieved_goal"], obs["desired_goal"]
    d = torch.linalg.vector_norm(goal - tip, dim=1, keepdim=True)
    return torch.cat([o[:, :4], goal, o[:, 4:6], d], dim=1)


def _paper_bounds(space: gym.spaces.Space) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of the paper's 9-D observation (from a goal-conditioned space's parts)."""
    if not isinstance(space, gym.spaces.Dict):
        return space.low, space.high
    o, g = space["observation"], space["desired_goal"]
    low = np.concatenate([o.low[:4], g.low, o.low[4:6], [0.0]])
    high = np.concatenate([o.high[:4], g.high, o.high[4:6], [30.0]])  # VineNavEnv's d bound
    return low.astype(np.float32), high.astype(np.float32)


class ObservationFeatures(BaseFeaturesExtractor):
    """Scale the observation by its bounds (9-D, or with the scene's rays); add arc features.

    ``features="arc"`` appends, computed from the observation by the constant-curvature
    model (Eq. 1-2, planar): the free tip of (s, kappa), the goal relative to it, and
    the arc that passes through the goal (its length and curvature) relative to (s,
    kappa). ``features="loop"`` adds, for each extreme curvature +-kappa_max, the
    distance from the goal to that free circle and the length at which the tip next
    passes its point nearest the goal, relative to s: goals near the base are reached
    by such loops. ``features="steps"`` adds to ``arc`` the same goal arc counted in
    steps of ``dt``, clipped to +-:data:`STEP_CLIP` and divided by it: the growth steps
    to its length, ``(s_goal - s) / (growth_rate dt)``; the signed steering steps to its
    curvature, ``(k_goal - kappa) / (curvature_rate dt)``; the larger of the two sizes
    (the free lattice distance to the goal); and the tip-goal distance in growth steps,
    ``d / (growth_rate dt)``. Near the goal these resolve one step where the ``arc``
    entries move by 0.01-0.02. The observation itself stays the paper's. A goal-conditioned
    observation (``GoalVineNavEnv``, for HER) is turned back into the paper's first.

    ``features="lattice"`` adds to ``steps`` the free-space lattice moves to the goal
    after each of the six actions and from the state (:func:`free_lattice_costs`, within
    :data:`STEP_CLIP` moves, divided by it plus one): where the goal is near, the
    planner's optimal moves in an empty scene.

    Args:
        observation_space: The env's observation space (bounds scale the inputs).
        features: One of :data:`EXTRACTOR_FEATURES`.
        dt: The task's step (s, > 0; ``steps`` and ``lattice``): with the observation's
            rate bounds (``growth_rate``, ``curvature_rate``) it sets the size of one step.
        d_max: The task's success radius (m, > 0; ``lattice`` only).

    Raises:
        ValueError: For an unknown ``features``, or a ``dt`` or ``d_max`` that is not > 0.
    """

    def __init__(
        self,
        observation_space: gym.spaces.Space,
        features: str = "raw",
        dt: float = NavConfig.dt,
        d_max: float = NavConfig.d_max,
    ) -> None:
        if features not in EXTRACTOR_FEATURES:
            raise ValueError(f"features must be one of {EXTRACTOR_FEATURES}, got {features!r}")
        if not float(dt) > 0.0 or not np.isfinite(dt):
            raise ValueError(f"dt must be > 0 (s), got {dt!r}")
        if not float(d_max) > 0.0 or not np.isfinite(d_max):
            raise ValueError(f"d_max must be > 0 (m), got {d_max!r}")
        low, high = _paper_bounds(observation_space)
        extra = {"raw": 0, "arc": 6, "loop": 10, "steps": 10, "lattice": 17}[features]
        n = low.size + extra  # rays pass
        super().__init__(observation_space, features_dim=n)
        self.goal_conditioned = isinstance(observation_space, gym.spaces.Dict)
        self.kappa_max = float(high[1])
        self.s_max = float(high[0])
        self.d_max = float(d_max)
        self.growth_step = float(high[2]) * float(dt)  # m per step at full growth
        self.steer_step = float(high[3]) * float(dt)  # 1/m per step at full steering
        scale = np.maximum(np.abs(low), np.abs(high))
        self.register_buffer("scale", torch.as_tensor(scale, dtype=torch.float32))
        self.features = features

    def forward(self, obs: torch.Tensor | dict[str, torch.Tensor]) -> torch.Tensor:
        """Features of a batch of observations (vectors, or goal-conditioned mappings)."""
        if self.goal_conditioned:
            obs = paper_observation(obs)
        x = obs / self.scale
        if self.features == "raw":
            return x
        s, k, xg, yg = obs[:, 0], obs[:, 1], obs[:, 4], obs[:, 5]
        tx, ty = _arc_tip(s, k)  # Eq. 1-2, planar: tip of the free arc
        r = torch.sqrt(xg * xg + yg * yg).clamp_min(1e-6)
        phi = torch.atan2(yg, xg)  # the arc through the goal turns by 2 phi
        sin_phi = torch.sin(phi)
        ratio = torch.where(
            phi.abs() < 1e-4,
            torch.ones_like(phi),
            phi / torch.where(phi.abs() < 1e-4, torch.ones_like(phi), sin_phi),
        )
        s_goal = (r * ratio).clamp(0, 10)
        k_goal = 2 * sin_phi / r
        extra = torch.stack(
            [
                tx / 5,
                ty / 5,
                (xg - tx) / 5,
                (yg - ty) / 5,
                (s_goal - s) / 5,
                (k_goal - k).clamp(-4, 4) / 2,
            ],
            dim=1,
        )
        if self.features == "arc":
            return torch.cat([x, extra], dim=1)
        if self.features in ("steps", "lattice"):
            grow = (s_goal - s) / self.growth_step
            steer = (k_goal - k) / self.steer_step
            steps = torch.stack(
                [grow, steer, torch.maximum(grow.abs(), steer.abs()), obs[:, 8] / self.growth_step],
                dim=1,
            )
            out = [x, extra, steps.clamp(-STEP_CLIP, STEP_CLIP) / STEP_CLIP]
            if self.features == "lattice":
                moves = free_lattice_costs(
                    s, k, obs[:, 4:6], (self.growth_step, self.steer_step),
                    (self.s_max, self.kappa_max), self.d_max, int(STEP_CLIP),
                )  # fmt: skip
                out.append(moves / (STEP_CLIP + 1))
            return torch.cat(out, dim=1)
        loops = []
        radius = 1.0 / self.kappa_max
        for sign in (1.0, -1.0):  # circle of curvature sign * kappa_max, centre (0, sign R)
            cy = sign * radius
            dist = torch.sqrt(xg * xg + (yg - cy) ** 2)
            alpha = torch.atan2(yg - cy, xg)
            # arc length from the base, moving counter-clockwise (sign +) or clockwise
            arc = radius * torch.remainder(sign * alpha + torch.pi / 2, 2 * torch.pi)
            arc = torch.where(arc < s, arc + 2 * torch.pi * radius, arc)  # the tip's next pass
            loops += [(dist - radius) / 5, (arc - s) / 5]
        return torch.cat([x, extra, torch.stack(loops, dim=1)], dim=1)
