"""Part of stage 4 (arrange) of a URDF's way: q0 found, not guessed, when the user gives no
``--q0``.

A candidate q0 is good when the end-effector Jacobian (base held, :func:`ee_jacobian`) is well
conditioned there and stays so along the Table 4 motion of the largest amplitude tried
(DESIGN §7: the end-effector moves along u by A, attitude held), followed by differential
inverse kinematics in PATH_STEPS steps inside the joint limits. The candidates, in a fixed
order (the search is deterministic: same URDF and options, same q0):

1. the chapter's q0 (its first n angles, 0 beyond the seventh), if inside every joint's limits
   less MARGIN of its range;
2. the middle of each range (0 for a continuous joint);
3. CANDIDATES points drawn uniformly inside the limits less the margin (a continuous joint in
   [-180, 180] deg) by numpy's PCG64 generator seeded with SEED.

Every candidate is in degrees rounded to 0.1, so that the q0 printed is the q0 used. The first
whose motion keeps the condition number below GOOD_COND is taken; if none does, the one with
the smallest largest condition number along its motion, if that is below MAX_JACOBIAN_COND.
The fixed-base Jacobian stands for the controller's generalized one (cond(H_em)): on a
satellite of 140 kg the base moves little; the amplitude trials of the write stage then check
the real run.

A tree (DESIGN §18): the search runs over the end-effector's chain as over a serial arm (the
Jacobian's columns of the other joints are zero: they do not move the end-effector); the joints
off it hold the middle of their ranges (to 0.1 deg, 0 for a continuous joint), the rest pose
their joint-space task keeps.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Callable, Iterator

import numpy as np

from freefloat.robot.model import Robot

#: Largest condition number of the end-effector Jacobian accepted at q0. The chapter's q0 has
#: 9.6; a wrist or elbow at full stretch reaches 1e4 and more within a degree of it. 1e3 keeps
#: the controller's pseudo-inverse away from the singularity by a margin of several degrees.
MAX_JACOBIAN_COND = 1e3
#: A motion is good below this condition number: a fifth of the controller's cond_max (500),
#: the margin for the base's motion that the fixed-base Jacobian leaves out.
GOOD_COND = 100.0
#: Candidates keep off each joint's stops by this fraction of its range.
MARGIN = 0.1
#: Random candidates after the chapter's q0 and the middle of the ranges.
CANDIDATES = 400
SEED = 29
#: Steps of the path from p0 to p0 + A u (the motion's far end), 2 Newton iterations each.
PATH_STEPS = 24
#: Position residual (m) beyond which the inverse kinematics has lost the path.
PATH_TOL = 1e-4


def ee_jacobian(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The end-effector body Jacobian with respect to the joint rates, base held (6 x n):
    (linear velocity of the ee origin, angular velocity), both in ee axes; zero columns for
    the joints off the end-effector's chain."""
    frames, ee = robot.forward_kinematics(q)
    cols = []
    for f, on in zip(frames, robot.ee_chain()):
        z = f.R[:, 2] if on else np.zeros(3)
        cols.append(np.concatenate([ee.R.T @ np.cross(z, ee.p - f.p), ee.R.T @ z]))
    return np.array(cols).T


def ee_condition(robot: Robot, q: np.ndarray) -> float:
    """The condition number of :func:`ee_jacobian` over the end-effector's chain."""
    return condition(ee_jacobian(robot, q)[:, robot.ee_chain()])


def chain_of(robot: Robot) -> Robot:
    """The end-effector's chain of a tree as a serial arm (the same base, joint frames and
    end-effector frame; the other joints left out)."""
    if robot.serial:
        return robot
    on = robot.ee_chain()
    return dataclasses.replace(robot, joints=tuple(j for j, c in zip(robot.joints, on) if c),
                               parents=(), ee_joint=0)


def off_chain_rest(robot: Robot) -> np.ndarray:
    """The joints' rest angles off the end-effector's chain: the middle of each range, deg to
    0.1 (0 for a continuous joint); the chain's entries are 0."""
    lo, hi = search_limits(robot)
    return np.where(robot.ee_chain(), 0.0, np.round(0.5 * (lo + hi), 1))


