//! **Stage 1 — motion estimation (paper §V).**
//!
//! Measurements in: the relative distance y = z − z_d (maybe missing in a period, maybe
//! delivered late) and the vertical acceleration (maybe biased). Out: a [`MotionEstimate`]
//! of the vehicle, the platform (eq. 19) and the accelerometer bias. The pieces:
//!
//! - [`Ukf`]: a generic, heap-free Merwe sigma-point filter over a [`Model`];
//! - [`PlatformModel`] / [`PlatformUkf`]: the platform-and-vehicle model of eq. (18) with
//!   the accelerometer bias appended (x6; its observability from y alone is argued in
//!   `platform_model`), discretised exactly over each dt; the deck as a narrow-band
//!   process (the linear wave model, see [`NoiseDensities`]), range latency compensated
//!   ([`PlatformUkf::with_latency`]), and the deck predicted with its σ over a horizon
//!   ([`PlatformUkf::predict_platform`]); its unscented transform is done in the model's
//!   structure (`platform_ut`: only the deck's rotation goes through the sigma points,
//!   the linear rows in closed form), the generic filter's result to rounding;
//! - [`HoverInitializer`]: the fit of a hover window that gives the UKF its close start,
//!   binned by real time ([`HoverInitializer::push_timed`]) and decimated for long
//!   windows ([`hover_bin_length`]);
//! - [`HoverObserver`]: the third-order complementary filter (height, velocity, bias) that
//!   holds height before the UKF runs, exactly discretised (rate-invariant);
//! - [`RelativeObserver`]: a three-state Kalman filter on the relative distance and the
//!   accelerometer alone (y, ẏ, deck acceleration), no deck model: what the terminal
//!   descent flies on;
//! - [`VelocityCheck`]: the relative observer's ẏ measured against a local quadratic fit
//!   of the range with the vehicle's motion removed, a moment later: the error its σ(ẏ)
//!   must not understate;
//! - [`LatencyEstimator`]: the range's delay against the accelerometer, measured in hover
//!   from a small known dither of the vehicle (a lock-in at 1.5 Hz);
//! - [`PlatformState`]: the platform's predicted motion, as the reference stage uses it.

mod estimate;
mod hover_init;
mod hover_observer;
mod latency;
mod platform;
mod platform_model;
mod platform_ut;
mod relative_observer;
mod state;
mod ukf;
mod velocity_check;

pub use estimate::*;
pub use hover_init::*;
pub use hover_observer::*;
pub use latency::*;
pub use platform::*;
pub use platform_model::*;
pub use relative_observer::*;
pub use state::*;
pub use ukf::*;
pub use velocity_check::*;
