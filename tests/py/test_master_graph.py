"""The transfer schedule from declared direct feedthrough, and algebraic-loop detection."""

from __future__ import annotations

import numpy as np
import pytest

from freefloat.cosim.loading.graph import Link, build_schedule
from freefloat.cosim.loading.units import DIMENSIONLESS, Unit, compatible, conversion, equivalent
from freefloat.errors import AlgebraicLoopError

COMPS = ["plant", "controller", "adaptation", "trajectory"]


def _freefloat(adaptation_feedthrough: bool = False):
    """The wiring of DESIGN §5 reduced to one variable per port group."""
    outputs = {"plant": ["q", "ee.acc", "ft"], "controller": ["qdd", "s"],
               "adaptation": ["ahat"], "trajectory": ["ref"]}
    deps = {"plant": {"q": set(), "ee.acc": {"qdd_cmd"}, "ft": {"qdd_cmd"}},
            "controller": {"qdd": None, "s": None},  # None: undeclared = all inputs
            "adaptation": {"ahat": None if adaptation_feedthrough else set()},
            "trajectory": {"ref": set()}}
    links = [Link(("plant", "q"), ("controller", "q")),
             Link(("trajectory", "ref"), ("controller", "ref")),
             Link(("adaptation", "ahat"), ("controller", "ahat")),
             Link(("controller", "qdd"), ("plant", "qdd_cmd")),
             Link(("plant", "ee.acc"), ("adaptation", "acc")),
             Link(("plant", "ft"), ("adaptation", "ft")),
             Link(("controller", "s"), ("adaptation", "s"))]
    return outputs, deps, links


def test_freefloat_order_is_gauss_seidel_at_the_communication_point():
    s = build_schedule(COMPS, *_freefloat())
    # The controller sees this point's plant state and estimate; the plant's feedthrough
    # outputs (acceleration, F/T) are read after this point's command was set; the
    # adaptation's inputs, read by doStep only, go in last with one call.
    assert s.describe() == ("get plant[1]; get adaptation[1]; get trajectory[1]; "
                            "set controller[3]; get controller[2]; set plant[1]; get plant[2]; "
                            "set adaptation[3]")
    assert s.levels[("plant", "q")] == 0 and s.levels[("controller", "qdd")] == 1
    assert s.levels[("plant", "ft")] == 2


def test_every_connected_input_is_set_once_after_its_source_was_read():
    s = build_schedule(COMPS, *_freefloat())
    got, set_ = set(), []
    _, _, links = _freefloat()
    src = {l.dst: l.src for l in links}
    for op in s.ops:
        for v in op.variables:
            if op.kind == "get":
                got.add((op.component, v))
            else:
                assert src[(op.component, v)] in got
                set_.append((op.component, v))
    assert sorted(set_) == sorted(src)


def test_an_fmu_whose_early_outputs_can_wait_is_read_once():
    """The capture's wiring reduced: the trajectory feeds through from the target, which feeds
    through from the plant, so the controller's error (from ref.r, level 0) is level 1 and its
    command (from ref.twist, level 2) level 3. Nothing needs the error before stage 3 (the
    adaptation takes it with doStep): one get of the controller, at stage 3. Where a consumer
    needs the early output sooner (below), the two gets stay."""
    outputs = {"plant": ["q", "held"], "target": ["handle"], "trajectory": ["r", "twist"],
               "controller": ["e", "qdd"], "adaptation": ["ahat"]}
    deps = {"plant": {"q": set(), "held": set()}, "target": {"handle": {"held"}},
            "trajectory": {"r": set(), "twist": {"handle"}},
            "controller": {"e": {"ref.r", "q"}, "qdd": {"ref.r", "ref.twist", "q"}},
            "adaptation": {"ahat": set()}}
    links = [Link(("plant", "held"), ("target", "held")),
             Link(("target", "handle"), ("trajectory", "handle")),
             Link(("plant", "q"), ("controller", "q")),
             Link(("trajectory", "r"), ("controller", "ref.r")),
             Link(("trajectory", "twist"), ("controller", "ref.twist")),
             Link(("controller", "e"), ("adaptation", "e"))]
    comps = list(outputs)
    s = build_schedule(comps, outputs, deps, links)
    assert s.levels[("controller", "e")] == 1 and s.levels[("controller", "qdd")] == 3
    # Then the controller's inputs go in at stage 3, and the trajectory's ref.r, which only
    # they take, waits for its twist: one get of the trajectory and one set of the controller.
    assert s.describe() == ("get plant[2]; get adaptation[1]; set target[1]; get target[1]; "
                            "set trajectory[1]; get trajectory[2]; set controller[3]; "
                            "get controller[2]; set adaptation[1]")
    # The error feeding an input that the trajectory's level-2 output depends on: it must be
    # read at stage 1, before that input is set at stage 2.
    deps["trajectory"]["twist"] = {"handle", "e"}
    links.append(Link(("controller", "e"), ("trajectory", "e")))
    s = build_schedule(comps, outputs, deps, links)
    assert s.describe().count("get controller") == 2
    assert s.describe().index("get controller[1]") < s.describe().index("set trajectory[2]")


