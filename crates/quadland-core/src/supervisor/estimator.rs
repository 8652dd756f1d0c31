//! The estimation stage as the supervisor runs it: the hover observer (always), the hover
//! window (until the UKF runs) and the UKF of §V with its consistency monitors (once it
//! runs). Which of the two exists is the [`Filter`] variant: the window's bookkeeping and
//! the UKF can never both be live.

use crate::error::ConfigError;
use crate::estimation::{
    FitJob, HOVER_INIT_CAPACITY, HOVER_OBSERVER_HOLD, HoverFit, HoverInitConfig, HoverInitError,
    HoverInitializer, HoverObserver, LatencyEstimate, LatencyEstimator, MAX_RANGE_LATENCY,
    MotionEstimate, PlatformMatrix, PlatformUkf, PlatformVector, RELATIVE_OBSERVER_GAP,
    RelativeObserver, RelativeObserverConfig, RelativeState, ScalarInnovation, UkfError,
};
use crate::scalar::{Real, lit};
use crate::supervisor::{
    ConsistencyMonitor, EstimatorConfig, HoverInitFailure, LATENCY_TOLERANCE, LanderConfig,
    NisMonitor, NotConsistent, TriggerConfig, Waiting,
};

/// The hover window's bookkeeping while it fills (the binning itself is the
/// initializer's): the time collected so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct HoverWindow<T: Real> {
    /// Hover data pushed into the initializer, s.
    collected: T,
    /// Why the last fit on a full window failed (`None` before the first fit).
    failure: Option<HoverInitFailure>,
    /// The fit of the full window in progress, `fit_passes` passes a step (the
    /// initializer's ring frozen under it).
    job: Option<FitJob<T>>,
}

impl<T: Real> HoverWindow<T> {
    fn new() -> Self {
        Self {
            collected: T::zero(),
            failure: None,
            job: None,
        }
    }
}

/// The running UKF and the monitors that judge it.
#[derive(Debug, Clone)]
pub(super) struct Running<T: Real> {
    pub(super) ukf: PlatformUkf<T>,
    /// Mean NIS over the last innovations (aborts and restarts).
    pub(super) nis: NisMonitor<T>,
    /// The §VI-D trigger's ẑ band and σ tests.
    pub(super) consistency: ConsistencyMonitor<T>,
    /// The covariance the filter started with (the hover fit's, validated positive
    /// definite, carried over the fit's age): what a numerical fault resets P to.
    p0: PlatformMatrix<T>,
    /// The fit's age to carry the filter over, once, in the step that started it (see
    /// [`EstimatorStage::collect_hover`]): (age, Δz, Δv).
    carry: Option<(T, T, T)>,
}

impl<T: Real> Running<T> {
    fn new(ukf: PlatformUkf<T>, carry: (T, T, T)) -> Self {
        let p0 = *ukf.P();
        Self {
            ukf,
            nis: NisMonitor::new(),
            consistency: ConsistencyMonitor::new(),
            p0,
            carry: Some(carry),
        }
    }

    /// After a numerical fault (a failed predict or update leaves x as it was): P back to
    /// the start covariance, the mean kept, so the deck prediction stays continuous.
    /// `false` when even that is refused (x not finite).
    fn recover(&mut self) -> bool {
        let x = *self.ukf.x();
        self.ukf.set_state(x, self.p0).is_ok()
    }
}

/// Collecting hover data, or running the UKF.
#[derive(Debug, Clone)]
pub(super) enum Filter<T: Real> {
    /// The hover window is filling; height comes from the hover observer.
    Collecting(HoverWindow<T>),
    /// The UKF runs.
    Running(Running<T>),
}

/// What one estimation step reports beside the estimate.
#[derive(Debug, Clone, Copy)]
pub(super) struct EstimateOutcome<T> {
    /// The motion estimate at t_k (eq. 19).
    pub(super) estimate: MotionEstimate<T>,
    /// The innovation of this step's relative distance (UKF running, sample present).
    pub(super) innovation: Option<ScalarInnovation<T>>,
    /// The UKF failed numerically in this step (it has been restarted).
    pub(super) fault: bool,
}

