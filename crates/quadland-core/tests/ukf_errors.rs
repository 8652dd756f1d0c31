//! Every bad input returns its typed error and leaves x and P bit-identical; configuration
//! is validated; no NaN ever enters the state.
use nalgebra::{SMatrix, SVector};
use quadland_core::error::InputError;
use quadland_core::{Model, SigmaConfig, Ukf, UkfError};
use quadland_core::{NoiseDensities, PlatformUkf};

type V5 = SVector<f64, 6>;
type M5 = SMatrix<f64, 6, 6>;

fn bits(f: &PlatformUkf<f64>) -> Vec<u64> {
    f.x()
        .iter()
        .chain(f.P().iter())
        .map(|v| v.to_bits())
        .collect()
}

fn p0() -> M5 {
    M5::from_diagonal(&V5::new(0.01, 0.01, 0.001, 0.001, 0.01, 0.01))
}

fn x0() -> V5 {
    V5::new(2.0, 0.0, 0.05, 0.08, 1.9, 0.0)
}

/// Both noise flavours, after a few steps so that P has off-diagonal terms.
fn filters() -> Vec<PlatformUkf<f64>> {
    let q = NoiseDensities {
        accel: 0.02,
        platform: 1e-3,
        platform_bandwidth: 0.0,
        omega: 1e-3,
        accel_bias: 1e-4,
    };
    let fixed = PlatformUkf::new(
        x0(),
        p0(),
        q.process_noise(0.02),
        1e-4,
        SigmaConfig::default(),
        Some(16.0),
    )
    .unwrap();
    let dens =
        PlatformUkf::from_noise_densities(x0(), p0(), q, 1e-4, SigmaConfig::default(), Some(16.0))
            .unwrap();
    let mut v = vec![fixed, dens];
    for f in &mut v {
        for k in 0..20 {
            f.predict(0.02, 0.01).unwrap();
            f.update(1.95 + 0.001 * k as f64).unwrap();
        }
    }
    v
}

#[test]
fn bad_predict_inputs_leave_state_bit_identical() {
    let dt_err = UkfError::Input(InputError::NonPositiveDt);
    let acc_err = UkfError::Input(InputError::NonFinite { name: "accel" });
    let cases: [(f64, f64, UkfError); 10] = [
        (0.02, f64::NAN, acc_err),
        (0.02, f64::INFINITY, acc_err),
        (0.02, f64::NEG_INFINITY, acc_err),
        (0.0, 0.0, dt_err),
        (-0.0, 0.0, dt_err),
        (-0.02, 0.0, dt_err),
        (f64::NAN, 0.0, dt_err),
        (f64::INFINITY, 0.0, dt_err),
        (f64::NEG_INFINITY, 0.0, dt_err),
        (f64::NAN, f64::NAN, dt_err),
    ];
    for mut f in filters() {
        for (dt, a, want) in cases {
            let before = bits(&f);
            assert_eq!(f.predict(dt, a), Err(want), "dt {dt} accel {a}");
            assert_eq!(bits(&f), before, "state changed on dt {dt} accel {a}");
        }
        // And the filter still works afterwards.
        f.predict(0.02, 0.0).unwrap();
        assert!(f.update(1.96).unwrap().nis.is_finite());
    }
}

#[test]
fn bad_measurements_leave_state_bit_identical() {
    for mut f in filters() {
        for y in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let before = bits(&f);
            assert_eq!(
                f.update(y),
                Err(UkfError::Input(InputError::NonFinite {
                    name: "measurement"
                }))
            );
            assert_eq!(bits(&f), before);
        }
    }
}

#[test]
fn gated_measurement_is_returned_but_not_applied() {
    for mut f in filters() {
        let before = bits(&f);
        let inn = f.update(f.x().x - f.x().z + 5.0).unwrap();
        assert!(!inn.accepted);
        assert!(inn.nis > 16.0);
        assert!((inn.residual - 5.0).abs() < 0.1);
        assert!(inn.variance > 0.0);
        assert_eq!(bits(&f), before);
        // With the gate disabled the same measurement is applied.
        f.inner_mut().set_gate(None).unwrap();
        assert!(f.update(f.x().x - f.x().z + 5.0).unwrap().accepted);
        assert_ne!(bits(&f), before);
    }
}

