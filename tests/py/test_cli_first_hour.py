"""What a new user meets in a first hour with the command line, each asserted as it prints:
the default archive and outputs of `run`, variants by law, notices for inputs a parameter
leaves unread or reads unconnected, joint counts in a port mismatch, `table4 --replace`
checked in every law first, the counts `check` and `fmus` print, and where `--help` says to
start."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from clikit import run_cli

from freefloat.cli.commands import _listing


def test_run_defaults_to_the_archive_and_writes_no_figures_or_csv(tmp_path: Path,
                                                                  freefloat_ssp: Path):
    # from another directory: dist/freefloat.ssp of the checkout the package runs from
    out = tmp_path / "out"
    r = run_cli(["run", "--stop", "0.01", "--out", out, "--no-progress"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("SystemStructure.ssd: 10 steps of 0.001 s")
    assert sorted(p.name for p in out.iterdir()) == ["parameters.json", "result.json",
                                                     "result.parquet"]
    # every file the run wrote, named once
    wrote = next(line for line in r.stdout.splitlines() if line.startswith("wrote "))
    assert sorted(wrote.removeprefix("wrote ").split(", ")) == \
        sorted(str(out / n) for n in ("parameters.json", "result.json", "result.parquet"))
    # the figures and the CSV when asked
    r = run_cli(["run", "--stop", "0.01", "--out", out, "--no-progress", "--plots",
                 "--format", "both"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert {"result.csv", "trajectory.png", "error.png", "estimates.png"} <= \
        {p.name for p in out.iterdir()}


@pytest.mark.parametrize("law, ssd", [("none", "NoAdaptation"), ("gradient", "SystemStructure"),
                                      ("composite", "Composite"), ("gj", "GeneralizedJacobian"),
                                      ("Composite", "Composite")])
def test_variants_by_law_and_by_name(tmp_path: Path, freefloat_ssp: Path, law, ssd):
    r = run_cli(["run", freefloat_ssp, "--variant", law, "--stop", "0.002", "--out", tmp_path,
                 "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"{ssd}.ssd: 2 steps")


def test_an_unknown_variant_lists_the_laws(tmp_path: Path, freefloat_ssp: Path):
    r = run_cli(["run", freefloat_ssp, "--variant", "gradiant", "--out", tmp_path])
    assert r.returncode == 1
    assert r.stderr.strip() == (
        "freefloat: error: freefloat.ssp: no variant 'gradiant.ssd' (available: Capture, "
        "CaptureNoAdaptation, Composite, CompositeFiltered, GeneralizedJacobian, NoAdaptation, "
        "SystemStructure; by law: none "
        "(NoAdaptation), gradient (SystemStructure), composite (Composite), composite_filtered "
        "(CompositeFiltered), gj (GeneralizedJacobian))")


def test_torque_mode_says_which_inputs_it_ignores_and_lacks(tmp_path: Path,
                                                            freefloat_ssp: Path):
    r = run_cli(["run", freefloat_ssp, "--set", "plant.actuation=torque", "--stop", "0.002",
                 "--out", tmp_path, "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert r.stderr.splitlines() == [
        "notice: plant.qdd_cmd[1..7] is connected (from controller.qdd_cmd) but "
        "plant.actuation = torque does not read it: what controller.qdd_cmd gives has no effect",
        "notice: plant.tau[1..7] drives the joints under plant.actuation = torque, but nothing "
        "is connected to it: it keeps its start value (or what a scenario sets)"]
    # the default (acceleration) and the servo mode (tau added to the servo's torque) say nothing
    for mode in ("acceleration", "servo"):
        r = run_cli(["run", freefloat_ssp, "--set", f"plant.actuation_code="
                     f"{1 if mode == 'acceleration' else 3}", "--stop", "0.002", "--out",
                     tmp_path, "--no-progress"])
        assert r.returncode == 0 and "notice" not in r.stderr, r.stderr


def test_a_port_mismatch_names_the_joint_counts(ur5_set, tmp_path: Path, freefloat_ssp: Path):
    out, _ = ur5_set
    six = out / "controller.fmu"
    r = run_cli(["run", freefloat_ssp, "--replace", f"controller={six}", "--out", tmp_path])
    assert r.returncode == 1
    assert r.stderr.startswith(
        "freefloat: error: SystemStructure: controller.fmu has q[1..6], qd[1..6], "
        "qdd_cmd[1..6] where the variant has q[1..7], qd[1..7], qdd_cmd[1..7] (an FMU for 6 "
        "joints in a system of 7); plant.qdd_cmd[7] would have no producer (controller.fmu "
        "gives no qdd_cmd[7])"), r.stderr


def test_check_counts_the_rows_it_shows(freefloat_ssp: Path, dist_fmu):
    # the sensor in the controller's place: whole arrays missing, one row each in the table
    r = run_cli(["check", freefloat_ssp, "--replace", f"controller={dist_fmu('sensor')}"])
    assert r.returncode == 1
    shown = [ln for ln in r.stdout.splitlines() if "  error: " in ln]
    assert len(shown) > 1
    assert f"\n{len(shown)} errors\n" in r.stdout


def test_table4_checks_every_law_before_the_first_run(tmp_path: Path, example_fmu: Path):
    # joint_pd fits the law none (the adaptation reads nothing) but not the gradient law
    out = tmp_path / "t4"
    r = run_cli(["table4", "--replace", f"controller={example_fmu}", "--stop", "0.01", "--out",
                 out, "--no-progress"])
    assert r.returncode == 1
    assert r.stderr.strip().endswith("(law gradient; nothing was run: --replace is checked in "
                                     "every law's variant first)"), r.stderr
    assert "law none" not in r.stderr and list(out.iterdir()) == []


def test_fmus_lists_what_it_counts(tmp_path: Path):
    files = [tmp_path / "plant.fmu", tmp_path / "freefloat.ssp",
             tmp_path / "variants" / "A.ssp", tmp_path / "variants" / "B.ssp"]
    assert _listing(tmp_path, files) == "plant.fmu, freefloat.ssp, variants/ (2 files)"


def test_help_says_where_to_start():
    out = subprocess.run([sys.executable, "-m", "freefloat", "--help"], capture_output=True,
                         text=True, check=True).stdout
    start = out[out.index("where to start:"):]
    for command in ("freefloat run ", "freefloat table4 ", "freefloat COMMAND --help"):
        assert command in start


def test_a_moved_start_is_followed_by_the_trajectory(tmp_path: Path, freefloat_ssp: Path):
    # 0.013 rad more on the first joint: 10 mm at the end effector. Not followed, the
    # controller's first command is 1e9 rad/s2 and the plant fails at t = 5 ms.
    r = run_cli(["run", freefloat_ssp, "--set", "plant.q0[1]=0.17", "--stop", "0.5", "--out",
                 tmp_path, "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert r.stderr.startswith("notice: --set plant.q0[1] moves the end effector at t = 0 by "
                               "10.4 mm from the trajectory's start: the trajectory starts "
                               "there instead (trajectory.p0 = ("), r.stderr
    from freefloat.cosim.master import load_result
    res = load_result(tmp_path)
    # the run starts on its trajectory: e_p(0) = 0 to the FMUs' rounding
    e0 = [res.column(f"controller.e_p[{i}]")[0] for i in (1, 2, 3)]
    assert max(map(abs, e0)) < 1e-9, e0
    # a start of one's own is kept, and the plant parameters that do not move it say nothing
    r = run_cli(["run", freefloat_ssp, "--set", "plant.target.mass=60", "--stop", "0.01",
                 "--out", tmp_path, "--no-progress"])
    assert r.returncode == 0 and "notice" not in r.stderr, r.stderr
    r = run_cli(["run", freefloat_ssp, "--set", "plant.q0[1]=0.17", "--set",
                 "trajectory.p0[1]=-0.5", "--stop", "0.002", "--out", tmp_path,
                 "--no-progress"])
    assert "moves the end effector" not in r.stderr


def test_sweep_cases_option_takes_n_or_a_selection(tmp_path: Path):
    from freefloat.cli.main import _cases
    assert _cases("5") == 5 and _cases("0,3,10-12,3") == [0, 3, 10, 11, 12]
    r = run_cli(["sweep", tmp_path / "s.toml", "--out", tmp_path, "--cases", "4-2"])
    assert r.returncode == 2
    assert "argument --cases: '4-2' is not N or a list of case numbers and ranges such as " \
           "0,3,10-12" in r.stderr


def test_run_takes_the_fmus_folder_and_says_what_a_folder_without_an_archive_holds(
        tmp_path: Path, freefloat_ssp: Path):
    """`freefloat run DIR`, DIR the --out folder of `freefloat fmus`, runs DIR/freefloat.ssp
    as table4 does; a folder of FMI 3.0 FMUs (`fmus --fmi 3` writes no SSP 1.0 archive) and
    any other folder are refused in one line saying why."""
    import shutil
    import zipfile

    folder = tmp_path / "set"
    folder.mkdir()
    shutil.copy(freefloat_ssp, folder / "freefloat.ssp")
    r = run_cli(["run", folder, "--stop", "0.01", "--out", tmp_path / "o", "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("SystemStructure.ssd: 10 steps")
    fmi3 = tmp_path / "fmi3"
    fmi3.mkdir()
    with zipfile.ZipFile(fmi3 / "plant.fmu", "w") as z:
        z.writestr("modelDescription.xml", '<?xml version="1.0"?>\n'
                   '<fmiModelDescription fmiVersion="3.0" modelName="plant"/>\n')
    for args in (["run", fmi3], ["capture", "--ssp", fmi3], ["table4", "--ssp", fmi3]):
        r = run_cli([*args, "--out", tmp_path / "o", "--no-progress"])
        assert r.returncode != 0 and r.stderr.count("\n") == 1, (args, r.stderr)
        assert f"{fmi3}: FMI 3.0 FMUs and no freefloat.ssp" in r.stderr, r.stderr
        assert "without --fmi 3" in r.stderr
    r = run_cli(["run", tmp_path / "o", "--no-progress"])
    assert r.returncode != 0 and "a folder without freefloat.ssp" in r.stderr, r.stderr
