"""One-line errors that name the place: the file and component, the variable, the FMI call
and the simulation time. Small hostile systems of the probe FMU, built in temporary dirs."""

from __future__ import annotations

from pathlib import Path

import pytest
from sspkit import Comp, ssd_text, write_ssp

from freefloat.cosim.master import simulate
from freefloat.errors import (
    AlgebraicLoopError,
    FmuCallError,
    FreeFloatError,
    ParameterError,
    SspError,
    UnitError,
)

IO = [("u", "input", "m"), ("x", "output", "m"), ("y", "output", "m")]


@pytest.fixture(autouse=True, params=["c", "python"])
def loop(request, monkeypatch) -> str:
    """Every error through both stepping loops: the C loop reports what failed and the master
    turns it into the same message as the Python loop's."""
    monkeypatch.setenv("FREEFLOAT_STEPPER", request.param)
    return request.param


def _ssp(tmp_path: Path, probe_fmu: Path, comps, conns, stop=2.0, fmus=None) -> Path:
    return write_ssp(tmp_path / "t.ssp", ssd_text(comps, conns, stop=stop),
                     fmus if fmus is not None else {"fmi_probe.fmu": probe_fmu})


def _one_line(err: pytest.ExceptionInfo) -> str:
    msg = str(err.value)
    assert "\n" not in msg and msg
    return msg


def test_algebraic_loop_is_reported(tmp_path: Path, probe_fmu: Path):
    # y feeds through from u in both: a.y -> b.u -> b.y -> a.u -> a.y
    comps = [Comp("a", "fmi_probe.fmu", IO), Comp("b", "fmi_probe.fmu", IO)]
    ssp = _ssp(tmp_path, probe_fmu, comps,
               [("a", "y", "b", "u", ""), ("b", "y", "a", "u", "")])
    with pytest.raises(AlgebraicLoopError) as err:
        simulate(ssp)
    msg = _one_line(err)
    assert "algebraic loop" in msg and "a.y -> b.u" in msg and "b.y -> a.u" in msg


def test_connector_unit_differs_from_the_fmu(tmp_path: Path, probe_fmu: Path):
    comps = [Comp("a", "fmi_probe.fmu", [("u", "input", "m"), ("y", "output", "mm")])]
    with pytest.raises(UnitError) as err:
        simulate(_ssp(tmp_path, probe_fmu, comps, []))
    assert _one_line(err) == ("unit mismatch: SystemStructure.ssd: connector 'a.y' has unit "
                              "'mm' but variable 'y' of fmi_probe.fmu has 'm'")


def test_missing_fmu_in_the_archive(tmp_path: Path, probe_fmu: Path):
    comps = [Comp("a", "fmi_probe.fmu", IO), Comp("b", "gone.fmu", IO)]
    with pytest.raises(SspError) as err:
        simulate(_ssp(tmp_path, probe_fmu, comps, [("a", "y", "b", "u", "")]))
    assert _one_line(err) == ("SystemStructure.ssd: component 'b': 'resources/gone.fmu' is not "
                              "in the archive t.ssp")


def test_unknown_variable_and_component_in_set(tmp_path: Path, probe_fmu: Path):
    ssp = _ssp(tmp_path, probe_fmu, [Comp("a", "fmi_probe.fmu", IO)], [])
    with pytest.raises(ParameterError) as err:
        simulate(ssp, overrides=["a.tua=1"])
    assert _one_line(err) == ("--set a.tua=1: component 'a' (fmi_probe.fmu) has no variable "
                              "'tua' (did you mean 'tau'?)")
    with pytest.raises(ParameterError, match=r"no component 'c' \(components: a\)"):
        simulate(ssp, overrides=["c.tau=1"])
    with pytest.raises(ParameterError, match="'a.y' .*cannot be set"):
        simulate(ssp, overrides=["a.y=1"])
    with pytest.raises(ParameterError, match="'fast' is not a valid Real value"):
        simulate(ssp, overrides=["a.tau=fast"])


