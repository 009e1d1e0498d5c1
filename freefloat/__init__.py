"""FreeFloat: adaptive operational-space control of a free-floating space robot.

The package holds the co-simulation master (on fmpy), the scenarios, analysis and plots.
The FMUs themselves are C++ and are built by ``make build`` into ``dist/``.
"""

from pathlib import Path

__version__ = "0.1.0"

#: Repository root when run from a checkout (where ``dist/`` is built).
REPO_ROOT = Path(__file__).resolve().parent.parent
DIST_DIR = REPO_ROOT / "dist"
