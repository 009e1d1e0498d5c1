"""The C stepping loop (freefloat/_stepper.c) against the Python loop it replaces: the same
FMI calls with the same values, so bit-identical results, on the shipped archive's variants
and through scenario events and modifiers (where the master steps those points in Python)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from freefloat.cosim.master import Master, simulate
from freefloat.cosim.stepping import cloop as stepper

STOP = 0.3  # s: 300 macro steps; any difference in a call or a value shows within a few


def _run(monkeypatch, loop: str, *args, **kwargs):
    monkeypatch.setenv("FREEFLOAT_STEPPER", loop)
    with Master(*args, **kwargs) as m:
        r = m.run(stop=STOP, progress=False)
        assert m.loop == loop
    return r


@pytest.mark.parametrize("variant", ["NoAdaptation", "SystemStructure", "Composite",
                                     "CompositeFiltered"])
def test_c_loop_is_bit_identical_to_the_python_loop(freefloat_ssp: Path, monkeypatch,
                                                    variant: str):
    a = _run(monkeypatch, "python", freefloat_ssp, variant)
    b = _run(monkeypatch, "c", freefloat_ssp, variant)
    assert a.data.dtype == b.data.dtype and a.steps == b.steps == 300
    assert a.data.tobytes() == b.data.tobytes()


def test_scenario_through_both_loops_is_bit_identical(freefloat_ssp: Path, monkeypatch):
    """Events at 0.1 and 0.2 s, a bias active from 0.1 s to the end: the C loop runs up to each
    event and stops while a modifier acts."""
    scenario = {"events": [
        {"time": 0.1, "model": "plant", "variable": "base_wrench[1]", "action": "override",
         "value": 30.0},
        {"time": 0.2, "model": "plant", "variable": "base_wrench[1]", "action": "reset"},
        {"time": 0.15, "model": "plant", "variable": "ft.wrench[3]", "action": "bias",
         "value": -1.0}]}
    rows = []
    for loop in ("python", "c"):
        monkeypatch.setenv("FREEFLOAT_STEPPER", loop)
        rows.append(simulate(freefloat_ssp, "Composite", stop=STOP, scenario=scenario,
                             progress=False).data)
    assert rows[0].tobytes() == rows[1].tobytes()
    assert rows[0].dtype.names == rows[1].dtype.names and "sensor.true.ft.wrench[3]" in \
        rows[0].dtype.names  # the bias shows as a consumer column (it acted)


def test_step_by_step_with_the_c_loop_stops_where_asked(freefloat_ssp: Path, monkeypatch):
    monkeypatch.setenv("FREEFLOAT_STEPPER", "c")
    with Master(freefloat_ssp, "SystemStructure", record=["controller.e_p"]) as m:
        m.initialize(stop=STOP)
        assert m.step_until(0.1234) == pytest.approx(0.123)
        assert m.k == 123
        e = m.get("controller.e_p[1]")
        m.step_until(STOP)
        r = m.result()
    assert r.data["controller.e_p[1]"][123] == e and r.steps == 300
    assert np.all(np.isfinite(r.data["controller.e_p[1]"]))


def test_stale_extension_is_refused(monkeypatch):
    """A build of _stepper.c whose structures differ from stepping/cloop.py's ctypes mirror would
    read garbage: available() refuses it by name."""
    if stepper._stepper is None:
        pytest.fail("freefloat.cosim.stepping._stepper is not built: pip install -e . (setup.py)")
    real = stepper._stepper.layout()
    monkeypatch.setattr(stepper._stepper, "layout", lambda: {**real, "op": real["op"] + 8},
                        raising=False)
    with pytest.raises(ImportError, match="reinstall the package"):
        stepper.available()
