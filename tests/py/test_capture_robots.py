"""`freefloat fmus` writes the target FMU and the Capture variants for any URDF robot (DESIGN
§13, §17): the chapter's URDF gives dist/'s capture, a third-party arm's set places the target
at its own hand as dist/ places it at the chapter's, and its Capture variant runs."""

import numpy as np
import pytest
from robotkit import SHIPPED

from freefloat import simulate
from freefloat.robot import write_fmus
from freefloat.robot.fmu_writer import start_values
from freefloat.robot.geometry import quaternion_matrix

RECORD = ["plant.captured", "plant.capture.time", "controller.e_p"]


def relative_pose(fmu_dir):
    """The target's start pose in the frame of the hand at q0 (the trajectory's p0, quat0)."""
    p_ee = start_values(fmu_dir / "trajectory.fmu", "p0")
    r_ee = quaternion_matrix(start_values(fmu_dir / "trajectory.fmu", "quat0"))
    p_t = start_values(fmu_dir / "target.fmu", "r0")
    r_t = quaternion_matrix(start_values(fmu_dir / "target.fmu", "quat0"))
    return r_ee.T @ (p_t - p_ee), r_ee.T @ r_t


@pytest.fixture(scope="module")
def chapter_set(tmp_path_factory, dist_dir):
    out = tmp_path_factory.mktemp("chapter_capture")
    path, ee, _ = SHIPPED["chapter"]
    write_fmus(path, ee, out, dist_dir, base_as_is=True)  # its root is the satellite
    return out


def test_the_chapters_urdf_gives_dists_capture(chapter_set, dist_dir, freefloat_ssp):
    assert (chapter_set / "target.fmu").is_file()
    assert (chapter_set / "variants" / "Capture.ssp").is_file()
    ours = simulate(chapter_set / "freefloat.ssp", "Capture", stop=12.0, record=RECORD,
                    progress=False).data
    dist = simulate(freefloat_ssp, "Capture", stop=12.0, record=RECORD, progress=False).data
    # The chapter's URDF gives dist/'s numbers to 1e-12 (DESIGN §13): the same capture point,
    # the same error along the way.
    assert ours["plant.capture.time"][-1] == dist["plant.capture.time"][-1] > 9.0
    np.testing.assert_allclose(ours["controller.e_p[3]"], dist["controller.e_p[3]"], rtol=0,
                               atol=1e-9)


@pytest.mark.parametrize("arm", ["panda", "ur5"])
def test_a_third_party_arm_gets_its_target_at_its_hand(arm, request, dist_dir):
    out, _ = request.getfixturevalue(f"{arm}_set")
    p_dist, r_dist = relative_pose(dist_dir)
    p_arm, r_arm = relative_pose(out)
    # The six decimals of p0 and quat0 (DESIGN §2) bound the agreement.
    np.testing.assert_allclose(p_arm, p_dist, atol=1e-5)
    np.testing.assert_allclose(r_arm, r_dist, atol=1e-5)
    # ... and the approach reaches it: captured in the time the chapter's arm takes, give or
    # take a second (measured: Panda 11.10 s, UR5 10.93 s, the chapter's 10.47 s).
    r = simulate(out / "freefloat.ssp", "CaptureNoAdaptation", stop=14.0, record=RECORD,
                 progress=False).data
    assert np.isfinite(r["controller.e_p[1]"]).all()
    assert r["plant.captured"][-1] == 1.0 and 9.5 < r["plant.capture.time"][-1] < 12.5
