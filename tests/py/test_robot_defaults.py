"""What `freefloat fmus` takes when told nothing (README "Your robot", docs/robots.md): the
default satellite, the tiny links made point masses, a bad tensor that matters refused; the
stages before anything is written (freefloat.robot.pipeline.plan), so no FMU run is needed."""

from __future__ import annotations

import clikit
import numpy as np
import pytest
import robotkit
from robotkit import SHIPPED, THIRD_PARTY

from freefloat import DIST_DIR
from freefloat.errors import FreeFloatError, UrdfError
from freefloat.robot.mount import CHAPTER_BASE, DEFAULT_SATELLITE, on_satellite
from freefloat.robot.pipeline import plan, read_robot
from freefloat.robot.read import TINY_MASS, read_urdf


def test_help_says_what_the_default_base_is():
    r = clikit.run_cli(["fmus", "--help"])
    text = " ".join(r.stdout.split())
    assert r.returncode == 0
    for words in ("by default the chapter's (140 kg", "inertia diag(18, 20, 22) kg m2",
                  "--base-as-is mounts it on nothing", "the URDF's root link is the spacecraft"):
        assert words in text, words


def test_default_base_is_the_chapters_satellite_under_the_root():
    """Kinova's root link has mass 0: with no option it sits on the chapter's satellite, the
    root's frame at the satellite's origin (the base is the satellite plus the root lumped)."""
    rel, ee = THIRD_PARTY["kinova"]
    path = robotkit.share() / rel
    p = plan(path, ee, DIST_DIR)
    assert p.satellite == DEFAULT_SATELLITE
    expected = on_satellite(read_robot(path, ee), CHAPTER_BASE)
    assert p.robot.base.mass == expected.base.mass > 140.0
    np.testing.assert_array_equal(p.robot.base.inertia, expected.base.inertia)
    np.testing.assert_array_equal(p.robot.joints[0].xyz, expected.joints[0].xyz)


def test_base_as_is_keeps_the_roots_own_base():
    path, ee, _ = SHIPPED["chapter"]
    p = plan(path, ee, DIST_DIR, base_as_is=True)
    assert p.satellite is None and p.robot.base.mass == 140.0  # chapter.urdf's own satellite
    # Its q0 is the chapter's: the search's first candidate, well conditioned all along.
    np.testing.assert_array_equal(p.arranged.configuration.q0_deg,
                                  [9, -122, -63, 81, 69, 46, 72])
    assert p.arranged.configuration.how.startswith("q0 the chapter's q0 (candidate 1)")


def test_base_as_is_with_a_base_option_is_refused(tmp_path):
    path, ee, _ = SHIPPED["chapter"]
    r = clikit.run_cli(["fmus", path, "--ee", ee, "--out", tmp_path / "out", "--base-as-is",
                        "--base-mass", "100"])
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert "--base-as-is takes the URDF's root as the spacecraft" in r.stderr
    with pytest.raises(FreeFloatError, match="exclude each other"):
        plan(path, ee, DIST_DIR, base_as_is=True, satellite=DEFAULT_SATELLITE)


def test_a_tiny_link_with_a_bad_tensor_becomes_a_point_mass():
    """B1-Z1's root 'base' (1e-6 kg of ~56 kg, every tensor entry 1e-6: rank 1, moments 0, 0,
    3e-6) is a point mass at its CoM, named in one notice; its mass stays."""
    rel, _ = THIRD_PARTY["b1_z1"]
    model = read_urdf(robotkit.share() / rel)
    total = sum(i.mass for i in model.links.values())
    base = model.links["base"]
    assert base.mass == 1e-6 < TINY_MASS * total
    np.testing.assert_array_equal(base.tensor, np.zeros((3, 3)))
    [notice] = [n for n in model.notices if "'base'" in n]
    assert "taken as a point mass at its CoM" in notice and "triangle inequality" in notice
    assert robotkit.point_masses(model.notices) == ["base"]


def _robot_with(tmp_path, mass: float, tensor: str) -> str:
    """The chapter's URDF with one more fixed link under 'link3' of this mass and tensor."""
    text = SHIPPED["chapter"][0].read_text()
    extra = (f'<link name="tag"><inertial><mass value="{mass}"/><inertia {tensor}/></inertial>'
             '</link><joint name="tag_joint" type="fixed"><parent link="link3"/>'
             '<child link="tag"/></joint></robot>')
    path = tmp_path / "tagged.urdf"
    path.write_text(text.replace("</robot>", extra))
    return path


RANK1 = 'ixx="1e-3" ixy="1e-3" ixz="1e-3" iyy="1e-3" iyz="1e-3" izz="1e-3"'


def test_a_bad_tensor_on_a_link_that_matters_is_refused(tmp_path):
    """The same rank-1 tensor on a link of 1 kg (of ~190): refused in one line naming it."""
    with pytest.raises(UrdfError) as err:
        read_urdf(_robot_with(tmp_path, 1.0, RANK1))
    message = str(err.value)
    assert message.startswith("tagged.urdf: link 'tag': non-physical inertia: violates the "
                              "triangle inequality") and "\n" not in message, message


def test_the_threshold_is_relative_to_the_robot(tmp_path):
    """Just below TINY_MASS of the robot's mass: taken; the lumped chain is the same but for the
    link's tensor (its mass and CoM are kept)."""
    path = _robot_with(tmp_path, 1e-5, RANK1)
    model = read_urdf(path)
    total = sum(i.mass for i in model.links.values())
    assert 1e-5 < TINY_MASS * total
    assert robotkit.point_masses(model.notices) == ["tag"]
    assert model.links["tag"].mass == 1e-5
    np.testing.assert_array_equal(model.links["tag"].tensor, np.zeros((3, 3)))
