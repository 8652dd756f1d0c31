//! Monte Carlo over randomized platforms and vehicles (rayon; seeded per run index, so the
//! result does not depend on the thread count).
//!
//! Per run i (ChaCha8 seeded from the sweep seed, stream i): platform amplitude
//! A ~ U(0, 0.4) m, frequency f ~ U(0.1, 0.5) Hz, phase ~ U(0, 2π); sensor noise as in the
//! scenario; plant mass ×U(0.8, 1.2) (the controller keeps its nominal mass: that is the
//! point); ground-effect radius ×U(0.7, 1.3). Runs whose platform breaks the generator's
//! feasibility rule a_max > margin·A·ω² are counted as *refused*, not failed.

use crate::platform::{PlatformSpec, Sinusoid};
use crate::scenario::Scenario;
use crate::simulate::{Summary, simulate};
use crate::{Result, SimError};
use indicatif::{ProgressBar, ProgressStyle};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::Serialize;

/// One run of a sweep: its random inputs and its summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// Run index.
    pub index: usize,
    /// Run seed (sensors), derived from the sweep seed and the index.
    pub seed: u64,
    /// Platform amplitude, m.
    pub amplitude: f64,
    /// Platform frequency, Hz.
    pub freq_hz: f64,
    /// Platform phase, rad.
    pub phase: f64,
    /// Plant mass, kg.
    pub mass: f64,
    /// Plant rotor radius R, m.
    pub rotor_radius: f64,
    /// A·ω² ≥ a_max/margin: refused by the feasibility rule (expected not to land).
    pub infeasible_by_rule: bool,
    /// The run's summary.
    pub summary: Summary,
}

impl SweepRow {
    /// Landed.
    pub fn success(&self) -> bool {
        self.summary.landed
    }
    /// CSV header matching [`SweepRow::csv_line`].
    pub fn csv_header() -> String {
        let mut h = vec![
            "index",
            "seed",
            "amplitude",
            "freq_hz",
            "phase",
            "mass",
            "rotor_radius",
            "infeasible_by_rule",
        ];
        let s = Summary::pair_names();
        h.extend(s);
        h.push("final_mode");
        h.join(",")
    }
    /// One CSV line.
    pub fn csv_line(&self) -> String {
        let mut v = vec![
            self.index.to_string(),
            self.seed.to_string(),
            format!("{}", self.amplitude),
            format!("{}", self.freq_hz),
            format!("{}", self.phase),
            format!("{}", self.mass),
            format!("{}", self.rotor_radius),
            u8::from(self.infeasible_by_rule).to_string(),
        ];
        v.extend(self.summary.to_pairs().iter().map(|(_, x)| format!("{x}")));
        v.push(self.summary.final_mode.clone());
        v.join(",")
    }
}

/// The randomized scenario of run `index` (and its seed).
pub fn sweep_case(base: &Scenario, index: usize, seed: u64) -> (Scenario, SweepRow) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    let amplitude = rng.random_range(0.0..0.4);
    let freq_hz = rng.random_range(0.1..0.5);
    let phase = rng.random_range(0.0..std::f64::consts::TAU);
    let mass = base.plant.mass * rng.random_range(0.8..1.2);
    let rotor_radius = base.plant.rotor_radius * rng.random_range(0.7..1.3);
    let run_seed: u64 = rng.random();
    let mut sc = base.clone();
    sc.platform = PlatformSpec::Sinusoids {
        components: vec![Sinusoid {
            amplitude,
            freq_hz,
            phase,
        }],
    };
    sc.plant.mass = mass;
    sc.plant.rotor_radius = rotor_radius;
    let w = std::f64::consts::TAU * freq_hz;
    let lim = base.lander.limits;
    // The rule of `GeneratorConfig::check_platform` on the planning deceleration
    // (1 − decel_reserve)·a_max, with the true amplitude and frequency.
    let infeasible = lim.a_max * (1.0 - lim.decel_reserve) <= lim.accel_margin * amplitude * w * w;
    let row = SweepRow {
        index,
        seed: run_seed,
        amplitude,
        freq_hz,
        phase,
        mass,
        rotor_radius,
        infeasible_by_rule: infeasible,
        summary: Summary::empty(),
    };
    (sc, row)
}

