"""OSP scenario files: libcosim's format read from JSON and YAML alike, every bad file refused
with one line naming the file, the event and what is wrong, before any FMU is loaded; the
shipped scenarios are valid; `freefloat run --scenario` end to end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from clikit import run_cli

from freefloat.cosim.changes.scenario import load_scenario
from freefloat.cosim.master import Master
from freefloat.errors import ScenarioError

ROOT = Path(__file__).resolve().parents[2]
PULSE = {"time": 0.5, "model": "plant", "variable": "base_wrench[1]", "action": "override",
         "value": 1.0}


@pytest.fixture(scope="module")
def master(ssp: Path):
    with Master(ssp, "Composite") as m:
        yield m


def _error(master: Master, doc: dict, stop: float | None = 1.0) -> str:
    with pytest.raises(ScenarioError) as err:
        master.initialize(stop=stop, scenario=doc)
    assert not master.initialized  # refused before anything was loaded
    return str(err.value)


def _event(**changes) -> dict:
    e = dict(PULSE, **changes)
    return {"events": [{k: v for k, v in e.items() if v is not None}]}


BAD = [
    (_event(model="plnt"), "scenario: event 1 (t=0.5 s, plnt.base_wrench[1]): no component "
     "'plnt' (components: {components})"),
    (_event(variable="base_wrench[7]"), "scenario: event 1 (t=0.5 s, plant.base_wrench[7]): "
     "component 'plant' (plant.fmu) has no variable 'base_wrench[7]' (did you mean "
     "'base_wrench[6]'?)"),
    (_event(action="push"), "scenario: event 1 (t=0.5 s, plant.base_wrench[1]): action 'push' "
     "is not one of override, bias, reset"),
    (_event(time=-0.1), "scenario: event 1 (t=-0.1 s, plant.base_wrench[1]): time -0.1 s is "
     "outside the run (0 to 1 s from its start)"),
    (_event(time=1.5), "scenario: event 1 (t=1.5 s, plant.base_wrench[1]): time 1.5 s is "
     "outside the run (0 to 1 s from its start)"),
    (_event(time="soon"), "scenario: event 1: time must be a number of seconds, not 'soon'"),
    (_event(time=None), "scenario: event 1: no 'time'"),
    (_event(value="ten"), "scenario: event 1 (t=0.5 s, plant.base_wrench[1]): value 'ten' is "
     "not a valid Real value for 'plant.base_wrench[1]'"),
    (_event(value=True), "scenario: event 1 (t=0.5 s, plant.base_wrench[1]): value True is "
     "not a valid Real value for 'plant.base_wrench[1]'"),
    (_event(model="adaptation", variable="law", value=1.5), "scenario: event 1 (t=0.5 s, "
     "adaptation.law): value 1.5 is not a valid Integer value for 'adaptation.law'"),
    (_event(model="adaptation", variable="projection", value=1), "scenario: event 1 (t=0.5 s, "
     "adaptation.projection): value 1 is not a valid Boolean value for "
     "'adaptation.projection'"),
    (_event(model="adaptation", variable="projection", action="bias", value=True),
     "scenario: event 1 (t=0.5 s, adaptation.projection): 'bias' does not apply to the "
     "Boolean variable 'adaptation.projection' (use override)"),
    (_event(model="controller", variable="k_null", value=5.0), "scenario: event 1 (t=0.5 s, "
     "controller.k_null): parameter 'k_null' of component 'controller' is fixed, not "
     "tunable: it can only be set before initialization"),
    (_event(variable="momentum[1]"), "scenario: event 1 (t=0.5 s, plant.momentum[1]): output "
     "'plant.momentum[1]' feeds no input: a modifier on it would change nothing"),
    (_event(variable="solver.steps", value=1), "scenario: event 1 (t=0.5 s, "
     "plant.solver.steps): 'plant.solver.steps' (causality 'local', variability 'discrete') "
     "cannot be changed; only inputs, tunable parameters and connected outputs can"),
    (_event(value=None), "scenario: event 1 (t=0.5 s, plant.base_wrench[1]): action "
     "'override' needs a 'value'"),
    (_event(model=None), "scenario: event 1: no 'model', and none in defaults"),
    ({"events": [dict(PULSE, valeu=1.0)]}, "scenario: event 1: unknown key 'valeu' (expected "
     "time, model, variable, action, value)"),
    ({"events": [PULSE], "stop": 2.0}, "scenario: unknown key 'stop' (expected description, "
     "defaults, events, end)"),
    ({"defaults": {"model": "plant", "time": 1}, "events": []}, "scenario: defaults: unknown "
     "key 'time' (expected model, variable, action)"),
    ({"events": {"time": 1}}, "scenario: 'events' must be a list of events"),
    ({"events": ["override"]}, "scenario: event 1 must be a mapping, not str"),
    ({"events": [PULSE], "end": 0}, "scenario: end must be > 0 s, not 0"),
]


@pytest.mark.parametrize("doc,message", BAD, ids=[m.split(": ", 2)[-1][:40] for _, m in BAD])
def test_bad_scenario_is_refused_before_the_run(master: Master, doc: dict, message: str):
    components = ", ".join(master.system.components)
    assert _error(master, doc) == message.replace("{components}", components)


def test_end_is_the_stop_time_unless_a_stop_is_given(master: Master):
    doc = {"events": [dict(PULSE, time=1.5)], "end": 2.0}
    assert "time 1.5 s is outside the run (0 to 1 s" in _error(master, doc, stop=1.0)
    master.initialize(scenario=doc, progress=False)  # end 2 s: the event is inside
    try:
        assert master.n * master.h == pytest.approx(2.0)
    finally:
        master.terminate()


def test_bad_files(master: Master, tmp_path: Path):
    (tmp_path / "bad.yml").write_text("events:\n  - time: 1\n    value: [1, 2\n")
    (tmp_path / "bad.json").write_text('{"events": [\n  {"time": 1,}\n]}\n')
    (tmp_path / "s.txt").write_text("{}")
    cases = {
        "bad.yml": f"{tmp_path / 'bad.yml'}: line 4: not valid YAML: expected ',' or ']', but "
                   "got '<stream end>'",
        "bad.json": f"{tmp_path / 'bad.json'}: line 2: not valid JSON: Expecting property "
                    "name enclosed in double quotes",
        "s.txt": f"{tmp_path / 's.txt'}: a scenario file is .json, .yml or .yaml",
        "missing.json": f"{tmp_path / 'missing.json'}: cannot read the scenario: No such file "
                        "or directory",
    }
    for name, message in cases.items():
        with pytest.raises(ScenarioError) as err:
            master.initialize(stop=1.0, scenario=tmp_path / name)
        assert str(err.value) == message
    (tmp_path / "ok.yml").write_text("events:\n  - {time: 0.5, model: plant, variable: "
                                     "'base_wrench[9]', action: reset}\n")
    with pytest.raises(ScenarioError, match=r"^ok.yml: event 1 \(t=0.5 s, plant.base_wrench"):
        master.initialize(stop=1.0, scenario=tmp_path / "ok.yml")  # messages name the file


def test_json_and_yaml_read_alike_with_libcosims_defaults(tmp_path: Path):
    # The shape of libcosim's own test data (tests/data/scenarios/scenario1.*), our names.
    doc = {"defaults": {"model": "plant", "variable": "base_wrench[1]", "action": "override"},
           "events": [{"time": 0.5, "variable": "base_wrench[2]", "action": "bias",
                       "value": 1.001},
                      {"time": 0.2, "value": -1.0}, {"time": 0.3, "action": "reset"}],
           "end": 1.0}
    (tmp_path / "s.json").write_text(json.dumps(doc))
    (tmp_path / "s.yaml").write_text(
        "---\ndefaults:\n  model: plant\n  variable: base_wrench[1]\n  action: override\n"
        "events:\n  - time: 0.5\n    variable: base_wrench[2]\n    action: bias\n"
        "    value: 1.001\n  - time: 0.2\n    value: -1.0\n  - time: 0.3\n    action: reset\n"
        "end: 1\n")
    a, b = load_scenario(tmp_path / "s.json"), load_scenario(tmp_path / "s.yaml")
    strip = [(e.time, e.model, e.variable, e.action, e.value) for e in a.events]
    assert strip == [(e.time, e.model, e.variable, e.action, e.value) for e in b.events]
    assert strip == [(0.5, "plant", "base_wrench[2]", "bias", 1.001),
                     (0.2, "plant", "base_wrench[1]", "override", -1.0),
                     (0.3, "plant", "base_wrench[1]", "reset", None)]
    assert a.end == b.end == 1.0


@pytest.mark.parametrize("name", ["thruster_pulse.yml", "ft_bias_step.json",
                                  "gain_change.yml"])
def test_shipped_scenarios_are_valid(master: Master, name: str):
    sc = load_scenario(ROOT / "scenarios" / name)
    assert sc.description and sc.end is not None and sc.events
    master.changes.schedule(sc, 0.0, 1e-3, round(sc.end / 1e-3))  # every event resolves
    assert len(master.changes.events) == len(sc.events)
    master.changes.schedule(None, 0.0, 1e-3, 1)


def test_cli_run_with_a_scenario(dist_dir: Path, tmp_path: Path):
    (tmp_path / "pulse.yml").write_text(
        "defaults: {model: plant, variable: 'base_wrench[2]'}\n"
        "events:\n  - {time: 0.02, action: override, value: 15}\n"
        "  - {time: 0.04, action: reset}\nend: 0.05\n")
    out = tmp_path / "out"
    cmd = ["run", str(dist_dir / "freefloat.ssp"),
           "--scenario", str(tmp_path / "pulse.yml"), "--record", "plant.momentum",
           "--format", "csv", "--plots", "--out", str(out), "--no-progress"]
    p = run_cli(cmd, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert "50 steps of 0.001 s to t = 0.05 s" in p.stdout  # end: the stop time
    assert str(out / "scenario.png") in p.stdout and (out / "scenario.png").is_file()
    d = np.genfromtxt(out / "result.csv", delimiter=",", names=True, deletechars="")
    assert np.all(d["plant.base_wrench[2]"][20:40] == 15) and d["plant.base_wrench[2]"][40] == 0
    # --stop wins over the scenario's end, and then the event at 0.04 s is outside the run
    p = run_cli(cmd + ["--stop", "0.03"], cwd=ROOT)
    assert p.returncode == 1
    assert p.stderr == ("freefloat: error: pulse.yml: event 2 (t=0.04 s, "
                        "plant.base_wrench[2]): time 0.04 s is outside the run (0 to 0.03 s "
                        "from its start)\n")
