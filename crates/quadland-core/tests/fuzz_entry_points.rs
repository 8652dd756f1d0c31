//! Property-based fuzzing of the core's public entry points with hostile floats: NaN, ±Inf,
//! ±0, subnormals, huge values and plain ones, in arbitrary sequences, in `f32` and `f64`.
//!
//! For every call, whatever the input:
//! - no panic;
//! - `PlatformUkf::{predict, update}`: x and P stay finite and P exactly symmetric; a call
//!   that returns an error leaves the filter bit-identical;
//! - `TrajectoryGenerator::{start, step, plan}`: an error leaves the generator unchanged;
//!   a returned reference is finite;
//! - `ArcController::step`: the thrust is finite and within [u_min, u_max], θ̂ stays in its
//!   bounds, an error leaves the controller unchanged;
//! - `Lander::step`: the thrust is finite and within [0, u_max], the UKF (once running)
//!   stays finite and symmetric, an error changes nothing (the whole state is compared).
//!
//! Bounded by default (a few seconds in the dev profile). Longer runs:
//! `QUADLAND_LONG_TESTS=1` (100× the cases) or `PROPTEST_CASES=n` (n cases per property).

use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;
use proptest::test_runner::Config;
use quadland_core::Lander;
use quadland_core::LanderConfig;
use quadland_core::PlatformState;
use quadland_core::Real;
use quadland_core::SigmaConfig;
use quadland_core::scalar::lit;
use quadland_core::{ArcConfig, ArcController};
use quadland_core::{GeneratorConfig, TrajectoryGenerator};
use quadland_core::{NoiseDensities, PlatformUkf};
use quadland_core::{Phase, Reference};

fn cases(default: u32) -> u32 {
    if let Some(n) = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        return n;
    }
    if std::env::var("QUADLAND_LONG_TESTS").is_ok_and(|v| v == "1") {
        return default * 100;
    }
    default
}

/// A fixed seed (override with `QUADLAND_PROPTEST_SEED=N` to explore others): a failure
/// found once is found again by the same command, so no regression file is needed.
fn seed() -> u64 {
    std::env::var("QUADLAND_PROPTEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x9e37_79b9_7f4a_7c15)
}

fn config(default: u32) -> Config {
    Config {
        cases: cases(default),
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed()),
        ..Config::default()
    }
}

macro_rules! nasty {
    ($t:ident) => {
        prop_oneof![
            4 => -10.0 as $t..10.0 as $t,
            1 => -1.0e3 as $t..1.0e3 as $t,
            2 => prop::sample::select(vec![
                $t::NAN,
                $t::INFINITY,
                $t::NEG_INFINITY,
                0.0,
                -0.0,
                $t::MIN_POSITIVE,
                -$t::MIN_POSITIVE,
                $t::from_bits(1),
                -$t::from_bits(1),
                $t::MAX,
                $t::MIN,
                $t::EPSILON,
                1.0e18 as $t,
                -1.0e18 as $t,
                1.0e-18 as $t,
                0.02,
                1.0,
            ]),
            2 => any::<$t>(),
        ]
    };
}

fn nasty_f64() -> impl Strategy<Value = f64> + Clone {
    nasty!(f64)
}

fn nasty_f32() -> impl Strategy<Value = f32> + Clone {
    nasty!(f32)
}

fn finite<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> bool {
    m.iter().all(|v| v.is_finite())
}

fn exactly_symmetric<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> bool {
    (0..N).all(|i| (0..N).all(|j| m[(i, j)] == m[(j, i)]))
}

fn dbg<D: std::fmt::Debug>(d: &D) -> String {
    format!("{d:?}")
}

// ---------------------------------------------------------------- UKF

#[derive(Debug, Clone, Copy)]
enum UkfOp<T> {
    Predict(T, T),
    Update(T),
}

fn ukf_op<T: std::fmt::Debug + Copy>(
    s: impl Strategy<Value = T> + Clone,
) -> impl Strategy<Value = UkfOp<T>> {
    prop_oneof![
        (s.clone(), s.clone()).prop_map(|(dt, a)| UkfOp::Predict(dt, a)),
        s.prop_map(UkfOp::Update),
    ]
}

