//! `PlatformUkf` does the unscented transform in the model's structure (the deck's
//! rotation through the sigma points, the linear rows in closed form, the range update
//! without latency as the Kalman update). It must be the textbook filter — the generic
//! `Ukf` over `PlatformModel`, which propagates every sigma point — to rounding, for
//! every Merwe parameter set, step size and latency.
//!
//! Tolerance of one step. The textbook filter forms each deviation f(χ) − x⁻ as the
//! difference of two numbers of the size of x, so each carries up to a few ε·‖x‖ of
//! rounding; a covariance entry sums 13 products of two deviations (each ≲ √((n+λ)‖P‖))
//! under weights whose absolute sum is Σ|W|; the structured filter's own rounding is
//! smaller. Hence |ΔP| ≤ 8ε·Σ|W|·(‖x‖·√((n+λ)‖P‖) + ‖P‖), |Δx| ≤ 8ε·Σ|W|·‖x‖ (ε the
//! f64 epsilon), asserted with a factor 10 of room: the estimate counts the roundings
//! but not how they line up, and the largest difference seen over these cases is 0.25 of
//! the asserted bound (2.5 times the estimate, in an update's x, where the gain's rounding
//! multiplies the residual). The angle-sum formula for the sigma points' angles adds a few
//! ulp of the sines, inside the same bound.
use nalgebra::{SMatrix, SVector};
use quadland_core::{PlatformMatrix, PlatformModel, PlatformUkf, PlatformVector};
use quadland_core::{SigmaConfig, Ukf};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

type Textbook = Ukf<f64, PlatformModel, 6, 1>;

fn random_state(r: &mut StdRng) -> (PlatformVector<f64>, PlatformMatrix<f64>) {
    let x = PlatformVector::new(
        r.random_range(0.5..5.0),
        r.random_range(-1.0..1.0),
        r.random_range(-0.5..0.5),
        r.random_range(-0.5..0.5),
        r.random_range(0.3..3.0),
        r.random_range(-0.2..0.2),
    );
    // P = A·Aᵀ + δ·I with the scales of a running filter (σ from 1 mm to 0.5).
    let scale = PlatformVector::new(
        10f64.powf(r.random_range(-3.0..-0.5)),
        10f64.powf(r.random_range(-3.0..-0.5)),
        10f64.powf(r.random_range(-3.0..-0.5)),
        10f64.powf(r.random_range(-3.0..-0.5)),
        10f64.powf(r.random_range(-3.0..-0.3)),
        10f64.powf(r.random_range(-3.0..-1.0)),
    );
    let a = SMatrix::<f64, 6, 6>::from_fn(|i, j| {
        scale[i]
            * if i == j {
                1.0
            } else {
                0.5 * r.random_range(-1.0..1.0)
            }
    });
    let p = a * a.transpose() + PlatformMatrix::from_diagonal(&scale.component_mul(&scale)) * 1e-3;
    (x, (p + p.transpose()) * 0.5)
}

fn params() -> [SigmaConfig<f64>; 4] {
    [
        SigmaConfig::default(),
        SigmaConfig {
            alpha: 0.5,
            beta: 2.0,
            kappa: 1.0,
        },
        SigmaConfig {
            alpha: 1.0,
            beta: 0.0,
            kappa: -3.0,
        },
        SigmaConfig {
            alpha: 0.1,
            beta: 2.0,
            kappa: 0.0,
        },
    ]
}

struct Bound {
    x: f64,
    p: f64,
}

fn bound(params: &SigmaConfig<f64>, x: &PlatformVector<f64>, p: &PlatformMatrix<f64>) -> Bound {
    let w = params.weights(6).unwrap();
    let sum_w = w.wm0.abs().max(w.wc0.abs()) + 12.0 * w.wi;
    let eps = f64::EPSILON;
    let (nx, np) = (x.amax(), p.amax());
    Bound {
        x: 10.0 * 8.0 * eps * sum_w * nx,
        p: 10.0 * 8.0 * eps * sum_w * (nx * (w.scale * np).sqrt() + np),
    }
}

fn assert_close(
    what: &str,
    (x, p): (&PlatformVector<f64>, &PlatformMatrix<f64>),
    (xr, pr): (&PlatformVector<f64>, &PlatformMatrix<f64>),
    b: &Bound,
) {
    let (dx, dp) = ((x - xr).amax(), (p - pr).amax());
    assert!(dx <= b.x, "{what}: |Δx| = {dx:e} > {:e}", b.x);
    assert!(dp <= b.p, "{what}: |ΔP| = {dp:e} > {:e}", b.p);
    assert_eq!(p, &p.transpose(), "{what}: P not exactly symmetric");
}

