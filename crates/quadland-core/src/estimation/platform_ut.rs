//! The unscented transform of the platform model (eq. 18 with the bias) done in its
//! structure: the same Merwe sigma points and weights as [`Ukf`](crate::estimation::Ukf),
//! only the deck's rotation taken through them.
//!
//! Of the six states x = [z, ż, s, c, ω, b] only (s, c) move nonlinearly: each sigma point
//! turns its own (s, c) by its own angle ω·dt (eq. 18). Everything else is linear in x:
//! z' = z + ż·dt + ½(v − b)·dt², ż' = ż + (v − b)·dt, ω' = ω, b' = b (the predict), and
//! y = z − s (the range, without latency). For a linear map F the unscented transform
//! with Merwe's points is exact, whatever (α, β, κ): the points are x̄ ± L_j (L the
//! Cholesky factor of (n+λ)·P), the weights sum to 1, the centre's deviation is zero and
//! 2·W_i·Σ_j L_j L_jᵀ = P, so the transform's mean of F·χ is F·x̄ and its covariance is
//! F·P·Fᵀ. What the textbook filter spends on those rows (propagating 13 full points,
//! 13 outer products of 6-vectors, a sine and a cosine per point) gives the same numbers
//! as the closed forms below; it differs only in rounding.
//!
//! * **Predict.** The linear rows and columns of P⁻ are F·P·Fᵀ (a sparse update of two
//!   rows and two columns). The (s, c) block and its cross terms are the transform's sums
//!   over the points' turned (s, c): the 2×2 block from 13 points, the cross terms
//!   Σ_j W_i·(F·L_j)·(e₊ⱼ − e₋ⱼ)ᵀ, because the linear part of χ±ⱼ deviates by ±F·L_j.
//! * **Angles.** Point ±j turns by (ω̄ ± L_ωj)·dt. One `sincos` of ω̄·dt and the angle-sum
//!   formula with the small angle L_ωj·dt give all of them; the small angle's sine and
//!   cosine are their Taylor polynomials when |L_ωj·dt| ≤ 1/32 (truncation below 2.4e-18
//!   relative: under half an f64 ulp), a `sincos` otherwise. Columns 5 and 6 of L have
//!   no ω entry (L is lower triangular, ω is state 5), so 11 angles are 6 evaluations.
//! * **Update.** Without latency, y = z − s is linear: ŷ = x̄₁ − x̄₃, P_yy = HPHᵀ,
//!   P_xy = PHᵀ, no sigma points at all. With latency τ, the range sees the deck turned
//!   back by −ω·τ (see [`PlatformUkf`](crate::estimation::PlatformUkf)): the same
//!   structured transform, P_xy = W_i·Σ_j L_j·(η₊ⱼ − η₋ⱼ) from the points' deviations.
//!
//! The results are written exactly symmetric (each pair of mirrored entries from one
//! value), so no symmetrisation follows.

use crate::estimation::{PlatformMatrix, PlatformVector, ScalarInnovation, UkfError, Weights};
use crate::scalar::{Real, lit};

/// The columns of L = chol((n+λ)·P), `l[j][i]` = L_ij (nalgebra's column-major order):
/// the filter's [`Ukf::sigma_factor`](crate::estimation::Ukf::sigma_factor), read in place.
type Columns<T> = [[T; 6]; 6];

/// (sin e, cos e) of a small angle: Taylor to e⁷ and e⁸ when |e| ≤ 1/32 (the first term
/// left out is below 2.4e-18 of the value), else [`Real::sincos`].
fn sincos_small<T: Real>(e: T) -> (T, T) {
    if e.abs() <= lit(0.031_25) {
        let e2 = e * e;
        let one = T::one();
        let sin = e * (one - e2 / lit(6.0) * (one - e2 / lit(20.0) * (one - e2 / lit(42.0))));
        let cos = one
            - e2 / lit(2.0)
                * (one - e2 / lit(12.0) * (one - e2 / lit(30.0) * (one - e2 / lit(56.0))));
        (sin, cos)
    } else {
        e.sincos()
    }
}

/// The (s, c) of every sigma point turned by its own angle ω·h: the centre, then the
/// points x̄ + L_j and x̄ − L_j.
struct Turned<T> {
    center: [T; 2],
    plus: [[T; 2]; 6],
    minus: [[T; 2]; 6],
}

impl<T: Real> Turned<T> {
    /// The weighted mean W_m0·χ₀ + W_i·Σ(χ₊ⱼ + χ₋ⱼ) of the turned (s, c).
    fn mean(&self, w: &Weights<T>) -> [T; 2] {
        let mut m = [self.center[0] * w.wm0, self.center[1] * w.wm0];
        for p in self.plus.iter().chain(self.minus.iter()) {
            m[0] += w.wi * p[0];
            m[1] += w.wi * p[1];
        }
        m
    }
}