fn new_ukf<T: Real>() -> PlatformUkf<T> {
    let x0 = SVector::<T, 6>::new(lit(2.0), lit(0.0), lit(0.05), lit(0.08), lit(1.9), lit(0.0));
    let p0 = SMatrix::<T, 6, 6>::from_diagonal(&SVector::<T, 6>::new(
        lit(0.01),
        lit(0.01),
        lit(0.001),
        lit(0.001),
        lit(0.01),
        lit(0.01),
    ));
    let noise = NoiseDensities {
        accel: lit(0.05),
        platform: lit(0.01),
        platform_bandwidth: lit(0.0),
        omega: lit(0.005),
        accel_bias: lit(1e-4),
    };
    PlatformUkf::from_noise_densities(
        x0,
        p0,
        noise,
        lit(1e-4),
        SigmaConfig::default(),
        Some(lit(16.0)),
    )
    .expect("valid filter")
}

fn check_ukf<T: Real>(ops: &[UkfOp<T>]) -> Result<(), TestCaseError> {
    let mut f = new_ukf::<T>();
    for (k, op) in ops.iter().enumerate() {
        let before = f.clone();
        let res = match *op {
            UkfOp::Predict(dt, a) => f.predict(dt, a).map(|_| ()),
            UkfOp::Update(y) => f.update(y).map(|_| ()),
        };
        if res.is_err() {
            prop_assert_eq!(dbg(&before), dbg(&f), "op {} {:?} changed the state", k, op);
        }
        prop_assert!(finite(f.x()), "x not finite after op {} {:?}", k, op);
        prop_assert!(finite(f.P()), "P not finite after op {} {:?}", k, op);
        prop_assert!(
            exactly_symmetric(f.P()),
            "P not symmetric after op {} {:?}",
            k,
            op
        );
    }
    Ok(())
}

// ---------------------------------------------------------------- generator

#[derive(Debug, Clone, Copy)]
enum GenOp<T> {
    Start(T, T, [T; 3]),
    Step(T, [T; 3]),
    Plan([T; 3]),
    Reset,
}

fn gen_op<T: std::fmt::Debug + Copy>(
    s: impl Strategy<Value = T> + Clone,
) -> impl Strategy<Value = GenOp<T>> {
    let p = [s.clone(), s.clone(), s.clone()];
    prop_oneof![
        2 => (s.clone(), s.clone(), p.clone()).prop_map(|(z, v, p)| GenOp::Start(z, v, p)),
        6 => (s.clone(), p.clone()).prop_map(|(dt, p)| GenOp::Step(dt, p)),
        2 => p.prop_map(GenOp::Plan),
        1 => Just(GenOp::Reset),
    ]
}

fn platform<T: Real>(p: [T; 3]) -> PlatformState<T> {
    PlatformState::new(p[0], p[1], p[2])
}

fn finite_ref<T: Real>(r: &Reference<T>) -> bool {
    r.z.is_finite() && r.z_dot.is_finite() && r.z_ddot.is_finite()
}

fn check_generator<T: Real>(ops: &[GenOp<T>]) -> Result<(), TestCaseError> {
    let mut g =
        TrajectoryGenerator::new(GeneratorConfig::new(lit(1.5), lit(-4.0), lit(4.0))).unwrap();
    for (k, op) in ops.iter().enumerate() {
        let before = g;
        match *op {
            GenOp::Start(z, v, p) => match g.start(z, v, &platform(p)) {
                Ok(r) => prop_assert!(finite_ref(&r), "start {:?} gave {:?}", op, r),
                Err(_) => prop_assert_eq!(dbg(&before), dbg(&g), "op {} {:?}", k, op),
            },
            GenOp::Step(dt, p) => match g.step(dt, &platform(p)) {
                Ok(r) => prop_assert!(finite_ref(&r), "step {:?} gave {:?}", op, r),
                Err(_) => prop_assert_eq!(dbg(&before), dbg(&g), "op {} {:?}", k, op),
            },
            GenOp::Plan(p) => {
                if let Ok(plan) = g.plan(&platform(p)) {
                    prop_assert!(
                        plan.touchdown.is_finite()
                            && plan.accel_end.is_finite()
                            && plan.decel_start.is_finite(),
                        "plan {:?}",
                        plan
                    );
                }
                prop_assert_eq!(dbg(&before), dbg(&g), "plan changed the state");
            }
            GenOp::Reset => g.reset(),
        }
    }
    Ok(())
}

