"""Writes the SSP 1.0 sources of dist/freefloat.ssp: four .ssd variants and the .ssv sets.

The variants differ only in the controller FMU and the adaptation-law parameter set, so they
are generated from one port table (DESIGN §5) instead of being kept in sync by hand. The
generated files are committed; tests/py/test_ssp_sources.py fails when they drift from this
script. Run from the repository root:  .venv/bin/python ssp/generate.py
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from lxml import etree

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
HERE = Path(__file__).resolve().parent

# SI units used by connectors and parameters: name -> base-unit exponents (SSP ssc:BaseUnit).
UNITS = {
    "1": {},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.s": {"kg": 1, "m": 1, "s": -1},
    "N.m.s": {"kg": 1, "m": 2, "s": -1},
    "J": {"kg": 1, "m": 2, "s": -2},
    "kg": {"kg": 1},
    "kg.m": {"kg": 1, "m": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "s": {"s": 1},
    "Hz": {"s": -1},
}

# Element units of the 6-vectors of DESIGN §5 (linear part first, then angular).
TWIST = ["m/s"] * 3 + ["rad/s"] * 3
ACC = ["m/s2"] * 3 + ["rad/s2"] * 3
WRENCH = ["N"] * 3 + ["N.m"] * 3
MOMENTUM = ["N.s"] * 3 + ["N.m.s"] * 3
PI_UNITS = ["kg"] + ["kg.m"] * 3 + ["kg.m2"] * 6  # π = (m, h, I_O) of DESIGN §3


def vec(name: str, units: list[str] | str, n: int | None = None) -> list[tuple[str, str]]:
    """Scalar connectors name[1..n] with one unit each (a list) or a common unit (a str)."""
    if isinstance(units, str):
        units = [units] * (n or 1)
    return [(f"{name}[{i + 1}]", u) for i, u in enumerate(units)]


# Ports per component kind: (inputs, outputs), each a list of (scalar name, unit).
PORTS = {
    "plant": (
        vec("qdd_cmd", "rad/s2", 7) + vec("tau", "N.m", 7) + vec("base_wrench", WRENCH),
        vec("q", "rad", 7) + vec("qd", "rad/s", 7) + vec("ee.r", "m", 3) + vec("ee.quat", "1", 4)
        + vec("ee.twist", TWIST) + vec("ee.acc", ACC) + vec("base.r", "m", 3)
        + vec("base.quat", "1", 4) + vec("base.twist", TWIST) + vec("ft.wrench", WRENCH)
        + vec("momentum", MOMENTUM) + [("kinetic_energy", "J")],
    ),
    "controller": (
        vec("q", "rad", 7) + vec("qd", "rad/s", 7) + vec("ee.r", "m", 3) + vec("ee.quat", "1", 4)
        + vec("ee.twist", TWIST) + vec("ref.r", "m", 3) + vec("ref.quat", "1", 4)
        + vec("ref.twist", TWIST) + vec("ref.acc", ACC) + vec("ahat", PI_UNITS),
        vec("qdd_cmd", "rad/s2", 7) + vec("s", TWIST) + vec("eta", TWIST) + vec("deta", ACC)
        + vec("e_p", "m", 3) + vec("e_o", "1", 3),
    ),
    "adaptation": (
        vec("ee.twist", TWIST) + vec("ee.acc", ACC) + vec("eta", TWIST) + vec("deta", ACC)
        + vec("s", TWIST) + vec("ft.wrench", WRENCH),
        vec("ahat", PI_UNITS),
    ),
    "sensor": (
        vec("true.ft.wrench", WRENCH) + vec("true.ee.twist", TWIST) + vec("true.ee.acc", ACC),
        vec("ft.wrench", WRENCH) + vec("ee.twist", TWIST) + vec("ee.acc", ACC),
    ),
    "trajectory": (
        [],
        vec("ref.r", "m", 3) + vec("ref.quat", "1", 4) + vec("ref.twist", TWIST)
        + vec("ref.acc", ACC),
    ),
}

# Connections: (from component, to component, arrays), an array a name of both ends or a
# (start, end) pair of names. Every element is connected. The sensor sits between the plant
# and the adaptation (DESIGN §11); its inputs are the plant's outputs with the prefix 'true.'.
WIRING = [
    ("trajectory", "controller", ["ref.r", "ref.quat", "ref.twist", "ref.acc"]),
    ("plant", "controller", ["q", "qd", "ee.r", "ee.quat", "ee.twist"]),
    ("adaptation", "controller", ["ahat"]),
    ("controller", "plant", ["qdd_cmd"]),
    ("plant", "sensor", [(a, "true." + a) for a in ("ee.twist", "ee.acc", "ft.wrench")]),
    ("sensor", "adaptation", ["ee.twist", "ee.acc", "ft.wrench"]),
    ("controller", "adaptation", ["eta", "deta", "s"]),
]

DESCRIPTIONS = {
    "plant": "Free-floating base, 7-DOF arm and grasped target (CVODE inside each step)",
    "controller": "Operational-space controller in inverted-chain form (chapter eq. 14)",
    "controller_gj": "Generalized-Jacobian resolved-acceleration controller (baseline)",
    "adaptation": "Target-parameter update law (none / gradient eq. 23 / composite eq. 25 / "
                  "composite on filtered signals)",
    "sensor": "Measured F/T wrench, twist and acceleration (identity unless a sensing set is "
              "bound)",
    "trajectory": "Desired end-effector trajectory of the Table 4 scenario (DESIGN §7)",
}

# name -> (description, controller FMU, law parameter set)
VARIANTS = {
    "SystemStructure": ("Adaptive operational-space control, gradient law (eq. 23)",
                        "controller", "law_gradient"),
    "NoAdaptation": ("Operational-space control without adaptation (ahat = ahat0 = 0)",
                     "controller", "law_none"),
    "Composite": ("Composite adaptive operational-space control (eq. 25)",
                  "controller", "law_composite"),
    "GeneralizedJacobian": ("Generalized-Jacobian controller baseline, gradient law",
                            "controller_gj", "law_gradient"),
    "CompositeFiltered": ("Composite law on filtered signals, no acceleration (DESIGN §11)",
                          "controller", "law_composite_filtered"),
}


def q(ns: str, tag: str) -> str:
    return f"{{{ns}}}{tag}"


def add_units(parent: etree._Element, tag_ns: str, used: set[str]) -> None:
    units = etree.SubElement(parent, q(tag_ns, "Units"))
    for name in sorted(used):
        unit = etree.SubElement(units, q(SSC, "Unit"), name=name)
        etree.SubElement(unit, q(SSC, "BaseUnit"), {k: str(v) for k, v in UNITS[name].items()})


def component(elements: etree._Element, name: str, fmu: str, bindings: list[str]) -> None:
    comp = etree.SubElement(elements, q(SSD, "Component"), name=name,
                            source=f"resources/{fmu}.fmu", description=DESCRIPTIONS[fmu],
                            type="application/x-fmu-sharedlibrary")
    conns = etree.SubElement(comp, q(SSD, "Connectors"))
    inputs, outputs = PORTS[name]
    # Inputs without a connection (plant tau, base_wrench) get no connector: SSP does not
    # need one, and fmpy's simulate_ssp mis-wires or rejects an unconnected input connector.
    wired = {end for _src, dst, arrays in WIRING if dst == name for _start, end in pairs(arrays)}
    inputs = [(p, u) for p, u in inputs if p.partition("[")[0] in wired]
    for kind, ports in (("input", inputs), ("output", outputs)):
        for port, unit in ports:
            c = etree.SubElement(conns, q(SSD, "Connector"), name=port, kind=kind)
            etree.SubElement(c, q(SSC, "Real"), unit=unit)
    if bindings:
        pbs = etree.SubElement(comp, q(SSD, "ParameterBindings"))
        for b in bindings:
            etree.SubElement(pbs, q(SSD, "ParameterBinding"), source=f"resources/{b}.ssv",
                             type="application/x-ssp-parameter-set")


def pairs(arrays: list) -> list[tuple[str, str]]:
    """(start array, end array) of a WIRING entry's arrays."""
    return [a if isinstance(a, tuple) else (a, a) for a in arrays]


