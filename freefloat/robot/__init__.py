"""Robots as data: a URDF file read as Pinocchio reads it, into the chain the FMUs model.

This sub-package owns the robot description: reading a URDF (:mod:`freefloat.robot.urdf`), the
chain from the root link (the base) to the end-effector link with fixed joints merged and
off-chain links frozen and lumped (:mod:`freefloat.robot.chain`), and the spatial helpers they
share (:mod:`freefloat.robot.spatial`); and the FMU set of a robot on the shipped binaries
(:mod:`freefloat.robot.fmu_writer`, :mod:`freefloat.robot.arrange`, :mod:`freefloat.robot.fmus`).
It may import the co-simulation engine (``freefloat.cosim``), the SSP generator
(``freefloat.sspgen``) and ``freefloat.errors``; it never imports the studies, the reports or
the command line (``freefloat.study``, ``freefloat.report``, ``freefloat.cli``).
"""

from freefloat.robot.chain import Body, Joint, Robot, read_robot

__all__ = ["Body", "Joint", "Robot", "read_robot"]
