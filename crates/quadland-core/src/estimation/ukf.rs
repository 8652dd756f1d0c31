//! A generic sigma-point (unscented) Kalman filter on fixed-size nalgebra types, the
//! estimator of paper §V ("the standard UKF algorithm").
//!
//! The filter follows the textbook additive-noise UKF with Van der Merwe's scaled sigma
//! points, exactly as filterpy 2.0 (`UnscentedKalmanFilter` + `MerweScaledSigmaPoints`):
//!
//! * λ = α²(n + κ) − n; weights W_m0 = λ/(n+λ), W_c0 = W_m0 + 1 − α² + β,
//!   W_i = 1/(2(n+λ)) for i = 1..2n.
//! * Sigma points χ_0 = x, χ_i = x + L_i, χ_{n+i} = x − L_i, where L_i is column i of the
//!   lower-triangular Cholesky factor of (n+λ)·P (= row i of filterpy's upper factor).
//! * predict: sigma points from (x, P), propagated through the model, weighted mean and
//!   covariance, then Q added once.
//! * update: sigma points **redrawn** from the predicted (x⁻, P⁻), observed, innovation
//!   covariance S = P_yy + R, cross-covariance P_xy, gain K = P_xy S⁻¹,
//!   x⁺ = x⁻ + K(y − ŷ), P⁺ = P⁻ − K S Kᵀ, then P⁺ symmetrised ((P⁺ + P⁺ᵀ)/2).
//!
//! Differences from filterpy, all documented here: filterpy's `update` reuses the
//! propagated sigma points of `predict` (whose spread does not contain Q) instead of
//! redrawing them; to compare, set `ukf.sigmas_f = ukf.points_fn.sigma_points(ukf.x, ukf.P)`
//! before each filterpy `update`. filterpy does not symmetrise P⁺ (our symmetrisation changes
//! P⁺ only at rounding level). filterpy inverts S with `inv`; we solve with its Cholesky
//! factor (same result to rounding).
//!
//! Because `2N + 1` cannot be written with stable const generics, a sigma-point set is a
//! center plus two `[SVector; N]` arrays ([`SigmaPoints`]).
//!
//! Every failure is a [`UkfError`]; on any error the state (x, P) is left bit-identical
//! (all work is done in temporaries and committed at the end), and nothing that is not
//! finite, or a P that is not positive definite, is ever committed.

use crate::error::{ConfigError, InputError, check_dt};
use crate::scalar::{Real, lit};
use core::fmt;
use nalgebra::{Cholesky, SMatrix, SVector};

/// A process and measurement model for [`Ukf`]: state size `N`, measurement size `M`.
///
/// Noise is additive (Q after the unscented transform of [`Model::propagate`], R after that
/// of [`Model::observe`]).
pub trait Model<T: Real, const N: usize, const M: usize> {
    /// The known input of the process model (e.g. a measured acceleration).
    type Input: Copy;

    /// The state `dt` seconds later, from state `x` under input `u` (the discrete f).
    fn propagate(&self, x: &SVector<T, N>, u: &Self::Input, dt: T) -> SVector<T, N>;

    /// The predicted measurement at state `x` (the h of y = h(x)).
    fn observe(&self, x: &SVector<T, N>) -> SVector<T, M>;

    /// Validates an input before it is used; the default accepts everything.
    fn check_input(&self, _u: &Self::Input) -> Result<(), InputError> {
        Ok(())
    }
}

/// Failure of a [`Ukf`] call. The filter state is unchanged whenever one is returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UkfError {
    /// Bad input (dt ≤ 0 or not finite, NaN/Inf input or measurement).
    Input(InputError),
    /// A covariance that must be positive definite is not (its Cholesky factorisation
    /// failed): P (sigma points) or the P that would be committed.
    NotPositiveDefinite,
    /// The innovation covariance S = P_yy + R could not be factorised.
    InnovationSingular,
    /// The result would contain NaN or Inf (propagated sigma points, x, P, NIS).
    NonFinite,
    /// A matrix handed to [`Ukf::set_state`] is not symmetric.
    NotSymmetric,
}