/// The estimation stage (see the module docs).
#[derive(Debug, Clone)]
pub(super) struct EstimatorStage<T: Real> {
    /// The estimator's noise model (copied from [`LanderConfig::estimator`]).
    config: EstimatorConfig<T>,
    /// Hover data needed before the UKF starts, s ([`LanderConfig::init_window`]).
    init_window: T,
    /// Passes over the window per step while it is fitted
    /// ([`LanderConfig::fit_passes_per_step`]; 0 = the whole fit at once).
    fit_passes: u16,
    /// Low-bandwidth complementary filter; runs all along (it holds the height whenever the
    /// UKF does not run).
    observer: HoverObserver<T>,
    /// The hover observer's low-pass of y applied to the UKF's deck height ẑ_d (0 while
    /// the UKF does not run): the part of the deck's heave that reaches the observer's
    /// height, which the hover hold subtracts ([`EstimatorStage::deck_in_hold`]).
    deck_follower: HoverObserver<T>,
    /// The hover-window fit (used while [`Filter::Collecting`]).
    init: HoverInitializer<T, HOVER_INIT_CAPACITY>,
    filter: Filter<T>,
    /// Time since the last relative distance, s.
    since_measurement: T,
    /// The last measured relative distance y, m.
    last_y: Option<T>,
    /// The measured relative distance and its rate, filtered ([`RANGE_RATE_BANDWIDTH`]):
    /// the closing speed the clearance watchdog projects with, m, m/s.
    y_track: Option<(T, T)>,
    /// The last relative distance the UKF's gate accepted and the time since, m, s (an
    /// outlier the gate rejected is not in it).
    accepted_y: Option<(T, T)>,
    /// The relative state (y, ẏ, deck acceleration) from y and the accelerometer alone,
    /// no deck model: what the terminal descent flies on. Runs all along.
    relative: RelativeObserver<T>,
    /// The measured acceleration, bias removed, low-passed over [`ACCEL_FILTER_TIME`]
    /// (the touchdown's land detector compares it with the thrust), m/s².
    accel_lp: Option<T>,
    /// The largest σ(ẏ) of the relative observer in each of the last
    /// [`SIGMA_HISTORY_BINS`] bins of [`SIGMA_HISTORY_BIN`] s (the newest first), m/s.
    sigma_v_bins: [T; SIGMA_HISTORY_BINS],
    /// Time into the newest bin, s.
    sigma_v_bin_time: T,
    /// Time the hover window's ring has been fed, s, up to `init_window` (the ring is
    /// never reset after `new`).
    ring_time: T,
    /// The range latency measured from the hover's dither (the latency in use is
    /// `config.range_latency`).
    latency: LatencyEstimator<T>,
}

/// The start rule tests σ(ẏ) over the last [`SIGMA_HISTORY_BINS`]·[`SIGMA_HISTORY_BIN`] =
/// 3 s (2.5–3 s: the newest bin is partly filled), about the length of a landing: a range that drops out in bursts every few seconds
/// leaves ẏ poorly known after each, and the landing will meet the next one.
pub(super) const SIGMA_HISTORY_BINS: usize = 6;
/// Length of one bin of the σ(ẏ) history, s.
pub(super) const SIGMA_HISTORY_BIN: f64 = 0.5;

/// Time constant of the acceleration low-pass the land detector reads, s: a few
/// accelerometer samples at 100–500 Hz, short against the 0.1 s the test takes.
pub(super) const ACCEL_FILTER_TIME: f64 = 0.02;

/// Bandwidth of the relative-distance rate tracker, rad/s: a critically damped α-β on
/// the measured y alone (no model, so it cannot be wrong about the deck). Its rate noise
/// for 1 cm range noise at 100 Hz is ≈ σ_y·√(ω³·T_s) ≈ 2 cm/s; a deck accelerating at
/// 1 m/s² makes it lag by 2a/ω = 0.25 m/s, which the watchdog's lead time covers.
pub(super) const RANGE_RATE_BANDWIDTH: f64 = 8.0;

impl<T: Real> EstimatorStage<T> {
    /// The hover initializer's settings for a window of `init_window` s.
    fn init_config(e: &EstimatorConfig<T>, init_window: T) -> HoverInitConfig<T> {
        let mut init_cfg = HoverInitConfig::new(
            crate::estimation::hover_bin_length(init_window),
            e.noise.accel,
        );
        // The lowest frequency searched is the one whose period fills the window.
        init_cfg.f_min = T::one() / init_window;
        // …and the highest stays below the hover's latency dither (1.5 Hz): what of the
        // dither a latency error of a few ms leaves in y (ż·δL ≈ 0.5 mm) is a clear peak
        // over a still deck (Fig. 4 then waited on the frequency of a 1.5 Hz "deck"). A
        // deck above 1.2 Hz is outside the envelope anyway unless it moves less than
        // a_max/2/ω² ≈ 5 cm.
        init_cfg.f_max = lit(crate::estimation::DITHER_HZ * 0.8);
        init_cfg.min_samples = 100;
        init_cfg.latency = e.range_latency;
        init_cfg
    }

