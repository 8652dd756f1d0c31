//! The one root finder of the reference stage: bounded, safeguarded Newton on an explicit
//! bracket (Newton's step where it stays inside the bracket, bisection where it does not,
//! in the manner of `rtsafe` and of Ruckig's `safeNewton`). As in `rtsafe`, a Newton step
//! shorter than the argument tolerance ends the search, before the bracket safeguard looks
//! at it: a converged step can land on the end just narrowed, and bisecting from there
//! would throw the converged point away.
//!
//! All four searches of the solver use it:
//! - t_s of eq. (17): the zero of the test trajectory's relative velocity ż'_a (eq. 16);
//! - the impact instant: the first zero of z'_a when S < 0 (eq. 16);
//! - the Ω1/Ω2→Ω3 switching instant: the zero of S = z'_a(t_s) along a segment (eq. 15);
//! - the reserve's Ω3 deceleration: the zero of S as a function of a_max (eqs. 15–17).
//!
//! The function is searched as an **increasing** one (a caller with a decreasing function
//! negates it, which is exact in floating point). Every iterate stays in the closed bracket,
//! every evaluation narrows it, the number of evaluations is bounded by
//! [`Search::max_iter`], and nothing can panic: a non-finite evaluation ends the search with
//! [`Outcome::NonFinite`].

use crate::scalar::{Real, lit};

/// The larger of a and b; b when either is NaN (the reference stage's comparisons).
#[inline]
pub(crate) fn fmax<T: Real>(a: T, b: T) -> T {
    if a > b { a } else { b }
}

/// The smaller of a and b; b when either is NaN.
#[inline]
pub(crate) fn fmin<T: Real>(a: T, b: T) -> T {
    if a < b { a } else { b }
}

/// What the caller knows about the bracket's ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Ends {
    /// f(lo) ≤ 0 ≤ f(hi) is known (from the maths, or from evaluations the caller made): a
    /// Newton step that leaves the bracket is replaced by bisection.
    Verified,
    /// The root is only presumed to lie in [lo, hi]. A Newton step beyond an end that has
    /// not been narrowed yet evaluates that end; if the sign there shows the root outside the
    /// bracket, the search ends with [`Outcome::BelowBracket`] or [`Outcome::AboveBracket`].
    Presumed,
}

/// One root search: bracket, start, tolerances and iteration bound.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Search<T> {
    /// Lower end of the bracket.
    pub lo: T,
    /// Upper end of the bracket, ≥ `lo`.
    pub hi: T,
    /// First iterate; the bracket's midpoint when it is outside [lo, hi] (or NaN).
    pub start: T,
    /// What is known about the ends.
    pub ends: Ends,
    /// |f(x)| ≤ `f_tol` ends the search at x ([`Outcome::Converged`]); 0 asks for an exact
    /// zero.
    pub f_tol: T,
    /// Absolute part of the argument tolerance.
    pub x_tol_abs: T,
    /// Relative part: the search settles when the last step or the bracket is within
    /// `x_tol_abs + x_tol_rel·max(|lo|, |hi|)` of the current bracket.
    pub x_tol_rel: T,
    /// Bound on the evaluations of f.
    pub max_iter: usize,
}

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Outcome {
    /// |f(x)| ≤ `f_tol` at the evaluated x.
    Converged,
    /// The step or the bracket fell below the argument tolerance; x is the last Newton (or
    /// bisection) iterate, more accurate than the evaluated points before it.
    Settled,
    /// `max_iter` evaluations without settling; x is the last iterate.
    Exhausted,
    /// [`Ends::Presumed`] only: f(lo) > 0, the root lies below the bracket (x = lo).
    BelowBracket,
    /// [`Ends::Presumed`] only: f(hi) < 0, the root lies above the bracket (x = hi).
    AboveBracket,
    /// f was not finite at x.
    NonFinite,
}

/// The result of [`safe_newton`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Root<T> {
    /// The final iterate (see [`Outcome`]); always inside the original bracket unless the
    /// start was NaN and the bracket too.
    pub x: T,
    /// The evaluated point with the smallest |f| (the first one on ties) and that |f|.
    pub best: Option<(T, T)>,
    /// How the search ended.
    pub outcome: Outcome,
}