impl fmt::Display for UkfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Input(e) => write!(f, "bad UKF input: {e}"),
            Self::NotPositiveDefinite => {
                f.write_str("covariance is not positive definite (Cholesky failed)")
            }
            Self::InnovationSingular => {
                f.write_str("innovation covariance S is singular (Cholesky failed)")
            }
            Self::NonFinite => f.write_str("UKF result would be NaN or Inf"),
            Self::NotSymmetric => f.write_str("covariance is not symmetric"),
        }
    }
}

impl core::error::Error for UkfError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Input(e) => Some(e),
            _ => None,
        }
    }
}

impl From<InputError> for UkfError {
    fn from(e: InputError) -> Self {
        Self::Input(e)
    }
}

/// Van der Merwe's scaled sigma-point parameters (α, β, κ).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SigmaConfig<T> {
    /// Spread α > 0 (filterpy `alpha`). Default 1.
    pub alpha: T,
    /// Prior-distribution parameter β (2 is optimal for Gaussians). Default 2.
    pub beta: T,
    /// Secondary scaling κ (filterpy `kappa`). Default 0.
    pub kappa: T,
}

impl<T: Real> Default for SigmaConfig<T> {
    fn default() -> Self {
        Self {
            alpha: T::one(),
            beta: lit(2.0),
            kappa: T::zero(),
        }
    }
}

impl<T: Real> SigmaConfig<T> {
    /// Checks α > 0, β and κ finite, and n + λ = α²(n + κ) > 0 for state size `n`.
    /// (Inlined with the `small-code` feature: a firmware's `Lander::new_in` checks a
    /// constant configuration, and these checks then fold away.)
    #[cfg_attr(feature = "small-code", inline(always))]
    pub fn validate(&self, n: usize) -> Result<(), ConfigError> {
        crate::error::check_positive("alpha", self.alpha)?;
        crate::error::check_finite("beta", self.beta)?;
        crate::error::check_finite("kappa", self.kappa)?;
        let c = self.alpha * self.alpha * (T::from_count(n) + self.kappa);
        if crate::error::finite_above(c, T::zero()) {
            Ok(())
        } else {
            Err(ConfigError::new(
                "kappa",
                self.kappa,
                "such that n + lambda = alpha^2 (n + kappa) > 0",
            ))
        }
    }

    /// The weights for state size `n` (validated first).
    pub fn weights(&self, n: usize) -> Result<Weights<T>, ConfigError> {
        self.validate(n)?;
        let nf = T::from_count(n);
        let a2 = self.alpha * self.alpha;
        let lambda = a2 * (nf + self.kappa) - nf;
        let c = nf + lambda;
        let wm0 = lambda / c;
        Ok(Weights {
            lambda,
            scale: c,
            wm0,
            wc0: wm0 + T::one() - a2 + self.beta,
            wi: T::one() / (lit::<T>(2.0) * c),
        })
    }
}

/// Merwe sigma-point weights (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights<T> {
    /// λ = α²(n + κ) − n.
    pub lambda: T,
    /// n + λ, the factor under the Cholesky factorisation.
    pub scale: T,
    /// Mean weight of the center point, λ/(n+λ).
    pub wm0: T,
    /// Covariance weight of the center point, W_m0 + 1 − α² + β.
    pub wc0: T,
    /// Mean and covariance weight of every other point, 1/(2(n+λ)).
    pub wi: T,
}

/// A set of 2N + 1 sigma points of dimension `D`: the center and N "plus"/"minus" points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SigmaPoints<T: Real, const D: usize, const N: usize> {
    /// χ_0.
    pub center: SVector<T, D>,
    /// χ_1 … χ_N (x + column i of the Cholesky factor).
    pub plus: [SVector<T, D>; N],
    /// χ_{N+1} … χ_{2N} (x − column i).
    pub minus: [SVector<T, D>; N],
}

impl<T: Real, const N: usize> SigmaPoints<T, N, N> {
    /// Merwe scaled sigma points of (x, P): x ± columns of chol((n+λ)·P).
    ///
    /// Fails with [`UkfError::NotPositiveDefinite`] when the factorisation fails.
    #[allow(non_snake_case)]
    pub fn merwe(
        x: &SVector<T, N>,
        P: &SMatrix<T, N, N>,
        w: &Weights<T>,
    ) -> Result<Self, UkfError> {
        let L = scaled_factor(P, w).ok_or(UkfError::NotPositiveDefinite)?;
        Ok(Self::from_factor(x, &L))
    }

