"""Direct calls into MuJoCo's C library, for loops compiled with numba.

A settle takes about 3 substeps in contact, and between two ``mj_step`` calls the
Python bindings and the loop cost more than the check done there
(:mod:`vine_mujoco.physics.sweep`). So the whole substep loop runs compiled
(:func:`vine_mujoco.physics.sweep.settle_substeps`): it calls ``mj_step`` and
``mj_kinematics`` of the ``libmujoco`` that the ``mujoco`` package ships and has
loaded (the same library, hence the same code and results as ``mujoco.mj_step``; a
test checks the trajectories are identical) on the ``mjModel`` / ``mjData`` pointers
of the bindings' objects, and reads ``mjData.ncon`` through an int32 view of that
field. Its offset in ``mjData`` is not exposed by the bindings and changes between
MuJoCo versions, so it is found once per process on a probe model: the one int32 of
the struct's header that follows ``ncon`` through a sequence of distinct contact counts.

When the library or the field cannot be found, :func:`direct` returns ``None`` and
:class:`vine_mujoco.physics.sim.VineSim` keeps the substep loop in Python (same results, slower).
An error raised inside ``mj_step`` (MuJoCo raises none for this model) would not reach
Python from the compiled loop.
"""

from __future__ import annotations

import ctypes
import glob
import os
from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np
from numpy.typing import NDArray

_PROBE_XML = """
<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="box" pos="0 0 1"><freejoint/><geom type="box" size="0.1 0.1 0.1"/></body>
    <body name="ball" pos="1 0 1"><freejoint/><geom type="sphere" size="0.1"/></body>
  </worldbody>
</mujoco>
"""
# (box in the floor, ball in the floor) -> ncon: a flat box touches at its 4 corners.
# The sequence of counts is not monotone (maxuse_con, the running maximum, is); the
# islands (1 per body in contact), constraint rows (4 per contact, pyramidal cones)
# and dofs differ from it: only ncon follows it.
_PROBE_STATES = ((True, False), (False, False), (True, True), (False, True), (False, False))
_PROBE_COUNTS = (4, 0, 5, 1, 0)


@dataclass(frozen=True)
class Direct:
    """The C entry points a compiled loop calls, and where ``ncon`` sits in ``mjData``."""

    mj_step: ctypes._CFuncPtr
    """``void mj_step(const mjModel*, mjData*)``."""
    mj_kinematics: ctypes._CFuncPtr
    """``void mj_kinematics(const mjModel*, mjData*)``."""
    ncon_offset: int
    """Byte offset of ``int ncon`` in ``mjData``."""

    def ncon_view(self, data: mujoco.MjData) -> NDArray[np.int32]:
        """A one-element int32 array aliasing ``data.ncon`` (valid while ``data`` lives)."""
        field = (ctypes.c_int32 * 1).from_address(data._address + self.ncon_offset)
        view = np.frombuffer(field, dtype=np.int32)
        if int(view[0]) != data.ncon:
            raise RuntimeError(
                "vine_mujoco.physics.libmujoco: the ncon view does not read data.ncon"
            )
        return view


def _library() -> ctypes.CDLL | None:
    """The ``libmujoco`` shipped in the ``mujoco`` package (already loaded by it)."""
    folder = os.path.dirname(mujoco.__file__)
    names = ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
    paths = sorted(p for name in names for p in glob.glob(os.path.join(folder, name)))
    for path in paths:
        try:
            return ctypes.CDLL(path)
        except OSError:
            continue
    return None


def _function(lib: ctypes.CDLL, name: str) -> ctypes._CFuncPtr:
    fn = getattr(lib, name)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    fn.restype = None
    return fn


def _header_words(data: mujoco.MjData) -> NDArray[np.int32]:
    """The int32 words of ``mjData`` before its ``qpos`` pointer (the info header).

    Read in 1 KiB chunks up to the chunk holding the pointer: the struct continues well
    beyond it (hundreds of array pointers), so nothing past the struct is read.
    """
    target = data.qpos.ctypes.data
    chunk, limit = 1024, 1 << 24
    parts: list[bytes] = []
    for start in range(0, limit, chunk):
        block = ctypes.string_at(data._address + start, chunk)
        parts.append(block)
        hits = np.flatnonzero(np.frombuffer(block, dtype=np.uint64) == target)
        if hits.size:
            end = start + 8 * int(hits[0])
            return np.frombuffer(b"".join(parts), dtype=np.int32)[: end // 4].copy()
    raise RuntimeError("qpos pointer not found in mjData")


def _find_ncon_offset() -> int | None:
    """Byte offset of ``ncon`` in ``mjData``, from a probe model (see the module docstring)."""
    model = mujoco.MjModel.from_xml_string(_PROBE_XML)
    data = mujoco.MjData(model)
    bodies = (model.body("box").id, model.body("ball").id)
    match: NDArray[np.bool_] | None = None
    for state, count in zip(_PROBE_STATES, _PROBE_COUNTS, strict=True):
        # no mj_resetData between states: it would reset maxuse_con as well
        for body, in_floor in zip(bodies, state, strict=True):
            adr = model.jnt_qposadr[model.body_jntadr[body]]
            data.qpos[adr + 2] = 0.05 if in_floor else 1.0
        mujoco.mj_forward(model, data)
        if data.ncon != count:
            return None
        hit = _header_words(data) == count
        match = hit if match is None else match[: hit.size] & hit[: match.size]
    assert match is not None
    found = np.flatnonzero(match)
    return 4 * int(found[0]) if found.size == 1 else None


@cache
def direct() -> Direct | None:
    """The direct entry points, or ``None`` where this MuJoCo build does not allow them."""
    lib = _library()
    if lib is None:
        return None
    try:
        step, kinematics = _function(lib, "mj_step"), _function(lib, "mj_kinematics")
        offset = _find_ncon_offset()
    except (AttributeError, RuntimeError):
        return None
    if offset is None:
        return None
    return Direct(step, kinematics, offset)
