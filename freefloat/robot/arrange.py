"""Stage 4 of a URDF's way (:mod:`freefloat.robot.pipeline`), arrange: the numbers of a Table 4
run for the mounted robot, as each robot FMU's start values.

- :func:`initial_configuration` gives q0: the user's, or the chapter's q0 clipped into the joint
  limits; either is refused where the end-effector Jacobian is (nearly) singular.
- :func:`trajectory_parameters` gives the Table 4 motion's start pose and direction (DESIGN §7)
  for the robot at q0.
- :func:`arrange` gathers them with the robot's parameters, its joint limits and the
  controllers' rest pose at q0: what each FMU's ``resources/parameters.txt`` gets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from freefloat.errors import UrdfError
from freefloat.robot.geometry import quaternion_wxyz
from freefloat.robot.model import Robot

#: The chapter's q0 (DESIGN §2), deg.
CHAPTER_Q0_DEG = (9.0, -122.0, -63.0, 81.0, 69.0, 46.0, 72.0)
#: Largest condition number of the end-effector Jacobian accepted at q0. The chapter's q0 has
#: 9.6; a wrist or elbow at full stretch reaches 1e4 and more within a degree of it. 1e3 keeps
#: the controller's pseudo-inverse away from the singularity by a margin of several degrees.
MAX_JACOBIAN_COND = 1e3
#: The Table 4 motion's parameters are written to 6 decimals, as DESIGN §2 and §7 give them
#: (the chapter's values then come out exactly as the FMUs' defaults).
DECIMALS = 6


def ee_jacobian(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The end-effector body Jacobian with respect to the joint rates, base held (6 x n):
    (linear velocity of the ee origin, angular velocity), both in ee axes."""
    frames, ee = robot.forward_kinematics(q)
    cols = []
    for f in frames:
        z = f.R[:, 2]
        cols.append(np.concatenate([ee.R.T @ np.cross(z, ee.p - f.p), ee.R.T @ z]))
    return np.array(cols).T


def initial_configuration(robot: Robot, q0_deg: list[float] | None = None) -> np.ndarray:
    """q0 (rad): ``q0_deg`` if given, else the chapter's q0 (its first n angles, 0 beyond the
    seventh) if it is inside the joint limits less a tenth of their range, else the middle of
    each joint's range. Raises UrdfError for a
    count that is not n, an angle outside a joint's limits, or a configuration whose
    end-effector Jacobian has a condition number above MAX_JACOBIAN_COND (its value given, and
    --q0 asked for)."""
    where = robot.source.name
    if q0_deg is None:
        deg = np.array([CHAPTER_Q0_DEG[k] if k < 7 else 0.0 for k in range(robot.n)])
        lower = np.array([j.limit.lower for j in robot.joints])
        upper = np.array([j.limit.upper for j in robot.joints])
        # A tenth of each finite range away from its ends: a joint at its limit would count
        # steps beyond it from the first step on.
        margin = np.where(np.isfinite(upper - lower), 0.1 * (upper - lower), 0.0)
        q = deg * (math.pi / 180.0)
        given = "the default q0 (the chapter's)"
        if np.any(q < lower + margin) or np.any(q > upper - margin):
            # Clipping the chapter's angles puts joints at their stops (an elbow straight):
            # the middle of each range is a bent, usually well-conditioned posture instead.
            q = np.where(np.isfinite(upper - lower), 0.5 * (lower + upper), 0.0)
            given = "the default q0 (the middle of each joint's range)"
    else:
        if len(q0_deg) != robot.n:
            raise UrdfError(f"{where}: --q0 has {len(q0_deg)} angles, the robot {robot.n} joints")
        q = np.array(q0_deg, dtype=float) * (math.pi / 180.0)
        for j, angle in zip(robot.joints, q):
            if not j.limit.lower <= angle <= j.limit.upper:
                raise UrdfError(f"{where}: --q0 of joint '{j.name}' ({math.degrees(angle):g} deg) "
                                f"is outside its limits [{math.degrees(j.limit.lower):g}, "
                                f"{math.degrees(j.limit.upper):g}] deg")
        given = "--q0"
    s = np.linalg.svd(ee_jacobian(robot, q), compute_uv=False)
    cond = s[0] / s[-1] if s[-1] > 0 else math.inf
    if not cond <= MAX_JACOBIAN_COND:
        shown = ", ".join(f"{math.degrees(a):.6g}" for a in q)
        raise UrdfError(f"{where}: {given} ({shown}) deg is singular: the end-effector "
                        f"Jacobian's condition number is {cond:.3g} (limit {MAX_JACOBIAN_COND:g});"
                        " give another with --q0")
    return q


def trajectory_parameters(robot: Robot, q0: np.ndarray,
                          target_com: np.ndarray) -> dict[str, float]:
    """p0 and quat0 (the end-effector pose at q0) and u (the unit vector from the base CoM to
    the target CoM at t = 0, DESIGN §7), rounded to DECIMALS as DESIGN gives them."""
    _, ee = robot.forward_kinematics(q0)
    target = ee.R @ np.asarray(target_com, float) + ee.p
    u = target - robot.base.com
    u = u / np.linalg.norm(u)
    out = {}
    for name, values in (("p0", ee.p), ("quat0", quaternion_wxyz(ee.R)), ("u", u)):
        for k, v in enumerate(values, start=1):
            out[f"{name}[{k}]"] = round(float(v), DECIMALS) + 0.0
    return out



@dataclass(frozen=True)
class Arranged:
    """q0 (rad) and, by FMU name, the start values of its resources/parameters.txt."""

    q0: np.ndarray
    values: dict[str, dict[str, float]]


def arrange(robot: Robot, q0_deg: list[float] | None, target_com: np.ndarray) -> Arranged:
    """q0 and what each robot FMU gets: the plant the robot, its limits and q0; the
    controllers the robot and the rest pose at q0; the trajectory the Table 4 motion's start
    pose and direction (``target_com``: the grasped body's CoM in the ee frame, the plant's)."""
    q0 = initial_configuration(robot, q0_deg)
    params = robot.parameters()
    plant = {**params, **robot.limit_parameters(),
             **{f"q0[{k + 1}]": float(a) for k, a in enumerate(q0)}}
    controller = {**params, **_rest_pose(robot, q0)}
    return Arranged(q0, {"plant": plant, "controller": controller, "controller_gj": controller,
                         "trajectory": trajectory_parameters(robot, q0, target_com)})


def _rest_pose(robot: Robot, q0: np.ndarray) -> dict[str, float]:
    """The controllers' input start values: the plant's initial state (q0 at rest, the
    end-effector pose there) and the reference on it, as the binaries compute them for the
    chapter's robot, so that a controller run alone starts with zero error."""
    _, ee = robot.forward_kinematics(q0)
    quat = quaternion_wxyz(ee.R)
    out = {f"q[{k + 1}]": float(a) for k, a in enumerate(q0)}
    for port, values in (("ee.r", ee.p), ("ee.quat", quat), ("ref.r", ee.p), ("ref.quat", quat)):
        out.update({f"{port}[{k + 1}]": float(v) for k, v in enumerate(values)})
    return out