    /// The Merwe points x ± columns of a given factor `L` = chol((n+λ)·P) (a filter's
    /// [`Ukf::sigma_factor`], kept from the commit that checked P).
    #[allow(non_snake_case)]
    pub fn from_factor(x: &SVector<T, N>, L: &SMatrix<T, N, N>) -> Self {
        // The columns as slices of the column-major storage, element by element: no index
        // and no view, so nothing a size-optimised build (opt-level "s") keeps a bounds
        // or length check for (the firmware's link-time no-panic proof). The same
        // additions as `x ± L.column(i)`.
        let mut plus = [*x; N];
        let mut minus = [*x; N];
        let columns = L.as_slice().chunks_exact(N);
        for ((p, m), c) in plus.iter_mut().zip(minus.iter_mut()).zip(columns) {
            for (((pe, me), &xe), &ce) in p.iter_mut().zip(m.iter_mut()).zip(x.iter()).zip(c) {
                *pe = xe + ce;
                *me = xe - ce;
            }
        }
        Self {
            center: *x,
            plus,
            minus,
        }
    }
}

impl<T: Real, const D: usize, const N: usize> SigmaPoints<T, D, N> {
    /// Every point passed through `f` (the unscented transform's nonlinearity).
    pub fn map<const E: usize>(
        &self,
        mut f: impl FnMut(&SVector<T, D>) -> SVector<T, E>,
    ) -> SigmaPoints<T, E, N> {
        let center = f(&self.center);
        let plus = core::array::from_fn(|i| self.plus.get(i).map_or(center, &mut f));
        let minus = core::array::from_fn(|i| self.minus.get(i).map_or(center, &mut f));
        SigmaPoints {
            center,
            plus,
            minus,
        }
    }

    /// `true` when every component of every point is finite.
    pub fn is_finite(&self) -> bool {
        self.iter().all(|p| p.iter().all(|v| v.is_finite()))
    }

    /// The points in filterpy order: center, plus 1..N, minus 1..N.
    pub fn iter(&self) -> impl Iterator<Item = &SVector<T, D>> {
        core::iter::once(&self.center)
            .chain(self.plus.iter())
            .chain(self.minus.iter())
    }

    /// Weighted mean Σ W_m,i χ_i.
    pub fn mean(&self, w: &Weights<T>) -> SVector<T, D> {
        let mut m = self.center * w.wm0;
        for p in self.plus.iter().chain(self.minus.iter()) {
            m.axpy(w.wi, p, T::one());
        }
        m
    }

    /// Weighted covariance Σ W_c,i (χ_i − m)(χ_i − m)ᵀ about `mean`.
    pub fn covariance(&self, mean: &SVector<T, D>, w: &Weights<T>) -> SMatrix<T, D, D> {
        self.cross_covariance(mean, self, mean, w)
    }

    /// Weighted cross-covariance Σ W_c,i (χ_i − m)(γ_i − m_o)ᵀ with another set `other`
    /// (the images of the same points).
    pub fn cross_covariance<const E: usize>(
        &self,
        mean: &SVector<T, D>,
        other: &SigmaPoints<T, E, N>,
        other_mean: &SVector<T, E>,
        w: &Weights<T>,
    ) -> SMatrix<T, D, E> {
        let mut c = SMatrix::<T, D, E>::zeros();
        let mut add = |wt: T, a: &SVector<T, D>, b: &SVector<T, E>| {
            let da = a - mean;
            let db = b - other_mean;
            c.ger(wt, &da, &db, T::one());
        };
        add(w.wc0, &self.center, &other.center);
        for (a, b) in self.plus.iter().zip(other.plus.iter()) {
            add(w.wi, a, b);
        }
        for (a, b) in self.minus.iter().zip(other.minus.iter()) {
            add(w.wi, a, b);
        }
        c
    }
}

/// The result of a measurement update: innovation, its covariance, NIS and the gate decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Innovation<T: Real, const M: usize> {
    /// y − ŷ, the measurement minus its prediction (from the redrawn prior sigma points).
    pub residual: SVector<T, M>,
    /// S = P_yy + R, the innovation covariance.
    pub variance: SMatrix<T, M, M>,
    /// Normalised innovation squared (y − ŷ)ᵀ S⁻¹ (y − ŷ).
    pub nis: T,
    /// `false` when the NIS gate rejected the measurement (state not updated).
    pub accepted: bool,
}