    /// The relative observer's settings.
    fn relative_config(e: &EstimatorConfig<T>) -> RelativeObserverConfig<T> {
        RelativeObserverConfig {
            deck_jerk: e.deck_jerk,
            accel: e.noise.accel,
            range_sigma: e.range_sigma,
            latency: e.range_latency,
            // The UKF's gate widened to 5σ: this filter has no model to be wrong about,
            // so only a gross outlier should be refused.
            gate: e.gate.map(|g| g.max(lit(25.0))),
        }
    }

    /// What building the stage checks (the relative observer's settings, then the hover
    /// window's), in that order.
    pub(super) fn check(config: &LanderConfig<T>) -> Result<(), ConfigError> {
        Self::relative_config(&config.estimator).validate()?;
        HoverInitializer::<T, HOVER_INIT_CAPACITY>::check(&Self::init_config(
            &config.estimator,
            config.init_window,
        ))
    }

    /// The stage, `config` checked by [`Self::check`].
    #[inline(always)]
    pub(super) fn new_unchecked(config: &LanderConfig<T>) -> Self {
        let init_cfg = Self::init_config(&config.estimator, config.init_window);
        let relative = RelativeObserver::new_unchecked(Self::relative_config(&config.estimator));
        Self {
            config: config.estimator,
            init_window: config.init_window,
            fit_passes: config.fit_passes_per_step,
            observer: HoverObserver::new(config.hover_bandwidth)
                .with_max_bias(config.hover_max_bias),
            deck_follower: HoverObserver::new(config.hover_bandwidth),
            init: HoverInitializer::new_unchecked(init_cfg),
            filter: Filter::Collecting(HoverWindow::new()),
            since_measurement: T::zero(),
            last_y: None,
            y_track: None,
            accepted_y: None,
            relative,
            accel_lp: None,
            sigma_v_bins: [T::zero(); SIGMA_HISTORY_BINS],
            sigma_v_bin_time: T::zero(),
            ring_time: T::zero(),
            latency: LatencyEstimator::new(),
        }
    }

    /// The range latency every estimator dates the range with, s.
    pub(super) fn range_latency(&self) -> T {
        self.config.range_latency
    }

    /// The range latency measured so far (`None` before [`crate::estimation::MIN_BLOCKS`]
    /// blocks of dither).
    pub(super) fn latency_estimate(&self) -> Option<LatencyEstimate<T>> {
        self.latency.estimate()
    }

    /// `true` once the latency flown is known to be within [`LATENCY_TOLERANCE`] of the
    /// measured one at 2σ: |L̂ − L_flown| + 2σ(L̂) ≤ tolerance (after
    /// [`crate::estimation::MIN_BLOCKS`] blocks). The hover then stops dithering.
    pub(super) fn latency_measured(&self) -> bool {
        self.latency.estimate().is_some_and(|e| {
            (e.latency - self.config.range_latency).abs() + e.sigma + e.sigma
                <= lit::<T>(LATENCY_TOLERANCE)
        })
    }

    /// `true` when the measured latency is, at 2σ, beyond what the estimators compensate:
    /// above [`MAX_RANGE_LATENCY`] or below 0 by more than half the tolerance (the range
    /// ahead of the accelerometer). The hover then stops dithering too.
    pub(super) fn latency_out_of_range(&self) -> bool {
        let half: T = lit(LATENCY_TOLERANCE * 0.5);
        self.latency.estimate().is_some_and(|e| {
            let two = e.sigma + e.sigma;
            e.latency - two > lit::<T>(MAX_RANGE_LATENCY) + half || e.latency + two < -half
        })
    }

    /// The hover's dither now: acceleration, velocity, position offset (m/s², m/s, m).
    pub(super) fn latency_dither(&self) -> (T, T, T) {
        self.latency.dither(self.config.latency_dither)
    }

    /// Feeds the latency measurement: the accelerometer and the range of this period
    /// while the hover dithers; otherwise the block in progress is dropped.
    pub(super) fn measure_latency(&mut self, dt: T, accel: T, y: Option<T>, dithering: bool) {
        if dithering {
            let _ = self.latency.step(dt, accel, y);
        } else {
            self.latency.pause();
        }
    }

    /// Why a landing cannot start on the latency: the latency flown not yet shown to be
    /// within the tolerance ([`EstimatorStage::latency_measured`]), or measured beyond
    /// what the estimators compensate ([`EstimatorStage::latency_out_of_range`]).
    pub(super) fn latency_ready(&self) -> Result<(), Waiting> {
        if self.latency_out_of_range() {
            Err(Waiting::RangeLatencyOutOfRange)
        } else if self.latency_measured() {
            Ok(())
        } else {
            Err(Waiting::RangeLatencyUnknown)
        }
    }

