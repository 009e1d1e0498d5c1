"""Stage 4 of a URDF's way (:mod:`freefloat.robot.pipeline`), arrange: the numbers of a Table 4
run for the mounted robot, as each robot FMU's start values.

- :func:`initial_configuration` gives q0: the user's (refused where the end-effector Jacobian
  is nearly singular), or the one :mod:`~freefloat.robot.search` finds;
- :func:`trajectory_parameters` gives the Table 4 motion's start pose and direction (DESIGN §7)
  for the robot at q0: u the user's ``--direction`` or the base-CoM-to-target-CoM line;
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
from freefloat.robot.search import (
    GOOD_COND,
    MAX_JACOBIAN_COND,
    ee_condition,
    ee_jacobian,
    search_q0,
)

__all__ = ["CHAPTER_Q0_DEG", "MAX_JACOBIAN_COND", "Arranged", "arrange", "ee_jacobian",
           "initial_configuration", "trajectory_parameters", "unit_direction"]

#: The chapter's q0 (DESIGN §2), deg.
CHAPTER_Q0_DEG = (9.0, -122.0, -63.0, 81.0, 69.0, 46.0, 72.0)
#: The Table 4 motion's parameters are written to 6 decimals, as DESIGN §2 and §7 give them
#: (the chapter's values then come out exactly as the FMUs' defaults).
DECIMALS = 6
#: The largest Table 4 amplitude (m, DESIGN §7): the motion the q0 search follows by default.
CHAPTER_AMPLITUDE = 0.3


@dataclass(frozen=True)
class Configuration:
    """q0 (rad) and in deg as given or found, and a line saying how it was chosen."""

    q0: np.ndarray
    q0_deg: np.ndarray
    how: str


def initial_configuration(robot: Robot, q0_deg: list[float] | None = None, *,
                          amplitude: float = CHAPTER_AMPLITUDE,
                          direction: np.ndarray | None = None,
                          target_com: tuple[float, ...] = (0.0, 0.0, 0.5)) -> Configuration:
    """q0: ``q0_deg`` if given, else the search's (:func:`~freefloat.robot.search.search_q0`,
    along the motion of ``amplitude`` m along ``direction`` or the base-CoM-to-target-CoM line
    of ``target_com``, the target's CoM in the ee frame). Raises UrdfError for a count that is
    not n, an angle outside a joint's limits, a given q0 whose end-effector Jacobian has a
    condition number above MAX_JACOBIAN_COND (its value given, and --q0 asked for), or a
    search that finds nothing."""
    where = robot.source.name
    if q0_deg is None:
        found = search_q0(robot, CHAPTER_Q0_DEG, amplitude,
                          lambda q: _direction(robot, q, target_com, direction))
        if found is None:
            raise UrdfError(f"{where}: no q0 found: every one of the candidates (the chapter's, "
                            "the middle of the ranges and the search's) is singular "
                            f"(condition number above {MAX_JACOBIAN_COND:g}) at q0 or along the "
                            f"{amplitude:g} m motion; give one with --q0")
        note = "" if found.path_cond <= GOOD_COND else f" (none below {GOOD_COND:g}: the best)"
        return Configuration(found.q0, found.q0_deg,
                             f"q0 {found.what} (candidate {found.tried}), condition number "
                             f"{found.cond:.3g} at q0, {found.path_cond:.3g} at most along "
                             f"the {amplitude:g} m motion{note}")
    if len(q0_deg) != robot.n:
        raise UrdfError(f"{where}: --q0 has {len(q0_deg)} angles, the robot {robot.n} joints")
    deg = np.array(q0_deg, dtype=float)
    q = deg * (math.pi / 180.0)
    for j, angle in zip(robot.joints, q):
        if not j.limit.lower <= angle <= j.limit.upper:
            raise UrdfError(f"{where}: --q0 of joint '{j.name}' ({math.degrees(angle):g} deg) "
                            f"is outside its limits [{math.degrees(j.limit.lower):g}, "
                            f"{math.degrees(j.limit.upper):g}] deg")
    cond = ee_condition(robot, q)
    if not cond <= MAX_JACOBIAN_COND:
        shown = ", ".join(f"{a:.6g}" for a in deg)
        raise UrdfError(f"{where}: --q0 ({shown}) deg is singular: the end-effector "
                        f"Jacobian's condition number is {cond:.3g} (limit {MAX_JACOBIAN_COND:g});"
                        " give another with --q0")
    return Configuration(q, deg, f"q0 given (--q0), condition number {cond:.3g} at q0")


def unit_direction(direction) -> np.ndarray:
    """A ``--direction`` as the unit vector written (DECIMALS): one already a unit vector to
    DECIMALS is kept as it is, so that a printed direction replays to the same numbers."""
    d = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(d))
    if not norm > 0:
        raise UrdfError(f"--direction {','.join(f'{v:g}' for v in d)} is zero")
    if abs(norm - 1.0) > 10.0 ** -DECIMALS:
        d = d / norm
    return np.round(d, DECIMALS) + 0.0


def _direction(robot: Robot, q0: np.ndarray, target_com: np.ndarray,
               direction: np.ndarray | None) -> np.ndarray:
    if direction is not None:
        return unit_direction(direction)
    _, ee = robot.forward_kinematics(q0)
    u = ee.R @ np.asarray(target_com, float) + ee.p - robot.base.com
    return u / np.linalg.norm(u)


def trajectory_parameters(robot: Robot, q0: np.ndarray, target_com: np.ndarray,
                          direction: np.ndarray | None = None) -> dict[str, float]:
    """p0 and quat0 (the end-effector pose at q0) and u (``direction``, else the unit vector
    from the base CoM to the target CoM at t = 0, DESIGN §7), rounded to DECIMALS as DESIGN
    gives them."""
    _, ee = robot.forward_kinematics(q0)
    u = _direction(robot, q0, target_com, direction)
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
    configuration: Configuration


def arrange(robot: Robot, q0_deg: list[float] | None, target_com: np.ndarray, *,
            amplitude: float = CHAPTER_AMPLITUDE,
            direction: np.ndarray | None = None) -> Arranged:
    """q0 and what each robot FMU gets: the plant the robot, its limits and q0; the
    controllers the robot and the rest pose at q0; the trajectory the Table 4 motion's start
    pose and direction; a tree's controllers also q0, the rest pose of the joints off the
    end-effector's chain (``target_com``: the grasped body's CoM in the ee frame, the plant's;
    ``amplitude``: the largest the write stage tries, the motion the q0 search follows)."""
    configuration = initial_configuration(robot, q0_deg, amplitude=amplitude,
                                          direction=direction, target_com=target_com)
    q0 = configuration.q0
    params = robot.parameters()
    plant = {**params, **robot.limit_parameters(),
             **{f"q0[{k + 1}]": float(a) for k, a in enumerate(q0)}}
    controller = {**params, **_rest_pose(robot, q0)}
    if not robot.serial:  # the rest pose the joints off the ee's chain hold (DESIGN §18)
        controller.update({f"q0[{k + 1}]": float(a) for k, a in enumerate(q0)})
    trajectory = trajectory_parameters(robot, q0, target_com, direction)
    values = {"plant": plant, "controller": controller, "controller_gj": controller,
              "trajectory": trajectory}
    if robot.ee2_joint:
        values["trajectory2"] = _second_reference(robot, q0, trajectory)
    return Arranged(q0, values, configuration)


def _second_reference(robot: Robot, q0: np.ndarray,
                      trajectory: dict[str, float]) -> dict[str, float]:
    """The reference of the second end-effector (``--ee2``, DESIGN §18), as the parameters of
    the SSP's second trajectory instance: its pose at q0 (DECIMALS, as the first's), held (the
    Table 4 shape of amplitude A = 0); u the first motion's, for a run that sets an A."""
    ee2 = robot.ee2_pose(q0)
    out = {"A": 0.0, **{f"u[{k}]": trajectory[f"u[{k}]"] for k in (1, 2, 3)}}
    for name, values in (("p0", ee2.p), ("quat0", quaternion_wxyz(ee2.R))):
        for k, v in enumerate(values, start=1):
            out[f"{name}[{k}]"] = round(float(v), DECIMALS) + 0.0
    return out


def _rest_pose(robot: Robot, q0: np.ndarray) -> dict[str, float]:
    """The controllers' input start values: the plant's initial state (q0 at rest, the
    end-effector pose there) and the reference on it, as the binaries compute them for the
    chapter's robot, so that a controller run alone starts with zero error."""
    _, ee = robot.forward_kinematics(q0)
    quat = quaternion_wxyz(ee.R)
    out = {f"q[{k + 1}]": float(a) for k, a in enumerate(q0)}
    ports = [("ee.r", ee.p), ("ee.quat", quat), ("ref.r", ee.p), ("ref.quat", quat)]
    if robot.ee2_joint:  # the second end-effector's, as its task reads them (--ee2)
        ee2 = robot.ee2_pose(q0)
        quat2 = quaternion_wxyz(ee2.R)
        ports += [("ee2.r", ee2.p), ("ee2.quat", quat2), ("ref2.r", ee2.p), ("ref2.quat", quat2)]
    for port, values in ports:
        out.update({f"{port}[{k + 1}]": float(v) for k, v in enumerate(values)})
    return out
