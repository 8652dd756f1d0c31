//! Filter-consistency monitor: the mean normalised innovation squared (NIS) over a window.
//!
//! For a consistent filter each NIS of a scalar measurement is χ²(1)-distributed, so the
//! mean of `N` of them is χ²(N)/N with mean 1. A mean well above its upper quantile says the
//! filter's model no longer explains the measurements (the platform changed its motion, a
//! sensor failed): the supervisor aborts a landing on it. Rejected (gated) measurements
//! count too: a run of outliers is exactly what the monitor must see.

use crate::scalar::Real;

/// Number of innovations averaged by [`NisMonitor`].
pub const NIS_WINDOW: usize = 32;

/// The upper 99.9 % quantile of χ²(32)/32 (= 62.49/32): the default abort threshold for the
/// mean NIS over [`NIS_WINDOW`] scalar innovations.
pub const NIS_MEAN_THRESHOLD_999: f64 = 1.953;

/// Running mean of the last [`NIS_WINDOW`] NIS values, in a fixed ring buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NisMonitor<T> {
    ring: [T; NIS_WINDOW],
    next: usize,
    count: usize,
    sum: T,
}

impl<T: Real> Default for NisMonitor<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> NisMonitor<T> {
    /// An empty monitor.
    pub fn new() -> Self {
        Self {
            ring: [T::zero(); NIS_WINDOW],
            next: 0,
            count: 0,
            sum: T::zero(),
        }
    }

    /// Forgets every sample.
    pub fn clear(&mut self) {
        *self = Self::new();
    }

    /// Adds one NIS value. Non-finite values are ignored (they never come from a healthy
    /// filter, whose errors are reported separately).
    pub fn push(&mut self, nis: T) {
        if !crate::error::finite_at_least(nis, T::zero()) {
            return;
        }
        if let Some(slot) = self.ring.get_mut(self.next) {
            if self.count == NIS_WINDOW {
                self.sum -= *slot;
            } else {
                self.count += 1;
            }
            *slot = nis;
            self.sum += nis;
        }
        self.next = (self.next + 1) % NIS_WINDOW;
        if self.count == NIS_WINDOW && self.next == 0 {
            // Re-sum once per lap so rounding in the running sum cannot accumulate.
            self.sum = self.ring.iter().fold(T::zero(), |a, &b| a + b);
        }
    }

    /// `true` once the window is full.
    pub fn is_full(&self) -> bool {
        self.count == NIS_WINDOW
    }

    /// Mean NIS over the samples held (0 when empty).
    pub fn mean(&self) -> T {
        if self.count == 0 {
            return T::zero();
        }
        let n = T::from_count(self.count);
        self.sum / n
    }

    /// `true` when the window is full and its mean exceeds `threshold`.
    pub fn exceeds(&self, threshold: T) -> bool {
        self.is_full() && self.mean() > threshold
    }
}