    /// Adopts the measured latency L̂ when it differs from the one flown by more than
    /// 2σ(L̂) and a tenth of [`LATENCY_TOLERANCE`] (the measurement says it is another; a
    /// restart refits at once, so a small correction costs little: with a 5 ms threshold
    /// instead, a datasheet latency that missed the wait for the control tick was kept,
    /// and 1 000 runs with the latency told landed 790 soft against 804):
    /// the hover window's samples are re-dated with it ([`HoverInitializer::set_latency`]),
    /// the relative observer fuses with it, and the UKF restarts from the re-dated window
    /// (at once when the window is full). L̂ is clamped to [0, [`MAX_RANGE_LATENCY`]]. The
    /// hover observer, which holds the height and does not date its samples, runs on.
    /// Returns `true` when the latency changed.
    pub(super) fn adopt_latency(&mut self) -> bool {
        let Some(e) = self.latency.estimate() else {
            return false;
        };
        let l = e.latency.max(T::zero()).min(lit(MAX_RANGE_LATENCY));
        let d = (l - self.config.range_latency).abs();
        if d <= lit::<T>(LATENCY_TOLERANCE * 0.1) || d <= e.sigma + e.sigma {
            return false;
        }
        // Both setters refuse only what `check_latency` refuses (l is clamped into range).
        if crate::estimation::check_latency("range_latency", l).is_err() {
            return false;
        }
        let _ = self.init.set_latency(l);
        let _ = self.relative.set_latency(l);
        self.config.range_latency = l;
        self.restart();
        true
    }

    /// The measured acceleration, bias removed, low-passed over [`ACCEL_FILTER_TIME`]
    /// (0 before the first step), m/s².
    pub(super) fn filtered_accel(&self) -> T {
        self.accel_lp.unwrap_or(T::zero())
    }

    /// One period: the hover observer, then the UKF (predict, update) or the hover window.
    /// Inputs are validated by the caller.
    pub(super) fn step(&mut self, dt: T, accel: T, y: Option<T>) -> EstimateOutcome<T> {
        let _ = self.observer.step(dt, accel, y); // inputs validated by the caller
        // The relative observer's deck-jerk density follows the deck the UKF estimates: a
        // deck acceleration of σ_a = Â·ω̂²/√2 correlated over 1/ω̂ (Gauss–Markov) has
        // q_j² = 2·σ_a²·ω̂ = Â²·ω̂⁵, times `deck_jerk_factor`² for a sea whose jerk is mostly
        // in the spectral tail above its peak; never below the configured `deck_jerk`. While the UKF
        // collects a new hover window the observer keeps the last q_j: the deck has not
        // changed because its estimator restarted (dropping to the floor made the flown
        // filter lag a steep sea by 0.14 m/s RMS after each restart).
        // Only Â and ω̂ of eq. (19) enter: read from the platform state, not the whole
        // estimate (its σ, phase and a copy of it per step).
        if let Filter::Running(r) = &self.filter {
            let deck = r.ukf.platform_state();
            let w = deck.omega.abs();
            let q_deck = self.config.deck_jerk_factor * deck.amplitude() * w * w * w.sqrt();
            let _ = self
                .relative
                .set_deck_jerk(q_deck.max(self.config.deck_jerk));
        }
        // The vehicle's acceleration with the hover observer's bias removed (what is left
        // of the bias goes into the relative observer's deck acceleration).
        let a = accel - self.observer.accel_bias();
        let _ = self.relative.step(dt, a, y); // finite inputs
        if let Some(r) = self.relative.state() {
            self.sigma_v_bin_time += dt;
            if self.sigma_v_bin_time > lit(SIGMA_HISTORY_BIN) {
                // Shifted by one (newest first), a new empty bin in front: `copy_within`
                // would bring `memmove` (1.5 KB) into a firmware for these few words.
                let mut carry = T::zero();
                for bin in self.sigma_v_bins.iter_mut() {
                    carry = core::mem::replace(bin, carry);
                }
                self.sigma_v_bin_time = T::zero();
            }
            self.sigma_v_bins[0] = self.sigma_v_bins[0].max(r.sigma_y_dot);
        }
        let w = (dt / lit(ACCEL_FILTER_TIME)).min(T::one());
        self.accel_lp = Some(self.accel_lp.map_or(a, |f| f + (a - f) * w));
        self.since_measurement += dt;
        if let Some((_, age)) = self.accepted_y.as_mut() {
            *age += dt;
        }
        if let Some(y) = y {
            self.track_y(y, self.since_measurement);
        }
        if y.is_some() {
            self.since_measurement = T::zero();
            self.last_y = y;
        }
        // A numerical fault (P no longer positive definite, a non-finite result) keeps the
        // mean and resets P to the start covariance (`Running::recover`) and is reported:
        // the supervisor re-estimates from a new hover window wherever it can
        // (`Lander::decide`), but a committed landing keeps a continuous deck prediction.
        let (innovation, fault) = match &mut self.filter {
            Filter::Running(r) => {
                let stepped = r
                    .ukf
                    .predict(dt, accel)
                    .and_then(|()| y.map(|y| r.ukf.update(y)).transpose());
                match stepped {
                    Ok(None) => (None, false),
                    Ok(Some(inn)) => {
                        r.nis.push(inn.nis);
                        if inn.accepted {
                            self.accepted_y = y.map(|y| (y, T::zero()));
                        }
                        (Some(inn), false)
                    }
                    Err(_) => {
                        if !r.recover() {
                            self.restart();
                        }
                        (None, true)
                    }
                }
            }
            Filter::Collecting(_) => (None, false),
        };
        // The hover window is a ring fed all along, whatever the filter does: a restart
        // then fits the newest `init_window` of data at once instead of waiting for a new
        // window (see `restart`).
        let _ = self.init.push_timed(dt, accel, y); // finite by construction
        self.ring_time = (self.ring_time + dt).min(self.init_window);
        self.collect_hover(dt);
        // Here, not in `collect_hover`: the carry-over's predict then sits where every
        // predict does on the stack, not under the fit's and the start's frames.
        if let Filter::Running(r) = &mut self.filter {
            if let Some(gap) = r.carry.take() {
                if Self::carry_over(&mut r.ukf, gap).is_ok() {
                    r.p0 = *r.ukf.P();
                } else {
                    self.filter = Filter::Collecting(HoverWindow {
                        collected: self.init_window * lit(0.75),
                        failure: Some(HoverInitFailure::Singular),
                        job: None,
                    });
                }
            }
        }
        // Built where it is returned (a local moved into it was one more copy).
        let outcome = EstimateOutcome {
            estimate: self.estimate(),
            innovation,
            fault,
        };
        // Same filter, no accelerometer, ẑ_d as its "range": its height is H_y·ẑ_d.
        let zd = match &self.filter {
            Filter::Running(_) => outcome.estimate.zd,
            Filter::Collecting(_) => T::zero(),
        };
        let _ = self.deck_follower.step(dt, T::zero(), Some(zd)); // finite inputs
        outcome
    }

