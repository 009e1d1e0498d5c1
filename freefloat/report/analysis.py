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


def rms_position_error(data: np.ndarray, e_p: str = E_P) -> float:
    """Chapter eq. (28): sqrt( Σ_i e_p(i)ᵀ e_p(i) / m ) over all m recorded points.

    Summed as the master's running sum adds them (each point's e_1² + e_2² + e_3², then the
    points in order: cumsum is sequential), so that over every point this is bit for bit the
    RMS of `rms_of_run`."""
    e = columns(data, e_p, 3)
    terms = np.zeros(len(e))
    for i in range(3):
        terms += e[:, i] * e[:, i]
    total = float(np.cumsum(terms)[-1]) if len(terms) else math.nan
    return math.sqrt(total / len(terms)) if len(terms) else math.nan


def rms_of_run(result, e_p: str = E_P) -> float:
    """Chapter eq. (28) over every communication point of a run: from its running sum when
    the run kept one (whatever its record interval), else from its recorded rows."""
    if e_p in result.sums:
        return math.sqrt(result.sums[e_p] / result.points)
    if result.record_interval is not None:
        raise FreeFloatError(f"the run kept no running sum of {e_p} and recorded only every "
                             f"{result.record_interval:g} s: its RMS would miss points")
    return rms_position_error(result.table([f"{e_p}[{i}]" for i in (1, 2, 3)]), e_p)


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
