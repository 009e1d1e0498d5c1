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

from freefloat.view.frames import REPLAY_RECORD, RunFrames, sample_run
from freefloat.view.page import write_replay
from freefloat.view.robot import RobotModel, TargetBody

__all__ = ["REPLAY_RECORD", "RobotModel", "RunFrames", "TargetBody", "sample_run",
           "write_replay"]
