"""A user's FMU in place of a component (--replace, DESIGN §16, docs/own-fmu.md): the
example C controller and a pythonfmu controller run where the variant needs only what they
give and are refused, before any binary is loaded, where it needs more or a port does not fit;
the check's table; the RMS of a controller without e_p."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from clikit import run_cli

from freefloat.cosim.loading.archive import SspArchive
from freefloat.cosim.loading.pipeline import bind_variant, check_replacements, read_variant
from freefloat.cosim.loading.replace import group
from freefloat.cosim.master import Master, simulate
from freefloat.errors import ReplaceError
from freefloat.report.analysis import columns, rms_position_error

# A controller as a pythonfmu user writes one: qdd_cmd only, no units declared, and one
# parameter whose name the archive's controller_gains set binds (k_null, 10 1/s there).
PY_CONTROLLER = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class QddOnly(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k_null = 0.5
        self.q, self.qd, self.qdd = [0.0] * 7, [0.0] * 7, [0.0] * 7
        for i in range(7):
            for arr, name, c in ((self.q, "q", Fmi2Causality.input),
                                 (self.qd, "qd", Fmi2Causality.input),
                                 (self.qdd, "qdd_cmd", Fmi2Causality.output)):
                self.register_variable(Real(f"{name}[{i + 1}]", causality=c,
                                            getter=lambda a=arr, i=i: a[i],
                                            setter=lambda v, a=arr, i=i: a.__setitem__(i, v)))
        self.register_variable(Real("k_null", causality=Fmi2Causality.parameter,
                                    variability="tunable"))
        self.bias = 0.25  # an input the archive has no connection for
        self.register_variable(Real("bias", causality=Fmi2Causality.input))

    def do_step(self, t, dt):
        for i in range(7):
            self.qdd[i] = -self.k_null * self.qd[i] + self.bias
        return True
'''


@pytest.fixture(scope="module")
def py_fmu(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("pythonfmu")
    (folder / "QddOnly.py").write_text(PY_CONTROLLER)
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(folder / "QddOnly.py"),
                    "-d", str(folder)], check=True, capture_output=True)
    return folder / "QddOnly.fmu"


def rewritten(fmu: Path, out: Path, edit=None, rename: dict[str, str] | None = None,
              binary: bytes | None = None) -> Path:
    """A copy of an FMU with its modelDescription.xml edited, entries renamed and the shared
    library's bytes replaced by `binary`."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "modelDescription.xml" and edit is not None:
                data = edit(data.decode()).encode()
            if info.filename.endswith(".so") and binary is not None:
                data = binary
            dst.writestr((rename or {}).get(info.filename, info.filename), data)
    return out


def _law(spec) -> str | None:
    values = [p.value for p in spec.components["adaptation"].parameters if p.name == "law"]
    return values[-1] if values else None


def test_example_controller_runs_its_law_in_noadaptation(freefloat_ssp, example_fmu):
    """qdd_cmd[k] = -Kp (q[k-1] - q_goal) - Kd qd[k-1]: the FMU steps on the inputs of the
    step's start; q_goal = q[0] + q_offset. Exact arithmetic of the same doubles in C and
    numpy up to the order of two products and a sum: 1e-12 relative."""
    r = simulate(freefloat_ssp, "NoAdaptation", stop=0.2, replace={"controller": example_fmu},
                 overrides=["controller.q_offset[2]=0.2", "controller.Kp=16"],
                 record=["plant.q", "plant.qd", "controller.qdd_cmd"])
    q, qd = columns(r.data, "plant.q", 7), columns(r.data, "plant.qd", 7)
    qdd = columns(r.data, "controller.qdd_cmd", 7)
    goal = q[0] + np.array([0, 0.2, 0, 0, 0, 0, 0])
    expected = -16.0 * (q[:-1] - goal) - 10.0 * qd[:-1]
    assert np.allclose(qdd[1:], expected, rtol=1e-12, atol=1e-12)
    # The plant follows: q2 - q2(0) = 0.2 (1 - 4/3 e^-2t + 1/3 e^-8t) for Kp = 16, Kd = 10
    # (poles -2, -8), other joints still. The command holds its value over a step and comes a
    # step late: O(h (|-2| + |-8|)) = 1 % of the continuous response.
    t = r.data["time"][-1]
    assert q[-1, 1] - q[0, 1] == pytest.approx(
        0.2 * (1 - 4 / 3 * math.exp(-2 * t) + 1 / 3 * math.exp(-8 * t)), rel=1e-2)
    assert np.abs(q[:, 0] - q[0, 0]).max() == 0.0
    assert r.parameters["controller.Kp"] == 16.0


