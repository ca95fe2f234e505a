"""MuJoCo in the loop: the scenario's arm simulated by MuJoCo, driven by a sac controller.

The arm is the paper's two-link arm (an MJCF model written here) or the scenario's URDF robot
(the URDF loaded by MuJoCo, ``urdf_model``).

The plant is MuJoCo's; the controller is ours, stepped once per sample through ``sac``. The loop
is the harness's closed loop (README, "Simulation"): at t_n = n dt the controller sees the arm's
state and the path's command u_m(t_n), and its torque (clamped to ``Scenario.torque_limit`` when
the scenario has one) is held over ``plant_substeps`` RK4 steps of dt / plant_substeps. The log
has the CSV's columns, so ``Scenario.metrics`` scores it with the harness's own definitions and
the result can be set beside ``sac.simulate``'s.

The joint side of the scenario's plant (``[plant] damping``, ``armature``) is MuJoCo's joint
``damping`` and ``armature`` (``model.dof_damping``, ``model.dof_armature``): under RK4 MuJoCo
evaluates the damper at every stage and adds the armature to M's diagonal, as our plant does, so
the two agree to round-off. Two terms have no MuJoCo counterpart and are refused or checked:

* Coulomb friction (``[plant] friction``): ours is the smooth f tanh(q̇ / v_s), a force of the
  state; MuJoCo's ``frictionloss`` is a constraint that its solver resolves each step (dry
  friction up to f, with its own regularisation), another model. A scenario with friction is
  refused here; the friction is tested against energy and deceleration in the Rust plant's tests.
* Stops (a URDF robot's position limits, ``Scenario.stops``): ours are spring–dampers, MuJoCo's
  limits constraints again. The model has none, and the loop raises if a joint passes a stop of
  ours, where the two plants would part.

The model reproduces the closed-form arm of docs/model.md §1 (eqs. 1-7): planar links along x,
hinges about z, each link's mass at its centre of mass lc_i with inertia I_i about it. Known traps
avoided:

* ``inertiafromgeom="false"``: the geoms (drawn only) never replace the explicit ``<inertial>``;
* principal inertias obey the triangle inequality: a rod along x has (ε, I, I), not (0, 0, I);
* ``integrator="RK4"`` at dt / plant_substeps, the only integrator that matches our RK4 plant
  (the others treat damping implicitly);
* the scenario's damping and armature, and no friction, joint limits or contacts (contacts are
  disabled);
* the tip is read after ``mj_kinematics`` on the current qpos: ``site_xpos`` after ``mj_step`` is
  that of the state before the step.

Run:  python python/examples/mujoco_paper.py [SCENARIO] [CONTROLLER...]
"""

from __future__ import annotations

import sys
import time
from typing import Dict, Optional, Tuple

import mujoco
import numpy as np

import sac

# The principal inertia about a rod's own axis: zero for a thin rod, but MuJoCo (like physics)
# wants every principal inertia positive and within the triangle inequality. It never acts: the
# arm only turns about z.
ROD_AXIS_INERTIA = 1e-6


def plant_step(sc: sac.Scenario) -> float:
    """The plant's RK4 step: dt / plant_substeps, as our plant divides it."""
    return sc.dt / sc.plant_substeps


def mjcf(sc: sac.Scenario) -> str:
    """The MJCF text of the scenario's two-link arm."""
    arm = sc.two_link
    if arm is None:
        raise ValueError(f"{sc.file}: [plant] is a URDF robot; this example builds the two-link arm")
    (m1, m2), (l1, l2), (c1, c2), (i1, i2) = (arm[k] for k in ("mass", "length", "com", "inertia"))
    (b1, b2), (j1, j2) = sc.damping, sc.armature
    eps = ROD_AXIS_INERTIA
    return f"""
<mujoco model="sac-two-link">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{plant_step(sc)!r}" integrator="RK4" gravity="0 0 0">
    <flag contact="disable"/>
  </option>
  <default>
    <joint type="hinge" axis="0 0 1" damping="0" armature="0" frictionloss="0" limited="false"/>
    <geom type="capsule" size="0.05" contype="0" conaffinity="0" mass="0"/>
  </default>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="q1" damping="{b1!r}" armature="{j1!r}"/>
      <inertial pos="{c1!r} 0 0" mass="{m1!r}" diaginertia="{eps!r} {i1!r} {i1!r}"/>
      <geom fromto="0 0 0 {l1!r} 0 0"/>
      <body name="link2" pos="{l1!r} 0 0">
        <joint name="q2" damping="{b2!r}" armature="{j2!r}"/>
        <inertial pos="{c2!r} 0 0" mass="{m2!r}" diaginertia="{eps!r} {i2!r} {i2!r}"/>
        <geom fromto="0 0 0 {l2!r} 0 0"/>
        <site name="tip" pos="{l2!r} 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def urdf_model(sc: sac.Scenario) -> mujoco.MjModel:
    """MuJoCo's model of the scenario's URDF robot: the URDF loaded by MuJoCo itself, with the
    same settings as the two-link arm's MJCF (RK4 at dt / plant_substeps, the scenario's gravity,
    damping and armature, no friction, limits or contacts) and a site ``tip`` at ``tip_offset`` in
    the tip link.
    Fixed links are kept (``fusestatic`` off) so that the tip link exists as a body."""
    urdf = sc.urdf
    if urdf is None:
        raise ValueError(f"{sc.file}: [plant] is the two-link arm; use mjcf()")
    if urdf["base_link"] is not None:
        raise ValueError(f"{sc.file}: a [plant] base_link other than the URDF's root is not supported here")
    spec = mujoco.MjSpec.from_file(urdf["file"])
    spec.compiler.fusestatic = False
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.timestep = plant_step(sc)
    spec.option.gravity = urdf["gravity"]
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    joints = list(spec.joints)
    if len(joints) != sc.joints:
        raise ValueError(f"{sc.file}: MuJoCo's model has {len(joints)} joints, the chain {sc.joints}")
    for joint, b, j in zip(joints, sc.damping, sc.armature):
        joint.damping = [b, 0.0, 0.0]
        joint.armature = j
        joint.frictionloss = 0.0
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    tip = spec.body(urdf["tip_link"]).add_site()
    tip.name = "tip"
    tip.pos = urdf["tip_offset"]
    model = spec.compile()
    if model.nv != sc.joints:
        raise ValueError(f"{sc.file}: MuJoCo's model has {model.nv} joints, the chain {sc.joints}")
    return model


def model_of(sc: sac.Scenario) -> mujoco.MjModel:
    """MuJoCo's model of the scenario's arm: the two-link arm's MJCF, or the URDF robot."""
    if sc.urdf is not None:
        return urdf_model(sc)
    return mujoco.MjModel.from_xml_string(mjcf(sc))