def test_nan_from_an_fmu_names_component_variable_and_time(tmp_path: Path, probe_fmu: Path):
    # Exact lag with tau = 1e-320: exp(-h/tau) = 0 and x0 - k u = 1e308 + 1e308 = inf, so
    # the first step computes inf * 0 = NaN: x is NaN at the first point after t0.
    comps = [Comp("a", "fmi_probe.fmu", IO,
                  {"tau": 1e-320, "x0": 1e308, "k": -1.0, "u": 1e308})]
    with pytest.raises(FmuCallError) as err:
        simulate(_ssp(tmp_path, probe_fmu, comps, []), step=0.01)
    # The FMU itself refuses to hand out the NaN: fmi2Error at the get, its message naming
    # the output (the master read several outputs in that call: the FMU's message says which).
    msg = _one_line(err)
    assert msg.startswith("fmi2GetReal") and "component 'a' returned Error at t=0.01 s: " in msg
    assert "output 'x' (vr 9) is nan, not a finite number" in msg
    assert (err.value.instance, err.value.call, err.value.time) == ("a", "fmi2GetReal", 0.01)


def test_nan_is_blamed_on_the_fmu_that_returned_it(tmp_path: Path, probe_fmu: Path):
    # The same NaN in a.x (see above), now connected to b.u: b would refuse it as input with
    # fmi2Error, but the master stops at the get, before the value moves on.
    comps = [Comp("a", "fmi_probe.fmu", IO, {"tau": 1e-320, "x0": 1e308, "k": -1.0,
                                             "u": 1e308}),
             Comp("b", "fmi_probe.fmu", IO, {"k": 1e-300})]  # b.y stays finite at t0
    with pytest.raises(FmuCallError) as err:
        simulate(_ssp(tmp_path, probe_fmu, comps, [("a", "x", "b", "u", "")]), step=0.01)
    msg = _one_line(err)
    assert msg.startswith("fmi2GetReal") and "component 'a' returned Error at t=0.01 s: " in msg
    assert "output 'x' (vr 9) is nan, not a finite number" in msg


def test_overflow_mid_run(tmp_path: Path, probe_fmu: Path):
    # a.x rises as 1e308 (1 - exp(-t)); b.x stays at 1.5e308 (tau = 1e300), so
    # b.y = b.x + a.x passes the largest double (1.798e308) once 1 - exp(-t) > 0.298, i.e.
    # after t = 0.353 s: first at the point 0.36 s. (a.y = a.x + 1e308 overflows later.)
    comps = [Comp("a", "fmi_probe.fmu", IO, {"tau": 1.0, "k": 1.0, "u": 1e308}),
             Comp("b", "fmi_probe.fmu", [("u", "input", "m"), ("y", "output", "m")],
                  {"tau": 1e300, "x0": 1.5e308, "k": 1.0})]
    ssp = _ssp(tmp_path, probe_fmu, comps, [("a", "x", "b", "u", "")], stop=3.0)
    with pytest.raises(FmuCallError) as err:
        simulate(ssp, step=0.01)
    # b's x and y are read in one get (x, which nothing takes, waits for y: DESIGN §8), so the
    # call names no single variable; the FMU's message names it.
    assert _one_line(err).startswith("fmi2GetReal: component 'b' returned Error at t=0.36 s: ")
    assert "output 'y' (vr 10) is inf, not a finite number" in str(err.value)


