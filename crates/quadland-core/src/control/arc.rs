//! Adaptive robust tracking control (ARC) of the vertical axis, paper §III, eqs. (4)–(13).
//!
//! # Model and error dynamics (eqs. 4–5)
//!
//! Dividing eq. (1) with ground effect (2) by k_G/m gives eq. (4): θ·v̇ = u − θ·g with the
//! unknown equivalent inertia θ = m/k_G ∈ [θ_min, θ_max] = [m/k_Gmax, m].
//! With w1 = z − z_r and w2 = ẇ1 + k1·w1 = v − ż_r + k1·w1:
//!
//! ```text
//! θ·ẇ2 = θ·v̇ − θ·z̈_r + θ·k1·ẇ1
//!      = u − θ·g − θ·z̈_r + θ·k1·ẇ1
//!      = u − θ·(g + z̈_r − k1·ẇ1)
//!      = u + φ·θ,            φ = −(g + z̈_r − k1·ẇ1)            (eq. 5, sign checked)
//! ```
//!
//! # Control law (eqs. 6–11)
//!
//! From the estimates ẑ, ẑ̇ (eq. 7, with the misprinted third line corrected):
//! ŵ1 = ẑ − z_r, ŵ1_dot = ẑ̇ − ż_r, ŵ2 = ŵ1_dot + k1·ŵ1, and φ̂ = −(g + z̈_r − k1·ŵ1_dot).
//!
//! - u_a = −φ̂·θ̂ (eq. 8): model compensation; with θ̂ = θ it cancels φ·θ in eq. (5).
//! - u_s1 = −k2·ŵ2 (eq. 10): nominal stabilising feedback.
//! - u_s2 = −h²/(4ε)·ŵ2 with h = |φ̂|·(θ_max − θ_min) (eq. 11), see below.
//! - u = u_a + u_s1 + u_s2 (eq. 6), saturated to [u_min, u_max].
//!
//! With perfect state knowledge (φ̂ = φ) the loop becomes
//! θ·ẇ2 = −k2·w2 + u_s2 − φ̂·θ̃ with θ̃ = θ̂ − θ, so the quantity u_s2 has to dominate is
//! φ̂·θ̃; eq. (11)'s first line is therefore read as ŵ2·(u_s2 − φ̂·θ̃) ≤ ε (the printed
//! "θ̂" is the parameter *error* θ̃, as in the ARC literature the paper cites).
//!
//! ## Why this u_s2 satisfies eq. (11)
//!
//! The projection keeps θ̂ ∈ [θ_min, θ_max] and θ is in the same interval, so
//! |θ̃| ≤ θ_max − θ_min and |φ̂·θ̃| ≤ h. Then, writing x = |ŵ2|,
//!
//! ```text
//! ŵ2·(u_s2 − φ̂·θ̃) ≤ −(h²/(4ε))·x² + h·x ≤ max_x [−(h²/(4ε))·x² + h·x] = ε   (at x = 2ε/h)
//! ŵ2·u_s2 = −(h²/(4ε))·ŵ2² ≤ 0
//! ```
//!
//! which are the two lines of eq. (11). (When h = 0 both sides are 0 ≤ ε.) This choice is
//! smooth (no chattering), needs no sign function, and its gain grows only where the
//! worst-case model error |φ̂|·(θ_max − θ_min) grows.
//!
//! ## Adaptation (eq. 9) and its discrete-time projection
//!
//! θ̂ is integrated as θ̂ ← clamp(θ̂ + dt·γ·φ̂·ŵ2, θ_min, θ_max). The clamp is the
//! discrete-time realisation of the discontinuous projection (9): inside the bounds it is
//! the plain Euler step of γ·φ̂·ŵ2; at θ_max with γ·φ̂·ŵ2 > 0 (or at θ_min with < 0) the
//! step would leave the interval and the clamp returns the bound, i.e. θ̂ does not move —
//! exactly the "0" branches of (9). A step that crosses a bound from inside stops on it,
//! which is what the continuous projection does at the crossing instant.
//!
//! ## Anti-windup
//!
//! While the command saturates (u outside [u_min, u_max] before clamping) the plant does
//! not receive u, so the error ŵ2 no longer reflects the parameter error alone; adapting on
//! it would wind θ̂ towards a bound. The adaptation is therefore **frozen** in every step
//! whose command saturates. θ̂ never leaves [θ_min, θ_max], saturated or not.
//!
//! ## Theorem 1 (eqs. 12–13)
//!
//! With θ constant, V = ½·θ·ŵ2² obeys V̇ ≤ −k2·ŵ2² + ε ≤ −λ·V + ε with λ = 2k2/θ_max, hence
//! V(t) ≤ e^(−λt)·V(0) + (ε/λ)(1 − e^(−λt)). The paper's V_s = ½·m·ŵ2² = k_G·V satisfies
//! eq. (13) exactly when k_G = 1 and with the ε-term multiplied by k_G ≤ k_Gmax otherwise.
//! The bound is for the continuous-time law; a sampled implementation adds a slack of the
//! order of dt·|u̇| (see the `arc_theorem` tests).

