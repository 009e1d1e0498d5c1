"""The name earlier versions of the guide imported (``from freefloat.sweep import sweep``).
Studies live in ``freefloat.study``; this module re-exports the sweep.

Once imported, this module is also the package's attribute ``freefloat.sweep`` (the import
system sets it, in place of the function that ``freefloat.__getattr__`` would give), so the
module runs a sweep when called: ``from freefloat import sweep; sweep(...)`` works whichever
of the two was imported first."""

import sys
import types

from freefloat.study.sweep import sweep

__all__ = ["sweep"]


class _Callable(types.ModuleType):
    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _Callable
