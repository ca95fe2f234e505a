"""MuJoCo as an independent plant: the same controllers through MuJoCo's arm give our metrics.

Both plants integrate the same equations of motion (docs/model.md §1, with the joints' damping
and armature where the scenario has them) with classical RK4 at dt / plant_substeps, so their
trajectories agree to round-off; the bound is the 1e-6 m the README states for the closed loop
(positions, errors, overshoots), and 1e-6 relative for torques. Coulomb friction is not compared
(MuJoCo's frictionloss is a constraint, not our smooth model): the example refuses it.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import mujoco_paper
import sac
from conftest import PAPER, shortened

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


def test_without_joint_terms_the_model_has_no_damping_armature_friction_limits_or_contacts(sc, model):
    # The paper's scenario sets none of [plant] damping, friction, armature or [sim] plant_substeps.
    assert sc.damping == [0.0, 0.0] and sc.armature == [0.0, 0.0] and sc.friction == [0.0, 0.0]
    assert sc.plant_substeps == 1 and sc.stops is None and sc.torque_limit is None
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 and model.opt.timestep == sc.dt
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


@pytest.mark.parametrize("scenario", URDF_SCENARIOS)
def test_urdf_robots_through_mujoco_follow_our_chain(tmp_path, scenario):
    path = shortened(tmp_path, scenario, 2.0)
    sc = sac.load_scenario(str(path))
    assert sc.urdf is not None and not sc.has_faults
    assert_mujoco_follows_our_plant(path, scenario)


def assert_mujoco_follows_our_plant(path, what: str) -> None:
    """Every controller of scenario `path` through MuJoCo within TOL_M of sac.simulate."""
    sc = sac.load_scenario(str(path))
    model = mujoco_paper.model_of(sc)
    ours = sac.simulate(str(path))
    for name in sc.controllers:
        log, metrics, _ = mujoco_paper.closed_loop(sc, name, model)
        ref = ours[name].log
        assert log.dtype.names == ref.dtype.names and log.shape == ref.shape, (what, name)
        gap = np.sqrt(sum((log[a] - ref[a]) ** 2 for a in sc.axes)).max()
        assert gap < TOL_M, (what, name, gap)
        assert metrics["diverged_at_s"] is None and ours[name].metrics["diverged_at_s"] is None
        for key in ("rms_error_m", "max_error_m", "rms_model_error_m"):
            assert abs(metrics[key] - ours[name].metrics[key]) < TOL_M, (what, name, key)


# Damping and armature of the order of the PUMA's motors seen through their gears (viscous
# friction and rotor inertia times the gear ratio squared), on the first three joints.
PUMA_JOINTS = {"damping": [5.8, 9.5, 4.0], "armature": [0.78, 2.3, 0.58]}


def test_damping_armature_and_substeps_through_mujoco_follow_our_plant(tmp_path):
    # puma560: gravity, continuous joints (no stops, no effort limits), two plant steps a sample.
    path = shortened(tmp_path, "puma560.toml", 2.0, plant=PUMA_JOINTS, sim={"plant_substeps": 2})
    sc = sac.load_scenario(str(path))
    assert sc.damping == PUMA_JOINTS["damping"] and sc.armature == PUMA_JOINTS["armature"]
    assert sc.plant_substeps == 2 and sc.stops is None and sc.torque_limit is None
    assert not any(sc.friction)
    model = mujoco_paper.model_of(sc)
    np.testing.assert_array_equal(model.dof_damping, sc.damping)
    np.testing.assert_array_equal(model.dof_armature, sc.armature)
    assert model.opt.timestep == sc.dt / 2 and model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert_mujoco_follows_our_plant(path, "puma560 with damping, armature, 2 sub-steps")


def test_the_joint_terms_move_the_tip_far_beyond_the_tolerance(tmp_path):
    # The agreement above is not that of two frictionless arms: the terms change the run.
    (tmp_path / "plain").mkdir()
    plain = shortened(tmp_path / "plain", "puma560.toml", 2.0)
    real = shortened(tmp_path, "puma560.toml", 2.0, plant=PUMA_JOINTS, sim={"plant_substeps": 2})
    plain, damped = (sac.simulate(str(p), ["dsac"])["dsac"].log for p in (plain, real))
    gap = np.sqrt(sum((plain[a] - damped[a]) ** 2 for a in ("x", "y", "z"))).max()
    assert gap > 1e3 * TOL_M, gap


def test_the_paper_s_arm_with_damping_armature_and_substeps_follows_our_plant(tmp_path):
    path = shortened(
        tmp_path,
        "paper.toml",
        10.0,
        plant={"damping": [2.0, 1.0], "armature": [1.0, 0.5]},
        sim={"plant_substeps": 2},
    )
    model = mujoco_paper.model_of(sac.load_scenario(str(path)))
    np.testing.assert_array_equal(model.dof_damping, [2.0, 1.0])
    np.testing.assert_array_equal(model.dof_armature, [1.0, 0.5])
    assert_mujoco_follows_our_plant(path, "paper with damping, armature, 2 sub-steps")


def test_coulomb_friction_is_not_compared(tmp_path):
    path = shortened(tmp_path, "paper.toml", 1.0, plant={"friction": [1.0, 0.5]})
    sc = sac.load_scenario(str(path))
    assert sc.friction == [1.0, 0.5] and sc.friction_velocity == [0.05, 0.05]
    with pytest.raises(ValueError, match="frictionloss is a constraint"):
        mujoco_paper.closed_loop(sc, "dsac")


def test_a_board_is_not_applied_by_this_loop(tmp_path, sc):
    assert not sc.has_board
    path = shortened(tmp_path, "paper.toml", 1.0, sim={"jitter_s": 1e-4})
    jittered = sac.load_scenario(str(path))
    assert jittered.has_board
    with pytest.raises(ValueError, match=r"\[sensor\], \[actuator\] and \[sim\] jitter_s"):
        mujoco_paper.closed_loop(jittered, "dsac")
