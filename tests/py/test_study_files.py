"""A study file as a user edits and copies it: TOML mistakes named by file, line and key, the
archive relative to the study file or, without `ssp`, dist/freefloat.ssp, and `sweep --cases`
running a few cases of a study."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from sweepkit import read_rows, write_study

from freefloat import DIST_DIR
from freefloat.errors import StudyError
from freefloat.study.spec import check_study, load_study
from freefloat.study.sweep import sweep

HEAD = 'variants = ["Composite"]\nstop = 0.5\nstep = 0.001\nsamples = 2\nseed = 1\n'


@pytest.mark.parametrize("text, message", [
    # a value where a table of that name follows (a typo of samples)
    (HEAD.replace("samples = 2", "sample = 3") + '[sample."sensor.ft.noise.force_std"]\n'
     'dist = "uniform"\nlow = 0.0\nhigh = 1.0\n',
     "s.toml:6: 'sample' is given twice, at line 4 (`sample = 3`) and line 6 "
     "(`[sample.\"sensor.ft.noise.force_std\"]`); did you mean 'samples'?"),
    # tomllib names no line for this one ("at end of document")
    (HEAD + "stop = 1.0\n", "s.toml:6: 'stop' is given twice, at line 2 (`stop = 0.5`) and "
                            "line 6 (`stop = 1.0`)"),
    (HEAD + "timeout = [1,\n", "s.toml:6: not valid TOML: Invalid value (`timeout = [1,`)"),
    (HEAD + "sampels = 3\n", "unknown key 'sampels' (did you mean 'samples'? known: "),
])
def test_toml_mistakes_name_the_file_line_and_key(tmp_path: Path, text, message):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(StudyError) as e:
        load_study(path)
    assert message in str(e.value) and "\n" not in str(e.value)


def test_without_ssp_the_study_runs_the_checkouts_archive(tmp_path: Path):
    path = tmp_path / "s.toml"
    path.write_text(HEAD)
    study = load_study(path)
    assert study.ssp == DIST_DIR / "freefloat.ssp"
    check_study(study)  # its names checked against that archive's FMUs


def test_a_copied_study_says_where_it_looked_for_its_archive(tmp_path: Path, repo_root: Path):
    copy = tmp_path / "targets.toml"
    shutil.copy(repo_root / "studies" / "targets.toml", copy)
    study = load_study(copy)  # the shipped study names no archive: it runs anywhere
    assert study.ssp == DIST_DIR / "freefloat.ssp"
    copy.write_text('ssp = "../dist/freefloat.ssp"\n' + copy.read_text())
    with pytest.raises(StudyError, match=r"targets.toml: ssp '.*/dist/freefloat.ssp' is not a "
                                         r"file \(a relative ssp is taken from the study "
                                         r"file's folder; without ssp the study runs "):
        check_study(load_study(copy))


def test_sweep_runs_the_cases_asked_for_and_resume_the_rest(tmp_path: Path, ssp: Path,
                                                           dask_scheduler):
    study = write_study(tmp_path, ssp, samples=2, variants=("Composite",), stop=0.05)
    out = tmp_path / "out"
    r = sweep(study, out, scheduler=dask_scheduler, cases=[2], progress=False)
    assert r.ran == 1 and [(x["case"], x["variant"]) for x in read_rows(out)] == \
        [(2, "Composite")]
    with pytest.raises(StudyError, match=r"--cases: study.toml has cases 0 to 3, no case 7"):
        sweep(study, out, scheduler=dask_scheduler, cases=[7], resume=True, progress=False)
    r = sweep(study, out, scheduler=dask_scheduler, cases=1, resume=True, progress=False)
    assert r.ran == 1 and r.rows == 2
    r = sweep(study, out, scheduler=dask_scheduler, resume=True, progress=False)
    assert r.ran == 2 and sorted(x["case"] for x in read_rows(out)) == [0, 1, 2, 3]


def test_a_study_setting_an_enumeration_and_its_twin_is_refused(tmp_path: Path):
    path = tmp_path / "s.toml"
    path.write_text(HEAD + '[set]\n"plant.actuation" = "torque"\n[[case]]\n'
                           '"plant.actuation_code" = 3\n')
    with pytest.raises(StudyError, match=r"s.toml: \[\[case\]\] 1 sets both "
                                         r"'plant.actuation_code' and 'plant.actuation', one "
                                         r"setting \(the Integer twin of the Enumeration\)"):
        check_study(load_study(path))