def connections(system: etree._Element) -> None:
    conns = etree.SubElement(system, q(SSD, "Connections"))
    for src, dst, arrays in WIRING:
        for start, end in pairs(arrays):
            for port, _unit in PORTS[dst][0]:
                if port == end or port.startswith(end + "["):
                    etree.SubElement(conns, q(SSD, "Connection"), startElement=src,
                                     startConnector=start + port[len(end):], endElement=dst,
                                     endConnector=port)


def ssd(name: str) -> etree._ElementTree:
    description, controller_fmu, law = VARIANTS[name]
    root = etree.Element(q(SSD, "SystemStructureDescription"), nsmap={"ssd": SSD, "ssc": SSC},
                         version="1.0", name=name, description=description)
    system = etree.SubElement(root, q(SSD, "System"), name="FreeFloat",
                              description="Free-floating space robot grasping an unknown target")
    elements = etree.SubElement(system, q(SSD, "Elements"))
    # The first binding of each component carries what differs from the FMU defaults: some
    # importers (OSP libcosim) apply only the first ParameterBinding of a component.
    component(elements, "plant", "plant", ["robot", "target"])
    component(elements, "controller", controller_fmu, ["robot", "controller_gains"])
    component(elements, "adaptation", "adaptation", [law])
    component(elements, "trajectory", "trajectory", ["trajectory"])
    component(elements, "sensor", "sensor", [])  # identity at its defaults
    connections(system)
    add_units(root, SSD, {u for ins, outs in PORTS.values() for _, u in ins + outs})
    etree.SubElement(root, q(SSD, "DefaultExperiment"), startTime="0.0", stopTime="20.0")
    return etree.ElementTree(root)


