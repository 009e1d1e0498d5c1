"""The master's stepping loop in C: the plan of one run (FMU handles and function pointers,
the gets and sets of a communication point with their buffers) for freefloat/_stepper.c.

Master._advance runs whole stretches of macro steps through it where nothing happens between
the steps in Python: no scenario event and no active modifier (those points go through the
Python loop, which makes the same calls). The C loop adds well under a microsecond per step
where the Python loop adds tens (one ctypes call, numpy gather and status check per transfer).

The extension is optional (setup.py): where it could not be compiled the Python loop runs all
steps, with the same results. FREEFLOAT_STEPPER=python selects the Python loop.
"""

from __future__ import annotations

import ctypes
import os

import numpy as np

try:
    from freefloat.cosim.stepping import _stepper
except ImportError:  # no C compiler when the package was installed
    _stepper = None

_dp = ctypes.POINTER(ctypes.c_double)


class _Fmu(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("get_real", ctypes.c_void_p),
                ("set_real", ctypes.c_void_p), ("do_step", ctypes.c_void_p),
                ("fmi3", ctypes.c_int32)]


class _Op(ctypes.Structure):
    _fields_ = [("kind", ctypes.c_int32), ("fmu", ctypes.c_int32), ("n", ctypes.c_size_t),
                ("vr", ctypes.POINTER(ctypes.c_uint)), ("n_vr", ctypes.c_size_t), ("values", _dp),
                ("gather", ctypes.POINTER(ctypes.c_ssize_t)), ("factor", _dp),
                ("offset", _dp)]


_ip = ctypes.POINTER(ctypes.c_ssize_t)


class _Plan(ctypes.Structure):
    _fields_ = [("n_fmus", ctypes.c_ssize_t), ("fmus", ctypes.POINTER(_Fmu)),
                ("n_ops", ctypes.c_ssize_t), ("ops", ctypes.POINTER(_Op)),
                ("y", _dp), ("ny", ctypes.c_ssize_t), ("u", _dp), ("nu", ctypes.c_ssize_t),
                ("rec_y", _ip), ("n_ry", ctypes.c_ssize_t), ("rec_u", _ip),
                ("n_ru", ctypes.c_ssize_t), ("rows", _dp), ("capacity", ctypes.c_ssize_t),
                ("fill", ctypes.c_ssize_t), ("every", ctypes.c_ssize_t),
                ("sq_index", _ip), ("sq_end", _ip), ("n_sq", ctypes.c_ssize_t),
                ("sq_sum", _dp), ("sq_last", _dp), ("seconds", _dp)]


def _layout() -> dict[str, int]:
    return {"fmu": ctypes.sizeof(_Fmu), "op": ctypes.sizeof(_Op), "plan": ctypes.sizeof(_Plan),
            "op.n": _Op.n.offset, "op.n_vr": _Op.n_vr.offset, "fmu.fmi3": _Fmu.fmi3.offset,
            "op.gather": _Op.gather.offset, "op.offset": _Op.offset.offset,
            "plan.ops": _Plan.ops.offset, "plan.nu": _Plan.nu.offset,
            "plan.fill": _Plan.fill.offset, "plan.sq_last": _Plan.sq_last.offset,
            "plan.seconds": _Plan.seconds.offset}


def available() -> bool:
    """The C loop is compiled, matches this module's structures, and is not switched off."""
    if _stepper is None or os.environ.get("FREEFLOAT_STEPPER", "c") == "python":
        return False
    if _stepper.layout() != _layout():  # a stale build of the extension: never guess
        raise ImportError(f"freefloat.cosim.stepping._stepper was built for other structures "
                          f"({_stepper.layout()} != {_layout()}): reinstall the package")
    return True


OK, DO_STEP, GET, SET, NOT_FINITE, FULL = range(6)


def _address(pointer) -> int:
    """The address a ctypes function or pointer (the instance handle) holds."""
    return ctypes.cast(pointer, ctypes.c_void_p).value


def _check(*arrays: np.ndarray, dtype=np.float64) -> None:
    for a in arrays:
        if a.dtype != dtype or not a.flags.c_contiguous:
            raise ValueError(f"the master's buffers must be contiguous {np.dtype(dtype)} arrays")


