"""The dynamics core on kinematic trees against Pinocchio 4.1, through the test-only C API.

Trees built in code (pinmodel.random_tree): two arms of 7 and 5 joints on the base with a
2-joint branch off the middle of the first (the ee at the end of either arm or of the branch),
and the 24-joint tree of four arms; random placements, random physical inertias, a random
payload on the ee joint; Pinocchio's model of the same tree has a JointModelFreeFlyer root and
zero gravity. For random states: every joint frame and the ee frame, mass matrix, Coriolis
matrix (computeCoriolisMatrix), nle, RNEA, forward dynamics (aba), the base acceleration of the
acceleration actuation, ee Jacobian and its time variation (zero columns off the ee chain), ee
acceleration, momentum, kinetic energy, and H', C' through T (DESIGN §3, also their task rows).

Tolerance. Each quantity is compared relative to its largest entry (the oracle's scale). Both
sides compute in double precision (eps = 2.2e-16) along paths of at most 24 joints: a frame is a
product of at most 2 x 24 placements (each rounding by a few eps), M and C are sums of at most
25 bodies of products of such frames with inertias, so the rounding of either side is bounded
by some 25 x 25 x 4 eps ~ 6e-13 of the scale, and observed at ~1e-14; RTOL = 1e-12 holds every
quantity that is a product and sum of these (kinematics, M, C, nle, RNEA, J, dJ, aee, momentum,
energy, T, dT, H', C'). Two quantities solve a linear system, and a backward-stable solve
(LDLT here, Pinocchio's ABA there) bounds their relative error only by n eps cond(A), cond(M) up
to ~1e4 for these random bodies: forward dynamics (A = M, n = nv) and the base acceleration of
the acceleration actuation (A = H_bb, n = 6) take max(1e-12, 4 n eps cond(A)) per sample, from
the oracle's own matrix (observed: ~3e-14). Any wrong term (an inertia on the wrong body, a
missing subtree, a column on the wrong joint) changes a quantity at O(1e-2) or more.
"""

from __future__ import annotations

import numpy as np
import pinmodel as pm
import pinocchio as pin
import pytest

RTOL = 1e-12
N_SAMPLES = 12


@pytest.fixture(scope="module")
def core(build_dir):
    path = build_dir / "tests" / "libffdyn_capi.so"
    assert path.is_file(), f"{path} missing: build the target ffdyn_capi (make build)"
    return pm.TreeCore(path)


def relerr(ours, ref):
    ours, ref = np.asarray(ours), np.asarray(ref)
    return np.max(np.abs(ours - ref)) / max(np.max(np.abs(ref)), 1e-300)


def random_state(rng, nj):
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    x = np.concatenate([rng.normal(size=3), quat, rng.uniform(-np.pi, np.pi, nj)])
    v = np.concatenate([0.5 * rng.normal(size=6), rng.normal(size=nj)])
    return x, v, rng.normal(size=6 + nj), 10.0 * rng.normal(size=6 + nj)


def oracle(tree: pm.Tree, model: pin.Model, x, v, vdot, tau) -> dict[str, np.ndarray]:
    """Every quantity of ffdyn_tree_eval from Pinocchio."""
    data = model.createData()
    q = pm.to_pin_q(x[:3], x[3:7], x[7:])
    fid = model.getFrameId("ee")
    pin.forwardKinematics(model, data, q, v, vdot)
    pin.updateFramePlacements(model, data)
    ref = {"oMi": np.array([np.concatenate([data.oMi[i].rotation.ravel(), data.oMi[i].translation])
                            for i in range(1, model.njoints)]),
           "oMee": np.concatenate([data.oMf[fid].rotation.ravel(), data.oMf[fid].translation]),
           "aee": pin.getFrameAcceleration(model, data, fid, pin.LOCAL).vector.copy()}
    m = pm.mass_matrix(model, data, q)
    ref["M"] = m
    ref["C"] = pin.computeCoriolisMatrix(model, data, q, v).copy()
    ref["nle"] = pin.nonLinearEffects(model, data, q, v).copy()
    ref["rnea"] = pin.rnea(model, data, q, v, vdot).copy()
    ref["ddq"] = pin.aba(model, data, q, v, tau).copy()
    pin.computeJointJacobiansTimeVariation(model, data, q, v)
    pin.updateFramePlacements(model, data)
    ref["J"] = pin.getFrameJacobian(model, data, fid, pin.LOCAL).copy()
    ref["dJ"] = pin.getFrameJacobianTimeVariation(model, data, fid, pin.LOCAL).copy()
    ref["nu"] = ref["J"] @ v
    qdd = vdot[6:]
    ddq_b = np.concatenate([-np.linalg.solve(m[:6, :6], m[:6, 6:] @ qdd + ref["nle"][:6]), qdd])
    ref["ddq_b"] = ddq_b
    ref["h"] = pm.total_momentum(model, data, q, v)
    ref["ke"] = np.array([pin.computeKineticEnergy(model, data, q, v)])
    ref["T"], ref["dT"], ref["Hp"], ref["Cp"] = pm.inverted_chain(model, data, q, v)
    ref["Hp_top"], ref["Cp_top"] = ref["Hp"][:6], ref["Cp"][:6]
    ref["vb"] = v[:6]
    return ref


