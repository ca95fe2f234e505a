//! The guards of every controller (sac_adapt::guard): random and hostile inputs never produce a
//! non-finite or over-limit output or state, faulty samples leave no trace, torque limits hold
//! with anti-windup, gains stay within their bounds, reset and re-seed do what they say.
#![allow(clippy::unwrap_used)]

use nalgebra::Vector2;
use proptest::prelude::*;
use sac_adapt::{
    Controller, DmsacParams, DmsacState, DsacParams, DsacState, Evaluation, Fault, FuzzyParams,
    FuzzyState, Limits, ParamError, TrackingParams, TustinState, channels,
};
use sac_plant::{ArmParams, ArmState, Elbow, TwoLinkArm};

/// Every scalar of a controller state: as bits (for "bit-identical") and for finiteness.
trait StateBits {
    fn vals(&self) -> Box<dyn Iterator<Item = f32> + '_>;
    fn bits(&self) -> Vec<u32> {
        self.vals().map(f32::to_bits).collect()
    }
    fn finite(&self) -> bool {
        self.vals().all(f32::is_finite)
    }
}

fn tustin_vals(t: &TustinState<f32, 2, 2>) -> impl Iterator<Item = f32> + '_ {
    t.k.iter().chain(t.u_prev.iter()).copied()
}

impl StateBits for DsacState<f32> {
    fn vals(&self) -> Box<dyn Iterator<Item = f32> + '_> {
        Box::new(
            self.x_m
                .iter()
                .copied()
                .chain(tustin_vals(&self.adaptation.k_ie))
                .chain(tustin_vals(&self.adaptation.k_ix))
                .chain(tustin_vals(&self.adaptation.k_iu)),
        )
    }
}
impl StateBits for DmsacState<f32> {
    fn vals(&self) -> Box<dyn Iterator<Item = f32> + '_> {
        Box::new(
            self.x_m
                .iter()
                .copied()
                .chain(tustin_vals(&self.adaptation.k_ie)),
        )
    }
}
impl StateBits for FuzzyState<f32> {
    fn vals(&self) -> Box<dyn Iterator<Item = f32> + '_> {
        Box::new(self.x_m.iter().copied())
    }
}

fn arm() -> TwoLinkArm<f32> {
    TwoLinkArm::new(ArmParams::paper()).unwrap()
}

const TORQUE_LIMIT: [f32; 2] = [200.0, 60.0];
const GAIN_LIMIT: f32 = 5000.0;

fn limits() -> Limits<f32> {
    Limits {
        torque: TORQUE_LIMIT,
        gain: GAIN_LIMIT,
    }
}

/// A hostile f32: ordinary values, extremes, subnormals, signed zeros, NaN and infinities.
fn hostile() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => -10.0f32..10.0,
        1 => prop::sample::select(vec![
            f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MAX, f32::MIN, f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE, 1e-40, -1e-40, 0.0, -0.0, 1e20, -1e20, 3.0e38,
        ]),
    ]
}

/// One step's inputs: q, q̇, u_m.
fn inputs() -> impl Strategy<Value = [f32; 8]> {
    prop::array::uniform8(hostile())
}

/// Runs `c` from its initial state through `seq`; checks the guard contract at every step.
fn check_sequence<C>(c: &C, seq: &[[f32; 8]]) -> Result<(), TestCaseError>
where
    C: Controller<f32>,
    C::State: StateBits,
{
    let mut state = c.initial_state(&Vector2::new(-0.79, 0.28));
    for v in seq {
        let (q, qd, u) = (
            Vector2::new(v[0], v[1]),
            Vector2::new(v[2], v[3]),
            channels([v[4], v[5]], [v[6], v[7]]),
        );
        let before = state.bits();
        let out = c.step(&mut state, &q, &qd, &u);
        prop_assert!(
            out.tau.iter().all(|t| t.is_finite()),
            "τ {:?} for {:?}",
            out.tau,
            v
        );
        prop_assert!(out.tau.x.abs() <= TORQUE_LIMIT[0] && out.tau.y.abs() <= TORQUE_LIMIT[1]);
        prop_assert!(state.finite(), "state became non-finite for {:?}", v);
        if v.iter().any(|x| !x.is_finite()) {
            prop_assert_eq!(out.fault, Some(Fault::NonFiniteInput));
        }
        if out.fault.is_some() {
            prop_assert_eq!(out.tau, Vector2::zeros());
            prop_assert_eq!(state.bits(), before, "an ignored step changed the state");
        }
    }
    Ok(())
}

