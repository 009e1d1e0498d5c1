"""Exceptions of the package. Every message is one line that names the place of the problem.

Imports nothing: the SSP generator (freefloat.sspgen), which the build runs with the system's
Python before .venv exists, raises its errors from here too."""

from __future__ import annotations


class FreeFloatError(Exception):
    """Base class: a problem a user can act on (bad input, bad file, failing FMU)."""


class ArchiveError(FreeFloatError):
    """An archive (.ssp, .fmu) is malformed or hostile; nothing of it was extracted."""


class SspError(FreeFloatError):
    """An SSP file is invalid, inconsistent with its FMUs, or uses what the master lacks."""


class UnitError(SspError):
    """Two connected ends, or a connector and its FMU variable, have incompatible units."""


class ReplaceError(SspError):
    """A user's FMU cannot take a component's place (--replace): the FMU itself (platform,
    FMI version or kind) or its ports. `check` is the compatibility table, where one was made.
    """

    def __init__(self, message: str, check: object = None) -> None:
        super().__init__(message)
        self.check = check


class AlgebraicLoopError(SspError):
    """The direct-feedthrough dependencies of the connected FMUs contain a cycle."""


class ParameterError(FreeFloatError):
    """A parameter binding or a --set override names an unknown or non-settable variable."""


class OutputError(FreeFloatError):
    """The output directory cannot be used: a file is in its place, or it is not writable."""


class RunSizeError(FreeFloatError):
    """Start, stop and step give more communication points than a run can hold."""


class ScenarioError(FreeFloatError):
    """A scenario (file, dict or step-by-step call) names an unknown model, variable or action,
    a time outside the run, a value of the wrong type, or a change the FMU does not allow."""


class FmuCallError(FreeFloatError):
    """An FMU call failed or an FMU produced a non-finite value during a simulation.

    Attributes name the FMI function, the component (instance name), the variable when one
    is known, and the simulation time of the communication point.
    """

    def __init__(self, message: str, *, call: str, instance: str, time: float,
                 variable: str | None = None, status: int | None = None) -> None:
        super().__init__(message)
        self.call = call
        self.instance = instance
        self.time = time
        self.variable = variable
        self.status = status


class StudyError(FreeFloatError):
    """A study file is malformed or names what the archive does not have."""


class UrdfError(FreeFloatError):
    """A URDF file cannot be read as a free-floating robot: not URDF, a malformed or
    non-physical element, or a chain FreeFloat does not model (the message names the joint or
    link)."""


class ViewError(FreeFloatError):
    """A replay cannot be made: what is missing, and where."""


class IsolationError(FmuCallError):
    """An FMU running in a process of its own (--isolate) crashed, or hung beyond the timeout;
    its process is gone and the Python process lives on. `result` is the run up to the last
    communication point, where the master could collect it (None before the first)."""

    result: object = None


class GenerateError(FreeFloatError):
    """The SSP generator (freefloat.sspgen.system, writer): a table or FMU that cannot make a
    consistent system; the message names the place."""


class PackageError(FreeFloatError):
    """The SSP packager (freefloat.sspgen.package): sources and FMUs that do not make a
    consistent archive; the message names the file."""