def solve_tol(a):
    """The first-order bound of a backward-stable solve (LDLT): n eps cond(A) relative, 4 x."""
    return 4.0 * a.shape[0] * np.finfo(float).eps * np.linalg.cond(a)


def off_chain(parent, ee_joint):
    on, k = set(), ee_joint
    while k > 0:
        on.add(k)
        k = parent[k - 1]
    return [j for j in range(1, len(parent) + 1) if j not in on]


CASES = [("two arms, ee on arm A", pm.TWO_ARMS, 9), ("two arms, ee on arm B", pm.TWO_ARMS, 14),
         ("two arms, ee on the branch", pm.TWO_ARMS, 6), ("24 joints", pm.FOUR_ARMS, 18),
         ("24 joints, ee mid-arm", pm.FOUR_ARMS, 9)]


@pytest.mark.parametrize("name,parent,ee_joint", CASES, ids=[c[0] for c in CASES])
def test_tree_against_pinocchio(core, name, parent, ee_joint):
    rng = np.random.default_rng([33, ee_joint, len(parent)])
    errors = {}
    for sample in range(N_SAMPLES):
        tree = pm.random_tree(rng, parent, ee_joint, payload=sample % 3 != 2)
        model = tree.pinocchio()
        x, v, vdot, tau = random_state(rng, tree.nj)
        ours = core.eval(tree, x, v, vdot, tau)
        ref = oracle(tree, model, x, v, vdot, tau)
        nv = 6 + tree.nj
        tol = {"ddq": max(RTOL, solve_tol(ref["M"])),
               "ddq_b": max(RTOL, solve_tol(ref["M"][:6, :6]))}
        for key, r in ref.items():
            err = relerr(ours[key], r)
            errors[key] = max(errors.get(key, 0.0), err)
            assert err < tol.get(key, RTOL), (f"{name}, sample {sample}: {key} relative error "
                                              f"{err:.3e} (tolerance {tol.get(key, RTOL):.1e})")
        assert nv == ours["M"].shape[0]
        off = [5 + j for j in off_chain(parent, ee_joint)]
        assert off and np.all(ours["J"][:, off] == 0.0) and np.all(ours["dJ"][:, off] == 0.0)
    print(name, {k: f"{e:.1e}" for k, e in errors.items()})


def test_a_wrong_parent_is_caught(core):
    """The comparison can fail: the core given the branch on joint 3 instead of joint 4 (a valid
    tree, another robot) is far from Pinocchio's model of the true one."""
    rng = np.random.default_rng(5)
    tree = pm.random_tree(rng, pm.TWO_ARMS, 9)
    x, v, vdot, tau = random_state(rng, tree.nj)
    ref = oracle(tree, tree.pinocchio(), x, v, vdot, tau)
    wrong = pm.Tree(**{**tree.__dict__, "parent": [3 if i == 4 else p
                                                  for i, p in enumerate(tree.parent)]})
    assert wrong.parent[4] == 3
    ours = core.eval(wrong, x, v, vdot, tau)
    for key in ("oMi", "M", "C", "nle", "h"):
        assert relerr(ours[key], ref[key]) > 1e-3, key


def permuted(tree: pm.Tree, order):
    """The same robot with its joints renumbered: new joint i + 1 is old joint order[i]."""
    new = {old: i + 1 for i, old in enumerate(order)}
    new[0] = 0
    return pm.Tree([new[tree.parent[o - 1]] for o in order], new[tree.ee_joint], tree.base,
                   [tree.placements[o - 1] for o in order], [tree.links[o - 1] for o in order],
                   tree.ee, tree.payload)


def contiguous_subtrees(parent):
    """Per joint: is its subtree (itself and its descendants) a run of consecutive numbers?"""
    out = []
    for k in range(1, len(parent) + 1):
        sub = {k}
        for j in range(k + 1, len(parent) + 1):
            if parent[j - 1] in sub:
                sub.add(j)
        out.append(max(sub) - min(sub) + 1 == len(sub))
    return out