def test_example_runs_in_every_variant_that_needs_only_what_it_gives(freefloat_ssp,
                                                                     example_fmu):
    """It gives qdd_cmd only: the variants it fits are those whose adaptation reads none of
    the controller's other outputs (law 0), read here from the variants' parameter sets."""
    with SspArchive(freefloat_ssp) as archive:
        idle = [v for v in archive.variants() if _law(read_variant(archive, v)) == "0"]
    check, fit = check_replacements(freefloat_ssp, "NoAdaptation", {"controller": example_fmu})
    assert fit == idle == ["CaptureNoAdaptation", "NoAdaptation"]
    assert not check.errors
    for variant in fit:
        r = simulate(freefloat_ssp, variant, stop=0.05, replace={"controller": example_fmu})
        assert r.steps == 50 and np.isfinite(r.data["plant.q[1]"]).all()


def test_pythonfmu_controller_runs_in_noadaptation_refused_in_composite(freefloat_ssp, py_fmu):
    with Master(freefloat_ssp, "NoAdaptation", replace={"controller": py_fmu}) as m:
        r = m.run(stop=0.05)
        assumed = [row.port for row in m.check.rows if row.status == "assumed"]
        free = [(row.port, row.detail) for row in m.check.rows if row.status == "free"]
    assert "q[1]" in assumed and "qdd_cmd[7]" in assumed  # no units declared: the connectors'
    assert free == [("bias", "unconnected, start 0.25")]
    # Its law on the recorded values: the free input at its start, k_null the archive's 10.
    qdd, qd = columns(r.data, "controller.qdd_cmd", 7), columns(r.data, "plant.qd", 7)
    assert np.allclose(qdd[1:], -10.0 * qd[:-1] + 0.25, rtol=1e-12, atol=1e-12)
    assert r.parameters["controller.k_null"] == 10.0  # the archive's set, not the FMU's 0.5
    with pytest.raises(ReplaceError) as e:
        Master(freefloat_ssp, "Composite", replace={"controller": py_fmu})
    msg = str(e.value)
    assert "\n" not in msg
    assert re.search(r"adaptation\.eta\[1\.\.6\].*would have no producer", msg), msg
    assert "variants that can run with it: CaptureNoAdaptation, NoAdaptation" in msg


@pytest.mark.parametrize("edit, problem", [
    (lambda x: x.replace('unit="rad/s2" start="0"', 'unit="rad/s" start="0"'),
     r"qdd_cmd\[1\.\.7\]: unit 'rad/s' where the variant has 'rad/s2'"),
    (lambda x: x.replace('name="qd[1]" valueReference="7" causality="input"',
                         'name="qd[1]" valueReference="7" causality="local" initial="exact"'),
     r"qd\[1\]: causality 'local' where the variant needs input"),
])
def test_a_port_that_does_not_fit_is_refused_before_any_binary_is_loaded(
        freefloat_ssp, example_fmu, tmp_path, edit, problem):
    """The binary is replaced by bytes no loader accepts: the refusal is the port's."""
    broken = rewritten(example_fmu, tmp_path / "bad.fmu", edit, binary=b"no shared library")
    with pytest.raises(ReplaceError, match=problem):
        Master(freefloat_ssp, "NoAdaptation", replace={"controller": broken})


