"""`freefloat sweep` on the Capture variants (DESIGN §17, studies/capture.toml): a row says
whether the capture happened and when."""

import tomllib
from pathlib import Path

import pyarrow.parquet as pq

from freefloat.study.sweep import sweep

ROOT = Path(__file__).resolve().parents[2]


def test_rows_say_whether_and_when_the_capture_happened(tmp_path, freefloat_ssp):
    # Two cases of the shipped study and one the plant refuses (a 10 um tolerance the hand
    # never meets), under both Capture variants, to 12 s.
    shipped = tomllib.loads((ROOT / "studies" / "capture.toml").read_text())
    fast, slow = shipped["case"][2], shipped["case"][6]  # 40 kg at 5.4, 150 kg at 0.9 deg/s

    def case(values: dict) -> str:
        return "[[case]]\n" + "".join(f'"{k}" = {v!r}\n' for k, v in values.items())

    study = tmp_path / "study.toml"
    study.write_text(f'ssp = "{freefloat_ssp}"\nvariants = ["Capture", "CaptureNoAdaptation"]\n'
                     "stop = 12.0\nstep = 0.001\nsamples = 0\nseed = 1\n"
                     + case(fast) + case(slow) + case({"plant.capture.tol_r": 1e-5}))
    r = sweep(study, tmp_path / "out", workers=2, progress=False)
    assert r.errors == 0 and r.rows == 6
    rows = {(x["case"], x["variant"]): x for x in
            pq.read_table(tmp_path / "out" / "results.parquet").to_pylist()}
    for k in (0, 1):
        row = rows[(k, "Capture")]
        assert row["captured"] == 1.0 and 9.0 < row["capture_time"] < 12.0, row
        # the approach does not depend on the law: the same capture without adaptation
        assert rows[(k, "CaptureNoAdaptation")]["capture_time"] == row["capture_time"]
    # A faster tumble swings the handle faster towards the hand: the sweep sees the difference
    # (10.27 s against 10.61 s in the shipped study).
    assert rows[(0, "Capture")]["capture_time"] < rows[(1, "Capture")]["capture_time"]
    for variant in ("Capture", "CaptureNoAdaptation"):
        refused = rows[(2, variant)]
        assert refused["captured"] == 0.0 and refused["capture_time"] is None, refused
