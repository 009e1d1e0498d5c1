"""The sensor in the closed loop of dist/freefloat.ssp (DESIGN §11): at its defaults it passes
the plant's signals bit for bit; the realistic set binds completely; law 3 with ideal sensors
tracks like the composite law; what realistic sensing costs; `freefloat table4 --sensing
realistic` writes four rows."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from clikit import run_cli

from freefloat.cosim.master import simulate
from freefloat.report.analysis import columns, rms_position_error
from freefloat.report.table4 import sensing_overrides

SIGNALS = ["ft.wrench", "ee.twist", "ee.acc"]


@pytest.fixture(scope="module")
def realistic(ssp: Path) -> list[str]:
    return sensing_overrides(ssp, "realistic")


def test_sensor_at_its_defaults_passes_the_plant_signals_bit_for_bit(ssp: Path):
    r = simulate(ssp, "Composite", stop=1.0,
                 record=[f"{c}.{s}" for c in ("plant", "sensor") for s in SIGNALS])
    for s in SIGNALS:
        plant, sensor = columns(r.data, f"plant.{s}", 6), columns(r.data, f"sensor.{s}", 6)
        assert np.array_equal(plant.view(np.uint64), sensor.view(np.uint64)), s
        assert np.abs(plant).max() > 0, s  # not vacuous: the signals move


def test_realistic_set_binds_completely_to_the_sensor(ssp: Path, realistic: list[str]):
    assert len(realistic) == 22 and all(o.startswith("sensor.") for o in realistic)
    r = simulate(ssp, "CompositeFiltered", stop=0.05, overrides=realistic,
                 record=["plant.ft.wrench", "sensor.ft.wrench", "sensor.ee.acc"])
    assert r.ignored == []
    assert r.parameters["sensor.acc.source"] == 2  # 'differentiated' in the .ssv
    assert r.parameters["sensor.ft.noise.force_std"] == 0.1
    # the measured wrench carries bias and noise, quantized to 1/16 N
    f = columns(r.data, "sensor.ft.wrench", 6)
    assert not np.array_equal(f, columns(r.data, "plant.ft.wrench", 6))
    np.testing.assert_array_equal(f[:, :3] * 16, np.round(f[:, :3] * 16))


@pytest.fixture(scope="module")
def table(shared_run, realistic: list[str]):
    """Position RMS (eq. 28) over the Table 4 motion for (law, sensing); 20 s, the session's
    shared runs (conftest shared_run: with ideal sensing, the runs of the Table 4 tests)."""
    # the master takes each parameter once: the twist noise replaced, not set a second time
    quiet = ["sensor.twist.noise.linear_std=0", "sensor.twist.noise.angular_std=0"]
    keep = [o for o in realistic if o.partition("=")[0] not in {q.partition("=")[0]
                                                                 for q in quiet}]
    assert len(keep) == len(realistic) - 2
    sets = {"ideal": [], "realistic": realistic, "realistic, no twist noise": keep + quiet}

    def rms(variant: str, sensing: str) -> float:
        return rms_position_error(shared_run(variant, overrides=sets[sensing]).data)

    return rms


def test_law3_with_ideal_sensors_tracks_like_the_composite_law(table):
    composite, law3 = table("Composite", "ideal"), table("CompositeFiltered", "ideal")
    gradient = table("SystemStructure", "ideal")
    # With exact signals the filtered prediction error vanishes at the true parameters as the
    # unfiltered one does; what the filter costs is lag: W_f follows W with the time constant
    # 1/lambda = 8 ms (20 Hz), 400 times shorter than the 3 s in which the composite law
    # identifies the mass. Expected: the same tracking within a factor 1.5 either way, and
    # both far below the gradient law.
    assert composite / 1.5 < law3 < 1.5 * composite, (law3, composite)
    assert law3 < 0.3 * gradient


def test_what_realistic_sensing_costs(table):
    """The composite law fed the differentiated acceleration of the measured twist loses
    against the ideal acceleration; law 3 stays below the gradient law. Law 3 does not beat
    the composite law here (docs/sensing.md: the twist noise in its filtered regressor)."""
    gradient = table("SystemStructure", "ideal")
    assert table("Composite", "realistic") > 1.5 * table("Composite", "ideal")
    assert table("CompositeFiltered", "realistic") < 0.7 * gradient
    assert table("Composite", "realistic") < 0.7 * gradient


def test_the_twist_noise_is_what_costs_law3(table):
    """docs/sensing.md: with the twist noise off and the rest realistic, law 3 is back at the
    composite law's level (its regressor passes the twist noise with the gain lambda)."""
    law3 = table("CompositeFiltered", "realistic, no twist noise")
    composite = table("Composite", "realistic, no twist noise")
    assert law3 < 1.1 * composite, (law3, composite)
    assert law3 < 0.5 * table("CompositeFiltered", "realistic")


def test_cli_table4_realistic_writes_four_laws(ssp: Path, tmp_path: Path):
    out = tmp_path / "t4"
    r = run_cli(["table4", "--ssp", ssp, "--sensing", "realistic", "--out", out, "--stop", "0.3",
                 "--no-progress"])
    assert r.returncode == 0, r.stderr
    rms = json.loads((out / "table4.json").read_text())
    assert list(rms) == ["none", "gradient", "composite", "composite_filtered"]
    md = (out / "table4.md").read_text()
    assert "realistic sensing" in md and "| composite_filtered |" in md
    assert "resources/sensing_realistic.ssv" in md
    for name in ("trajectory_composite_filtered", "error", "estimates"):
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    bad = run_cli(["table4", "--sensing", "noisy"])
    assert bad.returncode == 2 and "invalid choice: 'noisy'" in bad.stderr