use crate::error::{
    ConfigError, InputError, check_dt, check_input, check_non_negative, check_positive,
    finite_above,
};
use crate::reference::Reference;
use crate::scalar::{GRAVITY, Real, lit};

/// Parameters of the ARC tracking controller (paper §III).
///
/// The [`Default`] is an illustration for a ~0.5 kg quadrotor like the paper's KMel Nano+
/// (§VI-A), with gains chosen so that the same values work for control loops from 1 kHz
/// down to the paper's 50 Hz (§VI, Fig. 2):
///
/// | field | default | unit | why |
/// |---|---|---|---|
/// | `mass` | 0.5 | kg | KMel Nano+-class quadrotor |
/// | `k_g_max` | 2.0 | – | eq. (2) reaches 2 at z − z_d ≈ 0.35·R; below that the model is unreliable and the plant clamps |
/// | `k1` | 4.0 | 1/s | pole of w1(s)/w2(s) = 1/(s + k1); k1·dt = 0.08 at 50 Hz |
/// | `k2` | 2.0 | N·s/m | w2 pole k2/θ ∈ [4, 8] 1/s; with u_s2 at hover the total (k2 + h²/4ε)/θ_min = 20 1/s, i.e. 0.4 per 50 Hz sample (discrete-time stable and well damped, limit is 2) |
/// | `gamma` | 1.0 | kg·s²/m² | adaptation loop natural frequency ≈ g·√(γ/θ) ≈ 14–20 rad/s, ≤ 0.4 rad per 50 Hz sample |
/// | `epsilon` | 0.5 | W (N·m/s) | eq. (11); gives u_s2 gain h²/(4ε) ≈ 3 N·s/m at hover and a steady ŵ2 bound √(ε/k2) = 0.5 m/s (worst case, rarely reached) |
/// | `u_min` | 0.0 | N | rotors cannot pull |
/// | `u_max` | 2·m·g ≈ 9.81 | N | thrust-to-weight ratio 2 |
/// | `theta_hat_init` | `None` (= θ_max = m) | kg | no ground effect assumed at start |
/// | `adapt` | `true` | – | `false` holds θ̂ fixed (the Fig. 4 comparison) |
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ArcConfig<T> {
    /// Vehicle mass m, kg (θ_max = m, eq. 9). Finite and > 0.
    pub mass: T,
    /// The largest ground-effect gain k_G the controller must cope with (θ_min = m/k_Gmax,
    /// eq. 9). Finite and > 1.
    pub k_g_max: T,
    /// k1 of w2 = ẇ1 + k1·w1 (eq. 5), 1/s. Finite and > 0.
    pub k1: T,
    /// k2 of u_s1 = −k2·ŵ2 (eq. 10), N·s/m. Finite and > 0.
    pub k2: T,
    /// Adaptation gain γ of eq. (9), kg·s²/m². Finite and > 0.
    pub gamma: T,
    /// ε of eq. (11), W. Finite and > 0. Smaller ε: tighter V_s bound (eq. 13), higher gain.
    pub epsilon: T,
    /// Lower thrust limit, N. Finite and ≥ 0.
    pub u_min: T,
    /// Upper thrust limit, N. Finite, > `u_min` and > m·g (hover without ground effect).
    pub u_max: T,
    /// Initial θ̂, kg; `None` means θ_max = m (no ground effect). If given: finite and in
    /// [m/k_Gmax, m].
    pub theta_hat_init: Option<T>,
    /// `true`: adapt θ̂ by eq. (9). `false`: θ̂ held at its initial value.
    pub adapt: bool,
    /// Relative uncertainty δ of `mass`, in [0, 0.9) (default 0, the paper's known mass):
    /// the true mass lies in [(1 − δ)·m, (1 + δ)·m], so θ = m/k_G lies in
    /// [(1 − δ)·m/k_Gmax, (1 + δ)·m] and the projection of eq. (9) uses those bounds — a
    /// payload or battery that changes the mass stays inside the adaptation's reach.
    pub mass_uncertainty: T,
}

impl<T: Real> Default for ArcConfig<T> {
    fn default() -> Self {
        let mass = 0.5;
        Self {
            mass: lit(mass),
            k_g_max: lit(2.0),
            k1: lit(4.0),
            k2: lit(2.0),
            gamma: lit(1.0),
            epsilon: lit(0.5),
            u_min: lit(0.0),
            u_max: lit(2.0 * mass * GRAVITY),
            theta_hat_init: None,
            adapt: true,
            mass_uncertainty: T::zero(),
        }
    }
}

