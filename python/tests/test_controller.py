"""`sac.Controller` and `sac.Scenario` from Python: shapes, the start, and the step's guard."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sac
from conftest import PAPER


@pytest.fixture
def sc():
    return sac.load_scenario(str(PAPER))


def tip(q, length):
    """Forward kinematics of the two-link arm (docs/model.md §1)."""
    l1, l2 = length
    return np.array(
        [l1 * math.cos(q[0]) + l2 * math.cos(q[0] + q[1]), l1 * math.sin(q[0]) + l2 * math.sin(q[0] + q[1])]
    )


def test_scenario_reads_the_file_s_sections(sc):
    assert sc.dt == 0.001
    assert sc.duration == 60.0
    assert sc.steps == 60001
    assert sorted(sc.controllers) == ["dmsac", "dsac", "fuzzy"]
    assert sc.columns[0] == "t" and sc.columns[-1] == "tau2" and len(sc.columns) == 19


def test_the_start_puts_the_tip_on_the_path_s_start_with_the_elbow_of_the_file(sc):
    q0 = sc.start_joints()
    assert q0.dtype == np.float64 and q0.shape == (2,)
    u0 = sc.desired(0.0)
    assert u0.shape == (2, 2)
    np.testing.assert_allclose(tip(q0, sc.two_link["length"]), u0[0], atol=1e-12)
    assert q0[1] > 0  # elbow = "positive"


def test_desired_is_the_square_path(sc):
    # The square of side 12.6 m centred at the origin, one lap in 60 s, from the lower-right
    # corner counter-clockwise: 15 s a side at 12.6 / 15 = 0.84 m/s (docs/model.md §7).
    np.testing.assert_allclose(sc.desired(7.5), [[6.3, 0.0], [0.0, 0.84]], atol=1e-12)
    np.testing.assert_allclose(sc.desired(22.5), [[0.0, 6.3], [-0.84, 0.0]], atol=1e-12)


def test_a_step_returns_n_torques_and_last_reports_it(sc):
    ctrl = sc.controller("dsac")
    q0 = sc.start_joints()
    tau = ctrl.step(q0, np.zeros(2), sc.desired(0.001))
    assert tau.dtype == np.float64 and tau.shape == (2,)
    last = ctrl.last
    assert set(last) == {"e_y", "y_m", "force", "gains", "fault", "saturated"}
    assert last["fault"] is None and last["saturated"] is False
    assert last["e_y"].shape == (2, 2) and last["force"].shape == (2,)
    assert last["gains"].shape == (24,)  # DSAC: K_e, K_x, K_u, each P and I over 4 channels


def test_a_nan_measurement_is_ignored_with_zero_torque_and_a_fault(sc):
    q0 = sc.start_joints()
    a, b = sc.controller("dsac"), sc.controller("dsac")
    for k in range(50):
        u = sc.desired(k * sc.dt)
        a.step(q0, [0.0, 0.0], u)
        b.step(q0, [0.0, 0.0], u)
    tau = a.step([math.nan, q0[1]], [0.0, 0.0], sc.desired(0.05))
    np.testing.assert_array_equal(tau, [0.0, 0.0])
    assert a.last["fault"] == "non_finite_input"
    # The ignored step left the state as it was: both controllers go on alike.
    u = sc.desired(0.05)
    np.testing.assert_array_equal(a.step(q0, [0.0, 0.0], u), b.step(q0, [0.0, 0.0], u))
    assert a.last["fault"] is None


def test_reset_restarts_at_rest(sc):
    q0 = sc.start_joints()
    ctrl = sc.controller("fuzzy")
    first = ctrl.step(q0, [0.0, 0.0], sc.desired(0.0))
    for k in range(1, 100):
        ctrl.step(q0, [0.1, 0.0], sc.desired(k * sc.dt))
    ctrl.reset(q0)
    np.testing.assert_array_equal(ctrl.step(q0, [0.0, 0.0], sc.desired(0.0)), first)


def test_lists_and_flat_commands_are_accepted(sc):
    q0 = sc.start_joints()
    a, b = sc.controller("dmsac"), sc.controller("dmsac")
    u = sc.desired(0.2)
    np.testing.assert_array_equal(a.step(list(q0), [0, 0], u), b.step(q0, np.zeros(2), u.ravel()))


@pytest.mark.parametrize(
    "q, q_dot, u_m",
    [([0.0], [0.0, 0.0], np.zeros((2, 2))), ([0.0, 0.0], [0.0, 0.0], np.zeros(3)), ([0.0, 0.0], [0.0, 0.0], np.zeros((2, 3)))],
)
def test_wrong_lengths_are_value_errors(sc, q, q_dot, u_m):
    with pytest.raises(ValueError):
        sc.controller("dsac").step(q, q_dot, u_m)


def test_an_unknown_controller_is_a_key_error(sc):
    with pytest.raises(KeyError, match="unknown controller"):
        sc.controller("pid")
    with pytest.raises(KeyError):
        sac.simulate(str(PAPER), ["pid"])
