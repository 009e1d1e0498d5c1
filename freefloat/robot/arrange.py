"""From a URDF robot to the numbers of a Table 4 run: satellite and mount, q0, trajectory.

- :func:`on_satellite` puts an arm whose URDF root is a small flange on a satellite base (the
  chapter's 140 kg base unless told otherwise): the root's inertia is lumped into the base, the
  first joint's frame moves by the mount placement.
- :func:`initial_configuration` gives q0: the user's, or the chapter's q0 clipped into the joint
  limits; either is refused where the end-effector Jacobian is (nearly) singular.
- :func:`trajectory_parameters` gives the Table 4 motion's start pose and direction (DESIGN §7)
  for the robot at q0.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from freefloat.errors import UrdfError
from freefloat.robot.chain import Body, Robot
from freefloat.robot.spatial import Inertia, Placement, matrix_to_rpy

#: The chapter's base (DESIGN §2): mass, CoM, inertia about the CoM.
CHAPTER_BASE = Body(140.0, np.zeros(3), np.array([18.0, 20.0, 22.0, 0.0, 0.0, 0.0]))
#: The chapter's q0 (DESIGN §2), deg.
CHAPTER_Q0_DEG = (9.0, -122.0, -63.0, 81.0, 69.0, 46.0, 72.0)
#: Largest condition number of the end-effector Jacobian accepted at q0. The chapter's q0 has
#: 9.6; a wrist or elbow at full stretch reaches 1e4 and more within a degree of it. 1e3 keeps
#: the controller's pseudo-inverse away from the singularity by a margin of several degrees.
MAX_JACOBIAN_COND = 1e3
#: The Table 4 motion's parameters are written to 6 decimals, as DESIGN §2 and §7 give them
#: (the chapter's values then come out exactly as the FMUs' defaults).
DECIMALS = 6


def _tensor(six: np.ndarray) -> np.ndarray:
    xx, yy, zz, xy, yz, xz = six
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def on_satellite(robot: Robot, base: Body = CHAPTER_BASE,
                 mount: Placement | None = None) -> Robot:
    """The arm of ``robot`` with its root link fixed to a satellite ``base`` at ``mount``.

    base: the satellite's mass, CoM and inertia about its CoM, in its own frame (the new world
        frame at t = 0); mount: the root link's frame in the satellite frame (identity if None).
    """
    mount = mount or Placement.identity()
    root = Inertia(robot.base.mass, robot.base.com, _tensor(robot.base.inertia)).moved(mount)
    lumped = Inertia(base.mass, np.asarray(base.com, float), _tensor(base.inertia)) + root
    first = robot.joints[0]
    placed = mount * first.placement()
    joints = (dataclasses.replace(first, xyz=placed.p, rpy=matrix_to_rpy(placed.R)),
              *robot.joints[1:])
    return dataclasses.replace(robot, base=Body.of(lumped), joints=joints)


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


def quaternion_wxyz(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix (Shepperd's method)."""
    t = np.trace(r)
    cands = [t, r[0, 0], r[1, 1], r[2, 2]]
    k = int(np.argmax(cands))
    if k == 0:
        w = math.sqrt(1 + t) / 2
        q = np.array([w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w),
                      (r[1, 0] - r[0, 1]) / (4 * w)])
    else:
        i, j, m = k - 1, k % 3, (k + 1) % 3
        v = np.zeros(3)
        v[i] = math.sqrt(1 + 2 * r[i, i] - t) / 2
        v[j] = (r[j, i] + r[i, j]) / (4 * v[i])
        v[m] = (r[m, i] + r[i, m]) / (4 * v[i])
        w = (r[m, j] - r[j, m]) / (4 * v[i])
        q = np.array([w, *v])
    return q if q[0] >= 0 else -q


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