proptest! {
    // 2000 sequences of 50 steps: 10⁵ random inputs per controller.
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn dsac_survives_hostile_inputs(seq in prop::collection::vec(inputs(), 50)) {
        let c = DsacParams { tracking: TrackingParams { limits: limits(), ..TrackingParams::paper() }, ..DsacParams::paper() }.build(arm()).unwrap();
        check_sequence(&c, &seq)?;
    }

    #[test]
    fn dmsac_survives_hostile_inputs(seq in prop::collection::vec(inputs(), 50)) {
        let c = DmsacParams { tracking: TrackingParams { limits: limits(), ..TrackingParams::paper() }, ..DmsacParams::paper() }.build(arm()).unwrap();
        check_sequence(&c, &seq)?;
    }

    #[test]
    fn fuzzy_survives_hostile_inputs(seq in prop::collection::vec(inputs(), 50)) {
        let c = FuzzyParams { tracking: TrackingParams { limits: limits(), ..TrackingParams::paper() }, ..FuzzyParams::paper() }.build(arm()).unwrap();
        check_sequence(&c, &seq)?;
    }
}

/// Without torque or gain limits, absurd but finite inputs overflow; the step is then ignored,
/// not propagated.
#[test]
fn overflow_is_a_fault_not_a_nan() {
    let c = DsacParams::<f32>::paper().build(arm()).unwrap();
    let mut s = c.initial_state(&Vector2::new(-0.79, 0.28));
    let before = s;
    let out = c.step(
        &mut s,
        &Vector2::new(0.0, 0.0),
        &Vector2::new(3e38, -3e38),
        &channels([1e30, 0.0], [0.0, 0.0]),
    );
    assert_eq!(out.fault, Some(Fault::NonFiniteResult));
    assert_eq!(out.tau, Vector2::zeros());
    assert_eq!(s, before);
}

/// The paper closed loop, with a burst of NaN measurements injected at `burst`.
fn closed_loop_with_burst<C: Controller<f32>>(
    c: &C,
    burst: core::ops::Range<u32>,
) -> Vec<Vector2<f32>> {
    let plant = arm();
    let q0 = plant
        .inverse_kinematics(&Vector2::new(6.3, -6.3), Elbow::Positive)
        .unwrap();
    let mut s = c.initial_state(&q0);
    let mut a = ArmState::at_rest(q0);
    let mut taus = Vec::new();
    for n in 0..3000u32 {
        let t = n as f32 * 1e-3;
        let u = channels([6.3, -6.3 + 0.84 * t], [0.0, 0.84]);
        if burst.contains(&n) {
            let out = c.step(&mut s, &Vector2::new(f32::NAN, a.q.y), &a.q_dot, &u);
            assert_eq!(out.fault, Some(Fault::NonFiniteInput));
            taus.push(out.tau);
        } else {
            taus.push(c.step(&mut s, &a.q, &a.q_dot, &u).tau);
        }
        // The plant holds the last applied torque: for an ignored step, zero.
        a = plant.rk4_step(&a, taus.last().unwrap(), 1e-3);
    }
    taus
}