#[test]
fn non_pd_covariance_is_refused_by_cholesky() {
    for mut f in filters() {
        let before = bits(&f);
        let mut p = *f.P();
        p[(4, 4)] = -1.0; // not positive definite
        assert_eq!(f.set_state(*f.x(), p), Err(UkfError::NotPositiveDefinite));
        let singular = M5::from_diagonal(&V5::new(1.0, 1.0, 1.0, 1.0, 1.0, 0.0));
        assert_eq!(
            f.set_state(*f.x(), singular),
            Err(UkfError::NotPositiveDefinite)
        );
        let mut asym = *f.P();
        asym[(0, 1)] += 1.0;
        assert_eq!(f.set_state(*f.x(), asym), Err(UkfError::NotSymmetric));
        let mut nan_x = *f.x();
        nan_x.x = f64::NAN;
        assert_eq!(f.set_state(nan_x, *f.P()), Err(UkfError::NonFinite));
        assert_eq!(bits(&f), before);
    }
}

/// A model that collapses every sigma point to one point: with Q = 0 the predicted P⁻ is
/// zero, its Cholesky factorisation fails, and predict must refuse to commit it.
struct Collapse;
impl Model<f64, 2, 1> for Collapse {
    type Input = ();
    fn propagate(&self, _x: &SVector<f64, 2>, _u: &(), _dt: f64) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(1.0, 2.0)
    }
    fn observe(&self, x: &SVector<f64, 2>) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(x.x)
    }
}

/// A model whose propagation overflows to Inf/NaN for |x| > 1.
struct Blowup;
impl Model<f64, 2, 1> for Blowup {
    type Input = f64;
    fn propagate(&self, x: &SVector<f64, 2>, u: &f64, _dt: f64) -> SVector<f64, 2> {
        if x.x.abs() > 1.0 {
            SVector::<f64, 2>::new(f64::NAN, *u)
        } else {
            *x
        }
    }
    fn observe(&self, x: &SVector<f64, 2>) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(if x.y > 1.0 { f64::INFINITY } else { x.x })
    }
}

/// Scalar state, y = x²: with β = −5 the unscented P_yy = β·P² is negative, so
/// S = P_yy + R is not positive definite.
struct Square;
impl Model<f64, 1, 1> for Square {
    type Input = ();
    fn propagate(&self, x: &SVector<f64, 1>, _u: &(), _dt: f64) -> SVector<f64, 1> {
        *x
    }
    fn observe(&self, x: &SVector<f64, 1>) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(x.x * x.x)
    }
}

