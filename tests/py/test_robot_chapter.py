"""robots/chapter.urdf is the robot of DESIGN §2: its numbers, its reference values at q0, and
the FMUs' compiled defaults.

Three independent sources meet here: the DESIGN §2 table as typed in tests/py/pinmodel.py, the
reference values DESIGN §2 lists (computed with Pinocchio 4.1, printed to 6 decimals), and the
start values the plant FMU declares (generated from the C++ defaults).
"""

from __future__ import annotations

import fmikit
import numpy as np
import pinmodel
import pytest
import robotkit
from robotkit import SHIPPED

from freefloat.robot import read_robot

PATH, EE, _ = SHIPPED["chapter"]


@pytest.fixture(scope="module")
def chapter():
    return read_robot(PATH, EE)


def test_numbers_are_the_design_table(chapter):
    """Bit for bit: the URDF's +-pi/2 is the double nearest to 90 deg * pi/180, as in the C++."""
    assert chapter.base.mass == pinmodel.BASE_MASS
    np.testing.assert_array_equal(chapter.base.com, 0.0)
    np.testing.assert_array_equal(chapter.base.inertia, [18, 20, 22, 0, 0, 0])
    for i, j in enumerate(chapter.joints):
        np.testing.assert_array_equal(j.xyz, pinmodel.JOINT_XYZ[i])
        np.testing.assert_array_equal(j.rpy, np.array(pinmodel.JOINT_RPY_DEG[i]) * pinmodel.DEG)
        assert j.link.mass == pinmodel.LINK_MASS
        np.testing.assert_array_equal(j.link.com, pinmodel.LINK_COM[i])
        np.testing.assert_array_equal(j.link.inertia, [0.0056] * 3 + [0] * 3)
    np.testing.assert_array_equal(chapter.ee_xyz, pinmodel.EE_XYZ)
    np.testing.assert_array_equal(chapter.ee_rpy, 0.0)


def test_parameters_are_the_plant_fmus_defaults(chapter, plant_fmu):
    """Every robot parameter of the chapter URDF equals the plant FMU's start value (the C++
    defaults, printed by the description generator to 17 significant digits); its tree (the
    Integer robot.joint[i].parent, robot.ee.joint, DESIGN §18) is the serial chain, which the
    FMUs' defaults are, so none of them is written."""
    variables = fmikit.model_description(plant_fmu).modelVariables
    starts = {v.name: float(v.start) for v in variables if v.name.startswith("robot.")
              and v.causality == "parameter" and v.type == "Real"
              and not v.name.startswith("robot.ee2.")}  # off: the second ee's frame unused
    tree = {v.name: int(v.start) for v in variables if v.name.startswith("robot.")
            and v.causality == "parameter" and v.type == "Integer"}
    # robot.ee2.joint 0: no second end-effector (DESIGN §18's --ee2), the FMUs' default too.
    assert tree == {**{f"robot.joint[{i}].parent": up for i, up in
                       enumerate(chapter.tree, start=1)}, "robot.ee.joint": chapter.ee_number,
                    "robot.ee2.joint": 0}
    assert chapter.serial
    # The table's joint count, a constant (the length of q): the URDF's.
    assert [(v.type, v.variability, int(v.start)) for v in variables
            if v.name == "robot.joints"] == [("Integer", "constant", chapter.n)]
    ours = chapter.parameters()
    assert sorted(ours) == sorted(starts)
    for name, value in ours.items():
        assert value == pytest.approx(starts[name], rel=1e-15, abs=1e-300), name


def test_design_reference_values_at_q0():
    """Pinocchio's own reading of chapter.urdf gives DESIGN §2's reference values (printed to 6
    decimals: 5e-7 absolute; H_e's entries reach 163, printed to 6 significant digits or more:
    5e-6; cond to 3 decimals)."""
    full = pinmodel.pin.buildModelFromUrdf(str(PATH), pinmodel.pin.JointModelFreeFlyer())
    full.gravity = pinmodel.pin.Motion.Zero()
    fid = full.getFrameId("ee")
    data = full.createData()
    qp = pinmodel.to_pin_q(np.zeros(3), [1, 0, 0, 0], pinmodel.default_q0())
    pinmodel.pin.framesForwardKinematics(full, data, qp)
    oMe = data.oMf[fid]
    np.testing.assert_allclose(oMe.translation, [-0.507806, -0.536343, 0.624681], atol=5e-7)
    quat = pinmodel.pin.Quaternion(oMe.rotation)
    np.testing.assert_allclose([quat.w, quat.x, quat.y, quat.z],
                               [0.192773, -0.116381, -0.232860, 0.946082], atol=5e-7)
    target_com = oMe.act(np.array(pinmodel.TARGET_COM))
    np.testing.assert_allclose(target_com, [-0.662800, -0.734212, 1.056913], atol=5e-7)
    assert sum(i.mass for i in full.inertias) + pinmodel.TARGET_MASS == pytest.approx(250.6)
    _, _, hp, _ = pinmodel.inverted_chain(full, data, qp, np.zeros(full.nv))
    he = hp[:6, :6]
    np.testing.assert_allclose(np.diag(he), [163.1, 163.1, 163.1, 152.22619, 142.872444,
                                             41.51224], atol=5e-6)
    np.testing.assert_allclose([he[0, 4], he[0, 5], he[3, 4]],
                               [-133.897867, 47.660855, -8.580857], atol=5e-7)
    np.testing.assert_allclose(hp[0, 6:], [17.596266, -87.058522, 42.836267, -37.813876,
                                           41.927925, 33.893097, -47.660855], atol=5e-7)
    assert np.linalg.cond(hp[:6, 6:]) == pytest.approx(35.716, abs=5e-4)


def test_mass_matrix_is_the_design_models(chapter):
    """The URDF through the reader and the DESIGN model of pinmodel (no target): one matrix."""
    design = pinmodel.build_model(with_target=False)
    ours = robotkit.from_robot(chapter)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, 7)
        qp = pinmodel.to_pin_q(rng.normal(size=3), [1, 0, 0, 0], q)
        m_design = robotkit.mass_matrix(design, qp)
        np.testing.assert_allclose(robotkit.mass_matrix(ours, qp), m_design, rtol=0,
                                   atol=1e-13 * np.abs(m_design).max())