def deg(a: float) -> float:
    return math.radians(a)


# Robot of DESIGN §2 (angles in rad; inertia order Ixx, Iyy, Izz, Ixy, Iyz, Ixz about the CoM).
JOINT_RPY_DEG = [(0, 0, 0), (-90, 0, 0), (90, 0, 0), (-90, 0, 0), (90, 0, 0), (-90, 0, 0),
                 (90, 0, 0)]
JOINT_XYZ = [(0.3, 0, 0.5), (0, 0, 0.3), (0, -0.4, 0), (0, 0, 0.4), (0, -0.2, 0), (0, 0, 0.2),
             (0, 0, 0)]
LINK_COM = [(0, 0, 0.15), (0, -0.2, 0), (0, 0, 0.2), (0, -0.1, 0), (0, 0, 0.1), (0, 0, 0),
            (0, 0, 0.075)]


def robot_set() -> list[tuple[str, float, str]]:
    p = [("robot.base.mass", 140.0, "kg")]
    p += [(f"robot.base.com[{i + 1}]", 0.0, "m") for i in range(3)]
    p += [(f"robot.base.inertia[{i + 1}]", v, "kg.m2")
          for i, v in enumerate((18.0, 20.0, 22.0, 0.0, 0.0, 0.0))]
    for j in range(7):
        k = f"robot.link[{j + 1}]"
        p.append((f"{k}.mass", 3.3, "kg"))
        p += [(f"{k}.com[{i + 1}]", float(v), "m") for i, v in enumerate(LINK_COM[j])]
        p += [(f"{k}.inertia[{i + 1}]", v, "kg.m2")
              for i, v in enumerate((0.0056, 0.0056, 0.0056, 0.0, 0.0, 0.0))]
        k = f"robot.joint[{j + 1}]"
        p += [(f"{k}.xyz[{i + 1}]", float(v), "m") for i, v in enumerate(JOINT_XYZ[j])]
        p += [(f"{k}.rpy[{i + 1}]", deg(v), "rad") for i, v in enumerate(JOINT_RPY_DEG[j])]
    p += [(f"robot.ee.xyz[{i + 1}]", v, "m") for i, v in enumerate((0.0, 0.0, 0.15))]
    p += [(f"robot.ee.rpy[{i + 1}]", 0.0, "rad") for i in range(3)]
    return p


def target_set() -> list[tuple[str, float, str]]:
    p = [("target.mass", 87.5, "kg")]
    p += [(f"target.com[{i + 1}]", v, "m") for i, v in enumerate((0.0, 0.0, 0.5))]
    p += [(f"target.inertia[{i + 1}]", v, "kg.m2")
          for i, v in enumerate((11.25, 12.5, 12.5, 0.0, 0.0, 0.0))]
    return p


GAMMA_INV = (5e3, 10.0, 10.0, 10.0, 5e2, 5e2, 5e2, 5e-4, 5e-4, 5e-4)  # chapter §6


def law_set(law: int) -> list[tuple[str, float, str]]:
    p: list[tuple[str, float, str]] = [("law", law, "")]
    p += [(f"gamma_inv[{i + 1}]", v, "") for i, v in enumerate(GAMMA_INV)]
    p += [(f"R[{i + 1}]", 0.5, "") for i in range(6)]
    p += [(f"ahat0[{i + 1}]", 0.0, u) for i, u in enumerate(PI_UNITS)]
    if law == 3:
        p.append(("filter.cutoff", ACC_CUTOFF, "Hz"))
    return p