def test_a_unit_of_another_scale_is_converted(freefloat_ssp, example_fmu, tmp_path):
    """qdd_cmd declared in deg/s2 (rad 1, factor pi/180): the connection to the plant's rad/s2
    input gets the SSP unit conversion, factor pi/180."""
    def deg(x: str) -> str:
        x = x.replace('unit="rad/s2" start="0"', 'unit="deg/s2" start="0"')
        return x.replace("<UnitDefinitions>", '<UnitDefinitions>\n    <Unit name="deg/s2">'
                         f'<BaseUnit rad="1" s="-2" factor="{math.pi / 180!r}"/></Unit>')
    fmu = rewritten(example_fmu, tmp_path / "deg.fmu", deg)
    with SspArchive(freefloat_ssp) as archive:
        system = bind_variant(archive, "NoAdaptation", replace={"controller": fmu})
    t = next(t for t in system.transfers if t.src == ("controller", "qdd_cmd[3]"))
    assert t.dst == ("plant", "qdd_cmd[3]") and t.factor == pytest.approx(math.pi / 180, 1e-15)
    check, _ = check_replacements(freefloat_ssp, "NoAdaptation", {"controller": fmu})
    assert {r.status for r in check.rows if r.port.startswith("qdd_cmd")} == {"converted"}


@pytest.mark.parametrize("kind", ["win64 only", "model exchange"])
def test_an_fmu_the_master_cannot_run_is_refused_with_the_reason(freefloat_ssp, example_fmu,
                                                                  tmp_path, kind):
    if kind == "win64 only":
        fmu = rewritten(example_fmu, tmp_path / "w.fmu", rename={
            "binaries/linux64/joint_pd.so": "binaries/win64/joint_pd.dll"})
        reason = "binaries for win64 only, none for linux64"
    else:
        fmu = rewritten(example_fmu, tmp_path / "me.fmu", lambda x: re.sub(
            r"<CoSimulation[^>]*/>", '<ModelExchange modelIdentifier="joint_pd"/>', x))
        reason = "a Model Exchange FMU only"
    with pytest.raises(ReplaceError, match=reason):
        Master(freefloat_ssp, "NoAdaptation", replace={"controller": fmu})


def test_check_prints_the_table(freefloat_ssp, example_fmu):
    bad = run_cli(["check", freefloat_ssp, "--variant", "Composite",
                   "--replace", f"controller={example_fmu}"])
    assert bad.returncode == 1
    assert re.search(r"^controller\s+eta\[1\.\.3\]\s+adaptation\.eta\[1\.\.3\]\s+output\s+m/s"
                     r"\s+error", bad.stdout, re.M), bad.stdout
    assert re.search(r"^controller\s+q\[1\.\.7\]\s+plant\.q\[1\.\.7\]\s+input\s+rad\s+ok$",
                     bad.stdout, re.M)
    assert "variants that can run with it: CaptureNoAdaptation, NoAdaptation" in bad.stdout
    assert bad.stderr.count("\n") == 1 and "eta" in bad.stderr
    good = run_cli(["check", freefloat_ssp, "--variant", "NoAdaptation",
                    "--replace", f"controller={example_fmu}"])
    assert good.returncode == 0 and "compatible" in good.stdout and "idle" in good.stdout


def test_rms_from_reference_and_position_equals_that_of_e_p(table4_run):
    """Our controller's e_p is ref.r - ee.r at the same point (DESIGN §5): the RMS without the
    e_p columns (a user's controller) is the same number."""
    data = table4_run("composite").data
    without = data[[n for n in data.dtype.names if not n.startswith("controller.e_p")]]
    assert rms_position_error(without) == pytest.approx(rms_position_error(data), rel=1e-12)