    /// Counts the hover window while collecting (the initializer, fed every step, bins the
    /// control-rate samples by real time, [`HoverInitializer::push_timed`]) and, once
    /// `init_window` of data is in, fits the initial state and starts the UKF.
    ///
    /// With `fit_passes` = 0 (the default) the whole fit runs in the step the window is
    /// full. Otherwise it is spread over steps: that step starts a [`FitJob`] on the frozen
    /// ring ([`HoverInitializer::freeze`]) and each later step advances it by `fit_passes`
    /// passes (about 70 steps at 1). Its x0 is dated at the job's start;
    /// the UKF starts there and is carried to the present by one predict over the job's
    /// duration with the mean measured acceleration of that time, the height then moved by
    /// what the acceleration's departure from its mean added (the gap's exact double
    /// integral, [`HoverFit::gap_dz`]). The range measurements of those steps are not
    /// fused (the UKF fuses the next ones).
    ///
    /// Not inlined into [`Self::step`]: starting the UKF builds it (1.2 KB in `f32`) and
    /// moves it into place, and inlined, those temporaries stayed in `step`'s frame below
    /// every predict and update of the flight (the firmware's deepest call chain).
    #[inline(never)]
    fn collect_hover(&mut self, dt: T) {
        let Filter::Collecting(w) = &mut self.filter else {
            return;
        };
        let fitted = match w.job.as_mut() {
            Some(job) => match Self::advance_fit(job, &self.init, self.fit_passes) {
                None => return,
                Some(fitted) => fitted,
            },
            None => {
                w.collected += dt;
                if w.collected < self.init_window {
                    return;
                }
                match FitJob::new(&self.init) {
                    // The whole fit now: the job run to its end (the same result).
                    Ok(mut job) if self.fit_passes == 0 => {
                        match Self::advance_fit(&mut job, &self.init, 0) {
                            Some(fitted) => fitted,
                            None => return,
                        }
                    }
                    Ok(job) => {
                        w.job = Some(job);
                        self.init.freeze(true);
                        return;
                    }
                    Err(e) => Err(e),
                }
            }
        };
        w.job = None;
        self.init.freeze(false);
        self.start_ukf(fitted);
    }

