"""Recorded rows sampled to a playback rate: the frames a replay shows of one run.

A frame is a recorded row (never an interpolated or re-integrated state): for each playback
instant t0 + k / rate the row nearest in time. The kinematics need the plant's base pose and
joint angles (DESIGN §5: plant.base.r, plant.base.quat, plant.q); the readout and the overlays
use what else was recorded (controller.e_p, adaptation.ahat[1], trajectory.ref.r, and a
scenario's plant.base_wrench). A system with a target FMU (the capture, DESIGN §17) places the
target at its recorded handle pose (target.handle.r, target.handle.quat): flying free until
the grasp, then the held handle the plant gives it (attached, its outputs are the plant's
held.*); without one, the target rides in the hand from t = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from freefloat.errors import ViewError

PLANT = "plant"
TARGET = "target"
#: What `--view` adds to a narrowed --record: the kinematics, the readout's signals and the
#: target FMU's handle pose (none without a target FMU).
REPLAY_RECORD = [f"{PLANT}.base.r", f"{PLANT}.base.quat", f"{PLANT}.q", "controller.e_p",
                 "adaptation.ahat[1]", "trajectory.ref.r", f"{TARGET}.handle.r",
                 f"{TARGET}.handle.quat"]
#: Frames per simulated second by default, and the most a page holds: an hour at 30 per second
#: would be 108 000 frames (some 30 MB a run); longer runs are sampled more sparsely.
DEFAULT_RATE = 30.0
MAX_FRAMES = 20_000


@dataclass
class RunFrames:
    """One run's frames: every array has one row per frame (None: not recorded)."""
    name: str
    label: str
    time: np.ndarray                 # (N,) s
    base_r: np.ndarray               # (N, 3) m, world
    base_quat: np.ndarray            # (N, 4) w, x, y, z
    q: np.ndarray                    # (N, n) rad
    e_p: np.ndarray | None = None    # (N,) |e_p| m
    mass: np.ndarray | None = None   # (N,) ahat[1] kg
    ref_r: np.ndarray | None = None  # (N, 3) m, world
    wrench: np.ndarray | None = None  # (N, 6) base wrench, base frame (N, N m)
    rows: int = 0                    # recorded rows it was sampled from
    target_r: np.ndarray | None = None     # (N, 3) m, world: the target's handle frame (target
    target_quat: np.ndarray | None = None  # (N, 4) FMU); None: the target is in the hand


def _block(data: np.ndarray, name: str, n: int | None, where: str,
           required: bool = True) -> np.ndarray | None:
    """Columns name[1..n] (n None: as many as there are) as an (rows, n) array."""
    names = data.dtype.names
    cols = []
    while n is None or len(cols) < n:
        col = f"{name}[{len(cols) + 1}]"
        if col not in names:
            break
        cols.append(col)
    if not cols or (n is not None and len(cols) < n):
        if not required:
            return None
        raise ViewError(f"{where}: no column '{name}[{len(cols) + 1}]': the replay needs the "
                        f"plant's base pose and joint angles (record {', '.join(REPLAY_RECORD[:3])}"
                        ", or run with --view)")
    return np.column_stack([data[c] for c in cols]).astype(float)


def frame_rows(time: np.ndarray, rate: float, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Indices of the rows nearest to t0 + k / rate for k = 0, 1, ... up to the last row
    (always included). More than max_frames lowers the rate to fit."""
    if not (math.isfinite(rate) and rate > 0):
        raise ViewError(f"playback rate {rate} is not a positive number of frames per second")
    t0, t1 = float(time[0]), float(time[-1])
    count = int(math.floor((t1 - t0) * rate + 1e-9)) + 1
    if count > max_frames:  # an evenly thinner sampling of the whole run
        instants = np.linspace(t0, t1, max_frames)
    else:
        instants = t0 + np.arange(count) / rate
    if len(time) == 1:
        return np.zeros(1, dtype=np.intp)
    idx = np.clip(np.searchsorted(time, instants), 1, len(time) - 1)
    nearer_left = (instants - time[idx - 1]) <= (time[idx] - instants)
    idx = np.where(nearer_left, idx - 1, idx)
    # np.unique also drops repeats where the record is sparser than the rate.
    idx = np.unique(np.append(idx, len(time) - 1))
    return idx


def sample_run(data: np.ndarray, name: str, label: str | None = None,
               rate: float = DEFAULT_RATE, max_frames: int = MAX_FRAMES,
               where: str | None = None) -> RunFrames:
    """The frames of one recorded run (a structured array with 'time' and the plant's columns).

    Parameters:
        data: the recorded rows (SimulationResult.data, or a result file read back).
        name: the run's short name (a law, 'run').
        label: its caption on the page (default: name).
        rate: frames per simulated second.
        max_frames: the most frames kept (the rate is lowered to fit).
        where: the run's origin for error messages (default: 'run <name>').
    """
    where = where or f"run '{name}'"
    if data.dtype.names is None or "time" not in data.dtype.names or len(data) == 0:
        raise ViewError(f"{where}: no recorded rows with a 'time' column")
    rows = frame_rows(np.asarray(data["time"], dtype=float), rate, max_frames)
    d = data[rows]
    quat = _block(d, f"{PLANT}.base.quat", 4, where)
    e_p = _block(d, "controller.e_p", 3, where, required=False)
    ahat = "adaptation.ahat[1]"
    wrench = None
    if f"{PLANT}.base_wrench[1]" in d.dtype.names:  # a scenario's base wrench: six columns,
        wrench = np.column_stack([d[f"{PLANT}.base_wrench[{k}]"]  # the unchanged ones zero
                                  if f"{PLANT}.base_wrench[{k}]" in d.dtype.names
                                  else np.zeros(len(d)) for k in range(1, 7)])
    frames = RunFrames(
        name, label or name, np.asarray(d["time"], dtype=float),
        _block(d, f"{PLANT}.base.r", 3, where), quat / np.linalg.norm(quat, axis=1)[:, None],
        _block(d, f"{PLANT}.q", None, where),
        None if e_p is None else np.linalg.norm(e_p, axis=1),
        np.asarray(d[ahat], dtype=float) if ahat in d.dtype.names else None,
        _block(d, "trajectory.ref.r", 3, where, required=False), wrench, len(data))
    handle_quat = _block(d, f"{TARGET}.handle.quat", 4, where, required=False)
    if handle_quat is not None:
        frames.target_r = _block(d, f"{TARGET}.handle.r", 3, where, required=False)
        if frames.target_r is None:
            raise ViewError(f"{where}: '{TARGET}.handle.quat' recorded without "
                            f"'{TARGET}.handle.r': record both (or run with --view)")
        frames.target_quat = handle_quat / np.linalg.norm(handle_quat, axis=1)[:, None]
    for field_name in ("base_r", "base_quat", "q", "e_p", "mass", "ref_r", "wrench", "target_r",
                       "target_quat"):
        value = getattr(frames, field_name)
        if value is not None and not np.all(np.isfinite(value)):
            k = int(np.flatnonzero(~np.all(np.isfinite(value.reshape(len(d), -1)), axis=1))[0])
            raise ViewError(f"{where}: non-finite {field_name} at t = {frames.time[k]:g} s")
    return frames
