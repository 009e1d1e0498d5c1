"""Study files (freefloat.study): the checks done before anything runs, the reproducibility of
the cases, and the physically consistent target generator (freefloat.study.target)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from freefloat.study.spec import StudyError, check_study, load_study
from freefloat.study.target import TargetSpec, parse_target, principal_inertia, volume

HEAD = 'ssp = "{ssp}"\nvariants = ["Composite"]\nstop = 0.5\nstep = 0.001\nsamples = 2\nseed = 1\n'


def _study(tmp_path: Path, ssp: Path, body: str, head: str = HEAD) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(head.format(ssp=ssp) + body)
    return path


@pytest.fixture(scope="module")
def ssp(dist_dir: Path) -> Path:
    path = dist_dir / "freefloat.ssp"
    assert path.is_file(), f"{path} missing: run `make build`"
    return path


BAD = [
    ('[set]\n"plantt.target.mass" = 50.0\n',
     r"\[set\] \"plantt.target.mass\" \(Composite\): no component 'plantt' \(did you mean "
     r"'plant'\?"),
    ('[sample."plant.target.mas"]\ndist = "uniform"\nlow = 1.0\nhigh = 2.0\n',
     r"\[sample.\"plant.target.mas\"\] \(Composite\): component 'plant' \(plant.fmu\) has no "
     r"variable 'target.mas' \(did you mean 'target.mass'\?\)"),
    ('[[case]]\n"adaptation.lawz" = 1\n',
     r"\[\[case\]\] 1 \"adaptation.lawz\".*did you mean 'law'"),
    ('[sample."plant.target.mass"]\ndist = "gauss"\nmean = 1.0\nstd = 1.0\n',
     r"unknown distribution 'gauss' \(known: uniform, loguniform, normal, choice\)"),
    ('[sample."plant.target.mass"]\ndist = "uniform"\nlow = 5.0\nhigh = 5.0\n',
     r"\[sample.\"plant.target.mass\"\]: low >= high \(5 >= 5\)"),
    ('[sample."plant.target.mass"]\ndist = "loguniform"\nlow = 50.0\nhigh = 10.0\n',
     r"low >= high \(50 >= 10\)"),
    ("[target]\nsize = [0.3, 1.0]\nmass = [0.0, 10.0]\n",
     r"\[target\] mass: non-physical range \(values must be > 0, got 0.0\)"),
    ("[target]\nsize = [0.0, 1.0]\ndensity = [100.0, 200.0]\n",
     r"\[target\] size: non-physical range"),
    ("[target]\nsize = [0.3, 1.0]\nmass = { dist = \"normal\", mean = 50.0, std = 30.0 }\n",
     r"\[target\] mass: a normal distribution can draw values <= 0"),
    ('[target]\nshape = "cone"\nsize = [0.3, 1.0]\nmass = [1.0, 2.0]\n', r"unknown shape 'cone'"),
    ('[[case]]\n"plant.target.inertia[1]" = 1.0\n"plant.target.inertia[2]" = 1.0\n'
     '"plant.target.inertia[3]" = 3.0\n"plant.target.inertia[4]" = 0.0\n'
     '"plant.target.inertia[5]" = 0.0\n"plant.target.inertia[6]" = 0.0\n',
     r"case 0: target inertia violates the triangle inequality \(3 > 1 \+ 1\)"),
    ('[[case]]\n"plant.target.inertia[1]" = 1.0\n"plant.target.inertia[2]" = 1.0\n'
     '"plant.target.inertia[3]" = 1.0\n"plant.target.inertia[4]" = 2.0\n'
     '"plant.target.inertia[5]" = 0.0\n"plant.target.inertia[6]" = 0.0\n',
     r"case 0: target inertia is not positive definite"),
    ('[sample."plant.target.mass"]\ndist = "normal"\nmean = 1.0\nstd = 50.0\n',
     r"case \d: plant.target.mass = -[\d.]+ is not positive"),
]


@pytest.mark.parametrize("body, message", BAD, ids=range(len(BAD)))
def test_bad_study_is_one_line_error_before_any_run(tmp_path, ssp, body, message):
    with pytest.raises(StudyError, match=message) as e:
        check_study(load_study(_study(tmp_path, ssp, body)))
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("head, message", [
    (HEAD.replace("samples = 2", "samples = -1"), r"'samples' = -1 must be an integer >= 0"),
    (HEAD.replace('["Composite"]', '["Composite", "Compsite"]'),
     r"variants: freefloat.ssp: no variant 'Compsite.ssd' \(available: "),
    (HEAD.replace("stop = 0.5", "stop = 0.5005"), r"stop 0.5005 is not a whole number of steps"),
    (HEAD + "sampels = 3\n", r"unknown key 'sampels'"),
])
def test_bad_study_head(tmp_path, ssp, head, message):
    with pytest.raises(StudyError, match=message):
        check_study(load_study(_study(tmp_path, ssp, "", head)))


def test_cli_reports_a_bad_study_and_writes_nothing(tmp_path, ssp):
    study = _study(tmp_path, ssp, '[set]\n"plant.target.mas" = 50.0\n')
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "freefloat", "sweep", str(study), "--out",
                        str(out)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 1
    assert p.stderr.strip().count("\n") == 0, p.stderr
    assert "did you mean 'target.mass'" in p.stderr
    assert not out.exists()  # checked before anything ran or was written


TARGET = """[target]
shape = ["box", "cylinder", "ellipsoid"]
size = [0.2, 1.5]
mass = { dist = "loguniform", low = 10.0, high = 500.0 }
com = [[-0.2, 0.2], [-0.2, 0.2], [0.3, 0.8]]
[sample."sensor.ft.noise.force_std"]
dist = "choice"
values = [0.0, 0.5, 1.0]
"""


def test_cases_depend_only_on_seed_and_index(tmp_path, ssp):
    a = load_study(_study(tmp_path, ssp, TARGET))
    more = HEAD.replace("samples = 2", "samples = 40")
    b = load_study(_study(tmp_path, ssp, TARGET, more))
    assert [a.case(i) for i in range(2)] == [b.case(i) for i in range(2)]
    assert b.case(5) == b.case(5) and b.case(5) != b.case(6)
    other = load_study(_study(tmp_path, ssp, TARGET, more.replace("seed = 1", "seed = 2")))
    assert other.case(0) != b.case(0)


def test_generated_inertia_is_physical_for_every_sample(tmp_path, ssp):
    """Every sample of a wide study: positive definite, triangle inequality, the moments of the
    drawn body (eigenvalues are rotation-invariant), and products of inertia from the
    attitude. Checked here with numpy, independently of freefloat.study.target.check_inertia."""
    text = HEAD.replace("samples = 2", "samples = 600")
    st = load_study(_study(tmp_path, ssp, TARGET, text))
    check_study(st)  # every case passes the checks done before a sweep
    off = []
    for i in range(st.n_cases):
        c = st.case(i)
        xx, yy, zz, xy, yz, xz = (c[f"plant.target.inertia[{k}]"] for k in range(1, 7))
        ev = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
        assert ev[0] > 0, (i, ev)
        # Triangle inequality up to round-off of the rotation (1e-12 of the largest moment).
        assert ev[2] <= ev[0] + ev[1] + 1e-12 * ev[2], (i, ev)
        assert 10.0 <= c["plant.target.mass"] <= 500.0
        assert 0.3 <= c["plant.target.com[3]"] <= 0.8
        off.append(max(abs(xy), abs(yz), abs(xz)) / ev[2])
    assert np.median(off) > 0.01  # random attitudes: products of inertia occur


@pytest.mark.parametrize("shape", ["box", "cylinder", "ellipsoid"])
def test_inertia_formulas_against_a_grid_integration(shape):
    """The closed forms of freefloat.study.target against a midpoint-rule integration over the
    body's bounding box; the body's boundary cuts cells, an error of about one cell in 80 per
    extent, hence 3 %."""
    d = np.array([0.4, 0.7, 1.1]) if shape != "cylinder" else np.array([0.6, 0.6, 1.1])
    n = 80
    axes = [(np.arange(n) + 0.5) / n * di - di / 2 for di in d]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    if shape == "box":
        inside = np.ones_like(x, dtype=bool)
    elif shape == "cylinder":
        inside = x ** 2 + y ** 2 <= (d[0] / 2) ** 2
    else:
        inside = (x / (d[0] / 2)) ** 2 + (y / (d[1] / 2)) ** 2 + (z / (d[2] / 2)) ** 2 <= 1
    cell = np.prod(d) / n ** 3
    vol = inside.sum() * cell
    np.testing.assert_allclose(volume(shape, d), vol, rtol=0.03)
    rho = 1.0 / vol  # unit mass
    grid = rho * cell * np.array([((y ** 2 + z ** 2) * inside).sum(),
                                  ((x ** 2 + z ** 2) * inside).sum(),
                                  ((x ** 2 + y ** 2) * inside).sum()])
    np.testing.assert_allclose(principal_inertia(shape, 1.0, d), grid, rtol=0.03)


def test_aligned_attitude_gives_principal_axes():
    from freefloat.study.spec import parse_dist
    spec: TargetSpec = parse_target("t", {"shape": "box", "size": [0.5, 0.5001],
                                          "density": 100.0, "attitude": "aligned"},
                                    parse_dist, StudyError)
    c = spec.draw(np.random.default_rng(3))
    assert [c[f"plant.target.inertia[{k}]"] for k in (4, 5, 6)] == [0.0, 0.0, 0.0]
    np.testing.assert_allclose(c["plant.target.mass"], 100.0 * 0.5 ** 3, rtol=1e-3)
