"""MuJoCo as an independent plant: the same controllers through MuJoCo's arm give our metrics.

Both plants integrate the same equations of motion (docs/model.md §1) with classical RK4 at the
scenario's dt, so their trajectories agree to round-off; the bound is the 1e-6 m the README
states for the closed loop (positions, errors, overshoots), and 1e-6 relative for torques.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import mujoco_paper
import sac
from conftest import PAPER

TOL_M = 1e-6


@pytest.fixture(scope="module")
def sc():
    return sac.load_scenario(str(PAPER))


@pytest.fixture(scope="module")
def model(sc):
    return mujoco.MjModel.from_xml_string(mujoco_paper.mjcf(sc))


@pytest.fixture(scope="module")
def ours():
    return sac.simulate(str(PAPER))


def test_the_model_has_the_closed_form_mass_matrix(sc, model):
    # M(q) = [[a + 2b cos q2, d + b cos q2], [d + b cos q2, d]] with
    # a = m1 lc1² + m2 (l1² + lc2²) + I1 + I2, b = m2 l1 lc2, d = m2 lc2² + I2 (docs/model.md §1).
    arm = sc.two_link
    (m1, m2), (l1, _), (c1, c2), (i1, i2) = (arm[k] for k in ("mass", "length", "com", "inertia"))
    a = m1 * c1**2 + m2 * (l1**2 + c2**2) + i1 + i2
    b, d = m2 * l1 * c2, m2 * c2**2 + i2
    data = mujoco.MjData(model)
    for q in ([0.0, 0.0], [0.3, 1.2], [-2.0, -0.7]):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        full = np.zeros((2, 2))
        for j in range(2):
            unit = np.eye(2)[j]
            column = np.zeros(2)
            mujoco.mj_mulM(model, data, column, unit)
            full[:, j] = column
        c = math.cos(q[1])
        np.testing.assert_allclose(full, [[a + 2 * b * c, d + b * c], [d + b * c, d]], rtol=1e-12)


def test_the_model_has_no_damping_armature_friction_limits_or_contacts(model):
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert not model.dof_damping.any() and not model.dof_armature.any()
    assert not model.dof_frictionloss.any() and not model.jnt_limited.any()
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert not model.opt.gravity.any()


@pytest.mark.parametrize("name", ["dsac", "fuzzy", "dmsac"])
def test_every_controller_through_mujoco_gives_our_metrics(sc, model, ours, name):
    log, metrics, _ = mujoco_paper.closed_loop(sc, name, model)
    ref = ours[name]
    assert log.shape == ref.log.shape
    assert np.hypot(log["x"] - ref.log["x"], log["y"] - ref.log["y"]).max() < TOL_M
    assert metrics["steps"] == ref.metrics["steps"] and metrics["diverged_at_s"] is None
    for key in ("rms_error_m", "max_error_m", "rms_model_error_m"):
        assert abs(metrics[key] - ref.metrics[key]) < TOL_M, key
    np.testing.assert_allclose(metrics["overshoot_m"], ref.metrics["overshoot_m"], rtol=0, atol=TOL_M)
    np.testing.assert_allclose(metrics["peak_torque_nm"], ref.metrics["peak_torque_nm"], rtol=1e-6)


# URDF robots: MuJoCo loads the URDF itself (its own parser, its own inverse dynamics) and the
# chain is ours (SerialChain: CRBA and RNEA, docs/model.md). Two seconds of each shipped robot
# scenario without [faults], every controller, against sac.simulate of the same two seconds.
URDF_SCENARIOS = ["planar3.toml", "puma560.toml", "panda.toml"]


def shortened(tmp_path, name: str, seconds: float):
    """A copy of scenario `name` in tmp_path that runs `seconds`, its URDF path made absolute."""
    from conftest import SCENARIOS

    text = (SCENARIOS / name).read_text()
    start = text.index("duration = ")
    text = text[:start] + f"duration = {seconds}" + text[text.index("\n", start) :]
    start = text.index('urdf = "') + len('urdf = "')
    end = text.index('"', start)
    text = text[:start] + str((SCENARIOS / text[start:end]).resolve()) + text[end:]
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("scenario", URDF_SCENARIOS)
def test_urdf_robots_through_mujoco_follow_our_chain(tmp_path, scenario):
    path = shortened(tmp_path, scenario, 2.0)
    sc = sac.load_scenario(str(path))
    assert sc.urdf is not None and not sc.has_faults
    model = mujoco_paper.model_of(sc)
    ours = sac.simulate(str(path))
    for name in sc.controllers:
        log, metrics, _ = mujoco_paper.closed_loop(sc, name, model)
        ref = ours[name].log
        gap = np.sqrt(sum((log[a] - ref[a]) ** 2 for a in sc.axes)).max()
        assert gap < TOL_M, (scenario, name, gap)
        for key in ("rms_error_m", "max_error_m", "rms_model_error_m"):
            assert abs(metrics[key] - ours[name].metrics[key]) < TOL_M, (scenario, name, key)