/// [`Innovation`] of a scalar measurement (M = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ScalarInnovation<T> {
    /// y − ŷ.
    pub residual: T,
    /// S = P_yy + R.
    pub variance: T,
    /// NIS = (y − ŷ)² / S.
    pub nis: T,
    /// `false` when the NIS gate rejected the measurement (state not updated).
    pub accepted: bool,
}

impl<T: Real> From<Innovation<T, 1>> for ScalarInnovation<T> {
    fn from(i: Innovation<T, 1>) -> Self {
        Self {
            residual: i.residual.x,
            variance: i.variance.x,
            nis: i.nis,
            accepted: i.accepted,
        }
    }
}

/// `true` when every element is finite. (Out of line with the `small-code` feature: inlined at each
/// of its callers it cost more text than the call.)
#[cfg_attr(feature = "small-code", inline(never))]
pub(crate) fn all_finite<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> bool {
    // Over the storage's slice: nalgebra's element iterator costs a dozen instructions an
    // element here, the slice's one or two. A fold of `&`, not `all`: no exit per element,
    // so the host's build tests the entries two at a time (SSE2), without a branch each.
    // v·0 = 0 exactly when v is finite (∞·0 and NaN·0 are NaN): on the host a
    // multiply and a compare per pair of entries, where the bit test took twice that.
    m.as_slice()
        .iter()
        .fold(true, |ok, &v| ok & (v * T::zero() == T::zero()))
}

/// `true` when `m` is symmetric to √ε relative to its largest element.
pub(crate) fn is_symmetric<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> bool {
    let scale = m.iter().fold(T::zero(), |a, v| a.max(v.abs()));
    let tol = T::default_epsilon().sqrt() * scale;
    let d = m - m.transpose();
    d.iter().all(|v| v.abs() <= tol)
}

fn symmetrise<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> SMatrix<T, N, N> {
    (m + m.transpose()) * lit::<T>(0.5)
}

/// L = chol(scale·P), the offsets of the Merwe sigma points (scale = n + λ), written over
/// `l`: lower triangular, its strict upper triangle zero (nalgebra's factor). `false` when
/// it does not exist (P not positive definite, to rounding; `l` is then left as it was).
/// (A hand-written in-place factorisation with nalgebra's operations, tried for the copies
/// around this one, ran 7 % more instructions a hover step: nalgebra's is kept.)
#[allow(non_snake_case)]
fn factor_into<T: Real, const N: usize>(
    P: &SMatrix<T, N, N>,
    scale: T,
    l: &mut SMatrix<T, N, N>,
) -> bool {
    match Cholesky::new(P * scale) {
        Some(c) => {
            *l = c.unpack();
            true
        }
        None => false,
    }
}

/// [`factor_into`] a new matrix; `None` when it fails.
#[allow(non_snake_case)]
fn scaled_factor<T: Real, const N: usize>(
    P: &SMatrix<T, N, N>,
    w: &Weights<T>,
) -> Option<SMatrix<T, N, N>> {
    let mut l = SMatrix::zeros();
    factor_into(P, w.scale, &mut l).then_some(l)
}

/// Checks a covariance handed in as configuration: finite, symmetric, and (when `pd`)
/// positive definite, else (when not `pd`) a non-negative diagonal. Returns it symmetrised.
#[allow(non_snake_case)]
pub fn validate_covariance<T: Real, const N: usize>(
    field: &'static str,
    P: &SMatrix<T, N, N>,
    pd: bool,
) -> Result<SMatrix<T, N, N>, ConfigError> {
    if let Some(bad) = P.iter().find(|v| !v.is_finite()) {
        return Err(ConfigError::new(field, *bad, "finite in every element"));
    }
    if !is_symmetric(P) {
        let worst = (P - P.transpose()).amax();
        return Err(ConfigError::new(
            field,
            worst,
            "symmetric (asymmetry shown)",
        ));
    }
    let S = symmetrise(P);
    if pd {
        if Cholesky::new(S).is_none() {
            return Err(ConfigError::new(
                field,
                S.min(),
                "positive definite (Cholesky failed; min element shown)",
            ));
        }
    } else if let Some(bad) = S.diagonal().iter().find(|v| **v < T::zero()) {
        return Err(ConfigError::new(
            field,
            *bad,
            "positive semidefinite (negative diagonal)",
        ));
    }
    Ok(S)
}

