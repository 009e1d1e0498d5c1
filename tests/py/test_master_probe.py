"""The master on small systems of the FMI layer's probe FMU (a first-order lag,
dx/dt = (k u - x)/tau, y = x + k u with y fed through from u), built in temporary dirs."""

from __future__ import annotations

import ctypes
import io
from pathlib import Path

import numpy as np
import pytest
from sspkit import Comp, ssd_text, write_ssp

from freefloat.cosim.master import Master, simulate
from freefloat.cosim.stepping.instances import FmuCalls
from freefloat.cosim.stepping.progress import Progress
from freefloat.report.plots import write_csv

IO = [("u", "input", "m"), ("x", "output", "m"), ("y", "output", "m")]



def _chain(tmp_path: Path, probe_fmu: Path, lt: str = "", **params) -> Path:
    """a.y -> b.u (feedthrough into b), b.x -> a.u (no feedthrough): no algebraic loop."""
    comps = [Comp("a", "fmi_probe.fmu", IO, params.get("a", {})),
             Comp("b", "fmi_probe.fmu", IO, params.get("b", {}))]
    ssd = ssd_text(comps, [("a", "y", "b", "u", ""), ("b", "x", "a", "u", lt)], stop=2.0)
    return write_ssp(tmp_path / "chain.ssp", ssd, {"fmi_probe.fmu": probe_fmu})


def test_values_are_consistent_at_every_communication_point(tmp_path: Path, probe_fmu: Path):
    ssp = _chain(tmp_path, probe_fmu, '<ssc:LinearTransformation factor="-0.5" offset="1"/>',
                 a={"k": 3.0, "tau": 0.2}, b={"k": 0.7, "tau": 0.3})
    d = simulate(ssp).data
    # y = x + k u with u taken at the same t_k (Gauss–Seidel, no delay), row 0 included:
    # b.u = a.y and a.u = -0.5 b.x + 1 (the LinearTransformation).
    np.testing.assert_allclose(d["b.y"] - d["b.x"], 0.7 * d["a.y"], rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(d["a.y"] - d["a.x"], 3.0 * (-0.5 * d["b.x"] + 1.0),
                               rtol=1e-13, atol=1e-15)
    assert d["a.y"][0] == pytest.approx(3.0)  # at t0: a.u = 1 from the initial propagation


def test_binding_override_and_exact_time_grid(tmp_path: Path, probe_fmu: Path):
    comps = [Comp("p", "fmi_probe.fmu", IO, {"tau": 0.4, "u": 0.25})]
    ssp = write_ssp(tmp_path / "one.ssp", ssd_text(comps, [], stop=3.0),
                    {"fmi_probe.fmu": probe_fmu})
    r = simulate(ssp, step=0.1, overrides=["p.k=4"])
    t = r.data["time"]
    # t_k = t0 + k h exactly; a running sum of 0.1 would not hit these (checked: it drifts).
    assert np.array_equal(t, np.arange(31) * 0.1) and not np.array_equal(t, np.cumsum(
        np.r_[0, np.full(30, 0.1)]))
    # exact lag for constant input: x = k u (1 - exp(-t/tau)), with k from --set, u and tau
    # from the inline .ssv values (rounding only: 1e-14)
    np.testing.assert_allclose(r.data["p.x"], 1.0 * (1 - np.exp(-t / 0.4)), rtol=1e-12,
                               atol=1e-14)
    assert r.parameters["p.k"] == 4.0 and r.parameters["p.tau"] == 0.4
    assert r.steps == 30 and r.stop == pytest.approx(3.0)


def _counting(calls: dict[str, int], original):
    """FmuCalls.of with each FMI function behind a ctypes callback that counts its calls: the
    C loop and the Python loop both call through it."""
    d, vr = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_uint)
    get_t = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, vr, ctypes.c_size_t, d)
    step_t = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                              ctypes.c_int)
    keep = []  # the callbacks must outlive the run

    def of(slave):
        real = original(slave)

        def count(kind, fn):
            def call(*args):
                calls[kind] += 1
                return fn(*args)
            return call
        c = FmuCalls(real.component, get_t(count("get", real.get_real)),
                     get_t(count("set", real.set_real)), step_t(count("step", real.do_step)))
        keep.append(c)
        return c
    return of