def test_fmi2_error_mid_run_names_the_refused_variable(tmp_path: Path, probe_fmu: Path):
    # a.x = 1e299 (1 - exp(-t/5)); times 1e10 it exceeds the largest double once
    # 1 - exp(-t/5) > 0.1798, i.e. after t = 0.991 s: at the point 1 s the layer refuses the
    # input inf with fmi2Error and says which variable.
    # (b.k = 1e-300 keeps b's own outputs far from overflow.)
    comps = [Comp("a", "fmi_probe.fmu", IO, {"tau": 5.0, "k": 1.0, "u": 1e299}),
             Comp("b", "fmi_probe.fmu", IO, {"k": 1e-300})]
    ssp = _ssp(tmp_path, probe_fmu, comps,
               [("a", "x", "b", "u", '<ssc:LinearTransformation factor="1e10"/>')], stop=3.0)
    with pytest.raises(FmuCallError) as err:
        simulate(ssp, step=0.01)
    msg = _one_line(err)
    assert msg.startswith("fmi2SetReal (u): component 'b' returned Error at t=1 s: ")
    assert "'u' is not a finite number" in msg
    assert (err.value.call, err.value.variable, err.value.status) == ("fmi2SetReal", "u", 3)


@pytest.mark.parametrize("param, status", [("discard_after", "Discard"),
                                           ("fatal_after", "Fatal")])
def test_failing_step_names_call_component_and_time(tmp_path: Path, probe_fmu: Path, param, status):
    comps = [Comp("a", "fmi_probe.fmu", IO), Comp("b", "fmi_probe.fmu", IO, {param: 0.505})]
    ssp = _ssp(tmp_path, probe_fmu, comps, [("a", "x", "b", "u", "")])
    with pytest.raises(FmuCallError) as err:
        simulate(ssp, step=0.01)
    assert _one_line(err).startswith(f"fmi2DoStep: component 'b' returned {status} at t=0.5 s")


def test_initialization_error_names_the_parameter(tmp_path: Path, probe_fmu: Path):
    comps = [Comp("a", "fmi_probe.fmu", IO, {"tau": -1.0})]
    with pytest.raises(FmuCallError) as err:
        simulate(_ssp(tmp_path, probe_fmu, comps, []))
    msg = _one_line(err)  # the layer checks parameters on the first get or at exit
    assert msg.startswith("fmi2") and "component 'a' returned Error at t=0 s: " in msg
    assert "tau = -1" in msg
    with pytest.raises(FmuCallError) as err:  # the time is the run's, not the SSD's start
        simulate(_ssp(tmp_path, probe_fmu, comps, []), start=0.5, step=0.01)
    assert "component 'a' returned Error at t=0.5 s: " in _one_line(err)


def test_inconsistent_wiring_is_refused(tmp_path: Path, probe_fmu: Path):
    comps = [Comp("a", "fmi_probe.fmu", IO), Comp("b", "fmi_probe.fmu", IO)]
    twice = _ssp(tmp_path, probe_fmu, comps, [("a", "x", "b", "u", ""), ("a", "y", "b", "u", "")])
    with pytest.raises(SspError, match=r"input b.u is connected twice \(from a.x and a.y\)"):
        simulate(twice)
    outs = _ssp(tmp_path, probe_fmu, comps, [("a", "x", "b", "y", "")])
    with pytest.raises(SspError, match="does not join an output to an input"):
        simulate(outs)
    kind = [Comp("a", "fmi_probe.fmu", [("x", "input", "m")])]
    with pytest.raises(SspError, match="'a.x' is of kind 'input' but .* causality is 'output'"):
        simulate(_ssp(tmp_path, probe_fmu, kind, []))


def test_bad_time_grid(tmp_path: Path, probe_fmu: Path):
    ssp = _ssp(tmp_path, probe_fmu, [Comp("a", "fmi_probe.fmu", IO)], [])
    with pytest.raises(SspError, match="not start time 0.0 plus a positive whole number"):
        simulate(ssp, stop=1.0, step=0.3)
    with pytest.raises(FreeFloatError, match="no variant 'Other.ssd'"):
        simulate(ssp, "Other")
    work = tmp_path / "work"  # a system beside the extraction directory is not a variant
    work.mkdir()
    (work / "Outside.ssd").write_text(ssd_text([Comp("a", "fmi_probe.fmu", IO)], []))
    with pytest.raises(FreeFloatError, match=r"no variant '\.\./Outside.ssd' \(available: "
                                             r"SystemStructure\)"):
        simulate(ssp, "../Outside", workdir=work)
