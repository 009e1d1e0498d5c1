"""FreeFloat: adaptive operational-space control of a free-floating space robot.

The package holds the co-simulation master (on fmpy), the scenarios, analysis and plots.
The FMUs themselves are C++ and are built by ``make build`` into ``dist/``.

``from freefloat import simulate, Master, sweep`` works, but the names are looked up when first
asked for (PEP 562), not when the package is imported: the build runs
``python3 -m freefloat.sspgen.writer`` with the system's Python before numpy and fmpy are
installed, and importing ``freefloat.errors`` or ``freefloat.sspgen`` must not import the
engine.
"""

from __future__ import annotations

from importlib import import_module
from pathlib import Path

__version__ = "0.1.0"

#: Repository root when run from a checkout (where ``dist/`` is built).
REPO_ROOT = Path(__file__).resolve().parent.parent
DIST_DIR = REPO_ROOT / "dist"

#: The public names of the engine and the studies -> the module that defines them.
_LAZY = {"simulate": "freefloat.cosim.master", "Master": "freefloat.cosim.master",
         "SimulationResult": "freefloat.cosim.master", "sweep": "freefloat.study.sweep"}

__all__ = ["DIST_DIR", "REPO_ROOT", "__version__", *_LAZY]


def __getattr__(name: str) -> object:
    """A name of _LAZY, imported from its module the first time it is asked for."""
    if name not in _LAZY:
        raise AttributeError(f"module 'freefloat' has no attribute '{name}'")
    value = getattr(import_module(_LAZY[name]), name)
    globals()[name] = value  # asked once: later lookups do not come here
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