@pytest.mark.parametrize("loop", ["c", "python"])
def test_one_transfer_call_per_fmu_and_stage(tmp_path: Path, probe_fmu: Path, monkeypatch,
                                             loop: str):
    calls = {"get": 0, "set": 0, "step": 0}
    monkeypatch.setenv("FREEFLOAT_STEPPER", loop)
    monkeypatch.setattr(FmuCalls, "of", staticmethod(_counting(calls, FmuCalls.of)))
    with Master(_chain(tmp_path, probe_fmu)) as m:
        ops = m.schedule.describe()
        r = m.run(stop=1.0, step=0.01)
    assert m.loop == loop
    # a.x, b.x are final after doStep (level 0); a.u <- b.x, then a.y (level 1); b.u <- a.y,
    # then b.y (level 2). a.x feeds nothing: it is read with a.y, one get of a (and one update
    # of its outputs) fewer; b.x feeds a.u, set at stage 1, so b is read twice.
    assert ops == "get b[1]; set a[1]; get a[2]; set b[1]; get b[1]"
    points = r.steps + 2  # every communication point, plus the initialization-mode pass
    assert calls == {"get": 3 * points, "set": 2 * points, "step": 2 * r.steps}


def test_record_selection_progress_and_csv(tmp_path: Path, probe_fmu: Path):
    r = simulate(_chain(tmp_path, probe_fmu), record=["b.*", "a.x"], stop=0.5)
    assert r.data.dtype.names == ("time", "a.x", "b.x", "b.y")
    path = write_csv(r.data, tmp_path / "out" / "r.csv")
    assert path.read_text().splitlines()[0] == "time,a.x,b.x,b.y"
    back = np.loadtxt(path, delimiter=",", skiprows=1)
    for k, n in enumerate(r.data.dtype.names):  # 12 significant digits: 1e-11 relative
        np.testing.assert_allclose(back[:, k], r.data[n], rtol=1e-11, atol=1e-300)
    out = io.StringIO()
    bar = Progress(10, True, out)
    for k in range(1, 11):
        bar.update(k, k * 0.1)
    bar.close()
    assert "100.0%" in out.getvalue() and "t = 1.000 s" in out.getvalue()
    assert not Progress(10, None, io.StringIO()).enabled  # not a terminal: silent


def _ssv(params: list[tuple[str, str, str]]) -> str:
    """A .ssv with mm and s defined; params: (name, value, unit)."""
    body = "".join(f'<ssv:Parameter name="{n}"><ssv:Real value="{v}" unit="{u}"/>'
                   "</ssv:Parameter>" for n, v, u in params)
    return ('<?xml version="1.0" encoding="UTF-8"?><ssv:ParameterSet version="1.0" name="p" '
            'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
            'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon">'
            f"<ssv:Parameters>{body}</ssv:Parameters><ssv:Units>"
            '<ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit>'
            '<ssc:Unit name="ms"><ssc:BaseUnit s="1" factor="0.001"/></ssc:Unit>'
            "</ssv:Units></ssv:ParameterSet>")


def _bound(tmp_path: Path, probe_fmu: Path, ssv: str) -> Path:
    """One probe 'a' bound to resources/p.ssv (the binding follows the connectors)."""
    ssd = ssd_text([Comp("a", "fmi_probe.fmu", IO)], []).replace(
        "</ssd:Connectors>", "</ssd:Connectors><ssd:ParameterBindings><ssd:ParameterBinding "
        'source="resources/p.ssv"/></ssd:ParameterBindings>', 1)
    return write_ssp(tmp_path / "bound.ssp", ssd, {"fmi_probe.fmu": probe_fmu},
                     extra={"resources/p.ssv": ssv.encode()})


def test_ssv_values_are_converted_to_the_fmu_unit(tmp_path: Path, probe_fmu: Path):
    ssp = _bound(tmp_path, probe_fmu, _ssv([("x0", "500", "mm"), ("tau", "250", "ms")]))
    r = simulate(ssp, stop=0.1, step=0.01)
    assert r.parameters["a.x0"] == pytest.approx(0.5, rel=1e-15)
    assert r.parameters["a.tau"] == pytest.approx(0.25, rel=1e-15)
    assert r.data["a.x"][0] == pytest.approx(0.5, rel=1e-15)


def test_ssv_value_in_an_incompatible_unit_is_refused(tmp_path: Path, probe_fmu: Path):
    from freefloat.errors import UnitError
    ssp = _bound(tmp_path, probe_fmu, _ssv([("x0", "5", "ms")]))
    with pytest.raises(UnitError) as err:
        simulate(ssp)
    assert str(err.value) == ("unit mismatch: resources/p.ssv: parameter 'x0' is given in 'ms' "
                              "but 'a.x0' is in 'm'")