    /// `passes` more passes of the hover fit (0: to its end). Not inlined, so that its
    /// frame and the UKF's start ([`Self::start_ukf`]) are siblings under
    /// [`Self::collect_hover`], not one frame.
    #[inline(never)]
    fn advance_fit(
        job: &mut FitJob<T>,
        init: &HoverInitializer<T, HOVER_INIT_CAPACITY>,
        passes: u16,
    ) -> Option<Result<HoverFit<T>, HoverInitError>> {
        let passes = if passes == 0 {
            usize::MAX
        } else {
            usize::from(passes)
        };
        job.advance(init, passes)
    }

    /// Starts the UKF from the fit (or from a still deck when the fit found no clear
    /// peak), carried over the fit's age ([`Self::carry_over`]); on failure the window
    /// keeps collecting and the reason is kept.
    #[inline(never)]
    fn start_ukf(&mut self, fitted: Result<HoverFit<T>, HoverInitError>) {
        // One filter built and moved once: each `Result` and tuple around a 1 KB filter
        // (f32) is a copy in this frame, which is on the loop's deepest stack path.
        let (failure, retry) = match self.fit_start(fitted) {
            Ok((x0, p0, gap)) => {
                let e = &self.config;
                match PlatformUkf::from_noise_densities(
                    x0,
                    p0,
                    e.noise,
                    e.range_sigma * e.range_sigma,
                    e.sigma,
                    e.gate,
                ) {
                    Ok(mut ukf) => {
                        if ukf.set_latency(e.range_latency).is_ok() {
                            self.filter = Filter::Running(Running::new(ukf, gap));
                            return;
                        }
                        (HoverInitFailure::Singular, false)
                    }
                    Err(_) => (HoverInitFailure::Singular, false),
                }
            }
            Err(e) => (e.into(), true),
        };
        let collected = self.init_window * lit(0.75);
        if let Filter::Collecting(w) = &mut self.filter {
            w.failure = Some(failure);
            // Keep collecting: the ring keeps the newest samples; retry every window/4.
            if retry {
                w.collected = collected;
            }
        }
    }

    /// Carries a UKF started at a fit dated `age` s ago to now (see
    /// [`Self::collect_hover`]); `gap` = (age, Δz, Δv of the measured acceleration over
    /// it). An error (refused by the filter's checks) leaves the filter unusable: the
    /// caller drops it. Not inlined: its predict's sigma points stay out of the frame of
    /// the fit's steps.
    #[inline(never)]
    fn carry_over(ukf: &mut PlatformUkf<T>, gap: (T, T, T)) -> Result<(), UkfError> {
        let (age, dz, dv) = gap;
        if age <= T::zero() {
            return Ok(());
        }
        ukf.predict(age, dv / age)?;
        let mut x = *ukf.x();
        x.x += dz - lit::<T>(0.5) * dv * age;
        let p = *ukf.P();
        ukf.set_state(x, p)
    }

    /// The UKF's initial state and covariance from the full hover window's fit, with the
    /// time it is dated before now and the measured Δz, Δv since (zero for the still-deck
    /// start, taken from the hover observer now).
    #[allow(clippy::type_complexity)]
    fn fit_start(
        &self,
        fitted: Result<HoverFit<T>, HoverInitError>,
    ) -> Result<(PlatformVector<T>, PlatformMatrix<T>, (T, T, T)), HoverInitError> {
        match fitted {
            Ok(fit) => Ok((fit.x0, fit.p0, (fit.age, fit.gap_dz, fit.gap_dv))),
            // No significant sinusoid in a full window (or only at a band edge): the
            // platform is (nearly) still.
            // Start with A = 0: height and velocity from the hover observer, (s, c) known to
            // the range noise, ω unknown (the geometric mean of the band, σ = half of it) —
            // with A ≈ 0 the frequency does not matter (see `ConsistencyMonitor`). If the
            // platform does move, the innovations say so and the NIS monitor restarts the
            // estimator. (A still platform's best "peak" often sits on a band edge: same
            // treatment.)
            Err(HoverInitError::NoClearPeak { .. } | HoverInitError::PeakAtBandEdge { .. }) => {
                let r = self.config.range_sigma;
                let f = self.init.config();
                let w0 = T::two_pi() * (f.f_min * f.f_max).sqrt();
                let x0 = PlatformVector::<T>::new(
                    self.observer.z(),
                    self.observer.z_dot(),
                    T::zero(),
                    T::zero(),
                    w0,
                    self.observer.accel_bias(),
                );
                let sz = lit::<T>(2.0) * r;
                let sv: T = lit(0.05);
                let sw = w0 * lit(0.5);
                // The observer's bias after a window of several 1/ω_c: σ 0.05 m/s².
                let sb: T = lit(0.05);
                let p0 = PlatformMatrix::<T>::from_diagonal(&PlatformVector::<T>::new(
                    sz * sz,
                    sv * sv,
                    r * r,
                    r * r,
                    sw * sw,
                    sb * sb,
                ));
                Ok((x0, p0, (T::zero(), T::zero(), T::zero())))
            }
            Err(e) => Err(e),
        }
    }