// ---------------------------------------------------------------- ARC

fn check_arc<T: Real>(ops: &[[T; 6]]) -> Result<(), TestCaseError> {
    let params = ArcConfig::<T>::default();
    let mut c = ArcController::new(params).unwrap();
    let (lo, hi) = c.theta_bounds();
    for (k, &[dt, z, zd, zdd, zh, zhd]) in ops.iter().enumerate() {
        let before = c.clone();
        let r = Reference {
            z,
            z_dot: zd,
            z_ddot: zdd,
            phase: Phase::Hold,
        };
        match c.step(dt, &r, zh, zhd) {
            Ok(out) => {
                prop_assert!(
                    out.u.is_finite(),
                    "u = {:?} at op {} {:?}",
                    out.u,
                    k,
                    ops[k]
                );
                prop_assert!(
                    out.u >= params.u_min && out.u <= params.u_max,
                    "u = {:?} outside the limits",
                    out.u
                );
            }
            Err(_) => prop_assert_eq!(dbg(&before), dbg(&c), "op {} {:?}", k, ops[k]),
        }
        let th = c.theta_hat();
        prop_assert!(th.is_finite() && th >= lo && th <= hi, "θ̂ = {:?}", th);
    }
    Ok(())
}

// ---------------------------------------------------------------- Lander

#[derive(Debug, Clone, Copy)]
enum LanderOp<T> {
    Step(T, T, Option<T>),
    Request,
    Cancel,
}

fn lander_op<T: std::fmt::Debug + Copy>(
    s: impl Strategy<Value = T> + Clone,
) -> impl Strategy<Value = LanderOp<T>> {
    prop_oneof![
        12 => (s.clone(), s.clone(), proptest::option::of(s))
            .prop_map(|(dt, a, y)| LanderOp::Step(dt, a, y)),
        1 => Just(LanderOp::Request),
        1 => Just(LanderOp::Cancel),
    ]
}

/// The Lander's whole state, for "an error changes nothing": its `Debug` covers every
/// field (configuration, clock, estimation stage with the hover window or the UKF and its
/// monitors, controller, mode state, mission, last diagnostics). NaN-safe, unlike
/// `PartialEq`, and bit-exact: `{:?}` prints floats with round-trip precision.
fn snapshot<T: Real>(l: &Lander<T>) -> String {
    format!("{l:?}")
}

/// A Lander whose UKF runs, with a landing requested: 20 s of hover data over the paper's platform with a little
/// deterministic noise (the vehicle is not simulated: it reads a constant height over the
/// heaving deck).
fn warm_lander<T: Real>() -> Lander<T> {
    let mut l = Lander::new(LanderConfig::<T>::default()).unwrap();
    l.request_landing();
    let dt = 0.02;
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..1000 {
        let t = k as f64 * dt;
        let zd = 0.1 * (2.0 * std::f64::consts::PI * 0.3 * t).sin();
        let y = 3.0 - zd + 0.01 * noise();
        l.step(lit(dt), lit(0.05 * noise()), Some(lit(y))).unwrap();
    }
    l
}