# Realistic sensing (README "Sensing"): an ATI-class 6-axis F/T sensor and an encoder-derived
# twist; stated once here, not fitted to any result.
ACC_CUTOFF = 20.0  # Hz: differentiated acceleration, and law 3's filter (one bandwidth)
SENSING_REALISTIC = [
    ("ft.bias[1]", 0.2, "N"), ("ft.bias[2]", -0.15, "N"), ("ft.bias[3]", 0.1, "N"),
    ("ft.bias[4]", 0.01, "N.m"), ("ft.bias[5]", -0.008, "N.m"), ("ft.bias[6]", 0.005, "N.m"),
    ("ft.noise.force_std", 0.1, "N"), ("ft.noise.torque_std", 0.005, "N.m"),
    ("ft.filter.order", 2, ""), ("ft.filter.cutoff", 100.0, "Hz"),
    ("ft.sample_period", 1e-3, "s"), ("ft.delay", 0, ""),
    ("ft.resolution.force", 1 / 16, "N"), ("ft.resolution.torque", 1 / 752, "N.m"),
    ("twist.noise.linear_std", 1e-3, "m/s"), ("twist.noise.angular_std", 1e-3, "rad/s"),
    ("twist.filter.order", 1, ""), ("twist.filter.cutoff", 100.0, "Hz"),
    ("acc.source", "differentiated", ""), ("acc.filter.order", 2, ""),
    ("acc.filter.cutoff", ACC_CUTOFF, "Hz"),
    ("noise.seed", 1, ""),
]


def gains_set() -> list[tuple[str, float, str]]:
    p = [(f"Kv[{i + 1}]", v, "") for i, v in enumerate((10.0,) * 3 + (1000.0,) * 3)]
    p += [(f"Lambda[{i + 1}]", v, "") for i, v in enumerate((20.0,) * 3 + (3000.0,) * 3)]
    p.append(("k_null", 10.0, ""))
    return p


P0 = (-0.507806, -0.536343, 0.624681)          # DESIGN §2, end-effector at q0
QUAT0 = (0.192773, -0.116381, -0.232860, 0.946082)
U = (-0.457873, -0.507206, 0.730133)            # DESIGN §7, base CoM -> target CoM


def trajectory_set() -> list[tuple[str, float, str]]:
    p = [("A", 0.3, "m"), ("n", 4.0, ""), ("T", 20.0, "s")]
    p += [(f"u[{i + 1}]", v, "") for i, v in enumerate(U)]
    p += [(f"p0[{i + 1}]", v, "m") for i, v in enumerate(P0)]
    p += [(f"quat0[{i + 1}]", v, "") for i, v in enumerate(QUAT0)]
    return p


INTEGER_PARAMETERS = {"law", "ft.filter.order", "ft.delay", "twist.filter.order",
                      "acc.filter.order", "noise.seed"}

SETS = {
    "robot": ("Robot of DESIGN §2: base, links, joint placements, end-effector", robot_set),
    "target": ("True target of the chapter's Table 3 (plant only)", target_set),
    "controller_gains": ("Controller gains of the chapter §6", gains_set),
    "trajectory": ("Table 4 trajectory of DESIGN §7", trajectory_set),
    "law_none": ("No adaptation", lambda: law_set(0)),
    "law_gradient": ("Gradient law, eq. (23), chapter gains", lambda: law_set(1)),
    "law_composite": ("Composite law, eq. (25), chapter gains", lambda: law_set(2)),
    "law_composite_filtered": ("Composite law on filtered signals (law 3), chapter gains",
                               lambda: law_set(3)),
    "sensing_realistic": ("ATI-class F/T sensor (0.1 N / 0.005 N.m noise per sample, 1 kHz, "
                          "100 Hz low-pass, small bias), encoder twist, differentiated "
                          "acceleration (sensor)", lambda: SENSING_REALISTIC),
}


def ssv(name: str) -> etree._ElementTree:
    description, make = SETS[name]
    root = etree.Element(q(SSV, "ParameterSet"), nsmap={"ssv": SSV, "ssc": SSC},
                         version="1.0", name=name, description=description)
    params = etree.SubElement(root, q(SSV, "Parameters"))
    used: set[str] = set()
    for pname, value, unit in make():
        p = etree.SubElement(params, q(SSV, "Parameter"), name=pname)
        if isinstance(value, str):
            etree.SubElement(p, q(SSV, "Enumeration"), value=value)
        elif pname in INTEGER_PARAMETERS:
            etree.SubElement(p, q(SSV, "Integer"), value=str(int(value)))
        elif unit:
            etree.SubElement(p, q(SSV, "Real"), value=repr(float(value)), unit=unit)
            used.add(unit)
        else:
            etree.SubElement(p, q(SSV, "Real"), value=repr(float(value)))
    if used:
        add_units(root, SSV, used)
    return etree.ElementTree(root)


def render(tree: etree._ElementTree) -> bytes:
    return etree.tostring(tree, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def sources() -> dict[str, bytes]:
    """File name (relative to ssp/) -> content of every generated source."""
    out = {f"{name}.ssd": render(ssd(name)) for name in VARIANTS}
    out.update({f"resources/{name}.ssv": render(ssv(name)) for name in SETS})
    return out


def main() -> int:
    for rel, content in sources().items():
        path = HERE / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content)
        print(f"wrote ssp/{rel}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
