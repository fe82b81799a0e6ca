"""What the MuJoCo vine reports of its state (a part of ``VineSim``).

:class:`Queries` gives :class:`~vine_mujoco.physics.sim.VineSim` its read-only views:
the compiled model and data, the length and target curvature, joint angles and
curvatures, backbone points, the tip and its headings, the contacts (records with the
analytic model's keys), MuJoCo's warnings, and the export of the current vine as MJCF.
Positions in m (the base at the origin, initial heading +x), angles and headings in rad
(from +x toward +y), curvatures in 1/m. Arrays returned are copies.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.core.compiled import EntryPoints
from vine_mujoco.physics.contacts import binding_contacts, contact_records
from vine_mujoco.physics.mjcf import export_model
from vine_mujoco.physics.pool import StagePool


class Queries(StagePool):
    """Read-only views of the vine's state (a base of ``VineSim``)."""

    _contact_entries: EntryPoints
    """Entry points of :func:`~vine_mujoco.physics.contacts.contact_rows`, one per stage
    size."""

    @property
    def model(self) -> mujoco.MjModel:
        """The compiled model of the current pool stage."""
        return self._stage.model

    @property
    def data(self) -> mujoco.MjData:
        """Its data."""
        return self._stage.data

    @property
    def n_pool(self) -> int:
        """Segments in the current pool stage."""
        return self._stage.n_pool

    @property
    def length(self) -> float:
        """Current length s (m)."""
        return self._length

    @property
    def target_curvature(self) -> float:
        """Current target curvature kappa_t (1/m)."""
        return self._kappa

    @property
    def n_segments(self) -> int:
        """Number of active segments."""
        return self._chain_now.n

    def joint_angles(self) -> NDArray[np.float64]:
        """Angles q_i of the active joints (rad), base first."""
        return self._stage.joints[: self._chain_now.n].copy()

    def curvatures(self) -> NDArray[np.float64]:
        """Discrete curvature ``q_i / w_i`` at each active joint (1/m), base first."""
        n = self.n_segments
        return self.data.qpos[self._stage.qadr[:n]] / self._chain_now.params.weights[:n]

    def points(self) -> NDArray[np.float64]:
        """Backbone points: each active segment's start, then the tip; shape (n + 1, 2)."""
        st, n = self._stage, self._chain_now.n
        pts = np.empty((n + 1, 2))
        pts[:n] = st.ends[:n]
        pts[n] = st.tip_xy
        return pts

    def tip(self) -> NDArray[np.float64]:
        """Tip position (x, y) in metres."""
        return self._stage.tip_xy.copy()

    def tip_heading(self) -> float:
        """Heading of the tip segment (rad from +x toward +y)."""
        return float(self._stage.joints[: self._chain_now.n].sum())

    def push_heading(self) -> float:
        """Heading the growing tip pushes along (``GrowthModel.push_heading``, rad).

        The tangent at the tip of the arc the chain discretises: the tip chord's heading
        plus half its turn, ``q_n e_n / (2 w_n)`` (the chord of an arc lags its end
        tangent by half the arc's turn). On the free arc it is ``kappa_t s``, the
        analytic model's tip heading, so both backends judge a stall alike.
        """
        ch = self._chain_now
        n = ch.n
        q = self._stage.joints[:n]
        p = ch.params
        return float(q.sum()) + 0.5 * float(q[n - 1]) * float(p.edges[n - 1]) / float(
            p.weights[n - 1]
        )

    def contacts(self) -> list[dict]:
        """Active contacts, with the analytic model's keys (``contact_record``).

        Keys: ``segment``, ``obstacle``, ``with_segment``, ``distance_m``, ``point``,
        ``normal_force_N``; ``segment`` i touches with its end (``contact="ends"``) or
        its capsule; a self-contact has ``obstacle`` None and ``with_segment`` j.
        """
        st = self._stage
        if not self._contacts_current:
            mujoco.mj_forward(st.model, st.data)
            self._contacts_current = True
        args = st.contact_args
        if args is not None:  # read from the data's memory in one call (the same numbers)
            return contact_records(self._contact_entries.entry(st.n_pool, args)(*args))
        return binding_contacts(st)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far (name -> count); empty when none."""
        out = {}
        for i, w in enumerate(self.data.warning):
            if w.number:
                out[mujoco.mjtWarning(i).name] = int(w.number)
        return out

    def export(self, path: str) -> str:
        """Write the current vine (its equilibrium as keyframe ``current``) as standalone MJCF.

        Returns the path written.
        """
        return str(
            export_model(
                path,
                self.vine,
                self.obstacles,
                self._length,
                self._kappa,
                qpos=np.pad(self.joint_angles(), (0, self.vine.max_segments - self.n_segments)),
                sim=self.sim_config,
                contact=self.contact,
                self_contact=self.self_contact,
            )
        )