impl<T: Real> ArcConfig<T> {
    /// Checks every field against its bound (see the field docs); the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("mass", self.mass)?;
        // Both bounds finite: NaN and ±∞ fail the comparisons (no class test needed).
        if !(self.mass_uncertainty >= T::zero() && self.mass_uncertainty < lit(0.9)) {
            return Err(ConfigError::new(
                "mass_uncertainty",
                self.mass_uncertainty,
                "finite and within [0, 0.9)",
            ));
        }
        // Checks written out, not a `check_fields!` table: on a firmware whose configuration
        // is a constant they fold away, a table does not (measured: the table cost 76 B).
        if !(finite_above(self.k_g_max, T::one())) {
            return Err(ConfigError::new("k_g_max", self.k_g_max, "finite and > 1"));
        }
        check_positive("k1", self.k1)?;
        check_positive("k2", self.k2)?;
        check_positive("gamma", self.gamma)?;
        check_positive("epsilon", self.epsilon)?;
        check_non_negative("u_min", self.u_min)?;
        if !(finite_above(self.u_max, self.u_min)) {
            return Err(ConfigError::new("u_max", self.u_max, "finite and > u_min"));
        }
        if self.u_max <= self.mass * lit::<T>(GRAVITY) {
            return Err(ConfigError::new(
                "u_max",
                self.u_max,
                "> mass * g (hover without ground effect must be possible)",
            ));
        }
        let (lo, hi) = self.theta_bounds();
        if !(finite_above(lo, T::zero())) {
            return Err(ConfigError::new(
                "k_g_max",
                self.k_g_max,
                "such that mass / k_g_max > 0",
            ));
        }
        let t = self.initial_theta_hat();
        if !(t >= lo && t <= hi) {
            return Err(ConfigError::new(
                "theta_hat_init",
                t,
                "finite and within [mass / k_g_max, mass]",
            ));
        }
        Ok(())
    }

    /// (θ_min, θ_max) = ((1 − δ)·m/k_Gmax, (1 + δ)·m), kg (eq. 9; δ = `mass_uncertainty`, 0 in the paper).
    pub fn theta_bounds(&self) -> (T, T) {
        let d = self.mass_uncertainty;
        (
            self.mass * (T::one() - d) / self.k_g_max,
            self.mass * (T::one() + d),
        )
    }

    /// The initial θ̂: `theta_hat_init`, or θ_max = m when `None`.
    pub fn initial_theta_hat(&self) -> T {
        self.theta_hat_init.unwrap_or(self.mass)
    }
}

/// Everything one ARC step computed, for actuation and logging.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ArcOutput<T> {
    /// Thrust command, N, saturated to [u_min, u_max].
    pub u: T,
    /// u = u_a + u_s1 + u_s2 before saturation (eq. 6), N.
    pub u_unsaturated: T,
    /// ŵ1 = ẑ − z_r (eq. 7), m.
    pub w1: T,
    /// ŵ2 = ŵ1_dot + k1·ŵ1 (eq. 7, corrected), m/s.
    pub w2: T,
    /// φ̂ = −(g + z̈_r − k1·ŵ1_dot) (eq. 8), m/s².
    pub phi_hat: T,
    /// The θ̂ used for this command (u_a = −φ̂·θ̂), kg. The adapted value for the next step
    /// is [`ArcController::theta_hat`].
    pub theta_hat: T,
    /// `true` when u_unsaturated was outside [u_min, u_max]; the adaptation was frozen.
    pub saturated: bool,
    /// u_a = −φ̂·θ̂ (eq. 8), N.
    pub u_a: T,
    /// u_s1 = −k2·ŵ2 (eq. 10), N.
    pub u_s1: T,
    /// u_s2 = −h²/(4ε)·ŵ2, h = |φ̂|·(θ_max − θ_min) (eq. 11), N.
    pub u_s2: T,
}

/// The ARC tracking controller of paper §III: thrust from reference and estimated state.
#[derive(Debug, Clone, PartialEq)]
pub struct ArcController<T> {
    params: ArcConfig<T>,
    theta_min: T,
    theta_max: T,
    theta_hat: T,
    adapt: bool,
}

impl<T: Real> ArcController<T> {
    /// A controller with θ̂ at its initial value; fails if `params` breaks a bound.
    pub fn new(params: ArcConfig<T>) -> Result<Self, ConfigError> {
        params.validate()?;
        Ok(Self::new_unchecked(params))
    }

