"""Direct calls into MuJoCo's C library, for loops compiled with numba.

The compiled settle loop (:func:`vine_mujoco.physics.settle_loop.settle_substeps`) calls
``mj_step`` and ``mj_kinematics`` on the ``mjModel`` / ``mjData`` pointers of the
bindings' objects and reads ``mjData.ncon`` through an int32 view of that field. This
module finds those entry points and offsets, and the loop uses them only where they can
be trusted (:func:`status` says why not, elsewhere; design notes and measurements in
``docs/physics-direct-calls.md``):

* MuJoCo is a tested version (:data:`TESTED_MUJOCO`; ``pyproject.toml`` pins the range),
  and ``VINE_MUJOCO_DIRECT`` is not ``0`` (which forces the Python loop).
* The library is the one the bindings loaded: the versioned file the bindings link to
  (``libmujoco.so.<version>`` in the package), opened only if it is already mapped into
  the process (``RTLD_NOLOAD``, and ``/proc/self/maps`` on Linux), reporting the same
  version: the same code and results as ``mujoco.mj_step`` (a test checks the
  trajectories are identical).
* ``ncon``'s offset in ``mjData`` comes from MuJoCo's own description of the struct
  (``mujoco.introspect.structs``, generated from its headers): a ``ctypes.Structure`` of
  ``mjData`` and its nested statistics structs gives every field's offset, and reading
  ``narena``, ``time``, the ``qpos`` / ``qvel`` pointers and ``ncon`` (over a sequence of
  distinct contact counts on a probe model) at their offsets must give the bindings'
  values. Nothing is searched for. The contacts are read the same way
  (:func:`vine_mujoco.physics.contacts.contact_rows`, one call per step instead of the
  bindings' six array views): ``mjData.contact`` and ``efc_force`` and the fields of
  ``mjContact`` at their offsets must give the bindings' contacts on the probe.
* A MuJoCo error inside the compiled loop becomes a Python exception: each call goes
  through ``vine_guarded_call`` of the small C library ``vine_mujoco/physics/_guard.c``
  (an optional extension, built on install), which catches ``mju_error`` as the Python
  bindings do (a thread-local log handler that longjmps back to a ``setjmp``); the loop
  returns and :class:`~vine_mujoco.physics.sim.VineSim` raises ``mujoco.FatalError``
  with MuJoCo's message. Its copy of ``mjLogMessage`` is checked against MuJoCo's.

Otherwise :func:`direct` returns ``None`` and :class:`~vine_mujoco.physics.sim.VineSim`
runs the same loop in Python (same trajectory, tested; slower), warning once per process
(:class:`PythonSettleWarning`).
"""

from __future__ import annotations

import ctypes
import importlib.util
import os
import sys
import warnings
from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np
from numpy.typing import NDArray

TESTED_MUJOCO = ("4.0.1",)
"""MuJoCo versions the direct path was tested on (struct layouts, the private log-handler
hook the error guard uses, bit-identical trajectories); on any other the loop runs in Python."""

ENV_VAR = "VINE_MUJOCO_DIRECT"
"""``VINE_MUJOCO_DIRECT=0`` forces the Python settle loop (read whenever a model is built)."""

COMPILED = "compiled"
PYTHON = "python"


class PythonSettleWarning(RuntimeWarning):
    """The settle loop runs in Python instead of compiled code (same results, slower)."""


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
# Not monotone, so a field that only grows (maxuse_con) cannot pass for ncon.
_PROBE_STATES = ((True, False), (False, False), (True, True), (False, True), (False, False))
_PROBE_COUNTS = (4, 0, 5, 1, 0)

# C types of the scalar type names in mujoco.introspect's structs (mjtNum: checked).
_SCALARS = {
    "char": ctypes.c_char,
    "int": ctypes.c_int,
    "mjtNum": ctypes.c_double,
    "mjtBool": ctypes.c_bool,
    "mjtByte": ctypes.c_ubyte,
    "mjtSize": ctypes.c_int64,
    "size_t": ctypes.c_size_t,
    "uintptr_t": ctypes.c_size_t,
    "uint64_t": ctypes.c_uint64,
}


