"""Every parameter of every FMU for dist/ can be set from OSP libcosim (pip libcosimpy).

libcosim lists no Enumeration variable (its variable types are Real, Integer, Boolean and
String), so `actuation` (plant) and `shape` (trajectory) cannot be set from it. Each
Enumeration parameter therefore has an Integer twin, `<name>_code`, stored in the same field of
the FMU: tools that show Enumeration items keep the named variable, libcosim sets the twin.
Here: libcosim lists every other parameter, and setting the twin as a libcosim initial value
changes what the FMU does (the plant follows a joint torque only in torque mode; the
trajectory leaves the Table 4 line only for another shape).
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from fmpy import read_model_description
from test_win64_wine import dist_names


def libcosim_run(fmu: pathlib.Path, integers: dict[str, int], reals: dict[str, float],
                 outputs: list[str], stop: float = 0.2, step: float = 1e-3):
    """Runs the FMU alone in libcosim with these initial values; the outputs at stop."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=round(step * 1e9))
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name="x"))
    vrs = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    for name, value in integers.items():
        assert ex.integer_initial_value(idx, vrs[name], value), name
    for name, value in reals.items():
        assert ex.real_initial_value(idx, vrs[name], value), name
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(round(stop * 1e9)), f"libcosim could not run {fmu.name}"
    values = obs.last_real_values(idx, [vrs[n] for n in outputs])
    return vrs, np.array(values)


@pytest.mark.parametrize("name", dist_names())
def test_libcosim_lists_every_parameter_or_its_integer_twin(name, dist_dir):
    fmu = dist_dir / f"{name}.fmu"
    md = read_model_description(str(fmu))
    vrs, _ = libcosim_run(fmu, {}, {}, [], stop=1e-3)
    for v in md.modelVariables:
        if v.causality != "parameter":
            continue
        if v.type == "Enumeration":
            twin = next((w for w in md.modelVariables if w.name == f"{v.name}_code"), None)
            assert twin is not None and twin.type == "Integer", f"{name}.{v.name}: no twin"
            assert twin.valueReference != v.valueReference and twin.start == v.start
            assert f"{v.name}_code" in vrs, f"libcosim does not list {name}.{v.name}_code"
        else:
            assert v.name in vrs, f"libcosim does not list {name}.{v.name} ({v.type})"


def test_plant_actuation_code_from_libcosim(dist_fmu):
    # A joint torque moves the joint only when the plant integrates torques (mode 2); in the
    # default acceleration mode tau is ignored and the robot stays at rest.
    push = {"tau[1]": 50.0}
    vrs, rest = libcosim_run(dist_fmu("plant"), {}, push, ["qd[1]"])
    _, moving = libcosim_run(dist_fmu("plant"), {"actuation_code": 2}, push, ["qd[1]"])
    assert abs(rest[0]) < 1e-12 and abs(moving[0]) > 1e-3, (rest, moving)


def test_trajectory_shape_code_from_libcosim(dist_fmu):
    # Table 4 moves along the fixed line u; the circle (shape 3) leaves it.
    refs = ["ref.r[1]", "ref.r[2]", "ref.r[3]"]
    _, line = libcosim_run(dist_fmu("trajectory"), {}, {}, refs, stop=2.0)
    _, circle = libcosim_run(dist_fmu("trajectory"), {"shape_code": 3}, {}, refs, stop=2.0)
    assert np.linalg.norm(line - circle) > 1e-3, (line, circle)


def test_plant_limits_mode_code_from_libcosim(dist_fmu):
    # limits.mode is the fourth Enumeration: its twin limits.mode_code set from libcosim
    # saturates the joint torque at limits.effort (10 N.m against the 50 N.m pushed), so the
    # joint speeds up about 5 times less than with the limits ignored (mode 1, the default);
    # a factor above 3 leaves room for the coupling of the other joints and the base.
    push = {"tau[1]": 50.0, "limits.effort[1]": 10.0}
    _, ignored = libcosim_run(dist_fmu("plant"), {"actuation_code": 2}, push, ["qd[1]"])
    _, clipped = libcosim_run(dist_fmu("plant"), {"actuation_code": 2, "limits.mode_code": 2},
                              push, ["qd[1]"])
    assert abs(clipped[0]) > 1e-4 and abs(ignored[0]) > 3 * abs(clipped[0]), (ignored, clipped)
