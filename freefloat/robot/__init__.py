"""Robots as data: a URDF file read as Pinocchio reads it, into the chain the FMUs model, and
the FMU set of that robot on the shipped binaries.

A URDF's way is a pipeline (:mod:`freefloat.robot.pipeline`, :func:`write_fmus`), each stage
one module entered once: read (:mod:`~freefloat.robot.read`, the file's links and joints) →
tree (:mod:`~freefloat.robot.tree`, the tree from the root link, every revolute branch
active, its joints numbered as Pinocchio numbers them, fixed joints merged, ``--freeze``
branches frozen and lumped; DESIGN §18) → mount
(:mod:`~freefloat.robot.mount`, the arm on its satellite) → arrange
(:mod:`~freefloat.robot.arrange`, q0 and every FMU's start values) → write
(:mod:`~freefloat.robot.write`, the FMUs and the SSP). What the stages share: the robot's types
(:mod:`~freefloat.robot.model`), the one geometry of the package (:mod:`~freefloat.robot.geometry`:
rotations, placements, quaternions, inertias, forward kinematics; the replay and the command
line compute with it too) and the FMU file format (:mod:`~freefloat.robot.fmu_writer`).
It may import the co-simulation engine (``freefloat.cosim``), the SSP generator
(``freefloat.sspgen``) and ``freefloat.errors``; it never imports the studies, the reports or
the command line (``freefloat.study``, ``freefloat.report``, ``freefloat.cli``).
"""

from freefloat.robot.model import Body, Joint, Robot
from freefloat.robot.mount import Satellite
from freefloat.robot.pipeline import read_robot, write_fmus

__all__ = ["Body", "Joint", "Robot", "Satellite", "read_robot", "write_fmus"]