/// A sigma-point Kalman filter for the model `Mo` (state size `N`, measurement size `M`).
///
/// See the module docs for the exact algorithm. `Q` is used by [`Ukf::predict`];
/// [`Ukf::predict_with_noise`] takes a Q for this step instead (for a dt-dependent Q).
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct Ukf<T: Real, Mo, const N: usize, const M: usize> {
    model: Mo,
    x: SVector<T, N>,
    P: SMatrix<T, N, N>,
    Q: SMatrix<T, N, N>,
    R: SMatrix<T, M, M>,
    params: SigmaConfig<T>,
    weights: Weights<T>,
    gate: Option<T>,
    /// L = chol((n+λ)·P) of the P committed, computed by the commit's positive-definiteness
    /// check (that check *is* this factorisation) and kept for the next predict's or
    /// update's sigma points: the same input and operations, so the same bits as
    /// factorising again there, and one Cholesky per commit instead of two.
    factor: SMatrix<T, N, N>,
    /// `factor` is chol((n+λ)·P): `false` only after [`Ukf::inject_covariance_fault`].
    factor_ok: bool,
}

#[allow(non_snake_case)]
impl<T: Real, Mo: Model<T, N, M>, const N: usize, const M: usize> Ukf<T, Mo, N, M> {
    /// A filter with initial state `x0`, covariance `P0` (finite, symmetric, positive
    /// definite), process noise `Q` (finite, symmetric, non-negative diagonal), measurement
    /// noise `R` (finite, symmetric, positive definite), sigma parameters and NIS gate
    /// (`None` = accept everything; `Some(g)` needs g > 0).
    pub fn new(
        model: Mo,
        x0: SVector<T, N>,
        P0: SMatrix<T, N, N>,
        Q: SMatrix<T, N, N>,
        R: SMatrix<T, M, M>,
        params: SigmaConfig<T>,
        gate: Option<T>,
    ) -> Result<Self, ConfigError> {
        if let Some(bad) = x0.iter().find(|v| !v.is_finite()) {
            return Err(ConfigError::new("x0", *bad, "finite in every element"));
        }
        let P = validate_covariance("P0", &P0, true)?;
        let Q = validate_covariance("Q", &Q, false)?;
        let R = validate_covariance("R", &R, true)?;
        let weights = params.weights(N)?;
        check_gate(gate)?;
        let mut factor = SMatrix::zeros();
        if !factor_into(&P, weights.scale, &mut factor) {
            return Err(ConfigError::new(
                "P0",
                P.min(),
                "positive definite (Cholesky of (n+λ)·P0 failed; min element shown)",
            ));
        }
        Ok(Self {
            model,
            x: x0,
            P,
            Q,
            R,
            params,
            weights,
            gate,
            factor,
            factor_ok: true,
        })
    }

    /// Test support (feature `fault-injection`): overwrites P with −I, which no Cholesky
    /// factorisation accepts, so the next [`Ukf::predict`] fails with
    /// [`UkfError::NotPositiveDefinite`] as a real loss of positive definiteness would.
    #[cfg(feature = "fault-injection")]
    pub fn inject_covariance_fault(&mut self) {
        self.P = -SMatrix::<T, N, N>::identity();
        self.factor_ok = false;
    }

    /// The state estimate x.
    pub fn x(&self) -> &SVector<T, N> {
        &self.x
    }

    /// The state covariance P.
    pub fn P(&self) -> &SMatrix<T, N, N> {
        &self.P
    }

    /// The stored process noise Q (used by [`Ukf::predict`]).
    pub fn Q(&self) -> &SMatrix<T, N, N> {
        &self.Q
    }

    /// The measurement noise R.
    pub fn R(&self) -> &SMatrix<T, M, M> {
        &self.R
    }

    /// The model.
    pub fn model(&self) -> &Mo {
        &self.model
    }