    /// [`Self::new`] with `params` already validated.
    pub(crate) fn new_unchecked(params: ArcConfig<T>) -> Self {
        let (theta_min, theta_max) = params.theta_bounds();
        Self {
            params,
            theta_min,
            theta_max,
            theta_hat: params.initial_theta_hat(),
            adapt: params.adapt,
        }
    }

    /// One control period (eqs. 6–11): the thrust for the next `dt` seconds, given the
    /// reference (z_r, ż_r, z̈_r) and the estimated height ẑ (m) and velocity ẑ̇ (m/s).
    /// θ̂ is then adapted over `dt` (eq. 9, frozen while saturated).
    ///
    /// Errors: `dt` not finite and > 0, any input NaN/Inf, or inputs so large that the
    /// command overflows. On error the controller is unchanged.
    pub fn step(
        &mut self,
        dt: T,
        reference: &Reference<T>,
        z_hat: T,
        z_hat_dot: T,
    ) -> Result<ArcOutput<T>, InputError> {
        check_dt(dt)?;
        check_input("reference.z", reference.z)?;
        check_input("reference.z_dot", reference.z_dot)?;
        check_input("reference.z_ddot", reference.z_ddot)?;
        check_input("z_hat", z_hat)?;
        check_input("z_hat_dot", z_hat_dot)?;

        let p = &self.params;
        let g: T = lit(GRAVITY);
        // Eq. (7), third line corrected: ŵ2 = ŵ1_dot + k1·ŵ1.
        let w1 = z_hat - reference.z;
        let w1_dot = z_hat_dot - reference.z_dot;
        let w2 = w1_dot + p.k1 * w1;
        // Eq. (8): φ̂ = −(g + z̈_r − k1·ŵ1_dot).
        let phi_hat = -(g + reference.z_ddot - p.k1 * w1_dot);
        let theta_hat = self.theta_hat;
        let u_a = -phi_hat * theta_hat;
        // Eq. (10).
        let u_s1 = -p.k2 * w2;
        // Eq. (11): h ≥ |φ̂·θ̃| because both θ̂ and θ lie in [θ_min, θ_max].
        let h = phi_hat.abs() * (self.theta_max - self.theta_min);
        let u_s2 = -(h * h / (lit::<T>(4.0) * p.epsilon)) * w2;
        let u_unsaturated = u_a + u_s1 + u_s2;
        if !u_unsaturated.is_finite() {
            return Err(InputError::NonFinite {
                name: "u_unsaturated (inputs too large)",
            });
        }
        let saturated = u_unsaturated > p.u_max || u_unsaturated < p.u_min;
        let u = clamp(u_unsaturated, p.u_min, p.u_max);

        // Eq. (9) by Euler step + clamp (the discrete projection); frozen while saturated.
        let theta_next = if self.adapt && !saturated {
            let candidate = theta_hat + dt * p.gamma * phi_hat * w2;
            // ±Inf clamps to a bound; NaN (Inf·0 from an extreme dt) is refused.
            if candidate.partial_cmp(&candidate).is_none() {
                return Err(InputError::NonFinite {
                    name: "theta_hat increment (dt too large)",
                });
            }
            clamp(candidate, self.theta_min, self.theta_max)
        } else {
            theta_hat
        };
        self.theta_hat = theta_next;

        Ok(ArcOutput {
            u,
            u_unsaturated,
            w1,
            w2,
            phi_hat,
            theta_hat,
            saturated,
            u_a,
            u_s1,
            u_s2,
        })
    }

    /// The current θ̂ (kg), always within [`Self::theta_bounds`].
    pub fn theta_hat(&self) -> T {
        self.theta_hat
    }

    /// Turns the adaptation (eq. 9) on or off; off holds θ̂ at its current value.
    pub fn set_adaptation(&mut self, on: bool) {
        self.adapt = on;
    }

    /// `true` when θ̂ is being adapted.
    pub fn adaptation(&self) -> bool {
        self.adapt
    }

    /// Back to the state after [`Self::new`]: θ̂ initial, adaptation switch from the params.
    pub fn reset(&mut self) {
        self.theta_hat = self.params.initial_theta_hat();
        self.adapt = self.params.adapt;
    }

    /// The parameters the controller was built with.
    pub fn params(&self) -> &ArcConfig<T> {
        &self.params
    }

    /// (θ_min, θ_max) = ((1 − δ)·m/k_Gmax, (1 + δ)·m), kg (eq. 9; δ = `mass_uncertainty`, 0 in the paper).
    pub fn theta_bounds(&self) -> (T, T) {
        (self.theta_min, self.theta_max)
    }
}

/// `x` limited to [lo, hi] (lo ≤ hi); NaN is not expected here (callers check).
fn clamp<T: Real>(x: T, lo: T, hi: T) -> T {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}