#[test]
fn the_structured_predict_is_the_textbook_predict_to_rounding() {
    let mut r = StdRng::seed_from_u64(7);
    let mut ran = 0;
    for case in 0..400 {
        let (x, p) = random_state(&mut r);
        let q =
            PlatformMatrix::from_diagonal(&PlatformVector::new(1e-8, 1e-6, 1e-6, 1e-6, 1e-7, 1e-9));
        let sc = params()[case % 4];
        // From 1 kHz to a hover fit's carry-over: small angles (Taylor) and large ones.
        let dt = [0.001, 0.01, 0.02, 0.1, 0.7][case % 5];
        let a = r.random_range(-3.0..3.0);
        let mut ours = PlatformUkf::new(x, p, q, 1e-4, sc, None).unwrap();
        let mut textbook = Textbook::new(
            PlatformModel,
            x,
            p,
            q,
            SMatrix::<f64, 1, 1>::new(1e-4),
            sc,
            None,
        )
        .unwrap();
        let (o, t) = (ours.predict(dt, a), textbook.predict(dt, &a));
        assert_eq!(o.is_ok(), t.is_ok(), "case {case}: {o:?} vs {t:?}");
        if o.is_err() {
            continue; // e.g. κ = −3: a negative centre weight can lose definiteness
        }
        ran += 1;
        let b = bound(&sc, ours.x(), ours.P());
        assert_close(
            &format!("predict case {case} dt {dt}"),
            (ours.x(), ours.P()),
            (textbook.x(), textbook.P()),
            &b,
        );
    }
    assert!(ran >= 300, "only {ran} of 400 cases compared");
}

#[test]
fn the_structured_update_is_the_textbook_update_to_rounding() {
    let mut r = StdRng::seed_from_u64(11);
    let mut ran = 0;
    for case in 0..400 {
        let (x, p) = random_state(&mut r);
        let sc = params()[case % 4];
        let tau = [0.0, 0.0, 0.005, 0.02, 0.05][case % 5];
        let rv = 10f64.powf(r.random_range(-5.0..-2.0));
        let y = x.x - x.z + r.random_range(-0.05..0.05);
        let zero = PlatformMatrix::zeros();
        let mut ours = PlatformUkf::new(x, p, zero, rv, sc, None)
            .unwrap()
            .with_latency(tau)
            .unwrap();
        let mut textbook = Textbook::new(
            PlatformModel,
            x,
            p,
            zero,
            SMatrix::<f64, 1, 1>::new(rv),
            sc,
            None,
        )
        .unwrap();
        // No acceleration has been pushed: the delay integral D is 0 (PlatformUkf docs).
        let h = move |_: &PlatformModel, s: &PlatformVector<f64>| {
            let (sn, cs) = (s.a * tau).sin_cos();
            SVector::<f64, 1>::new(s.x - s.y * tau - 0.5 * s.b * tau * tau - (cs * s.z - sn * s.w))
        };
        let o = ours.update(y);
        let t = textbook.update_with(
            &SVector::<f64, 1>::new(y),
            h,
            &SMatrix::<f64, 1, 1>::zeros(),
        );
        assert_eq!(o.is_ok(), t.is_ok(), "case {case}: {o:?} vs {t:?}");
        let (Ok(o), Ok(t)) = (o, t) else { continue };
        ran += 1;
        let b = bound(&sc, &x, &p);
        let what = format!("update case {case} tau {tau}");
        assert!(
            (o.residual - t.residual.x).abs() <= b.x,
            "{what}: residual {} vs {}",
            o.residual,
            t.residual.x
        );
        assert!(
            (o.variance - t.variance.x).abs() <= b.p,
            "{what}: S {} vs {}",
            o.variance,
            t.variance.x
        );
        assert!(
            (o.nis - t.nis).abs() <= 1e-9 * t.nis.max(1.0),
            "{what}: NIS {} vs {}",
            o.nis,
            t.nis
        );
        assert_eq!(o.accepted, t.accepted);
        assert_close(
            &what,
            (ours.x(), ours.P()),
            (textbook.x(), textbook.P()),
            &b,
        );
    }
    assert!(ran >= 300, "only {ran} of 400 cases compared");
}