    /// The sigma-point parameters.
    pub fn params(&self) -> &SigmaConfig<T> {
        &self.params
    }

    /// The sigma-point weights.
    pub fn weights(&self) -> &Weights<T> {
        &self.weights
    }

    /// L = chol((n+λ)·P), the offsets of the sigma points of the current (x, P)
    /// ([`SigmaPoints::from_factor`]); [`UkfError::NotPositiveDefinite`] when P has none.
    pub fn sigma_factor(&self) -> Result<&SMatrix<T, N, N>, UkfError> {
        if self.factor_ok {
            Ok(&self.factor)
        } else {
            Err(UkfError::NotPositiveDefinite)
        }
    }

    /// The NIS gate (`None` = disabled).
    pub fn gate(&self) -> Option<T> {
        self.gate
    }

    /// Changes the NIS gate (`Some(g)` needs g finite and > 0).
    pub fn set_gate(&mut self, gate: Option<T>) -> Result<(), ConfigError> {
        check_gate(gate)?;
        self.gate = gate;
        Ok(())
    }

    /// Replaces the stored process noise (validated as in [`Ukf::new`]).
    pub fn set_process_noise(&mut self, Q: SMatrix<T, N, N>) -> Result<(), ConfigError> {
        self.Q = validate_covariance("Q", &Q, false)?;
        Ok(())
    }

    /// Replaces the measurement noise (validated as in [`Ukf::new`]).
    pub fn set_measurement_noise(&mut self, R: SMatrix<T, M, M>) -> Result<(), ConfigError> {
        self.R = validate_covariance("R", &R, true)?;
        Ok(())
    }

    /// Replaces (x, P), e.g. to re-initialise. `x` must be finite, `P` finite, symmetric
    /// and positive definite; otherwise the error is returned and nothing changes.
    pub fn set_state(&mut self, x: SVector<T, N>, P: SMatrix<T, N, N>) -> Result<(), UkfError> {
        if !all_finite(&x) || !all_finite(&P) {
            return Err(UkfError::NonFinite);
        }
        if !is_symmetric(&P) {
            return Err(UkfError::NotSymmetric);
        }
        self.commit(&x, &symmetrise(&P))
    }

    /// Time update over `dt` with input `u`, using the stored Q.
    pub fn predict(&mut self, dt: T, u: &Mo::Input) -> Result<(), UkfError> {
        let Q = self.Q;
        self.predict_with_noise(dt, u, &Q)
    }

    /// Time update over `dt` with input `u` and process noise `Q` for this step:
    /// χ = sigma points of (x, P); χ' = f(χ, u, dt); x⁻ = Σ W_m χ'; P⁻ = Σ W_c (χ' − x⁻)(·)ᵀ + Q.
    ///
    /// Errors (state unchanged): [`UkfError::Input`] for a bad dt or input,
    /// [`UkfError::NotPositiveDefinite`] if P (or the resulting P⁻) is not positive definite,
    /// [`UkfError::NonFinite`] if Q or the result is not finite.
    pub fn predict_with_noise(
        &mut self,
        dt: T,
        u: &Mo::Input,
        Q: &SMatrix<T, N, N>,
    ) -> Result<(), UkfError> {
        check_dt(dt)?;
        self.model.check_input(u)?;
        if !all_finite(Q) {
            return Err(UkfError::NonFinite);
        }
        let sigma = SigmaPoints::from_factor(&self.x, self.sigma_factor()?);
        let prop = sigma.map(|s| self.model.propagate(s, u, dt));
        if !prop.is_finite() {
            return Err(UkfError::NonFinite);
        }
        let x = prop.mean(&self.weights);
        let P = symmetrise(&(prop.covariance(&x, &self.weights) + Q));
        self.commit(&x, &P)
    }

    /// Measurement update with `y`. Sigma points are redrawn from (x⁻, P⁻); see the module
    /// docs for the equations. Returns the innovation; when the NIS exceeds the gate the
    /// measurement is not applied and `accepted` is `false` (this is not an error).
    ///
    /// Errors (state unchanged): [`UkfError::Input`] for a non-finite `y`,
    /// [`UkfError::NotPositiveDefinite`] (P or P⁺), [`UkfError::InnovationSingular`] (S),
    /// [`UkfError::NonFinite`].
    pub fn update(&mut self, y: &SVector<T, M>) -> Result<Innovation<T, M>, UkfError> {
        let zero = SMatrix::<T, M, M>::zeros();
        self.update_with(y, |m, x| m.observe(x), &zero)
    }