fn turn<T: Real>(x: &PlatformVector<T>, l: &Columns<T>, h: T) -> Turned<T> {
    let (s0, c0) = (x.a * h).sincos();
    let rot = |sn: T, cs: T, s: T, c: T| [cs * s + sn * c, cs * c - sn * s];
    let center = rot(s0, c0, x.z, x.w);
    let mut plus = [center; 6];
    let mut minus = [center; 6];
    for ((p, m), col) in plus.iter_mut().zip(minus.iter_mut()).zip(l.iter()) {
        let [_, _, ds, dc, dw, _] = *col;
        let (se, ce) = sincos_small(dw * h);
        // sin and cos of ω̄h ± e.
        let (a, b) = (s0 * ce, c0 * se);
        let (c, d) = (c0 * ce, s0 * se);
        *p = rot(a + b, c - d, x.z + ds, x.w + dc);
        *m = rot(a - b, c + d, x.z - ds, x.w - dc);
    }
    Turned {
        center,
        plus,
        minus,
    }
}

/// Writes `lower(i, j)` for i ≥ j into both (i, j) and (j, i) of `out`.
fn symmetric<T: Real>(out: &mut PlatformMatrix<T>, lower: impl Fn(usize, usize) -> T) {
    *out = PlatformMatrix::from_fn(|i, j| if i >= j { lower(i, j) } else { lower(j, i) });
}

/// The UKF time update of the platform model over `dt` with measured acceleration
/// `accel` and process noise `q`, from (x, P) and L = chol((n+λ)·P) in `l`: (x⁻, P⁻)
/// written into `out` (in place: no move of the 6×6 result), the textbook filter's
/// result to rounding (see the module docs). The caller checks x⁻, P⁻ (finite, positive
/// definite) on commit.
#[allow(non_snake_case)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn predict<T: Real>(
    x: &PlatformVector<T>,
    P: &PlatformMatrix<T>,
    l: &Columns<T>,
    w: &Weights<T>,
    accel: T,
    dt: T,
    q: &PlatformMatrix<T>,
    out_x: &mut PlatformVector<T>,
    out_p: &mut PlatformMatrix<T>,
) {
    let t = turn(x, l, dt);
    let m = t.mean(w);
    let dev = |p: &[T; 2]| [p[0] - m[0], p[1] - m[1]];
    let half: T = lit(0.5);
    let hdt2 = half * dt * dt;
    let a = accel - x.b;
    *out_x = PlatformVector::<T>::new(
        x.x + x.y * dt + half * a * dt * dt,
        x.y + a * dt,
        m[0],
        m[1],
        x.a,
        x.b,
    );

    // F·P·Fᵀ: rows 1 and 2 (z, ż) replaced, then columns 1 and 2. `g[c][r]` = entry (r, c).
    let mut g: Columns<T> = (*P).into();
    for col in g.iter_mut() {
        let [p0, p1, _, _, _, p5] = *col;
        col[0] = p0 + dt * p1 - hdt2 * p5;
        col[1] = p1 - dt * p5;
    }
    let [mut g0, mut g1, g2, g3, g4, g5] = g;
    for ((a0, a1), &a5) in g0.iter_mut().zip(g1.iter_mut()).zip(g5.iter()) {
        let (v0, v1) = (*a0, *a1);
        *a0 = v0 + dt * v1 - hdt2 * a5;
        *a1 = v1 - dt * a5;
    }
    let mut g = [g0, g1, g2, g3, g4, g5];

    // The (s, c) block and its cross terms from the turned points.
    let e0 = dev(&t.center);
    let mut nn = [
        w.wc0 * e0[0] * e0[0],
        w.wc0 * e0[1] * e0[0],
        w.wc0 * e0[1] * e0[1],
    ];
    let mut cross = [[T::zero(); 2]; 6]; // [row of a linear state][s or c]
    for ((p, mi), col) in t.plus.iter().zip(t.minus.iter()).zip(l.iter()) {
        let (ep, em) = (dev(p), dev(mi));
        nn[0] += w.wi * (ep[0] * ep[0] + em[0] * em[0]);
        nn[1] += w.wi * (ep[1] * ep[0] + em[1] * em[0]);
        nn[2] += w.wi * (ep[1] * ep[1] + em[1] * em[1]);
        let [l0, l1, _, _, l4, l5] = *col;
        // F·L_j on the linear states z, ż, ω, b.
        let d = [
            l0 + dt * l1 - hdt2 * l5,
            l1 - dt * l5,
            T::zero(),
            T::zero(),
            l4,
            l5,
        ];
        let diff = [w.wi * (ep[0] - em[0]), w.wi * (ep[1] - em[1])];
        for (row, dr) in cross.iter_mut().zip(d) {
            row[0] += dr * diff[0];
            row[1] += dr * diff[1];
        }
    }
    let mut set = |i: usize, j: usize, v: T| {
        if let Some(e) = g.get_mut(j).and_then(|c| c.get_mut(i)) {
            *e = v;
        }
        if let Some(e) = g.get_mut(i).and_then(|c| c.get_mut(j)) {
            *e = v;
        }
    };
    for (r, row) in cross.iter().enumerate() {
        if r != 2 && r != 3 {
            set(r, 2, row[0]);
            set(r, 3, row[1]);
        }
    }
    set(2, 2, nn[0]);
    set(3, 2, nn[1]);
    set(3, 3, nn[2]);
    symmetric(out_p, |i, j| {
        let v = g
            .get(j)
            .and_then(|c| c.get(i))
            .copied()
            .unwrap_or(T::zero());
        v + q.get((i, j)).copied().unwrap_or(T::zero())
    });
}