/// 3 000 steps of hover over a deck with a biased accelerometer, both filters fed the same
/// data: they stay within 1e-9 (relative) of each other, the bound the filterpy comparison
/// uses for the same reason (the same arithmetic in another order, its rounding amplified
/// by the conditioning of 3 000 updates).
#[test]
fn a_structured_run_follows_the_textbook_run() {
    let mut r = StdRng::seed_from_u64(3);
    let (dt, bias) = (0.02, 0.08);
    let x0 = PlatformVector::new(1.0, 0.0, 0.1, 0.25, 1.6, 0.0);
    let p0 = PlatformMatrix::from_diagonal(&PlatformVector::new(0.01, 0.01, 0.05, 0.05, 0.1, 0.01));
    let q = PlatformMatrix::from_diagonal(&PlatformVector::new(1e-6, 1e-5, 1e-5, 1e-5, 1e-6, 1e-8));
    let sc = SigmaConfig::default();
    let mut ours = PlatformUkf::new(x0, p0, q, 1e-4, sc, None).unwrap();
    let mut textbook = Textbook::new(
        PlatformModel,
        x0,
        p0,
        q,
        SMatrix::<f64, 1, 1>::new(1e-4),
        sc,
        None,
    )
    .unwrap();
    let (mut z, mut v) = (1.0, 0.0);
    let mut worst: f64 = 0.0;
    for k in 0..3000 {
        let t = f64::from(k + 1) * dt;
        let a = 0.3 * (0.7 * t).sin() + r.random_range(-0.05..0.05);
        z += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
        let y = z - 0.3 * (1.9 * t + 0.4).sin() + r.random_range(-0.01..0.01);
        ours.predict(dt, a + bias).unwrap();
        textbook.predict(dt, &(a + bias)).unwrap();
        ours.update(y).unwrap();
        textbook.update_scalar(y).unwrap();
        let ex = (ours.x() - textbook.x()).norm() / textbook.x().norm();
        let ep = (ours.P() - textbook.P()).norm() / textbook.P().norm();
        worst = worst.max(ex).max(ep);
    }
    assert!(worst <= 1e-9, "worst relative difference {worst:e}");
    // And the run is a real one: the deck's frequency and the bias are learned.
    assert!((ours.x().a - 1.9).abs() < 0.05, "ω {}", ours.x().a);
    assert!((ours.x().b - bias).abs() < 0.03, "b {}", ours.x().b);
}