/// Faulty samples leave no trace: a controller that saw a NaN burst computes, on the first
/// sample after it, exactly what a controller that never saw the burst computes on the same
/// measurement — the jump is only what the arm's motion during the burst causes.
#[test]
fn after_a_nan_burst_the_controller_continues_as_if_it_never_happened() {
    let c = DsacParams::<f32>::paper().build(arm()).unwrap();
    let plant = arm();
    let q0 = plant
        .inverse_kinematics(&Vector2::new(6.3, -6.3), Elbow::Positive)
        .unwrap();
    let (mut faulty, mut clean) = (c.initial_state(&q0), c.initial_state(&q0));
    let mut a = ArmState::at_rest(q0);
    for n in 0..2000u32 {
        let t = n as f32 * 1e-3;
        let u = channels([6.3, -6.3 + 0.84 * t], [0.0, 0.84]);
        let in_burst = (1000..1020).contains(&n);
        let q_meas = if in_burst {
            Vector2::new(a.q.x, f32::NAN)
        } else {
            a.q
        };
        let out = c.step(&mut faulty, &q_meas, &a.q_dot, &u);
        if !in_burst {
            let reference = c.step(&mut clean, &a.q, &a.q_dot, &u);
            assert_eq!(out.tau, reference.tau, "step {n}");
            assert_eq!(faulty, clean, "step {n}");
        }
        a = plant.rk4_step(&a, &out.tau, 1e-3);
    }
    // And the burst did not destabilise the loop: the torque after it stays moderate.
    let taus = closed_loop_with_burst(&c, 1000..1020);
    let peak_after = taus[1020..].iter().map(|t| t.amax()).fold(0.0, f32::max);
    let peak_before = taus[100..1000].iter().map(|t| t.amax()).fold(0.0, f32::max);
    assert!(
        peak_after < 20.0 * peak_before.max(1.0),
        "after {peak_after} before {peak_before}"
    );
}

/// With tight torque limits on the paper loop: the output never exceeds them, and while it
/// saturates no integral gain element grows in magnitude.
#[test]
fn torque_limits_hold_and_integrators_do_not_wind_up() {
    let lim = Limits {
        torque: [20.0, 5.0],
        gain: f32::INFINITY,
    };
    let c = DsacParams {
        tracking: TrackingParams {
            limits: lim,
            ..TrackingParams::paper()
        },
        ..DsacParams::paper()
    }
    .build(arm())
    .unwrap();
    let plant = arm();
    let q0 = plant
        .inverse_kinematics(&Vector2::new(6.3, -6.3), Elbow::Positive)
        .unwrap();
    let mut s = c.initial_state(&q0);
    let mut a = ArmState::at_rest(q0);
    let mut saturated_steps = 0;
    for n in 0..20_000u32 {
        let t = n as f32 * 1e-3;
        let u = channels(
            [6.3, -6.3 + 0.84 * t.min(15.0)],
            [0.0, if t < 15.0 { 0.84 } else { 0.0 }],
        );
        let before = s;
        let out = c.step(&mut s, &a.q, &a.q_dot, &u);
        assert!(out.tau.x.abs() <= 20.0 && out.tau.y.abs() <= 5.0);
        if out.saturated {
            saturated_steps += 1;
            for (old, new) in [
                (before.adaptation.k_ie, s.adaptation.k_ie),
                (before.adaptation.k_ix, s.adaptation.k_ix),
                (before.adaptation.k_iu, s.adaptation.k_iu),
            ] {
                for i in 0..4 {
                    assert!(
                        new.k[i].abs() <= old.k[i].abs(),
                        "step {n}: integral element {i} grew while saturated"
                    );
                }
            }
        }
        a = plant.rk4_step(&a, &out.tau, 1e-3);
    }
    assert!(
        saturated_steps > 100,
        "the limits must actually bite ({saturated_steps} saturated steps)"
    );
}