def closed_loop(
    sc: sac.Scenario, name: str, model: Optional[mujoco.MjModel] = None
) -> Tuple[np.ndarray, Dict[str, object], float]:
    """Controller ``name`` of the scenario driving MuJoCo's arm over the scenario's duration.

    Returns the log (a structured array with the CSV's columns), its metrics (Scenario.metrics)
    and the loop's steps per second.
    """
    if sc.has_faults:
        raise ValueError(f"{sc.file}: [faults] are applied by sac.simulate only, not in this loop")
    if sc.has_board:
        raise ValueError(
            f"{sc.file}: [sensor], [actuator] and [sim] jitter_s are applied by sac.simulate only,"
            " not in this loop"
        )
    if any(sc.friction):
        raise ValueError(
            f"{sc.file}: Coulomb friction is our smooth f tanh(q̇ / v_s); MuJoCo's frictionloss is a"
            " constraint of its solver, another model: not compared in this loop"
        )
    model = model or model_of(sc)
    substeps = sc.plant_substeps
    if model.opt.timestep != plant_step(sc):
        raise ValueError(f"{sc.file}: the model's timestep is not dt / plant_substeps = {plant_step(sc)!r}")
    limit = None if sc.torque_limit is None else np.asarray(sc.torque_limit)
    lower, upper = (None, None) if sc.stops is None else map(np.asarray, sc.stops)
    axes = [0, 1] if sc.urdf is None else sc.urdf["task_axes"]
    data = mujoco.MjData(model)
    tip = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tip")
    q0 = sc.start_joints()
    data.qpos[:] = q0
    data.qvel[:] = 0.0
    ctrl = sc.controller(name)
    ctrl.reset(q0)
    n, dt = sc.steps, sc.dt
    columns = sc.columns
    applied = "tau_applied1" in columns
    log = np.empty((n, len(columns)))
    jac = np.zeros((3, model.nv))
    start = time.perf_counter()
    for k in range(n):
        t = k * dt
        q, q_dot = data.qpos.copy(), data.qvel.copy()
        if lower is not None and ((q < lower) | (q > upper)).any():
            raise RuntimeError(
                f"{sc.file}: {name} takes a joint beyond its stop at t = {t} s (q = {q}): MuJoCo's"
                " model has no stops, the two plants part here"
            )
        # The tip of the current state (site_xpos is stale after mj_step).
        mujoco.mj_kinematics(model, data)
        mujoco.mj_jacSite(model, data, jac, None, tip)
        p = data.site_xpos[tip, axes].copy()
        p_dot = (jac @ q_dot)[axes]
        u_m = sc.desired(t)
        tau = ctrl.step(q, q_dot, u_m)
        y_m = ctrl.last["y_m"]
        log[k, 0] = t
        # The actuator's clamp, as the harness applies it (its command is what the log's tau keeps).
        tau_in = tau if limit is None else np.clip(tau, -limit, limit)
        row = [q, q_dot, p, p_dot, y_m[0], y_m[1], u_m[0], u_m[1], tau]
        log[k, 1:] = np.concatenate(row + [tau_in] if applied else row)
        data.qfrc_applied[:] = tau_in
        for _ in range(substeps):
            mujoco.mj_step(model, data)
    rate = n / (time.perf_counter() - start)
    return sac.structured(log, columns), sc.metrics(log), rate


def main(argv: list[str]) -> int:
    path = argv[1] if len(argv) > 1 else "crates/sim/scenarios/paper.toml"
    sc = sac.load_scenario(path)
    names = argv[2:] or sc.controllers
    ours = sac.simulate(path, names)
    print(f"{'controller':<10} {'rms (MuJoCo)':>14} {'rms (ours)':>14} {'max |Δp| [m]':>14} {'steps/s':>10}")
    for name in names:
        log, metrics, rate = closed_loop(sc, name)
        ref = ours[name].log
        dp = np.sqrt(sum((log[a] - ref[a]) ** 2 for a in sc.axes)).max()
        print(
            f"{name:<10} {metrics['rms_error_m']:>14.9f} {ours[name].metrics['rms_error_m']:>14.9f}"
            f" {dp:>14.3e} {rate:>10.0f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