@dataclass(frozen=True)
class Direct:
    """The C entry points a compiled loop calls, and where ``ncon`` sits in ``mjData``."""

    guard: ctypes._CFuncPtr
    """``int vine_guarded_call(void* fn, const mjModel*, mjData*)``: ``fn(m, d)``; 0, or
    1 after a MuJoCo error (see :meth:`error`)."""
    mj_step: int
    """Address of ``void mj_step(const mjModel*, mjData*)`` (for :attr:`guard`)."""
    mj_kinematics: int
    """Address of ``void mj_kinematics(const mjModel*, mjData*)``."""
    ncon_offset: int
    """Byte offset of ``int ncon`` in ``mjData``."""
    message: ctypes._CFuncPtr
    """``const char* vine_guard_message(void)``: this thread's last MuJoCo error."""
    contacts: tuple[int, ...]
    """Where the contacts are (:func:`_contact_layout`): the byte offsets of the pointers
    ``contact`` and ``efc_force`` in ``mjData``, then ``sizeof(mjContact)`` and the offsets
    of its ``dist``, ``pos``, ``geom`` and ``efc_address``."""

    @property
    def guard_address(self) -> int:
        """Address of :attr:`guard`, as the compiled loop calls it."""
        return int(ctypes.cast(self.guard, ctypes.c_void_p).value)

    def ncon_view(self, data: mujoco.MjData) -> NDArray[np.int32]:
        """A one-element int32 array aliasing ``data.ncon`` (valid while ``data`` lives)."""
        field = (ctypes.c_int32 * 1).from_address(data._address + self.ncon_offset)
        view = np.frombuffer(field, dtype=np.int32)
        if int(view[0]) != data.ncon:
            raise RuntimeError(
                "vine_mujoco.physics.libmujoco: the ncon view does not read data.ncon"
            )
        return view

    def error(self) -> mujoco.FatalError:
        """The exception for the MuJoCo error the guard caught last on this thread."""
        return mujoco.FatalError(self.message().decode(errors="replace"))


@dataclass(frozen=True)
class DirectStatus:
    """Whether the settle loop runs compiled here, and why (or why not)."""

    direct: Direct | None
    """The entry points, or ``None``: the loop runs in Python."""
    reason: str
    """One line: what was checked, or what failed."""

    @property
    def loop(self) -> str:
        """:data:`COMPILED` or :data:`PYTHON`."""
        return PYTHON if self.direct is None else COMPILED


class _Unavailable(Exception):
    """A check of the direct path failed (the message says which)."""


def status() -> DirectStatus:
    """The settle loop this process uses for models built now (see the module docstring)."""
    if os.environ.get(ENV_VAR, "").strip().lower() in ("0", "false", "no", "off"):
        return DirectStatus(None, f"{ENV_VAR}={os.environ[ENV_VAR]} forces the Python loop")
    return _probe()


def direct() -> Direct | None:
    """The direct entry points, or ``None`` where they are not to be used (see :func:`status`)."""
    return status().direct


_warned = False


def warn_python_loop(reason: str) -> None:
    """Warn, once per process, that a settle runs in Python instead of compiled code."""
    global _warned
    if _warned:
        return
    _warned = True
    # point at the first caller outside the package
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep
    frame, level = sys._getframe(0), 1
    while frame.f_back is not None and frame.f_code.co_filename.startswith(package):
        frame, level = frame.f_back, level + 1
    warnings.warn(
        f"vine_mujoco: the settle loop runs in Python, not compiled: {reason}. "
        "Same results, slower.",
        PythonSettleWarning,
        stacklevel=level,
    )


@cache
def _probe() -> DirectStatus:
    """Run every check of the direct path once per process."""
    try:
        version = _check_version()
        lib = _library(version)
        guard, message = _guard(lib)
        offset = _ncon_offset()
        contacts = _contact_layout()
    except _Unavailable as exc:
        return DirectStatus(None, str(exc))
    except AttributeError as exc:  # e.g. the bindings' struct address (_address) is gone
        return DirectStatus(None, f"the bindings lack what the direct path reads ({exc})")
    step, kinematics = (_address(lib, name) for name in _CALLS)
    reason = (
        f"MuJoCo {version} (tested), {os.path.basename(lib._name)} as loaded by the bindings, "
        f"mjData.ncon at byte {offset} (mujoco.introspect, verified), error guard built"
    )
    return DirectStatus(Direct(guard, step, kinematics, offset, message, contacts), reason)


_CALLS = ("mj_step", "mj_kinematics")


def _check_version() -> str:
    version = mujoco.__version__
    if version not in TESTED_MUJOCO:
        raise _Unavailable(f"MuJoCo {version} is untested (tested: {', '.join(TESTED_MUJOCO)})")
    if mujoco.mj_versionString() != version:
        raise _Unavailable(
            f"the mujoco package {version} runs libmujoco {mujoco.mj_versionString()}"
        )
    return version