def test_reads_that_wait_give_the_same_values(freefloat_ssp, monkeypatch):
    """The capture (DESIGN §17) with its reads moved (one get of the controller and of the
    trajectory a point) and read at their levels: every recorded value bit for bit the same,
    through the grasp (near 10.47 s)."""
    from freefloat import simulate
    from freefloat.cosim.loading import graph
    from freefloat.cosim.master import Master
    from freefloat.report.capture import SCENARIO

    def run():
        with Master(freefloat_ssp, "Capture") as m:
            gets = m.schedule.describe().count("get controller")
        return gets, simulate(freefloat_ssp, "Capture", stop=11.0, scenario=str(SCENARIO),
                              progress=False)

    gets, moved = run()
    monkeypatch.setattr(graph, "_read_stages", lambda c, o, d, s, levels: dict(levels))
    gets_at_levels, at_levels = run()
    # At their levels the controller is read three times: after the plant (q, qd, ee.*), after
    # the trajectory's ref.r, ref.quat (they feed through from the plant's captured and ee.*,
    # the detumble's start) and after its ref.twist, ref.acc (from the target's handle, which
    # comes after the plant's held.*).
    assert (gets, gets_at_levels) == (1, 3)
    assert moved.data["plant.captured"][-1] == 1.0
    assert moved.data.dtype.names == at_levels.data.dtype.names
    for name in moved.data.dtype.names:
        assert np.array_equal(moved.data[name], at_levels.data[name]), name


def test_feedthrough_cycle_is_an_algebraic_loop_naming_its_path():
    with pytest.raises(AlgebraicLoopError) as err:
        build_schedule(COMPS, *_freefloat(adaptation_feedthrough=True))
    msg = str(err.value)
    assert "\n" not in msg
    for hop in ("plant.ee.acc -> adaptation.acc", "adaptation.ahat -> controller.ahat",
                "controller.qdd -> plant.qdd_cmd"):
        assert hop in msg


def test_self_loop_through_one_fmu():
    with pytest.raises(AlgebraicLoopError, match=r"a\.y -> a\.u"):
        build_schedule(["a"], {"a": ["y"]}, {"a": {"y": {"u"}}}, [Link(("a", "y"), ("a", "u"))])


def test_unconnected_inputs_do_not_create_levels():
    # y depends on u, but u is not connected: a constant, so y is final after doStep.
    s = build_schedule(["a", "b"], {"a": ["y"], "b": ["z"]}, {"a": {"y": {"u"}}, "b": {"z": set()}},
                       [Link(("a", "y"), ("b", "w"))])
    assert s.describe() == "get a[1]; get b[1]; set b[1]"


def test_unit_conversion_factors():
    mm = Unit("mm", (0, 1, 0, 0, 0, 0, 0, 0), 0.001)
    m = Unit("m", (0, 1, 0, 0, 0, 0, 0, 0))
    degc = Unit("degC", (0, 0, 0, 0, 1, 0, 0, 0), 1.0, 273.15)
    kelvin = Unit("K", (0, 0, 0, 0, 1, 0, 0, 0))
    assert conversion(mm, m) == (0.001, 0.0)
    f, o = conversion(degc, kelvin)
    assert f * 20.0 + o == pytest.approx(293.15, abs=1e-12)
    assert compatible(mm, m) and not equivalent(mm, m)
    assert not compatible(m, DIMENSIONLESS)
    assert not compatible(Unit("furlong", None), m)  # undefined: by name only
    assert compatible(Unit("furlong", None), Unit("furlong", None))