fn gbits<M, const N: usize, const K: usize>(u: &Ukf<f64, M, N, K>) -> Vec<u64>
where
    M: Model<f64, N, K>,
{
    u.x()
        .iter()
        .chain(u.P().iter())
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn cholesky_failure_in_predict_leaves_state_bit_identical() {
    let mut u = Ukf::new(
        Collapse,
        SVector::<f64, 2>::new(0.0, 0.0),
        SMatrix::<f64, 2, 2>::identity(),
        SMatrix::<f64, 2, 2>::zeros(),
        SMatrix::<f64, 1, 1>::new(1.0),
        SigmaConfig::default(),
        None,
    )
    .unwrap();
    let before = gbits(&u);
    assert_eq!(u.predict(0.1, &()), Err(UkfError::NotPositiveDefinite));
    assert_eq!(gbits(&u), before);
}

#[test]
fn non_finite_model_results_leave_state_bit_identical() {
    let mk = |x: f64, y: f64| {
        Ukf::new(
            Blowup,
            SVector::<f64, 2>::new(x, y),
            SMatrix::<f64, 2, 2>::identity() * 0.01,
            SMatrix::<f64, 2, 2>::identity() * 0.01,
            SMatrix::<f64, 1, 1>::new(1.0),
            SigmaConfig::default(),
            None,
        )
        .unwrap()
    };
    let mut u = mk(0.95, 0.0);
    let before = gbits(&u);
    assert_eq!(u.predict(0.1, &0.0), Err(UkfError::NonFinite));
    assert_eq!(gbits(&u), before);
    let mut u = mk(0.0, 0.95);
    let before = gbits(&u);
    assert_eq!(
        u.update(&SVector::<f64, 1>::new(0.0)),
        Err(UkfError::NonFinite)
    );
    assert_eq!(gbits(&u), before);
}

#[test]
fn singular_innovation_leaves_state_bit_identical() {
    let mut u = Ukf::new(
        Square,
        SVector::<f64, 1>::new(0.0),
        SMatrix::<f64, 1, 1>::new(1.0),
        SMatrix::<f64, 1, 1>::zeros(),
        SMatrix::<f64, 1, 1>::new(1.0),
        SigmaConfig {
            alpha: 1.0,
            beta: -5.0,
            kappa: 0.0,
        },
        None,
    )
    .unwrap();
    let before = gbits(&u);
    assert_eq!(u.update_scalar(0.5), Err(UkfError::InnovationSingular));
    assert_eq!(gbits(&u), before);
}

#[test]
fn configuration_is_validated() {
    let q = M5::identity() * 1e-6;
    let ok = |x: V5, p: M5, q: M5, r: f64, s: SigmaConfig<f64>, g: Option<f64>| {
        PlatformUkf::new(x, p, q, r, s, g)
            .map(|_| ())
            .map_err(|e| e.field)
    };
    let d = SigmaConfig::default();
    assert_eq!(ok(x0(), p0(), q, 1e-4, d, Some(16.0)), Ok(()));
    let mut x = x0();
    x.y = f64::NAN;
    assert_eq!(ok(x, p0(), q, 1e-4, d, None), Err("x0"));
    let mut p = p0();
    p[(2, 2)] = -1.0;
    assert_eq!(ok(x0(), p, q, 1e-4, d, None), Err("P0"));
    let mut p = p0();
    p[(1, 0)] = 0.5;
    assert_eq!(ok(x0(), p, q, 1e-4, d, None), Err("P0"));
    let mut p = p0();
    p[(3, 3)] = f64::INFINITY;
    assert_eq!(ok(x0(), p, q, 1e-4, d, None), Err("P0"));
    assert_eq!(ok(x0(), p0(), -q, 1e-4, d, None), Err("Q"));
    for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(ok(x0(), p0(), q, r, d, None), Err("R"));
    }
    for a in [0.0, -1.0, f64::NAN] {
        assert_eq!(
            ok(x0(), p0(), q, 1e-4, SigmaConfig { alpha: a, ..d }, None),
            Err("alpha")
        );
    }
    // n + κ ≤ 0 makes n + λ = α²(n + κ) ≤ 0 (n = 6).
    assert_eq!(
        ok(x0(), p0(), q, 1e-4, SigmaConfig { kappa: -6.0, ..d }, None),
        Err("kappa")
    );
    assert_eq!(
        ok(
            x0(),
            p0(),
            q,
            1e-4,
            SigmaConfig {
                beta: f64::NAN,
                ..d
            },
            None
        ),
        Err("beta")
    );
    for g in [0.0, -1.0, f64::NAN] {
        assert_eq!(ok(x0(), p0(), q, 1e-4, d, Some(g)), Err("gate"));
    }
    let bad = NoiseDensities {
        accel: -1.0,
        platform: 0.0,
        platform_bandwidth: 0.0,
        omega: 0.0,
        accel_bias: 0.0,
    };
    let e = PlatformUkf::from_noise_densities(x0(), p0(), bad, 1e-4, d, None).unwrap_err();
    assert_eq!(e.field, "accel");
    assert!(e.to_string().contains("accel"));
    let bad = NoiseDensities {
        accel_bias: -1.0,
        ..NoiseDensities { accel: 0.0, ..bad }
    };
    let e = PlatformUkf::from_noise_densities(x0(), p0(), bad, 1e-4, d, None).unwrap_err();
    assert_eq!(e.field, "accel_bias");
}

#[test]
fn errors_display_and_source() {
    use core::error::Error;
    let e = UkfError::Input(InputError::NonPositiveDt);
    assert!(e.to_string().contains("dt"));
    assert!(e.source().is_some());
    assert!(
        UkfError::NotPositiveDefinite
            .to_string()
            .contains("positive definite")
    );
}
