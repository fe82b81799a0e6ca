"""The MuJoCo vine's contacts as records with the analytic model's keys.

:func:`contact_rows` reads them from ``mjData``'s memory in one compiled call (on the
layout :mod:`vine_mujoco.physics.libmujoco` verified) and :func:`contact_records` makes
the records; :func:`binding_contacts` reads them through the bindings' views, where the
direct calls are off: the same records (a test compares them). Frictionless contacts
(condim 1) have one constraint row each, whose force is the normal force (N; what
``mj_contactForce`` returns first). Distances and points are in metres.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import intrinsic
from numpy.typing import NDArray

from vine_mujoco.core.contacts import contact_record
from vine_mujoco.physics.stage import NO_SEGMENT, Stage


@intrinsic
def _load(typingctx, address, like):  # noqa: ARG001 (numba's signature)
    """The value of ``like``'s type (float64, int32 or intp) stored at ``address`` (an int)."""
    sig = like(types.intp, like)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        ptr = builder.inttoptr(args[0], context.get_value_type(signature.return_type).as_pointer())
        return builder.load(ptr)

    return sig, codegen


@njit(cache=True)
def contact_rows(data: int, layout: tuple, seg_of: NDArray, obstacle_of: NDArray) -> NDArray:
    """The contacts of ``mjData`` at address ``data``, read from its memory in one call.

    ``layout``: the offset of ``ncon`` in ``mjData``, then
    :attr:`vine_mujoco.physics.libmujoco.Direct.contacts`; ``seg_of``: each geom id's
    segment index (-1: the base's sphere,
    :data:`~vine_mujoco.physics.stage.NO_SEGMENT`: none); ``obstacle_of``: its
    obstacle index (-1: none). Returns one row per contact between a segment and an
    obstacle or between two points of the chain (self-contact, the base's as segment -1):
    ``(segment, obstacle, with_segment, distance, x, y, normal force)`` (-1: none), in
    MuJoCo's order (:func:`contact_records` makes the records).
    """
    at_ncon, base, efc, size, dist, pos, geom, adr = layout
    ncon = _load(data + at_ncon, np.int32(0))
    first = _load(data + base, 0)
    forces = _load(data + efc, 0)
    out = np.empty((ncon, 7))
    n = 0
    for i in range(ncon):
        at = first + i * size
        g1, g2 = _load(at + geom, np.int32(0)), _load(at + geom + 4, np.int32(0))
        s1, s2 = seg_of[g1], seg_of[g2]
        o1, o2 = obstacle_of[g1], obstacle_of[g2]
        if s1 >= 0 and o2 >= 0:
            seg, ob, other = s1, o2, -1
        elif s2 >= 0 and o1 >= 0:
            seg, ob, other = s2, o1, -1
        elif s1 > NO_SEGMENT and s2 > NO_SEGMENT:  # self-contact, between two spheres
            seg, ob, other = min(s1, s2), -1, max(s1, s2)
        else:
            continue
        a = _load(at + adr, np.int32(0))
        # frictionless (condim 1): one constraint row each, its force the normal force
        force = _load(forces + 8 * a, 0.0) if a >= 0 else 0.0
        out[n, 0], out[n, 1], out[n, 2] = seg, ob, other
        out[n, 3] = _load(at + dist, 0.0)
        out[n, 4], out[n, 5] = _load(at + pos, 0.0), _load(at + pos + 8, 0.0)
        out[n, 6] = force
        n += 1
    return out[:n]


def contact_records(rows: NDArray) -> list[dict]:
    """The records (``contact_record``) of :func:`contact_rows`' rows, in their order."""
    return [
        contact_record(
            int(seg),
            None if ob < 0 else int(ob),
            dist,
            (x, y),
            force,
            with_segment=None if other < 0 else int(other),
        )
        for seg, ob, other, dist, x, y, force in rows.tolist()
    ]


def binding_contacts(stage: Stage) -> list[dict]:
    """The records of the stage's contacts, read through the bindings' ``mjData.contact``.

    Contacts between a segment and an obstacle, and (self-contact) between two points of
    the chain, the lower segment index first; others are left out.
    """
    d = stage.data
    if d.ncon == 0:
        return []
    con = d.contact
    seg_of, ob_of, efc_force = stage.seg_of_geom, stage.obstacle_of_geom, d.efc_force
    out: list[dict] = []
    rows = zip(
        con.geom.tolist(),
        con.dist.tolist(),
        con.pos.tolist(),
        con.efc_address.tolist(),
        strict=True,
    )
    for (g1, g2), dist, point, adr in rows:
        force = float(efc_force[adr]) if adr >= 0 else 0.0
        seg = seg_of.get(g1, seg_of.get(g2))
        ob = ob_of.get(g1, ob_of.get(g2))
        if seg is not None and ob is not None:
            out.append(contact_record(seg, ob, dist, point, force))
        elif g1 in seg_of and g2 in seg_of:  # self-contact, between two spheres
            a, b = sorted((seg_of[g1], seg_of[g2]))
            out.append(contact_record(a, None, dist, point, force, with_segment=b))
    return out