class Stepper:
    """The plan of one initialized run. `advance(k0, k1)` steps from point k0 to k1 and
    returns (code, k_done, where, status) as _stepper.c defines them; the record buffer
    (recorder.Recorder: `rows`, `rec_y`, `rec_u`, `fill`, `every`) and the running sums
    (recorder.Sums: `index`, `end`, `total`, `last`) are the plan's."""

    def __init__(self, calls: dict, order: list[str], ops: list, y: np.ndarray, u: np.ndarray,
                 record, sums, t0: float, h: float) -> None:
        _check(y, u)
        index = {name: i for i, name in enumerate(order)}
        self._fmus = (_Fmu * len(order))()
        for name, i in index.items():
            c = calls[name]
            self._fmus[i] = _Fmu(_address(c.component), _address(c.get_real),
                                 _address(c.set_real), _address(c.do_step), int(c.fmi3))
        self._ops = (_Op * len(ops))()
        for j, op in enumerate(ops):
            s = self._ops[j]
            s.kind, s.fmu, s.n, s.vr, s.values = (0 if op.kind == "get" else 1), \
                index[op.comp], op.n, op.vr, op.ptr
            s.n_vr = op.n  # FMI 3.0: the variables' vrs, an array once, for its n values
            if op.vr3 is not None:
                s.vr, s.n_vr = op.vr3, op.nvr
            if op.kind == "set":
                s.gather = op.gather.ctypes.data_as(ctypes.POINTER(ctypes.c_ssize_t))
                if op.factor is not None:
                    s.factor = op.factor.ctypes.data_as(_dp)
                    s.offset = op.offset.ctypes.data_as(_dp)
        self._plan = _Plan(len(order), self._fmus, len(ops), self._ops,
                           y.ctypes.data_as(_dp), y.size, u.ctypes.data_as(_dp), u.size)
        _check(sums.index, sums.end, dtype=np.intp)
        _check(sums.total, sums.last)
        p = self._plan
        p.sq_index, p.sq_end = sums.index.ctypes.data_as(_ip), sums.end.ctypes.data_as(_ip)
        p.n_sq = sums.end.size
        p.sq_sum, p.sq_last = sums.total.ctypes.data_as(_dp), sums.last.ctypes.data_as(_dp)
        self._keep = [ops, sums]  # what the plan points into lives as long as it does
        self.record = record
        self.attach(record)
        self._address = ctypes.addressof(self._plan)
        self.t0, self.h = t0, h

    def attach(self, record) -> None:
        """Points the plan at the record's buffer and columns (again after they change)."""
        _check(record.rec_y, record.rec_u, dtype=np.intp)
        _check(record.rows)
        if record.rows.shape[1] != record.rec_y.size + record.rec_u.size or \
                record.rows.shape[0] < 1:
            raise ValueError("the record buffer's rows must hold its columns")
        p = self._plan
        p.rec_y, p.n_ry = record.rec_y.ctypes.data_as(_ip), record.rec_y.size
        p.rec_u, p.n_ru = record.rec_u.ctypes.data_as(_ip), record.rec_u.size
        p.rows, p.capacity = record.rows.ctypes.data_as(_dp), record.rows.shape[0]
        p.every = record.every
        self._keep[2:] = [record.rec_y, record.rec_u, record.rows]

    def time_calls(self) -> None:
        """From now on, add up the time spent inside each FMU's fmi2GetReal, fmi2SetReal and
        fmi2DoStep (two clock reads a call, ~50 ns: for benchmarks)."""
        self._seconds = np.zeros(3 * len(self._fmus))
        self._plan.seconds = self._seconds.ctypes.data_as(_dp)

    def call_seconds(self, order: list[str]) -> dict[str, float]:
        """'<fmu> GetReal' etc. -> seconds inside those calls since time_calls()."""
        return {f"{name} {call}": float(self._seconds[3 * i + j]) for i, name in
                enumerate(order) for j, call in enumerate(("GetReal", "SetReal", "DoStep"))}

    def advance(self, k0: int, k1: int) -> tuple[int, int, int, int]:
        self._plan.fill = self.record.fill
        try:
            return _stepper.advance(self._address, k0, k1, self.t0, self.h)
        finally:
            self.record.fill = self._plan.fill