def _library(version: str) -> ctypes.CDLL:
    """The ``libmujoco`` the bindings loaded: their versioned file, already mapped."""
    folder = os.path.dirname(mujoco.__file__)
    if sys.platform.startswith("linux"):
        name = f"libmujoco.so.{version}"
    elif sys.platform == "darwin":
        name = f"libmujoco.{version}.dylib"
    elif sys.platform == "win32":
        name = "mujoco.dll"
    else:
        raise _Unavailable(f"no direct calls on {sys.platform}")
    path = os.path.join(folder, name)
    if not os.path.isfile(path):
        raise _Unavailable(f"{name} is not in the mujoco package ({folder})")
    if sys.platform == "win32":
        kernel32 = ctypes.WinDLL("kernel32", use_last_error=True)
        kernel32.GetModuleHandleW.restype = ctypes.c_void_p
        if not kernel32.GetModuleHandleW(ctypes.c_wchar_p(path)):
            raise _Unavailable(f"{name} is not the library the bindings loaded")
        lib = ctypes.CDLL(path)
    else:
        try:  # RTLD_NOLOAD: only a library already in the process opens
            lib = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LOCAL)
        except OSError:
            raise _Unavailable(f"{name} is not the library the bindings loaded") from None
        if sys.platform.startswith("linux") and os.path.realpath(path) not in _mapped_files():
            raise _Unavailable(f"{name} is not mapped into this process")
    try:
        lib.mj_versionString.restype = ctypes.c_char_p
        loaded = lib.mj_versionString().decode()
        for name in (*_CALLS, "_mjPRIVATE_setTlsLogHandler", "_mjPRIVATE_getGlobalLogHandler"):
            getattr(lib, name)
    except AttributeError as exc:
        raise _Unavailable(f"libmujoco lacks a function: {exc}") from None
    if loaded != version:
        raise _Unavailable(f"{path} reports version {loaded}")
    return lib


def _address(lib: ctypes.CDLL, name: str) -> int:
    """Address of the function ``name`` of ``lib``."""
    return ctypes.cast(getattr(lib, name), ctypes.c_void_p).value


def _mapped_files() -> set[str]:
    """Files mapped into this process (Linux)."""
    with open("/proc/self/maps") as maps:
        rows = [line.split(maxsplit=5) for line in maps]
    return {row[5].strip() for row in rows if len(row) == 6}


def _guard(lib: ctypes.CDLL) -> tuple[ctypes._CFuncPtr, ctypes._CFuncPtr]:
    """``vine_guarded_call`` and ``vine_guard_message``, initialised for ``lib``."""
    spec = importlib.util.find_spec("vine_mujoco.physics._guard")
    if spec is None or spec.origin is None:
        raise _Unavailable(
            "the error guard vine_mujoco.physics._guard is not built; "
            "reinstall with a C compiler to build it"
        )
    try:
        helper = ctypes.CDLL(spec.origin)
        init, layout = helper.vine_guard_init, helper.vine_guard_layout
        call, message = helper.vine_guarded_call, helper.vine_guard_message
    except (OSError, AttributeError) as exc:
        raise _Unavailable(f"the error guard does not load: {exc}") from None
    words = (ctypes.c_longlong * 4)()
    layout.argtypes, layout.restype = [ctypes.c_void_p], None
    layout(words)
    msg = _struct("mjLogMessage", {})
    expected = (msg.level.offset, msg.subject.offset, msg.func.offset, ctypes.sizeof(msg))
    if tuple(words) != expected or int(mujoco.mjtLogLevel.mjLOG_ERROR) != 3:
        raise _Unavailable("the error guard's mjLogMessage is not this MuJoCo's")
    init.argtypes, init.restype = [ctypes.c_void_p, ctypes.c_void_p], None
    init(
        _address(lib, "_mjPRIVATE_setTlsLogHandler"),
        _address(lib, "_mjPRIVATE_getGlobalLogHandler"),
    )
    call.argtypes, call.restype = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p], ctypes.c_int
    message.argtypes, message.restype = [], ctypes.c_char_p
    return call, message