/// The UKF measurement update of the platform model (x, P, and L = chol((n+λ)·P) in
/// `l`, which only a latency needs: `None` fails then) with the relative distance `y` taken `tau` seconds ago (τ ≥ 0; `d` the accelerometer's delay integral over τ, see
/// [`PlatformUkf`](crate::estimation::PlatformUkf)), measurement variance `r` (R plus the
/// process noise over τ), NIS gate `gate`: the textbook filter's result to rounding (see
/// the module docs). The innovation; when the gate accepted it (`accepted`), the state
/// to commit is written into `out_x`, `out_p` (in place), else they are left as they
/// were. Errors as [`Ukf::update_with`](crate::estimation::Ukf::update_with)'s; the
/// caller checks y and r and commits.
#[allow(non_snake_case)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn update<T: Real>(
    x: &PlatformVector<T>,
    P: &PlatformMatrix<T>,
    l: Option<&Columns<T>>,
    w: &Weights<T>,
    y: T,
    r: T,
    tau: T,
    d: T,
    gate: Option<T>,
    out_x: &mut PlatformVector<T>,
    out_p: &mut PlatformMatrix<T>,
) -> Result<ScalarInnovation<T>, UkfError> {
    let mut pxy = [T::zero(); 6];
    let (y_hat, pyy) = if tau <= T::zero() {
        // y = z − s: P_xy = P·Hᵀ (column z minus column s), P_yy = H·P·Hᵀ.
        let [cz, _, cs, _, _, _]: Columns<T> = (*P).into();
        for ((o, a), b) in pxy.iter_mut().zip(cz).zip(cs) {
            *o = a - b;
        }
        let [pz, _, ps, ..] = pxy;
        (x.x - x.z, pz - ps)
    } else {
        // y = z − ż·τ + D − b·τ²/2 − (s, c) turned by −ω·τ (its s).
        let l = l.ok_or(UkfError::NotPositiveDefinite)?;
        let t = turn(x, l, -tau);
        let half: T = lit(0.5);
        let htau2 = half * tau * tau;
        let [mr, _] = t.mean(w);
        let eta0 = mr - t.center[0];
        let mut pyy = w.wc0 * eta0 * eta0;
        for ((p, m), col) in t.plus.iter().zip(t.minus.iter()).zip(l.iter()) {
            let [l0, l1, _, _, _, l5] = *col;
            let lin = l0 - tau * l1 - htau2 * l5;
            let (ep, em) = (lin - (p[0] - mr), -lin - (m[0] - mr));
            pyy += w.wi * (ep * ep + em * em);
            let k = w.wi * (ep - em);
            for (o, &lc) in pxy.iter_mut().zip(col.iter()) {
                *o += lc * k;
            }
        }
        (x.x - x.y * tau - htau2 * x.b + d - mr, pyy)
    };
    let s = pyy + r;
    if !(s.is_finite() && pxy.iter().all(|v| v.is_finite())) {
        return Err(UkfError::NonFinite);
    }
    if s <= T::zero() {
        return Err(UkfError::InnovationSingular);
    }
    let residual = y - y_hat;
    let nis = residual * residual / s;
    if !nis.is_finite() {
        return Err(UkfError::NonFinite);
    }
    let accepted = gate.is_none_or(|g| nis <= g);
    let innovation = ScalarInnovation {
        residual,
        variance: s,
        nis,
        accepted,
    };
    if !accepted {
        return Ok(innovation);
    }
    let k = pxy.map(|v| v / s);
    let kv = PlatformVector::<T>::from(k);
    *out_x = x + kv * residual;
    symmetric(out_p, |i, j| {
        let (ki, kj) = (
            k.get(i).copied().unwrap_or(T::zero()),
            k.get(j).copied().unwrap_or(T::zero()),
        );
        P.get((i, j)).copied().unwrap_or(T::zero()) - ki * s * kj
    });
    Ok(innovation)
}
