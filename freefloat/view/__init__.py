"""The 3D replay of runs (DESIGN §14): one self-contained replay.html per result directory.

What it owns: the robot model the scene is drawn from (robot.py: joint placements, axes, link
CoMs and optional visuals, read from a run's parameters or the plant FMU's start values; its
placements, inertias and forward kinematics are the robot reader's own formulas,
`freefloat.robot.geometry`, so that the page and the FMU set compute each number alike), the
sampling of recorded rows to a playback rate (frames.py), the scene description and the page
(page.py: three.js, shipped in vendor/ by build/setup.sh, inlined so the file needs no network),
and reading a result directory back (results.py).

What it may import: numpy, scipy, fmpy, pyarrow, `freefloat.errors` (its `ViewError`), the
geometry of `freefloat.robot`, the engine's results (`freefloat.cosim`) and the report's
helpers (`freefloat.report`). Never the studies, the
command line or the SSP generator (`freefloat.study`, `freefloat.cli`, `freefloat.sspgen`;
tests/py/test_layout.py): `freefloat view` and `--view` call into this package, not the other
way round.
"""

from importlib import import_module

#: The package's names -> the module that defines them, imported when first asked for (PEP
#: 562): `freefloat run` writes its parameters file with results.py and needs neither the
#: page nor the robot model (nor the robot reader they import).
_LAZY = {"REPLAY_RECORD": "freefloat.view.frames", "RunFrames": "freefloat.view.frames",
         "sample_run": "freefloat.view.frames", "write_replay": "freefloat.view.page",
         "RobotModel": "freefloat.view.robot", "TargetBody": "freefloat.view.robot"}

__all__ = ["REPLAY_RECORD", "RobotModel", "RunFrames", "TargetBody", "sample_run",
           "write_replay"]


def __getattr__(name: str) -> object:
    """A name of _LAZY, imported from its module the first time it is asked for."""
    if name not in _LAZY:
        raise AttributeError(f"module 'freefloat.view' has no attribute '{name}'")
    value = getattr(import_module(_LAZY[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
