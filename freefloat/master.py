"""The names earlier versions of the guide imported (``from freefloat.master import simulate,
Master``). The engine lives in ``freefloat.cosim``; this module re-exports its public names."""

from freefloat.cosim.master import Master, SimulationResult, simulate

__all__ = ["Master", "SimulationResult", "simulate"]
