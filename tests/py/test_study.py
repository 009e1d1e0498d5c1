"""Study files (freefloat.study): the checks done before anything runs, the reproducibility of
the cases, and the physically consistent target generator (freefloat.study.target)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from freefloat.errors import StudyError
from freefloat.study import target
from freefloat.study.spec import check_study, load_study
from freefloat.study.target import TargetSpec, parse_target, principal_inertia, volume

HEAD = 'ssp = "{ssp}"\nvariants = ["Composite"]\nstop = 0.5\nstep = 0.001\nsamples = 2\nseed = 1\n'


def _study(tmp_path: Path, ssp: Path, body: str, head: str = HEAD) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(head.format(ssp=ssp) + body)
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


def principal_moments(shape: str, mass: float, d: np.ndarray) -> np.ndarray:
    """The textbook principal moments about the CoM of a homogeneous solid, typed here
    independently of freefloat.study.target: box of edges d; solid cylinder of radius d[0]/2
    and length d[2] along z; ellipsoid of semi-axes d/2."""
    if shape == "box":
        a, b, c = d
        return mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    if shape == "cylinder":
        r, length = d[0] / 2, d[2]
        side = mass * (3 * r * r + length * length) / 12
        return np.array([side, side, mass * r * r / 2])
    a, b, c = d / 2
    return mass / 5 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def test_generated_inertia_is_physical_for_every_sample(tmp_path, ssp, monkeypatch):
    """Every sample of a wide study: positive definite, triangle inequality, the moments of the
    drawn body (eigenvalues are rotation-invariant), and products of inertia from the
    attitude. Checked here with numpy, independently of freefloat.study.target.check_inertia.

    The case holds only the rotated tensor, so the drawn shape and extents are taken where the
    generator hands them to its closed forms (a spy around principal_inertia, which returns the
    generator's own result); the moments they must give are principal_moments above."""
    drawn = []
    real = target.principal_inertia

    def spy(shape, mass, d):
        drawn.append((shape, mass, np.array(d, dtype=float)))
        return real(shape, mass, d)

    monkeypatch.setattr(target, "principal_inertia", spy)
    text = HEAD.replace("samples = 2", "samples = 600")
    st = load_study(_study(tmp_path, ssp, TARGET, text))
    check_study(st)  # every case passes the checks done before a sweep
    off, shapes = [], set()
    for i in range(st.n_cases):
        drawn.clear()
        c = st.case(i)
        assert len(drawn) == 1, (i, drawn)  # one body per case
        shape, mass, d = drawn[0]
        shapes.add(shape)
        assert mass == c["plant.target.mass"] and np.all((0.2 <= d) & (d <= 1.5)), (i, d)
        assert shape != "cylinder" or d[0] == d[1], (i, d)  # one diameter
        xx, yy, zz, xy, yz, xz = (c[f"plant.target.inertia[{k}]"] for k in range(1, 7))
        ev = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
        assert ev[0] > 0, (i, ev)
        # Triangle inequality up to round-off of the rotation (1e-12 of the largest moment).
        assert ev[2] <= ev[0] + ev[1] + 1e-12 * ev[2], (i, ev)
        # The eigenvalues of R diag(I) R^T are the drawn body's moments, up to the rounding of
        # R (scipy's quaternion to matrix, ~2 eps), the two 3x3 products (~3 eps each) and
        # eigvalsh (backward stable, ~3 eps): ~16 eps of the largest moment; 64 eps leaves 4x
        # (measured: 6.4 eps over these 600 cases). A wrong factor or a swapped extent in a
        # closed form moves them by percent.
        moments = np.sort(principal_moments(shape, mass, d))
        tol = 64 * np.finfo(float).eps * moments[2]
        assert np.abs(ev - moments).max() <= tol, (i, shape, d, ev, moments)
        assert 10.0 <= c["plant.target.mass"] <= 500.0
        assert 0.3 <= c["plant.target.com[3]"] <= 0.8
        off.append(max(abs(xy), abs(yz), abs(xz)) / ev[2])
    assert shapes == {"box", "cylinder", "ellipsoid"}  # each closed form was checked
    assert np.median(off) > 0.01  # random attitudes: products of inertia occur


def chord_sums(shape: str, d: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray, float]:
    """The body of extents d and unit density integrated along z exactly and over (x, y) on
    m x m cells of the quadrant x, y >= 0 (times 4: the body is symmetric). At (x, y) the body
    spans z in [-Z, Z], Z from its equation, so a column holds volume 2Z, and
    int (y² + z²) dz = 2Z y² + 2Z³/3 (I_xx; I_yy with x², I_zz = 2Z (x² + y²)); the cells'
    int x², int y² are exact (mean of x² over [x0, x0 + h] = (x0 + h/2)² + h²/12). Z falls as
    |x|, |y| grow, so over a cell it lies between its values at the corners nearest to and
    farthest from the axis: the sums with those two values bracket (V, I_xx, I_yy, I_zz).
    Returns (lower, upper, the cell area)."""
    a, b, c = d / 2
    hx, hy = a / m, b / m
    x0, y0 = hx * np.arange(m), hy * np.arange(m)  # the cells' inner edges
    x2 = ((x0 + hx / 2) ** 2 + hx ** 2 / 12)[:, None]
    y2 = ((y0 + hy / 2) ** 2 + hy ** 2 / 12)[None, :]

    def chord(x, y):
        r = (x[:, None] / a) ** 2 + (y[None, :] / b) ** 2
        if shape == "box":
            return np.full(r.shape, c)
        if shape == "cylinder":
            return np.where(r <= 1.0, c, 0.0)
        return c * np.sqrt(np.clip(1.0 - r, 0.0, None))

    sums = []
    for z in (chord(x0 + hx, y0 + hy), chord(x0, y0)):  # far corners, then near ones
        cap = (2 * z ** 3 / 3).sum()
        sums.append(4 * hx * hy * np.array([2 * z.sum(), 2 * (z * y2).sum() + cap,
                                            2 * (z * x2).sum() + cap,
                                            2 * (z * (x2 + y2)).sum()]))
    return sums[0], sums[1], hx * hy


@pytest.mark.parametrize("shape", ["box", "cylinder", "ellipsoid"])
def test_inertia_formulas_against_a_grid_integration(shape):
    """The closed forms of freefloat.study.target (volume, and the moments of a body of unit
    density, mass = volume) between the two sums of chord_sums, which bracket the exact
    integrals of the body over its own equation (|x| <= a, ..., x²/a² + y²/b² <= 1, ...)."""
    d = np.array([0.4, 0.7, 1.1]) if shape != "cylinder" else np.array([0.6, 0.6, 1.1])
    m = 1000  # cells per half extent
    lower, upper, area = chord_sums(shape, d, m)
    v = volume(shape, d)
    closed = np.array([v, *principal_inertia(shape, v, d)])
    # Round-off of the sums: m² = 1e6 terms of one sign, numpy's pairwise summation ~log2(m²)
    # = 20 eps, a few eps per term; 1e-13 (450 eps) bounds it.
    eps = 1e-13
    assert np.all(lower * (1 - eps) <= closed) and np.all(closed <= upper * (1 + eps)), (
        shape, lower, closed, upper)
    if shape == "box":
        # Z = c in every column: the two sums coincide and the grid integrates the box exactly,
        # so the closed forms are checked to round-off (3 % let a box formula off by 2 % pass).
        np.testing.assert_array_equal(lower, upper)
        return
    # The bracket is the tolerance, and its width is the discretisation error of the curved
    # boundary, bounded: along a diagonal of cells the near corner of one is the far corner of
    # the next, so sum(g(Z_near) - g(Z_far)) over it telescopes to at most g(c) (g = 2Z or
    # 2Z³/3, increasing), times the largest weight (1, y² <= b², x² <= a², x² + y²); 2m - 1
    # diagonals, 4 quadrants: ~1/m. For the volume that is 16 (2m - 1) / (pi (2m)²) = 0.25 %
    # (cylinder, reached: every diagonal leaves it) and 24 (2m - 1) / (pi (2m)²) = 0.38 %
    # (ellipsoid); the moments' brackets measure 0.30 to 0.56 % wide (bounds 0.4 to 1.9 %).
    a, b, c = d / 2
    cap = 2 * c ** 3 / 3
    bound = 4 * (2 * m - 1) * area * np.array([2 * c, 2 * c * b * b + cap, 2 * c * a * a + cap,
                                               2 * c * (a * a + b * b)])
    assert np.all(upper - lower <= bound * (1 + eps)), (upper - lower, bound)


def test_aligned_attitude_gives_principal_axes():
    from freefloat.study.spec import parse_dist
    spec: TargetSpec = parse_target("t", {"shape": "box", "size": [0.5, 0.5001],
                                          "density": 100.0, "attitude": "aligned"},
                                    parse_dist, StudyError)
    c = spec.draw(np.random.default_rng(3))
    assert [c[f"plant.target.inertia[{k}]"] for k in (4, 5, 6)] == [0.0, 0.0, 0.0]
    np.testing.assert_allclose(c["plant.target.mass"], 100.0 * 0.5 ** 3, rtol=1e-3)