/// Runs `n` randomized copies of `scenario` (see the module docs) on `threads` threads
/// (default: rayon's), with an optional progress bar. Rows come back in index order.
pub fn sweep(
    scenario: &Scenario,
    n: usize,
    seed: u64,
    threads: Option<usize>,
    progress: bool,
) -> Result<Vec<SweepRow>> {
    scenario.validate()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| SimError::Scenario(format!("thread pool: {e}")))?;
    let bar = if progress {
        let b = ProgressBar::new(n as u64);
        if let Ok(st) =
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs [{elapsed} < {eta}]")
        {
            b.set_style(st);
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let rows: Result<Vec<SweepRow>> = pool.install(|| {
        (0..n)
            .into_par_iter()
            .map(|i| {
                let (sc, mut row) = sweep_case(scenario, i, seed);
                let r = simulate(&sc, row.seed, None)?;
                row.summary = r.summary;
                bar.inc(1);
                Ok(row)
            })
            .collect()
    });
    bar.finish_and_clear();
    rows
}

/// Percentile (nearest rank) of the finite values; NaN when there are none.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let k = ((p / 100.0) * (v.len() - 1) as f64).round() as usize;
    v[k.min(v.len() - 1)]
}

/// A per-run number extracted from a summary.
type Metric = fn(&Summary) -> f64;

/// A printable summary table of a sweep.
pub fn report(rows: &[SweepRow]) -> String {
    let n = rows.len();
    let refused = rows.iter().filter(|r| r.infeasible_by_rule).count();
    let feasible: Vec<&SweepRow> = rows.iter().filter(|r| !r.infeasible_by_rule).collect();
    let ok = feasible.iter().filter(|r| r.success()).count();
    let refused_landed = rows
        .iter()
        .filter(|r| r.infeasible_by_rule && r.success())
        .count();
    let failed = feasible.len() - ok;
    let mut s = format!(
        "runs: {n}\n  refused (infeasible by the feasibility rule a_max <= margin·A·ω²): {refused} ({refused_landed} of them landed anyway)\n  feasible: {}  landed: {ok}  failed: {failed}  success rate (feasible): {:.1} %  (all runs: {:.1} %)\n",
        feasible.len(),
        100.0 * ok as f64 / feasible.len().max(1) as f64,
        100.0 * rows.iter().filter(|r| r.success()).count() as f64 / n.max(1) as f64,
    );
    let landed: Vec<&SweepRow> = rows.iter().filter(|r| r.success()).collect();
    s += &format!(
        "  {:<28} {:>9} {:>9} {:>9} {:>9}\n",
        "over landed runs", "p5", "p50", "p95", "max"
    );
    let cols: [(&str, Metric); 4] = [
        ("landing time (s)", |x| x.landing_time),
        ("touchdown |v_rel| (m/s)", |x| x.touchdown_velocity.abs()),
        ("min clearance (m)", |x| x.min_clearance),
        ("max tracking error (m)", |x| x.max_tracking_error),
    ];
    for (name, f) in cols {
        let v: Vec<f64> = landed.iter().map(|r| f(&r.summary)).collect();
        s += &format!(
            "  {:<28} {:>9.4} {:>9.4} {:>9.4} {:>9.4}\n",
            name,
            percentile(&v, 5.0),
            percentile(&v, 50.0),
            percentile(&v, 95.0),
            percentile(&v, 100.0)
        );
    }
    let mut reasons = std::collections::BTreeMap::<String, usize>::new();
    for r in rows.iter().filter(|r| !r.success()) {
        *reasons.entry(r.summary.final_mode.clone()).or_default() += 1;
    }
    s += &format!("  final modes of the runs that did not land: {reasons:?}\n");
    s
}
