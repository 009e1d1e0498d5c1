"""Figures of merit of a run: the chapter's RMS position error and the true target parameters."""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from freefloat.errors import FreeFloatError

#: π order of DESIGN §3: (m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) at the
#: end-effector origin, with h = m c.
PI_LABELS = ["m", "h_x", "h_y", "h_z", "I_xx", "I_yy", "I_zz", "I_xy", "I_yz", "I_xz"]
PI_UNITS = ["kg", "kg m", "kg m", "kg m", "kg m²", "kg m²", "kg m²", "kg m²", "kg m²", "kg m²"]


def columns(data: np.ndarray, array: str, n: int) -> np.ndarray:
    """The columns array[1..n] of a result as an (rows, n) float array."""
    names = [f"{array}[{i + 1}]" for i in range(n)]
    missing = [c for c in names if c not in data.dtype.names]
    if missing:
        raise FreeFloatError(f"the result has no column '{missing[0]}' (recorded: "
                             f"{', '.join(data.dtype.names[:6])}, ...)")
    return np.column_stack([data[c] for c in names])


#: The running sum of eq. (28) that runs keep (cosim Recording.squares).
E_P = "controller.e_p"
#: Where the position error comes from when the controller does not give e_p (a user's FMU,
#: docs/own-fmu.md): the reference and the actual end-effector position, world frame.
REFERENCE, ACTUAL = "trajectory.ref.r", "plant.ee.r"


def has_columns(data: np.ndarray, array: str, n: int) -> bool:
    return all(f"{array}[{i + 1}]" in data.dtype.names for i in range(n))


def position_error(data: np.ndarray, e_p: str = E_P) -> np.ndarray:
    """e_p = p_d − p (DESIGN §5, m, world) per recorded point as (rows, 3): the controller's
    output where the result has it, else trajectory.ref.r − plant.ee.r at the same point (what
    our controller computes e_p from: the two agree to rounding, tests/py/test_replace.py)."""
    if has_columns(data, e_p, 3) or not (has_columns(data, REFERENCE, 3)
                                         and has_columns(data, ACTUAL, 3)):
        return columns(data, e_p, 3)  # raises naming e_p when neither is there
    return columns(data, REFERENCE, 3) - columns(data, ACTUAL, 3)


def rms_position_error(data: np.ndarray, e_p: str = E_P) -> float:
    """Chapter eq. (28): sqrt( Σ_i e_p(i)ᵀ e_p(i) / m ) over all m recorded points (e_p from
    the reference and actual positions when the controller does not give it).

    Summed as the master's running sum adds them (each point's e_1² + e_2² + e_3², then the
    points in order: cumsum is sequential), so that over every point this is bit for bit the
    RMS of `rms_of_run`."""
    e = position_error(data, e_p)
    terms = np.zeros(len(e))
    for i in range(3):
        terms += e[:, i] * e[:, i]
    total = float(np.cumsum(terms)[-1]) if len(terms) else math.nan
    return math.sqrt(total / len(terms)) if len(terms) else math.nan


def error_columns(names, e_p: str = E_P) -> list[str] | None:
    """The columns eq. (28) is computed from among a result's names: e_p, else the reference
    and actual positions; None when neither is there."""
    for arrays in ([e_p], [REFERENCE, ACTUAL]):
        cols = [f"{a}[{i}]" for a in arrays for i in (1, 2, 3)]
        if all(c in names for c in cols):
            return cols
    return None


def rms_of_run(result, e_p: str = E_P) -> float:
    """Chapter eq. (28) over every communication point of a run: from its running sum when
    the run kept one (whatever its record interval), else from its recorded rows."""
    if e_p in result.sums:
        return math.sqrt(result.sums[e_p] / result.points)
    if result.record_interval is not None:
        raise FreeFloatError(f"the run kept no running sum of {e_p} and recorded only every "
                             f"{result.record_interval:g} s: its RMS would miss points")
    cols = error_columns(result.names, e_p)
    if cols is None:
        raise FreeFloatError(f"the result has no column '{e_p}[1]' (nor {REFERENCE} and "
                             f"{ACTUAL})")
    return rms_position_error(result.table(cols), e_p)


def true_pi(parameters: Mapping[str, float], prefix: str = "plant.target") -> np.ndarray:
    """π of the target bound to the plant (DESIGN §3), from its mass, CoM and inertia about
    the CoM: h = m c and I_O = I_C + m S(c)ᵀ S(c) = I_C + m (|c|² 1 − c cᵀ)."""
    try:
        m = parameters[f"{prefix}.mass"]
        c = np.array([parameters[f"{prefix}.com[{i}]"] for i in (1, 2, 3)])
        xx, yy, zz, xy, yz, xz = (parameters[f"{prefix}.inertia[{i}]"] for i in range(1, 7))
    except KeyError as e:
        raise FreeFloatError(f"no parameter {e} in the run's parameters") from None
    ic = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    io = ic + m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    return np.array([m, *(m * c), io[0, 0], io[1, 1], io[2, 2], io[0, 1], io[1, 2], io[0, 2]])
