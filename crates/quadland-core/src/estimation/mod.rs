//! **Stage 1 — motion estimation (paper §V).**
//!
//! Measurements in: the relative distance y = z − z_d (maybe missing in a period) and the
//! vertical acceleration. Out: a [`MotionEstimate`] of the vehicle and the platform
//! (eq. 19). The pieces:
//!
//! - [`Ukf`]: a generic, heap-free Merwe sigma-point filter over a [`Model`];
//! - [`PlatformModel`] / [`PlatformUkf`]: the platform-and-vehicle model of eq. (18),
//!   discretised exactly over each dt;
//! - [`HoverInitializer`]: the fit of a hover window that gives the UKF its close start;
//! - [`HoverObserver`]: the complementary filter that holds height before the UKF runs;
//! - [`PlatformState`]: the platform's predicted motion, as the reference stage uses it.

mod estimate;
mod hover_init;
mod hover_observer;
mod platform;
mod platform_model;
mod ukf;

pub use estimate::*;
pub use hover_init::*;
pub use hover_observer::*;
pub use platform::*;
pub use platform_model::*;
pub use ukf::*;