    /// Back to collecting; the hover observer, which has run all along, takes over the
    /// height hold. The ring has been fed while the UKF ran, so the window counts as
    /// holding what the ring holds (up to `init_window`): a full ring is fitted in this
    /// step, on the newest data, instead of waiting `init_window` for a fresh one. Its
    /// samples are measurements (y and the accelerometer), valid whatever the filter made
    /// of them; a platform that changed its motion fails the fit's F test or, later, the
    /// NIS monitor again, each time on newer data.
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    pub(super) fn restart(&mut self) {
        // A fit in progress (a latency re-dated the window under it) is dropped.
        self.init.freeze(false);
        self.filter = Filter::Collecting(HoverWindow {
            collected: self.ring_time,
            failure: None,
            job: None,
        });
    }

    /// The motion estimate now: the UKF's, or before it runs the hover observer's height
    /// with no platform knowledge (zero platform state with unit variances, so the σ fields
    /// say "unknown" rather than "known to be still").
    pub(super) fn estimate(&self) -> MotionEstimate<T> {
        match &self.filter {
            Filter::Running(r) => r.ukf.estimate(),
            Filter::Collecting(_) => {
                let x = PlatformVector::<T>::new(
                    self.observer.z(),
                    self.observer.z_dot(),
                    T::zero(),
                    T::zero(),
                    T::zero(),
                    self.observer.accel_bias(),
                );
                MotionEstimate::from_state(&x, &PlatformMatrix::<T>::identity())
            }
        }
    }

    /// The state the hover and the go-around fly on: the hover observer's height and
    /// velocity (ẑ, ẑ̇). The observer is the measured relative distance y complemented by
    /// the accelerometer at a fixed low bandwidth, with the accelerometer bias estimated:
    /// it is linear with fixed gains, so it cannot diverge, it does not drift (its height
    /// follows y, the one quantity that does not drift), and it does not depend on the
    /// UKF, whose platform model may not match the deck. Holding its height holds the
    /// measured relative distance below its bandwidth and the absolute height above it;
    /// the hover takes the slow heave out with [`EstimatorStage::deck_in_hold`].
    pub(super) fn hold_state(&self) -> (T, T) {
        (self.observer.z(), self.observer.z_dot())
    }

    /// Feeds the rate tracker with a sample `h` seconds after the previous one. After a
    /// gap longer than the hover observer's hold the rate restarts from the mean rate over
    /// the gap.
    fn track_y(&mut self, y: T, h: T) {
        self.y_track = Some(match self.y_track {
            None => (y, T::zero()),
            Some((y0, _)) if h > lit(HOVER_OBSERVER_HOLD) => (y, (y - y0) / h),
            Some((y0, v0)) => {
                let w: T = lit(RANGE_RATE_BANDWIDTH);
                // Semi-implicit, gains clamped so that a long step cannot overshoot.
                let pred = y0 + v0 * h;
                let r = y - pred;
                let k1 = (lit::<T>(2.0) * w * h).min(T::one());
                let k2 = (w * w * h).min(T::one() / h);
                (pred + k1 * r, v0 + k2 * r)
            }
        });
    }

    /// The measured relative distance's rate (from the samples alone), m/s; 0 before two
    /// samples.
    pub(super) fn measured_rate(&self) -> T {
        self.y_track.map_or(T::zero(), |(_, v)| v)
    }

    /// The deck's heave as it appears in the hover observer's height, and its rate: the
    /// observer's low-pass of y, H_y(s), applied to the UKF's ẑ_d. The observer's height is
    /// ẑ = z − H_y·z_d (it integrates the vehicle's own motion from the accelerometer and
    /// corrects with y = z − z_d at its bandwidth), so a hold of ẑ = h − H_y·ẑ_d holds the
    /// absolute height z ≈ h instead of following the deck's slow heave. Limited to ±`cap`
    /// (a diverging UKF moves the hold by at most that; the clearance watchdog, on the
    /// measured y, stays the guard).
    pub(super) fn deck_in_hold(&self, cap: T) -> (T, T) {
        let (d, v) = (self.deck_follower.z(), self.deck_follower.z_dot());
        let cap = cap.max(T::zero());
        if d.abs() <= cap {
            (d, v)
        } else {
            (d.max(-cap).min(cap), T::zero())
        }
    }

    /// The relative state from the relative observer (`None` before the first sample).
    pub(super) fn relative_state(&self) -> Option<RelativeState<T>> {
        self.relative.state()
    }