/// Safeguarded Newton for an increasing `f` on `search`'s bracket. `f(x)` returns (f(x),
/// f'(x)); a derivative that is not > 0 (or not finite) makes that step a bisection.
///
/// With the `small-code` feature one copy of the search serves every `f` (taken as `dyn`):
/// the solver's four searches are four copies of it otherwise, ≈ 380 B of a firmware's
/// text each; without it each `f` is inlined into its own copy (the host's generator step
/// ran 1.5 % more instructions through the `dyn`).
#[inline]
pub(crate) fn safe_newton<T: Real>(search: &Search<T>, mut f: impl FnMut(T) -> (T, T)) -> Root<T> {
    #[cfg(feature = "small-code")]
    let f: &mut dyn FnMut(T) -> (T, T) = &mut f;
    #[cfg(not(feature = "small-code"))]
    let f = &mut f;
    search_root(search, f)
}

/// [`safe_newton`] itself.
#[cfg_attr(feature = "small-code", inline(never))]
fn search_root<T: Real, F: FnMut(T) -> (T, T) + ?Sized>(search: &Search<T>, f: &mut F) -> Root<T> {
    let (lo0, hi0) = (search.lo, search.hi);
    let (mut lo, mut hi) = (lo0, hi0);
    let half: T = lit(0.5);
    let presumed = search.ends == Ends::Presumed;
    let mut x = if search.start >= lo && search.start <= hi {
        search.start
    } else {
        half * (lo + hi)
    };
    let mut best: Option<(T, T)> = None;
    for _ in 0..search.max_iter {
        let (fx, dfx) = f(x);
        if !fx.is_finite() {
            return Root {
                x,
                best,
                outcome: Outcome::NonFinite,
            };
        }
        let mag = fx.abs();
        if best.is_none_or(|(_, b)| mag < b) {
            best = Some((x, mag));
        }
        if presumed && x >= hi0 && fx < T::zero() {
            return Root {
                x: hi0,
                best,
                outcome: Outcome::AboveBracket,
            };
        }
        if presumed && x <= lo0 && fx > T::zero() {
            return Root {
                x: lo0,
                best,
                outcome: Outcome::BelowBracket,
            };
        }
        if mag <= search.f_tol {
            return Root {
                x,
                best,
                outcome: Outcome::Converged,
            };
        }
        if fx < T::zero() {
            lo = x;
        } else {
            hi = x;
        }
        let scale = if lo.abs() > hi.abs() {
            lo.abs()
        } else {
            hi.abs()
        };
        let tol = search.x_tol_abs + search.x_tol_rel * scale;
        let newton = dfx > T::zero();
        let mut next = if newton {
            x - fx / dfx
        } else {
            half * (lo + hi)
        };
        // A Newton step within the tolerance has converged, whichever side of x it
        // points to: it is taken (kept inside the bracket) and the search ends. Tested before
        // the safeguard below, which would replace a sub-ulp step that lands on x (x being
        // the end just narrowed) by a bisection of the whole remaining bracket, and Newton
        // would then climb back in halvings: 20–50 evaluations instead of 3–4.
        if newton && (next - x).abs() <= tol {
            return Root {
                x: fmin(fmax(next, lo), hi),
                best,
                outcome: Outcome::Settled,
            };
        }
        if !(next > lo && next < hi) {
            // Outside the open bracket: a presumed end not yet narrowed is tried (it may hold
            // the root, e.g. a clamped start), otherwise bisect.
            next = if presumed && next >= hi && hi == hi0 {
                hi0
            } else if presumed && next <= lo && lo == lo0 {
                lo0
            } else {
                half * (lo + hi)
            };
        }
        let settled = (next - x).abs() <= tol || hi - lo <= tol;
        x = next;
        if settled {
            return Root {
                x,
                best,
                outcome: Outcome::Settled,
            };
        }
    }
    Root {
        x,
        best,
        outcome: Outcome::Exhausted,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn search(lo: f64, hi: f64, start: f64, ends: Ends) -> Search<f64> {
        Search {
            lo,
            hi,
            start,
            ends,
            f_tol: 0.0,
            x_tol_abs: 0.0,
            x_tol_rel: 2.0 * f64::EPSILON,
            max_iter: 64,
        }
    }

    #[test]
    fn finds_a_simple_root_to_rounding() {
        // f = x² − 2 on [0, 2]: the root √2, to a few ulps (the settle rule is 2ε·|hi|).
        let r = safe_newton(&search(0.0, 2.0, 1.0, Ends::Verified), |x| {
            (x * x - 2.0, 2.0 * x)
        });
        assert!(matches!(r.outcome, Outcome::Settled | Outcome::Converged));
        assert!((r.x - 2f64.sqrt()).abs() <= 8.0 * f64::EPSILON);
    }

    #[test]
    fn newton_from_one_side_settles_in_a_few_evaluations() {
        // A convex increasing f started above its root: every Newton iterate stays above,
        // only `hi` narrows, and the last step is below an ulp. Newton's quadratic
        // convergence from |x − r| ≤ 0.6 reaches rounding in ≤ 6 steps
        // (0.6 → 0.13 → 6e-3 → 1.3e-5 → 6e-11 → 1.3e-21); the settled point must not be
        // traded for a bisection of [0, x] (which took 30+ evaluations to climb back).
        for (k, start) in [2.0, 1.5, 1.42, 1.4143].into_iter().enumerate() {
            let mut n = 0;
            let r = safe_newton(&search(0.0, 2.0, start, Ends::Verified), |x| {
                n += 1;
                (x * x - 2.0 - 1e-3 * k as f64, 2.0 * x)
            });
            let root = (2.0 + 1e-3 * k as f64).sqrt();
            assert!(n <= 7, "start {start}: {n} evaluations");
            assert!(
                (r.x - root).abs() <= 8.0 * f64::EPSILON,
                "start {start}: {r:?}"
            );
        }
    }

    #[test]
    fn zero_derivative_falls_back_to_bisection_and_stays_in_the_bracket() {
        // f = (x − 0.3)³ has f'(0.3) = 0; Newton alone converges linearly, the bracket
        // keeps every iterate inside [0, 1].
        let mut inside = true;
        let r = safe_newton(&search(0.0, 1.0, 0.0, Ends::Verified), |x| {
            inside &= (0.0..=1.0).contains(&x);
            ((x - 0.3).powi(3), 3.0 * (x - 0.3).powi(2))
        });
        assert!(inside);
        assert!((r.x - 0.3).abs() < 1e-4, "{r:?}");
    }

    #[test]
    fn presumed_bracket_reports_a_root_outside_it() {
        let above = safe_newton(&search(0.0, 1.0, 0.5, Ends::Presumed), |x| (x - 3.0, 1.0));
        assert_eq!(above.outcome, Outcome::AboveBracket);
        assert_eq!(above.x, 1.0);
        let below = safe_newton(&search(2.0, 4.0, 3.0, Ends::Presumed), |x| (x - 1.0, 1.0));
        assert_eq!(below.outcome, Outcome::BelowBracket);
        assert_eq!(below.x, 2.0);
    }

    #[test]
    fn non_finite_and_bounded() {
        let r = safe_newton(&search(0.0, 1.0, 0.5, Ends::Verified), |_| (f64::NAN, 1.0));
        assert_eq!(r.outcome, Outcome::NonFinite);
        let mut n = 0;
        let s = Search {
            max_iter: 5,
            ..search(0.0, 1.0, 0.5, Ends::Verified)
        };
        // A discontinuous sign change at 1/3: bisection never hits it exactly.
        let r = safe_newton(&s, |x| {
            n += 1;
            (if x < 1.0 / 3.0 { -1.0 } else { 1.0 }, 0.0)
        });
        assert_eq!(n, 5);
        assert_eq!(r.outcome, Outcome::Exhausted);
    }

    #[test]
    fn best_is_the_smallest_residual_evaluated() {
        let r = safe_newton(&search(0.0, 2.0, 1.9, Ends::Verified), |x| (x - 1.0, 1.0));
        // Newton from 1.9 hits 1 exactly: converged there.
        assert_eq!(r.outcome, Outcome::Converged);
        assert_eq!(r.best, Some((1.0, 0.0)));
    }
}
