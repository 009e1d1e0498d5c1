"""Where the README shows it: ``from freefloat.sweep import sweep``. Studies live in
``freefloat.study``; this module re-exports the sweep."""

from freefloat.study.sweep import sweep

__all__ = ["sweep"]