/// Bounded gains: every reported element and every integral state within ±gain_limit.
#[test]
fn gain_bounds_hold() {
    let lim = Limits {
        torque: [f32::INFINITY; 2],
        gain: 0.5,
    };
    let c = DsacParams {
        tracking: TrackingParams {
            limits: lim,
            ..TrackingParams::paper()
        },
        ..DsacParams::paper()
    }
    .build(arm())
    .unwrap();
    let f = FuzzyParams {
        tracking: TrackingParams {
            limits: lim,
            ..TrackingParams::paper()
        },
        evaluation: Evaluation::Table,
        ..FuzzyParams::paper()
    }
    .build(arm())
    .unwrap();
    let plant = arm();
    let q0 = plant
        .inverse_kinematics(&Vector2::new(6.3, -6.3), Elbow::Positive)
        .unwrap();
    let (mut s, mut sf) = (c.initial_state(&q0), f.initial_state(&q0));
    let mut a = ArmState::at_rest(q0);
    let mut clipped = false;
    for n in 0..5000u32 {
        let t = n as f32 * 1e-3;
        let u = channels([6.3, -6.3 + 0.84 * t], [0.0, 0.84]);
        let out = c.step(&mut s, &a.q, &a.q_dot, &u);
        for g in [out.gains.e, out.gains.x, out.gains.u] {
            assert!(g.p.amax() <= 0.5 && g.i.amax() <= 0.5);
            clipped |= g.p.amax() == 0.5 || g.i.amax() == 0.5;
        }
        assert!(
            s.adaptation.k_ie.k.amax() <= 0.5
                && s.adaptation.k_ix.k.amax() <= 0.5
                && s.adaptation.k_iu.k.amax() <= 0.5
        );
        let of = f.step(&mut sf, &a.q, &a.q_dot, &u);
        assert!(of.gains.gain.amax() <= 0.5);
        a = plant.rk4_step(&a, &out.tau, 1e-3);
    }
    assert!(clipped, "the bound must bite");
}

#[test]
fn reset_and_reseed() {
    let c = DsacParams::<f32>::paper().build(arm()).unwrap();
    let m = DmsacParams::<f32>::paper().build(arm()).unwrap();
    let q = Vector2::new(-0.79, 0.28);
    let qd = Vector2::new(0.1, -0.2);
    let (mut s, mut sm) = (c.initial_state(&q), m.initial_state(&q));
    let u = channels([6.0, -6.0], [0.3, 0.8]);
    for _ in 0..100 {
        c.step(&mut s, &q, &qd, &u);
        m.step(&mut sm, &q, &qd, &u);
    }
    assert!(s.adaptation.k_ie.k.amax() > 0.0 && sm.adaptation.k_ie.k.amax() > 0.0);
    let x_m = s.x_m;
    c.reset_adaptation(&mut s);
    m.reset_adaptation(&mut sm);
    assert_eq!(
        s,
        DsacState {
            x_m,
            ..DsacState::at_rest(&Vector2::zeros())
        }
    );
    assert_eq!(sm.adaptation.k_ie, TustinState::default());
    // Re-seeded at the measurement, the next step sees zero error: a bumpless start.
    c.reseed(&mut s, &q, &qd);
    let out = c.step(&mut s, &q, &qd, &u);
    assert_eq!(out.e_y, sac_adapt::Channels::<f32>::zeros());
    assert_eq!(out.tau, Vector2::zeros());
}

#[test]
fn invalid_limits_are_named() {
    let bad = |l: Limits<f64>| {
        DsacParams {
            tracking: TrackingParams {
                limits: l,
                ..TrackingParams::paper()
            },
            ..DsacParams::paper()
        }
        .build(TwoLinkArm::new(ArmParams::paper()).unwrap())
        .err()
    };
    assert_eq!(
        bad(Limits {
            torque: [0.0, 1.0],
            gain: 1.0
        }),
        Some(ParamError::NonPositive("tracking.limits.torque"))
    );
    assert_eq!(
        bad(Limits {
            torque: [1.0, f64::NAN],
            gain: 1.0
        }),
        Some(ParamError::NonFinite("tracking.limits.torque"))
    );
    assert_eq!(
        bad(Limits {
            torque: [1.0, 1.0],
            gain: -2.0
        }),
        Some(ParamError::NonPositive("tracking.limits.gain"))
    );
    assert_eq!(
        bad(Limits {
            torque: [f64::INFINITY; 2],
            gain: f64::INFINITY
        }),
        None
    );
    let f = FuzzyParams {
        tracking: TrackingParams {
            limits: Limits {
                torque: [1.0, -1.0],
                gain: 1.0,
            },
            ..TrackingParams::paper()
        },
        ..FuzzyParams::paper()
    };
    assert_eq!(
        f.build(TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap())
            .err(),
        Some(ParamError::NonPositive("tracking.limits.torque"))
    );
}