def condition(jacobian: np.ndarray) -> float:
    s = np.linalg.svd(jacobian, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else math.inf


def search_limits(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's range less MARGIN at both ends (deg); [-180, 180] where unbounded."""
    lo = np.array([j.limit.lower for j in robot.joints], dtype=float)
    hi = np.array([j.limit.upper for j in robot.joints], dtype=float)
    bounded = np.isfinite(lo) & np.isfinite(hi)
    lo_deg = np.full(robot.n, -180.0)
    hi_deg = np.full(robot.n, 180.0)
    width = np.degrees(hi[bounded] - lo[bounded])
    lo_deg[bounded] = np.degrees(lo[bounded]) + MARGIN * width
    hi_deg[bounded] = np.degrees(hi[bounded]) - MARGIN * width
    return lo_deg, hi_deg


def candidates(robot: Robot, chapter_deg: tuple[float, ...]) -> Iterator[tuple[str, np.ndarray]]:
    """(what, q0 in deg to 0.1) in the search's order."""
    lo, hi = search_limits(robot)
    chapter = np.array([chapter_deg[k] if k < len(chapter_deg) else 0.0 for k in range(robot.n)])
    if np.all((chapter >= lo) & (chapter <= hi)):
        yield "the chapter's q0", chapter
    middle = np.round(0.5 * (lo + hi), 1)
    yield "the middle of each joint's range", middle
    rng = np.random.Generator(np.random.PCG64(SEED))
    inner_lo, inner_hi = np.ceil(lo * 10) / 10, np.floor(hi * 10) / 10  # on the grid, inside
    for k in range(CANDIDATES):
        yield f"search point {k + 1} of {CANDIDATES}", np.clip(
            np.round(rng.uniform(lo, hi), 1), inner_lo, inner_hi)


def path_condition(robot: Robot, q0: np.ndarray, direction: np.ndarray,
                   amplitude: float, give_up: float = math.inf) -> float:
    """The largest condition number of the end-effector Jacobian along the straight motion of
    ``amplitude`` (m) along ``direction`` from the ee position at q0 (rad), attitude held;
    infinite where the inverse kinematics leaves the joint limits or loses the path, or
    once the number passes ``give_up`` (a candidate that cannot be taken any more)."""
    lower = np.array([j.limit.lower for j in robot.joints])
    upper = np.array([j.limit.upper for j in robot.joints])
    _, ee0 = robot.forward_kinematics(q0)
    q = q0.copy()
    worst = condition(ee_jacobian(robot, q))
    for s in np.linspace(0.0, 1.0, PATH_STEPS + 1)[1:]:
        goal = ee0.p + s * amplitude * direction
        for _ in range(2):
            _, ee = robot.forward_kinematics(q)
            r = ee.R.T @ ee0.R  # attitude error, in ee axes
            error = np.concatenate([ee.R.T @ (goal - ee.p),
                                    0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0],
                                                    r[1, 0] - r[0, 1]])])
            q = q + np.linalg.pinv(ee_jacobian(robot, q), rcond=1e-10) @ error
        _, ee = robot.forward_kinematics(q)
        if np.linalg.norm(goal - ee.p) > PATH_TOL or np.any(q < lower) or np.any(q > upper):
            return math.inf
        worst = max(worst, condition(ee_jacobian(robot, q)))
        if worst > give_up:
            return math.inf
    return worst


@dataclass(frozen=True)
class Found:
    """The q0 found (deg, to 0.1; rad), what it is, its condition numbers, candidates tried."""

    q0_deg: np.ndarray
    q0: np.ndarray
    what: str
    cond: float       # at q0
    path_cond: float  # the largest along the motion
    tried: int


def search_q0(robot: Robot, chapter_deg: tuple[float, ...], amplitude: float,
              direction_of: Callable[[np.ndarray], np.ndarray]) -> Found | None:
    """The search of this module's docstring; None if no candidate is acceptable.

    direction_of: q0 (rad) -> the unit direction of the motion from there (the user's, or the
    base-CoM-to-target-CoM line, which moves with the end-effector)."""
    if not robot.serial:  # the chain's search, the other joints at rest (module docstring)
        on, rest = robot.ee_chain(), off_chain_rest(robot)

        def whole(chain: np.ndarray, others: np.ndarray) -> np.ndarray:
            out = others.copy()
            out[on] = chain
            return out
        found = search_q0(chain_of(robot), chapter_deg, amplitude,
                          lambda q: direction_of(whole(q, rest * (math.pi / 180.0))))
        if found is None:
            return None
        deg = whole(found.q0_deg, rest)
        return dataclasses.replace(found, q0_deg=deg, q0=deg * (math.pi / 180.0))
    best: Found | None = None
    tried = 0
    for what, deg in candidates(robot, chapter_deg):
        tried += 1
        q = deg * (math.pi / 180.0)
        cond = condition(ee_jacobian(robot, q))
        if not cond <= MAX_JACOBIAN_COND:
            continue
        along = path_condition(robot, q, direction_of(q), amplitude,
                               MAX_JACOBIAN_COND if best is None else best.path_cond)
        if along <= GOOD_COND:
            return Found(deg, q, what, cond, along, tried)
        if along <= MAX_JACOBIAN_COND and (best is None or along < best.path_cond):
            best = Found(deg, q, what, cond, along, tried)
    return None if best is None else Found(best.q0_deg, best.q0, best.what, best.cond,
                                           best.path_cond, tried)