    /// [`Ukf::update`] with another measurement function `h(model, x)` and `extra_r` added
    /// to R for this update (e.g. a measurement taken earlier than the state's time, whose
    /// model propagates x back; the process noise over that interval goes into `extra_r`).
    /// Same errors and guarantees as [`Ukf::update`]; `extra_r` must be finite.
    pub fn update_with(
        &mut self,
        y: &SVector<T, M>,
        h: impl Fn(&Mo, &SVector<T, N>) -> SVector<T, M>,
        extra_r: &SMatrix<T, M, M>,
    ) -> Result<Innovation<T, M>, UkfError> {
        if !all_finite(y) || !all_finite(extra_r) {
            return Err(InputError::NonFinite {
                name: "measurement",
            }
            .into());
        }
        let w = self.weights;
        let sigma = SigmaPoints::from_factor(&self.x, self.sigma_factor()?);
        let ys = sigma.map(|s| h(&self.model, s));
        if !ys.is_finite() {
            return Err(UkfError::NonFinite);
        }
        let y_hat = ys.mean(&w);
        let S = symmetrise(&(ys.covariance(&y_hat, &w) + self.R + extra_r));
        let Pxy = sigma.cross_covariance(&self.x, &ys, &y_hat, &w);
        if !all_finite(&S) || !all_finite(&Pxy) {
            return Err(UkfError::NonFinite);
        }
        let chol = Cholesky::new(S).ok_or(UkfError::InnovationSingular)?;
        let residual = y - y_hat;
        let nis = residual.dot(&chol.solve(&residual));
        if !nis.is_finite() {
            return Err(UkfError::NonFinite);
        }
        let accepted = self.gate.is_none_or(|g| nis <= g);
        let innovation = Innovation {
            residual,
            variance: S,
            nis,
            accepted,
        };
        if !accepted {
            return Ok(innovation);
        }
        // K = P_xy S⁻¹, computed as Kᵀ = S⁻¹ P_xyᵀ (S symmetric).
        let K = chol.solve(&Pxy.transpose()).transpose();
        let x = self.x + K * residual;
        let P = symmetrise(&(self.P - K * S * K.transpose()));
        self.commit(&x, &P)?;
        Ok(innovation)
    }

    /// Commits (x, P) if both are finite and P is positive definite, that is, if
    /// chol((n+λ)·P) exists (n + λ > 0, so the same test as chol(P) to rounding), and keeps
    /// that factor for the next sigma points. By reference: the structured filter computes
    /// them in place, and each move of P is a 288-byte copy in `f64`.
    /// (Out of line: one copy for the predict and the update; f64 hover −50 instructions a
    /// step.)
    #[inline(never)]
    pub(crate) fn commit(
        &mut self,
        x: &SVector<T, N>,
        P: &SMatrix<T, N, N>,
    ) -> Result<(), UkfError> {
        if !all_finite(x) || !all_finite(P) {
            return Err(UkfError::NonFinite);
        }
        // A failure leaves the factor of the P kept as it was.
        if !factor_into(P, self.weights.scale, &mut self.factor) {
            return Err(UkfError::NotPositiveDefinite);
        }
        self.factor_ok = true;
        self.x = *x;
        self.P = *P;
        Ok(())
    }
}

impl<T: Real, Mo: Model<T, N, 1>, const N: usize> Ukf<T, Mo, N, 1> {
    /// [`Ukf::update`] for a scalar measurement.
    pub fn update_scalar(&mut self, y: T) -> Result<ScalarInnovation<T>, UkfError> {
        self.update(&SVector::<T, 1>::new(y)).map(Into::into)
    }

    /// The scalar measurement noise variance R.
    pub fn r_scalar(&self) -> T {
        self.R.x
    }
}

fn check_gate<T: Real>(gate: Option<T>) -> Result<(), ConfigError> {
    match gate {
        Some(g) => crate::error::check_positive("gate", g),
        None => Ok(()),
    }
}
