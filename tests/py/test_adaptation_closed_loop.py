"""The Table 4 scenario of DESIGN §7 in closed loop through the master (freefloat.master) on the
variants of dist/freefloat.ssp (plant, controller, trajectory, adaptation; 1 ms, 20 s,
acceleration actuation, chapter gains, ahat0 = 0): the adaptation laws must pay off as issue 5
demands. The run of each law is the session's shared one (conftest table4_run)."""

import numpy as np

from freefloat.report.analysis import columns, rms_position_error

M_TRUE = 87.5  # kg, DESIGN §2


def test_gradient_law_at_least_40_percent_below_no_adaptation(table4_run):
    none, grad = table4_run("none"), table4_run("gradient")
    assert none.parameters["adaptation.law"] == 0 and grad.parameters["adaptation.law"] == 1
    assert np.all(columns(none.data, "adaptation.ahat", 10) == 0.0)  # law 0 held ahat0 = 0
    assert rms_position_error(grad.data) <= 0.6 * rms_position_error(none.data)


def test_composite_law_at_least_30_percent_below_gradient(table4_run):
    grad, comp = table4_run("gradient"), table4_run("composite")
    assert comp.parameters["adaptation.law"] == 2
    assert rms_position_error(comp.data) <= 0.7 * rms_position_error(grad.data)


def test_composite_mass_estimate_within_2_percent(table4_run):
    mass = table4_run("composite").data["adaptation.ahat[1]"][-1]
    assert abs(mass - M_TRUE) <= 0.02 * M_TRUE, mass

