"""The trajectory's start follows the arm's: when --set moves the end effector's pose at t = 0
(the plant's q0, its base pose, its robot), the trajectory starts from that pose too; in a set
of `freefloat fmus --ee2`, trajectory2 from the second end-effector's.

The archive's trajectory starts at the end-effector pose of the archive's q0 (trajectory.p0,
quat0: the values `freefloat fmus` or the build wrote), so a run whose arm starts elsewhere
would begin with an error of that size, which the controller turns into an acceleration the
plant cannot integrate (a 0.013 rad change of q0[1] is 1e9 rad/s2 at t = 5 ms). Here the
plant's pose at t = 0 is read from a run initialized with the same --set values and, where it
differs from the trajectory's start, given to the trajectory (p0, quat0) as --set values of
its own, with a notice. A --set of trajectory.p0 or quat0 is the user's own start: kept.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

if TYPE_CHECKING:
    from freefloat.cosim.loading.archive import SspArchive

#: The plant's end-effector pose at t = 0 -> the trajectory's start parameters (DESIGN §5).
POSE = (("plant.ee.r", "trajectory.p0", 3), ("plant.ee.quat", "trajectory.quat0", 4))
#: A second end-effector's (`freefloat fmus --ee2`, DESIGN §18): its trajectory2 follows it so.
POSE2 = (("plant.ee2.r", "trajectory2.p0", 3), ("plant.ee2.quat", "trajectory2.quat0", 4))
#: Farther apart than this, the start is followed: the archive writes p0 with 6 significant
#: digits (5e-7 m at most for |p0| < 1 m), and a start error below 1e-5 m or 1e-5 in the
#: quaternion is far below what moves the controller (Table 4 errors are millimetres).
TOLERANCE = 1e-5


def _keys(overrides: Sequence[str]) -> list[str]:
    return [o.partition("=")[0].strip() for o in overrides]


def followed_start(ssp: str | Path | SspArchive, variant: str | None, overrides: Sequence[str],
                   replace: Mapping[str, str] | None = None, isolate: object = None,
                   timeout: float | None = None) -> tuple[list[str], str | None]:
    """The --set values with the trajectory's start following the plant's pose at t = 0, and
    the notice that says so (None: nothing to follow; lines after the first begin "notice: ");
    trajectory2's (a second end-effector's) likewise. replace, isolate, timeout: as the run has
    them (Master), so that the pose is read as the run will start. ssp an open SspArchive: the
    run that follows reuses the FMUs extracted here."""
    keys = _keys(overrides)
    if not any(k.startswith("plant.") for k in keys):
        return list(overrides), None
    from freefloat.cosim.master import Master
    from freefloat.errors import FreeFloatError

    try:
        with Master(ssp, variant, overrides, record=[POSE[0][0]], replace=replace,
                    isolate=isolate, timeout=timeout) as m:
            if not {"plant", "trajectory"} <= set(m.system.components):
                return list(overrides), None
            poses = [pose for pose in (POSE, POSE2)
                     if pose[0][1].partition(".")[0] in m.system.components
                     and not any(k.startswith((pose[0][1], pose[1][1])) for k in keys)]
            if not poses:  # every start is the user's own
                return list(overrides), None
            m.initialize(progress=False)
            now = {name: [m.get(f"{name}[{i}]") for i in range(1, n + 1)]
                   for pose in poses for a, b, n in pose for name in (a, b)}
    except FreeFloatError:  # the run itself will say what is wrong, in its own words
        return list(overrides), None
    extra, notices = [], []
    moved = ", ".join(k for k in keys if k.startswith("plant."))
    for pose in poses:
        (r_name, p_name, _), (q_name, quat_name, _) = pose
        r, p0, q, q0 = now[r_name], now[p_name], now[q_name], now[quat_name]
        sign = -1.0 if sum(a * b for a, b in zip(q, q0)) < 0 else 1.0  # q and -q: one attitude
        far = max(abs(a - b) for a, b in zip(r, p0))
        turned = max(abs(sign * a - b) for a, b in zip(q, q0))
        if max(far, turned) <= TOLERANCE:
            continue
        extra += [f"{p_name}[{i}]={v!r}" for i, v in enumerate(r, 1)]
        extra += [f"{quat_name}[{i}]={sign * v!r}" for i, v in enumerate(q, 1)]
        hand, trajectory = r_name.split(".")[1], p_name.split(".")[0]
        what = "the end effector" if hand == "ee" else "the second end effector (ee2)"
        notices.append(
            f"--set {moved} moves {what} at t = 0 by {1e3 * far:.3g} mm from the "
            f"{trajectory}'s start: the {trajectory} starts there instead ({p_name} = "
            f"({', '.join(f'{v:.6g}' for v in r)}) m, quat0 from the plant; --set "
            f"{p_name}[i] or quat0[i] keeps a start of your own)")
    return list(overrides) + extra, "\nnotice: ".join(notices) or None