fn check_lander<T: Real>(mut l: Lander<T>, ops: &[LanderOp<T>]) -> Result<(), TestCaseError> {
    let u_max = l.config().arc.u_max;
    for (k, op) in ops.iter().enumerate() {
        match *op {
            LanderOp::Request => l.request_landing(),
            LanderOp::Cancel => l.cancel_landing(),
            LanderOp::Step(dt, a, y) => {
                let before = snapshot(&l);
                match l.step(dt, a, y) {
                    Ok(cmd) => {
                        prop_assert!(
                            cmd.thrust.is_finite()
                                && cmd.thrust >= T::zero()
                                && cmd.thrust <= u_max,
                            "thrust {:?} at op {} {:?} (mode {:?})",
                            cmd.thrust,
                            k,
                            op,
                            cmd.mode
                        );
                    }
                    Err(_) => prop_assert_eq!(before, snapshot(&l), "op {} {:?}", k, op),
                }
                if let Some(u) = l.ukf() {
                    prop_assert!(finite(u.x()) && finite(u.P()), "UKF not finite, op {}", k);
                    prop_assert!(exactly_symmetric(u.P()), "P not symmetric, op {}", k);
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn fuzz_ukf_f64(ops in prop::collection::vec(ukf_op(nasty_f64()), 1..40)) {
        check_ukf(&ops)?;
    }

    #[test]
    fn fuzz_ukf_f32(ops in prop::collection::vec(ukf_op(nasty_f32()), 1..40)) {
        check_ukf(&ops)?;
    }

    #[test]
    fn fuzz_generator_f64(ops in prop::collection::vec(gen_op(nasty_f64()), 1..40)) {
        check_generator(&ops)?;
    }

    #[test]
    fn fuzz_generator_f32(ops in prop::collection::vec(gen_op(nasty_f32()), 1..40)) {
        check_generator(&ops)?;
    }

    #[test]
    fn fuzz_arc_f64(ops in prop::collection::vec(prop::array::uniform6(nasty_f64()), 1..40)) {
        check_arc(&ops)?;
    }

    #[test]
    fn fuzz_arc_f32(ops in prop::collection::vec(prop::array::uniform6(nasty_f32()), 1..40)) {
        check_arc(&ops)?;
    }

    #[test]
    fn fuzz_lander_cold_f64(ops in prop::collection::vec(lander_op(nasty_f64()), 1..60)) {
        check_lander(Lander::new(LanderConfig::<f64>::default()).unwrap(), &ops)?;
    }

    #[test]
    fn fuzz_lander_cold_f32(ops in prop::collection::vec(lander_op(nasty_f32()), 1..60)) {
        check_lander(Lander::new(LanderConfig::<f32>::default()).unwrap(), &ops)?;
    }
}

proptest! {
    // Each case replays 1000 warm-up steps first.
    #![proptest_config(config(48))]

    #[test]
    fn fuzz_lander_warm_f64(ops in prop::collection::vec(lander_op(nasty_f64()), 1..60)) {
        check_lander(warm_lander::<f64>(), &ops)?;
    }

    #[test]
    fn fuzz_lander_warm_f32(ops in prop::collection::vec(lander_op(nasty_f32()), 1..60)) {
        check_lander(warm_lander::<f32>(), &ops)?;
    }
}

#[test]
fn warm_lander_runs_the_ukf() {
    assert!(warm_lander::<f64>().estimator_ready());
    assert!(warm_lander::<f32>().estimator_ready());
}

/// A finite but absurd sample (a corrupted bus word: 1e300 m/s², a 10⁶ m range, a 100 s
/// period) is refused with `OutOfRange` naming the input and changes nothing. Accepted, one
/// such acceleration put the hover observer's height at 7·10²⁹⁷ m for good.
#[test]
fn absurd_finite_inputs_are_refused() {
    use quadland_core::{InputError, LanderError, MAX_ACCEL, MAX_DT, MAX_REL_DISTANCE};
    let mut l = warm_lander::<f64>();
    let before = snapshot(&l);
    let cases: [(f64, f64, Option<f64>, &str, u32); 4] = [
        (0.01, 1e300, Some(3.0), "accel", MAX_ACCEL),
        (0.01, -1.5e3, Some(3.0), "accel", MAX_ACCEL),
        (0.01, 0.0, Some(1e6), "rel_distance", MAX_REL_DISTANCE),
        (100.0, 0.0, Some(3.0), "dt", MAX_DT),
    ];
    for (dt, a, y, name, limit) in cases {
        match l.step(dt, a, y) {
            Err(LanderError::Input(InputError::OutOfRange { name: n, limit: b })) => {
                assert_eq!((n, b), (name, limit));
            }
            other => panic!("{name}: {other:?}"),
        }
        assert_eq!(
            before,
            snapshot(&l),
            "{name}: the refused step changed the Lander"
        );
    }
    // The bounds themselves are accepted.
    assert!(
        l.step(
            f64::from(MAX_DT) * 0.01,
            f64::from(MAX_ACCEL) * 0.01,
            Some(3.0)
        )
        .is_ok()
    );
}
