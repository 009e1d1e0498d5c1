"""Reading and changing a run between its steps: the master's get, set, bias, reset and
modify, libcosim's manipulator actions (DESIGN §8) on the value transfer of modifiers.py."""

from __future__ import annotations

from typing import TYPE_CHECKING

from freefloat.errors import FreeFloatError

if TYPE_CHECKING:
    from freefloat.cosim.changes.modifiers import Changes
    from freefloat.cosim.loading.buffers import Buffers
    from freefloat.cosim.stepping.instances import Instances
    from freefloat.cosim.stepping.loop import Stepping


class BetweenSteps:
    """What a master offers between steps. It needs of the master: `changes`, `buffers`, the
    running `run_` with its `inst`, `time` and `_check_running`."""

    changes: Changes
    buffers: Buffers
    run_: Stepping | None
    inst: Instances | None
    time: float

    def _check_running(self, what: str) -> None:
        raise NotImplementedError

    def get(self, name: str) -> float | int | bool:
        """The value of 'component.variable' at the current communication point: an output
        as its producer gave it, a connected input as its consumer got it (after modifiers),
        any other variable as the FMU reports it."""
        self._check_running(f"get {name}")
        target = self.changes.target(name, f"get {name} at t={self.time:g} s", for_get=True)
        if target.kind == "output":
            return float(self.buffers.y[target.index])
        if target.kind == "input":
            return float(self.buffers.u[target.index])
        return self.inst.get_value(target.component, target.variable, self.time)

    def set(self, name: str, value: object) -> None:
        """`override`: the consumer(s) of 'component.variable' see value from the current
        communication point on, until reset; an unconnected input or a tunable parameter is
        set to it (before initialize: any parameter, as a start value)."""
        self.modify(name, "override", value)

    def bias(self, name: str, value: float) -> None:
        """The consumer(s) of 'component.variable' see the producer's value plus value."""
        self.modify(name, "bias", value)

    def reset(self, name: str) -> None:
        """Removes the modifier of 'component.variable': consumers see the producer's value
        again, an unconnected input or a parameter gets its start value back."""
        self.modify(name, "reset")

    def modify(self, name: str, action: str, value: object = None) -> None:
        """One libcosim action ('override', 'bias', 'reset') at the current communication
        point; the point is propagated again so that every consumer sees it at once."""
        if self.inst is not None:
            self._check_running(f"{action} {name}")
        self.changes.act(name, action, value)
        if self.inst is not None:
            try:
                self.run_.point(self.run_.k)
            except FreeFloatError as e:
                self.run_.failed = str(e)
                raise