def _ctype(t, built: dict) -> type:
    """The ctypes type of a type of ``mujoco.introspect`` (``KeyError``: unknown)."""
    from mujoco.introspect import ast_nodes

    if isinstance(t, ast_nodes.PointerType):
        return ctypes.c_void_p
    if isinstance(t, ast_nodes.ArrayType):
        out = _ctype(t.inner_type, built)
        for extent in reversed(t.extents):
            out = out * int(extent)
        return out
    if isinstance(t, ast_nodes.ValueType):
        if t.name in _SCALARS:
            return _SCALARS[t.name]
        return _struct(t.name, built)
    raise KeyError(repr(t))


def _struct(name: str, built: dict) -> type[ctypes.Structure]:
    """A ``ctypes.Structure`` with the fields of MuJoCo's struct ``name``, nested ones too."""
    from mujoco.introspect import structs

    if name not in built:
        try:
            fields = [(f.name, _ctype(f.type, built)) for f in structs.STRUCTS[name].fields]
        except KeyError as exc:
            raise _Unavailable(f"mujoco.introspect: unknown type in {name}: {exc}") from None
        built[name] = type(name, (ctypes.Structure,), {"_fields_": fields})
    return built[name]


def _ncon_offset() -> int:
    """Byte offset of ``ncon`` in ``mjData``, from MuJoCo's struct description, verified."""
    layout = _struct("mjData", {})
    model = mujoco.MjModel.from_xml_string(_PROBE_XML)
    data = mujoco.MjData(model)
    if data.qpos.dtype != np.float64:
        raise _Unavailable("mjtNum is not double")
    base = data._address

    def read(field: str, ctype: type):
        return ctype.from_address(base + getattr(layout, field).offset).value

    data.time = 1234.5
    checks = [
        read("narena", ctypes.c_int64) == data.narena,
        read("time", ctypes.c_double) == 1234.5,
        read("qpos", ctypes.c_void_p) == data.qpos.ctypes.data,
        read("qvel", ctypes.c_void_p) == data.qvel.ctypes.data,
    ]
    bodies = (model.body("box").id, model.body("ball").id)
    for state, count in zip(_PROBE_STATES, _PROBE_COUNTS, strict=True):
        for body, in_floor in zip(bodies, state, strict=True):
            adr = model.jnt_qposadr[model.body_jntadr[body]]
            data.qpos[adr + 2] = 0.05 if in_floor else 1.0
        mujoco.mj_forward(model, data)
        checks.append(data.ncon == count and read("ncon", ctypes.c_int32) == count)
    if not all(checks):
        raise _Unavailable(
            "mjData's layout from mujoco.introspect does not read the probe's fields"
        )
    return layout.ncon.offset


def _contact_layout() -> tuple[int, ...]:
    """:attr:`Direct.contacts`, from MuJoCo's struct description, verified on the probe.

    Reading each contact of the probe (the box's four corners and the ball in the floor)
    at these offsets must give the bindings' ``dist``, ``pos``, ``geom``, ``efc_address``
    and the normal force ``efc_force[efc_address]``.
    """
    data_layout, contact = _struct("mjData", {}), _struct("mjContact", {})
    offsets = (
        data_layout.contact.offset,
        data_layout.efc_force.offset,
        ctypes.sizeof(contact),
        contact.dist.offset,
        contact.pos.offset,
        contact.geom.offset,
        contact.efc_address.offset,
    )
    model = mujoco.MjModel.from_xml_string(_PROBE_XML)
    data = mujoco.MjData(model)
    for body in (model.body("box").id, model.body("ball").id):
        data.qpos[model.jnt_qposadr[model.body_jntadr[body]] + 2] = 0.05
    mujoco.mj_forward(model, data)
    base, efc, size, dist, pos, geom, adr = offsets
    first = ctypes.c_void_p.from_address(data._address + base).value or 0
    forces = ctypes.c_void_p.from_address(data._address + efc).value or 0
    con = data.contact
    rows = []
    for i in range(data.ncon):
        at = first + i * size
        a = ctypes.c_int.from_address(at + adr).value
        rows.append(
            (
                ctypes.c_double.from_address(at + dist).value,
                tuple((ctypes.c_double * 3).from_address(at + pos)),
                tuple((ctypes.c_int * 2).from_address(at + geom)),
                a,
                ctypes.c_double.from_address(forces + 8 * a).value,
            )
        )
    bindings = [
        (float(d), tuple(p), tuple(g), int(a), float(data.efc_force[a]))
        for d, p, g, a in zip(con.dist, con.pos, con.geom, con.efc_address, strict=True)
    ]
    if data.ncon != 5 or rows != bindings:
        raise _Unavailable("mjContact's layout from mujoco.introspect does not read the probe's")
    return offsets