    /// `true` while the range samples arrive at their usual rate: the time since the last
    /// one is at most [`RELATIVE_OBSERVER_GAP`] typical intervals, and the typical interval
    /// is known (before the observer's second sample nothing is continuous).
    ///
    /// This is the sensor half of the relative observer's gap rule only, on purpose. The
    /// observer also counts an interval longer than its whiteness window T_w (0.2 s) as a
    /// gap, because its test's running mean spans T_w and cannot use a longer step; that
    /// says nothing about whether the sensor is delivering. For a range faster than
    /// 1/(T_w/3) ≈ 15 Hz the two agree; for a 10 Hz range one dropped sample (0.2 s) is
    /// still continuous here, where the T_w half would put the contact tests at the edge
    /// of refusing on every such interval.
    pub(super) fn range_continuous(&self) -> bool {
        let typical = self.relative.sample_interval();
        typical > T::zero() && self.since_measurement <= lit::<T>(RELATIVE_OBSERVER_GAP) * typical
    }

    /// The largest σ(ẏ) of the relative observer over the last 3 s (over what it has
    /// seen of them), m/s; `None` before its first sample.
    pub(super) fn recent_sigma_y_dot(&self) -> Option<T> {
        self.relative.state()?;
        Some(self.sigma_v_bins.iter().fold(T::zero(), |m, &v| m.max(v)))
    }

    /// The last relative distance the UKF accepted and its age, s (`None` before one).
    pub(super) fn accepted_y(&self) -> Option<(T, T)> {
        self.accepted_y
    }

    /// The last measured relative distance, m (`None` before the first sample).
    pub(super) fn last_y(&self) -> Option<T> {
        self.last_y
    }

    pub(super) fn observer(&self) -> &HoverObserver<T> {
        &self.observer
    }

    pub(super) fn running(&self) -> Option<&Running<T>> {
        match &self.filter {
            Filter::Running(r) => Some(r),
            Filter::Collecting(_) => None,
        }
    }

    /// Test support (feature `fault-injection`): corrupts the running UKF's covariance;
    /// `false` while the hover window is still collecting (no UKF to corrupt).
    #[cfg(feature = "fault-injection")]
    pub(super) fn inject_fault(&mut self) -> bool {
        match &mut self.filter {
            Filter::Running(r) => {
                r.ukf.inject_covariance_fault();
                true
            }
            Filter::Collecting(_) => false,
        }
    }

    pub(super) fn since_measurement(&self) -> T {
        self.since_measurement
    }

    /// `true` when the UKF runs and its mean NIS over a full window exceeds `threshold`.
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    pub(super) fn nis_exceeds(&self, threshold: T) -> bool {
        self.running().is_some_and(|r| r.nis.exceeds(threshold))
    }

    /// Mean NIS over the monitor's window (0 while collecting).
    pub(super) fn nis_mean(&self) -> T {
        self.running().map_or(T::zero(), |r| r.nis.mean())
    }

    /// Forgets the NIS and trigger history (a new hover after a go-around).
    pub(super) fn clear_monitors(&mut self) {
        if let Filter::Running(r) = &mut self.filter {
            r.nis.clear();
            r.consistency.clear();
        }
    }

    /// The §VI-D trigger: feeds the consistency monitor with this period's estimate and
    /// says why the estimate is not yet good enough to land (`Ok` when it is).
    pub(super) fn consistency_check(
        &mut self,
        trigger: &TriggerConfig<T>,
        measurement_timeout: T,
        dt: T,
        est: &MotionEstimate<T>,
    ) -> Result<(), Waiting> {
        let r = match &mut self.filter {
            Filter::Running(r) => r,
            Filter::Collecting(w) => {
                return Err(match w.failure {
                    Some(f) => Waiting::HoverFitFailed(f),
                    None => Waiting::CollectingHoverData,
                });
            }
        };
        let d = r.ukf.P().diagonal();
        let sd = |v: T| v.max(T::zero()).sqrt();
        let ok = r
            .consistency
            .update(trigger, dt, est.z, sd(d.z), sd(d.w), sd(d.a), est.amplitude);
        if self.since_measurement > measurement_timeout {
            return Err(Waiting::NoMeasurements);
        }
        ok.map_err(Waiting::NotConsistent)
    }

    /// The innovations must have been seen, and be consistent, over a full NIS window.
    pub(super) fn nis_settled(&self, threshold: T) -> Result<(), Waiting> {
        match self.running() {
            Some(r) if r.nis.is_full() && !r.nis.exceeds(threshold) => Ok(()),
            _ => Err(Waiting::NotConsistent(
                NotConsistent::InnovationsInconsistent,
            )),
        }
    }
}