def test_any_parents_first_numbering_is_the_same_robot(core):
    """Parents first is all the core needs: numbered breadth first (arm A's and arm B's joints
    interleaved, no subtree a run of consecutive numbers), the robot has the same M, C, nle,
    J, dJ, H' and C' up to the permutation of the joints (the reference: Pinocchio's model of
    the depth-first numbering)."""
    rng = np.random.default_rng(7)
    tree = pm.random_tree(rng, pm.TWO_ARMS, 9)
    depth = {0: 0}
    for j, p in enumerate(tree.parent, start=1):
        depth[j] = depth[p] + 1
    order = sorted(range(1, tree.nj + 1), key=lambda j: (depth[j], j))
    other = permuted(tree, order)
    assert all(p < i + 1 for i, p in enumerate(other.parent))
    assert not all(contiguous_subtrees(other.parent)) and all(contiguous_subtrees(tree.parent))
    x, v, vdot, tau = random_state(rng, tree.nj)
    ref = oracle(tree, tree.pinocchio(), x, v, vdot, tau)
    cols = list(range(6)) + [5 + o for o in order]  # new column k is old column cols[k]
    xo = np.concatenate([x[:7], x[7:][np.array(order) - 1]])
    ours = core.eval(other, xo, v[cols], vdot[cols], tau[cols])
    for key in ("M", "C", "T", "dT", "Hp", "Cp"):
        assert relerr(ours[key], ref[key][np.ix_(cols, cols)]) < RTOL, key
    for key in ("nle", "rnea"):
        assert relerr(ours[key], ref[key][cols]) < RTOL, key
    for key in ("J", "dJ"):
        assert relerr(ours[key], ref[key][:, cols]) < RTOL, key
    assert relerr(ours["ddq"], ref["ddq"][cols]) < max(RTOL, solve_tol(ref["M"]))
    assert relerr(ours["oMi"][1:], ref["oMi"][1:][np.array(order) - 1]) < RTOL


def test_the_chapters_robot_as_a_tree_is_the_serial_chain(core):
    """buildTreeModel with parent[i] = i and the ee on joint 7 is the chapter's robot: the same
    numbers as Pinocchio's pinmodel.build_model (whose test is test_dynamics_pinocchio.py)."""
    rng = np.random.default_rng(11)
    model = pm.build_model(with_target=True)
    inertias = [model.inertias[i] for i in range(model.njoints)]
    placements = [model.jointPlacements[i] for i in range(2, model.njoints)]
    target = pin.Inertia.FromDynamicParameters(pm.pi_to_pin(pm.TARGET_PI))
    ee = model.frames[model.getFrameId("ee")].placement
    links = [pin.Inertia(pm.LINK_MASS, np.array(c, dtype=float), pm.LINK_INERTIA)
             for c in pm.LINK_COM]
    tree = pm.Tree(list(range(7)), 7, inertias[1], placements, links, ee, target)
    for _ in range(5):
        x, v, vdot, tau = random_state(rng, 7)
        ref = oracle(tree, model, x, v, vdot, tau)
        ours = core.eval(tree, x, v, vdot, tau)
        for key in ("oMi", "M", "C", "nle", "J", "dJ", "Hp", "Cp", "h"):
            assert relerr(ours[key], ref[key]) < RTOL, key


BAD = [  # (nj, parent, ee joint, the message)
    (5, [0, 1, 2, 9, 3], 5, "joint 4: parent 9 does not exist (0 = the base, 1..3 = the joints "
     "before it)"),
    (5, [0, 1, 3, 2, 4], 5, "joint 3: parent 3 does not exist (0 = the base, 1..2 = the joints "
     "before it)"),  # a loop: joint 3 its own parent
    (4, [0, 4, 1, 2], 4, "joint 2: parent 4 does not exist (0 = the base, 1 = the joint before "
     "it)"),  # a loop 2 -> 4 -> 2: a parent not before its child
    (3, [-1, 0, 1], 3, "joint 1: parent -1 does not exist (0 = the base, joint 1 is the first)"),
    (30, [0] + list(range(1, 30)), 30, "24 joints at most, got 30"),
    (5, [0, 1, 2, 3, 4], 0, "ee joint 0 does not exist (1..5 = the joints)"),
    (5, [0, 1, 2, 3, 4], 6, "ee joint 6 does not exist (1..5 = the joints)"),
]


@pytest.mark.parametrize("nj,parent,ee_joint,message", BAD)
def test_bad_trees_are_refused_in_one_line(core, nj, parent, ee_joint, message):
    rng = np.random.default_rng(nj)
    spec = pm.random_tree(rng, [0] * nj, 1).spec()
    with pytest.raises(ValueError) as err:
        core.build(parent, ee_joint, spec)
    assert str(err.value) == message
    # RobotParams (validate, buildModel): the same line; there eeJoint 0 is the last joint
    if nj <= 24 and ee_joint != 0:
        with pytest.raises(ValueError) as err:
            core.params(nj, parent, ee_joint)
        assert str(err.value) == message.replace("joints)", "joints, 0 = the last)") \
            if message.startswith("ee joint") else message
    elif nj > 24:
        with pytest.raises(ValueError, match="^24 joints at most, got 30$"):
            core.params(nj, parent, ee_joint)


def test_good_trees_pass_robot_params(core):
    core.params(7, list(range(7)), 0)  # the chapter's robot: the defaults
    core.params(24, pm.FOUR_ARMS, 18)
    core.params(14, pm.TWO_ARMS, 0)