/// The same one-step comparisons in f32 (what the firmware runs), with the bound of the
/// module docs in f32's epsilon: the small-angle polynomials and the angle-sum formula
/// hold there as in f64.
#[test]
fn the_structured_step_is_the_textbook_step_in_f32_too() {
    type Textbook32 = Ukf<f32, PlatformModel, 6, 1>;
    let mut r = StdRng::seed_from_u64(13);
    let mut ran = 0;
    for case in 0..400 {
        let (x64, p64) = random_state(&mut r);
        let (x, p) = (x64.cast::<f32>(), p64.cast::<f32>());
        let sc = SigmaConfig::<f32>::default();
        let dt = [0.001f32, 0.01, 0.1, 0.7][case % 4];
        let tau = [0.0f32, 0.02][case % 2];
        let a = r.random_range(-3.0f32..3.0);
        let q = PlatformMatrix::<f32>::from_diagonal(&PlatformVector::new(
            1e-8, 1e-6, 1e-6, 1e-6, 1e-7, 1e-9,
        ));
        let rv = 1e-4f32;
        let (Ok(ours), Ok(mut textbook)) = (
            PlatformUkf::new(x, p, q, rv, sc, None).and_then(|f| f.with_latency(tau)),
            Textbook32::new(
                PlatformModel,
                x,
                p,
                q,
                SMatrix::<f32, 1, 1>::new(rv),
                sc,
                None,
            ),
        ) else {
            continue; // P not positive definite once rounded to f32
        };
        let mut ours = ours;
        if ours.predict(dt, a).is_err() || textbook.predict(dt, &a).is_err() {
            continue;
        }
        let y = ours.x().x - ours.x().z + 0.01;
        // The predict pushed its acceleration into the filter's ring: over τ the delay
        // integral of that one sample is D = a·τ²/2 (`PlatformUkf`'s docs).
        let d = 0.5 * a * tau * tau;
        let h = move |_: &PlatformModel, s: &PlatformVector<f32>| {
            let (sn, cs) = (s.a * tau).sin_cos();
            SVector::<f32, 1>::new(
                s.x - s.y * tau + d - 0.5 * s.b * tau * tau - (cs * s.z - sn * s.w),
            )
        };
        // The predict is compared through the update that follows it: both filters start
        // the update from their own predicted state, so the bound is taken at it.
        let w = sc.weights(6).unwrap();
        let sum_w = w.wm0.abs().max(w.wc0.abs()) + 12.0 * w.wi;
        let (nx, np) = (textbook.x().amax(), textbook.P().amax());
        let bx = 10.0 * 8.0 * f32::EPSILON * sum_w * nx;
        let bp = 10.0 * 8.0 * f32::EPSILON * sum_w * (nx * (w.scale * np).sqrt() + np);
        let (dx, dp) = (
            (ours.x() - textbook.x()).amax(),
            (ours.P() - textbook.P()).amax(),
        );
        assert!(
            dx <= bx && dp <= bp,
            "f32 predict case {case}: |Δx| {dx:e} (≤ {bx:e}), |ΔP| {dp:e} (≤ {bp:e})"
        );
        let o = ours.update(y);
        let t = textbook.update_with(
            &SVector::<f32, 1>::new(y),
            h,
            &SMatrix::<f32, 1, 1>::zeros(),
        );
        if let (Ok(_), Ok(_)) = (o, t) {
            // From predicted states that differ by up to the predict's bound, plus the
            // update's own rounding: twice the bound.
            ran += 1;
            let (dx, dp) = (
                (ours.x() - textbook.x()).amax(),
                (ours.P() - textbook.P()).amax(),
            );
            assert!(
                dx <= 2.0 * bx && dp <= 2.0 * bp,
                "f32 update case {case}: |Δx| {dx:e}, |ΔP| {dp:e}"
            );
        }
    }
    assert!(ran >= 300, "only {ran} of 400 cases compared");
}

/// The filter keeps L = chol((n+λ)·P) from the commit that checked P and draws the next
/// sigma points from it instead of factorising again: it must be, bit for bit, the factor
/// a fresh factorisation of the P it holds gives (the same input and operations), through
/// a run with latency (whose update needs the factor too), and a commit the check refuses
/// must leave both as they were.
#[test]
fn the_kept_sigma_factor_is_a_fresh_factorisation_bit_for_bit() {
    let mut r = StdRng::seed_from_u64(11);
    let (dt, tau) = (0.01, 0.03);
    let x0 = PlatformVector::new(2.0, 0.0, 0.2, 0.1, 1.2, 0.0);
    let p0 = PlatformMatrix::from_diagonal(&PlatformVector::new(0.01, 0.01, 0.05, 0.05, 0.1, 0.01));
    let q = PlatformMatrix::from_diagonal(&PlatformVector::new(1e-6, 1e-5, 1e-5, 1e-5, 1e-6, 1e-8));
    for sc in params() {
        let mut f = PlatformUkf::new(x0, p0, q, 1e-4, sc, None)
            .and_then(|f| f.with_latency(tau))
            .unwrap();
        let fresh = |f: &PlatformUkf<f64>| {
            nalgebra::Cholesky::new(f.P() * f.inner().weights().scale)
                .unwrap()
                .unpack()
        };
        assert_eq!(*f.inner().sigma_factor().unwrap(), fresh(&f), "after new");
        for k in 0..400 {
            let t = f64::from(k) * dt;
            f.predict(dt, 0.2 * (0.9 * t).sin()).unwrap();
            assert_eq!(*f.inner().sigma_factor().unwrap(), fresh(&f), "predict {k}");
            if k % 2 == 0 {
                f.update(2.0 - 0.2 * (1.2 * t).sin() + r.random_range(-0.01..0.01))
                    .unwrap();
                assert_eq!(*f.inner().sigma_factor().unwrap(), fresh(&f), "update {k}");
            }
        }
        let (x, p, l) = (*f.x(), *f.P(), *f.inner().sigma_factor().unwrap());
        let mut bad = p;
        bad[(2, 2)] = -1.0;
        assert!(f.set_state(x, bad).is_err());
        assert_eq!(
            (*f.x(), *f.P(), *f.inner().sigma_factor().unwrap()),
            (x, p, l)
        );
    }
}