def test_run_prints_the_rms_of_a_controller_without_e_p(freefloat_ssp, example_fmu, tmp_path):
    r = run_cli(["run", freefloat_ssp, "--variant", "NoAdaptation", "--stop", "0.05",
                 "--replace", f"controller={example_fmu}", "--format", "csv", "--plots",
                 "--out", tmp_path, "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert "position RMS error (eq. 28, from trajectory.ref.r - plant.ee.r)" in r.stdout
    assert "notice: NoAdaptation: controller.eta[1..6]: idle" in r.stderr
    assert (tmp_path / "result.csv").is_file()
    assert (tmp_path / "error.png").is_file()  # |e_p| from the positions, no e_o line


def test_a_study_checks_its_replacements_before_anything_runs(freefloat_ssp, example_fmu,
                                                              tmp_path):
    from freefloat.errors import StudyError
    from freefloat.study.spec import check_study, load_study

    def study(extra: str) -> Path:
        path = tmp_path / "study.toml"
        path.write_text(f'ssp = "{freefloat_ssp}"\nvariants = ["NoAdaptation", "Composite"]\n'
                        f"stop = 0.01\nstep = 0.001\nsamples = 1\nseed = 1\n{extra}")
        return path

    with pytest.raises(StudyError, match=r"\[replace\.Bogus\]: 'Bogus' is not one of the "
                                         "variants"):
        load_study(study('[replace.Bogus]\ncontroller = "x.fmu"\n'))
    st = load_study(study(f'isolate = true\n[replace]\ncontroller = "{example_fmu}"\n'))
    assert st.run_options("Composite")["replace"] == {"controller": str(example_fmu)}
    with pytest.raises(StudyError, match=r"variants: Composite: adaptation\.s\[1\.\.6\].*would "
                                         r"have no producer.*can run with it: "
                                         r"CaptureNoAdaptation, NoAdaptation"):
        check_study(st)
    ok = load_study(study(f'isolate = "replaced"\n[replace.NoAdaptation]\n'
                          f'controller = "{example_fmu}"\n'))
    check_study(ok)  # Composite keeps its own controller
    assert ok.run_options("Composite")["replace"] is None


def test_the_archives_own_controller_as_a_replacement_changes_nothing(freefloat_ssp, dist_fmu):
    """Every port matches itself (all rows ok, the bound sets all apply; the plant's inputs
    that the archive leaves unconnected listed) and the variants of Table 4's laws give
    bit-identical records with the archive's own controller and plant as replacements."""
    from freefloat.report.table4 import RECORD as TABLE4_RECORD
    from freefloat.report.table4 import VARIANTS as TABLE4_VARIANTS

    own = {"controller": dist_fmu("controller"), "plant": dist_fmu("plant")}  # two at once
    check, fit = check_replacements(freefloat_ssp, "Composite", own)
    assert {r.status for r in check.rows if r.status != "free"} == {"ok"} and len(fit) >= 4
    free = {f"{r.component}.{r.port}" for r in group(check.rows, by_unit=False)
            if r.status == "free"}
    # the archive leaves them; the capture's inputs are wired in the Capture variants only,
    # the controller's second end-effector's (DESIGN §18, --ee2) in none: this system has none
    assert free == {"plant.tau[1..7]", "plant.base_wrench[1..6]", "plant.grasp",
                    "plant.handle.r[1..3]", "plant.handle.quat[1]", "plant.handle.quat[2..4]",
                    "plant.handle.twist[1..6]", "controller.ee2.r[1..3]", "controller.ee2.quat[1]",
                    "controller.ee2.quat[2..4]", "controller.ee2.twist[1..6]",
                    "controller.ref2.r[1..3]", "controller.ref2.quat[1]",
                    "controller.ref2.quat[2..4]", "controller.ref2.twist[1..6]",
                    "controller.ref2.acc[1..6]"}
    assert len(re.findall(r"(\d+) of \1 bound values apply", check.table())) == 2
    for variant in TABLE4_VARIANTS.values():
        kw = dict(stop=0.1, record=TABLE4_RECORD)
        mine = simulate(freefloat_ssp, variant, replace=own, **kw)
        assert mine.data.tobytes() == simulate(freefloat_ssp, variant, **kw).data.tobytes()


def test_a_hostile_fmu_is_refused_before_anything_is_written(freefloat_ssp, tmp_path):
    """A user's FMU goes through the archive's checks (archive.safe_extract)."""
    from freefloat.errors import ArchiveError

    evil = tmp_path / "evil.fmu"
    with zipfile.ZipFile(evil, "w") as z:
        z.writestr("modelDescription.xml", "<fmiModelDescription/>")
        z.writestr("../outside.txt", "x")
    with pytest.raises(ArchiveError, match=r"entry '\.\./outside\.txt' leaves the extraction"):
        Master(freefloat_ssp, "NoAdaptation", replace={"controller": evil})
    assert not (tmp_path.parent / "outside.txt").exists()
