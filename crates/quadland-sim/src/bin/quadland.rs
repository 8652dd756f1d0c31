//! `quadland`: run the paper's scenarios, Monte Carlo sweeps and figures.

use clap::{Parser, Subcommand};
use quadland_sim::log_live::LiveOptions;
use quadland_sim::{LogOptions, Scenario, Summary, simulate_logged, sweep};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// `println!`/`print!` that go on quietly when standard output is a closed pipe
/// (`quadland sweep … | head`): the reader has what it wanted, the std macros would panic
/// there, and the command still finishes its work (the sweep's CSV and figure). Any other
/// write error ends the program with exit code 1.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        stdout_result(writeln!(std::io::stdout().lock(), $($t)*));
    }};
}
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        stdout_result(write!(std::io::stdout().lock(), $($t)*));
    }};
}

/// What [`outln!`] does with a write's result.
fn stdout_result(r: std::io::Result<()>) {
    match r {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        Err(e) => {
            eprintln!("error: writing to standard output: {e}");
            std::process::exit(1);
        }
    }
}

/// Quadrotor vertical landing on a heaving platform: simulator of the paper's control
/// structure (UKF motion estimation, time-optimal reference, ARC tracking).
#[derive(Parser)]
#[command(name = "quadland", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run one scenario closed-loop, print its summary and write an MCAP log.
    ///
    /// Exit code: 0 when the run did what the scenario asks (a landing when it requests
    /// one before its end; otherwise hovering and estimating without touching the
    /// platform), 2 when it did not, 1 on an error (bad scenario, bad --set, I/O).
    Run {
        /// Built-in scenario name (see `quadland scenarios`); default fig6-oscillating.
        scenario: Option<String>,
        /// Read the scenario from a TOML file instead of a built-in.
        #[arg(long, conflicts_with = "scenario")]
        file: Option<PathBuf>,
        /// Run seed (default: the scenario's `seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Override a (nested) scenario key, e.g. `--set lander.limits.v_max=1.0`,
        /// `--set controller=px4` (proposed|divergence|px4), `--set platform.hs=1.0`;
        /// repeatable, applied together, then validated. VALUE is a TOML value (`1.5`,
        /// `true`, `[1, 2]`, `{ a = 1 }`) or a bare string.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// MCAP log path (default `out/<scenario>-<seed>.mcap`).
        #[arg(long, conflicts_with = "no_log")]
        log: Option<PathBuf>,
        /// Do not write a log.
        #[arg(long)]
        no_log: bool,
        /// The log's message encoding: `protobuf` (compact, fast, with Foxglove's 3-D scene
        /// topics /tf and /scene) or `json` (JSON Schema per topic, readable anywhere).
        #[arg(long, value_name = "FORMAT", default_value = "protobuf", value_parser = ["protobuf", "json"])]
        log_format: String,
        /// The log's chunk compression: `lz4` (fast), `zstd` (smaller files) or `none`.
        #[arg(long, value_name = "CODEC", default_value = "lz4", value_parser = ["lz4", "zstd", "none"])]
        log_compression: String,
        /// Also serve the run live on ws://127.0.0.1:PORT (the Foxglove WebSocket protocol:
        /// in Foxglove, Open connection → Foxglove WebSocket; layout docs/foxglove-layout.json),
        /// every topic of the log, paced by --speed.
        #[arg(long, conflicts_with = "no_log")]
        live: bool,
        /// Port of the live view (0: any free port, printed at the start).
        #[arg(long, value_name = "PORT", default_value_t = 8765, requires = "live")]
        live_port: u16,
        /// Sim seconds per wall-clock second in the live view (> 0; `inf`: unpaced).
        #[arg(long, value_name = "X", default_value_t = 1.0, requires = "live")]
        speed: f64,
        /// Start only once a viewer has subscribed to every topic (at most 60 s), so that it
        /// sees the whole run.
        #[arg(long, requires = "live")]
        live_wait: bool,
    },
    /// Monte Carlo campaign around a scenario: scoreboard per deck-motion envelope, CSV per run.
    ///
    /// The scenario is kept; sea state, sensor faults, vehicle and control rate are
    /// redrawn per run within the scenario's [sweep] ranges; each run classified
    /// (soft/firm/hard/declined/aborted/unfinished/non_finite) and placed in the deck-motion
    /// envelope; prints the scoreboard per envelope class and writes a CSV row per run.
    ///
    /// Exit code: 0 when no run was hard or non-finite, 2 otherwise, 1 on an error.
    Sweep {
        /// Built-in scenario name (default sea-campaign).
        scenario: Option<String>,
        /// Read the scenario from a TOML file instead of a built-in.
        #[arg(long, conflicts_with = "scenario")]
        file: Option<PathBuf>,
        /// Number of runs.
        #[arg(short, long, default_value_t = 1000)]
        n: usize,
        /// Sweep seed (run i's inputs depend only on it and i).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Which controller flies every run (default: the scenario's).
        #[arg(long, value_parser = ["proposed", "divergence", "px4"])]
        controller: Option<String>,
        /// H_s range, m, `LO,HI` (overrides the scenario's sweep.hs).
        #[arg(long, value_name = "LO,HI")]
        hs: Option<String>,
        /// T_p range, s, `LO,HI` (overrides sweep.tp).
        #[arg(long, value_name = "LO,HI")]
        tp: Option<String>,
        /// γ range, `LO,HI` (overrides sweep.gamma).
        #[arg(long, value_name = "LO,HI")]
        gamma: Option<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Override a scenario key before randomizing (e.g. `--set sweep.accel_bias=0.1`);
        /// repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Per-run CSV (default `out/sweep-<scenario>-<controller>-<seed>.csv`).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Also render the (H_s, T_p) figure to this path prefix (writes .svg and .png).
        #[arg(long)]
        figure: Option<PathBuf>,
        /// Print run I's drawn scenario as TOML and exit, without running the campaign. Its
        /// first line is the command that reproduces row I of the CSV, with the run's seed
        /// (a u64, which TOML integers cannot hold): `quadland sweep --case 17 > case.toml`,
        /// then `quadland run --file case.toml --seed <the seed it names>`.
        #[arg(long, value_name = "I")]
        case: Option<usize>,
    },
    /// Render Figs. 3-6 (SVG + PNG) from fresh runs.
    Figures {
        /// Output directory.
        #[arg(long, default_value = "docs/figures")]
        out: PathBuf,
    },
    /// List the built-in scenarios.
    Scenarios,
    /// Print a built-in scenario's TOML (complete, every key).
    ShowScenario {
        /// Scenario name.
        name: String,
    },
}

/// Prints the live view's address (and flushes: a script may be waiting for it).
fn announce_live(port: u16) {
    outln!(
        "live:                   ws://127.0.0.1:{port} (Foxglove: Open connection → Foxglove WebSocket)"
    );
    stdout_result(std::io::Write::flush(&mut std::io::stdout()));
}

fn load(
    name: Option<String>,
    file: Option<PathBuf>,
    sets: &[String],
) -> Result<Scenario, Box<dyn std::error::Error>> {
    let sc = match file {
        Some(f) => {
            let text = std::fs::read_to_string(&f)
                .map_err(|e| format!("cannot read scenario file {}: {e}", f.display()))?;
            Scenario::from_toml_str(&text).map_err(|e| format!("{}: {e}", f.display()))?
        }
        None => Scenario::builtin(
            name.as_deref()
                .unwrap_or(quadland_sim::scenario::DEFAULT_SCENARIO),
        )?,
    };
    // All `--set`s form one patch list, validated once (so two keys that must agree, like
    // plant.u_max and lander.arc.u_max, can be changed together).
    let mut patches = Vec::with_capacity(sets.len());
    for s in sets {
        let (k, v) = s
            .split_once('=')
            .ok_or_else(|| format!("--set {s}: expected KEY=VALUE"))?;
        patches.push((
            k.trim().to_string(),
            quadland_sim::overrides::parse_value(v.trim()),
        ));
    }
    Ok(sc.with_overrides(&patches)?)
}

/// `value` with `prec` decimals, or `none` when it is NaN (a run that never got there).
fn num(value: f64, prec: usize, none: &str) -> String {
    if value.is_nan() {
        none.to_string()
    } else {
        format!("{value:.prec$}")
    }
}

fn print_summary(s: &Summary) {
    outln!(
        "landed:                 {}",
        if s.landed { "yes" } else { "NO" }
    );
    outln!("final mode:             {}", s.final_mode);
    if !s.landed && !s.final_waiting.is_empty() {
        outln!("  waiting because:      {}", s.final_waiting);
    }
    let trig = num(s.trigger_time, 3, "never");
    outln!(
        "trigger at:             {trig}{}",
        if s.trigger_time.is_nan() { "" } else { " s" }
    );
    if s.landing_time.is_nan() {
        outln!(
            "landing time:           — (no contact after a trigger; planned {})",
            num(s.planned_landing_time, 3, "—")
        );
    } else {
        let planned = if s.planned_landing_time.is_nan() {
            "no plan".to_string()
        } else if s.time_optimal_landing_time.is_nan() {
            format!("planned {:.3} s", s.planned_landing_time)
        } else {
            format!(
                "planned {:.3} s; time-optimal bound {:.3} s, {:.2}×",
                s.planned_landing_time,
                s.time_optimal_landing_time,
                s.landing_time / s.time_optimal_landing_time
            )
        };
        outln!(
            "landing time:           {:.3} s from the trigger ({planned})",
            s.landing_time
        );
    }
    if s.touchdown_velocity.is_nan() {
        outln!("touchdown velocity:     — (no contact)");
    } else {
        outln!(
            "touchdown velocity:     {:+.4} m/s (relative)",
            s.touchdown_velocity
        );
    }
    outln!(
        "min clearance:          {:.4} m (before contact)",
        s.min_clearance
    );
    outln!(
        "max tracking error:     {:.4} m (|z - z_r| while landing; last 0.3 m: {:.4} m)",
        s.max_tracking_error,
        s.final_tracking_error
    );
    if s.zd_error_rms.is_nan() {
        outln!("z_d estimation error:   — (no platform estimate)");
    } else {
        outln!(
            "z_d estimation error:   rms {:.4} m, max {:.4} m (after the UKF starts)",
            s.zd_error_rms,
            s.zd_error_max
        );
    }
    if s.range_latency_flown.is_finite() {
        if s.latency_measured.is_finite() {
            outln!(
                "range latency:          flown {:.1} ms, measured {:.1} ± {:.1} ms (hover dither)",
                1e3 * s.range_latency_flown,
                1e3 * s.latency_measured,
                1e3 * s.latency_sigma
            );
        } else {
            outln!(
                "range latency:          flown {:.1} ms, not yet measured",
                1e3 * s.range_latency_flown
            );
        }
    }
    outln!("attempts / go-arounds:  {} / {}", s.attempts, s.aborts);
    for r in &s.abort_reasons {
        outln!("  go-around {r}");
    }
    if s.contacts_outside_landing > 0 {
        outln!(
            "CONTACT OUTSIDE A LANDING: {} (first in mode {}, worst {:.3} m/s)",
            s.contacts_outside_landing,
            s.contact_mode,
            s.worst_contact_speed
        );
    }
    if s.interrupted {
        outln!("(interrupted at t = {:.2} s)", s.sim_time);
    }
}

/// What the scenario asks for: a landing (a request before the end), or only hovering
/// and estimating (Fig. 5) without touching the platform.
fn scenario_ok(sc: &Scenario, s: &Summary) -> bool {
    if sc.land_request_at < sc.duration {
        s.landed
    } else {
        s.contacts == 0
    }
}

fn main() -> ExitCode {
    match real_main() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn real_main() -> Result<ExitCode, Box<dyn std::error::Error>> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Run {
            scenario,
            file,
            seed,
            sets,
            log,
            no_log,
            log_format,
            log_compression,
            live,
            live_port,
            speed,
            live_wait,
        } => {
            let sc = load(scenario, file, &sets)?;
            let seed = seed.unwrap_or(sc.seed);
            let log = if no_log {
                None
            } else {
                Some(log.unwrap_or_else(|| PathBuf::from(format!("out/{}-{seed}.mcap", sc.name))))
            };
            let stop = Arc::new(AtomicBool::new(false));
            let s2 = Arc::clone(&stop);
            if let Err(e) = ctrlc::set_handler(move || s2.store(true, Ordering::Relaxed)) {
                eprintln!("warning: no Ctrl-C handler: {e}");
            }
            outln!("scenario {} (seed {seed}): {}", sc.name, sc.description);
            if !sets.is_empty() {
                outln!("overrides applied:      {}", sets.join(", "));
            }
            let t0 = std::time::Instant::now();
            let log_options = LogOptions {
                format: log_format.parse()?,
                compression: log_compression.parse()?,
                live: live.then_some(LiveOptions {
                    announce: Some(announce_live),
                    port: live_port,
                    speed,
                    wait_for_viewer: live_wait,
                }),
                ..LogOptions::default()
            };
            let r = simulate_logged(&sc, seed, log.as_deref(), &log_options, Some(&stop))?;
            print_summary(&r.summary);
            outln!(
                "wall time:              {:.2} s",
                t0.elapsed().as_secs_f64()
            );
            if let Some(l) = log {
                outln!("log:                    {}", l.display());
            }
            Ok(if scenario_ok(&sc, &r.summary) {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(2)
            })
        }
        Cmd::Sweep {
            scenario,
            file,
            n,
            seed,
            controller,
            hs,
            tp,
            gamma,
            threads,
            sets,
            csv,
            figure,
            case,
        } => {
            let mut sets = sets;
            if let Some(c) = &controller {
                sets.push(format!("controller={c}"));
            }
            for (key, v) in [("hs", &hs), ("tp", &tp), ("gamma", &gamma)] {
                if let Some(v) = v {
                    sets.push(format!("sweep.{key}=[{v}]"));
                }
            }
            let name = scenario.or_else(|| {
                file.is_none()
                    .then(|| quadland_sim::scenario::DEFAULT_CAMPAIGN.to_string())
            });
            let sc = load(name, file, &sets)?;
            if let Some(i) = case {
                let (mut one, run_seed, _) = quadland_sim::sweep::sweep_case(&sc, i, seed);
                one.name = format!("{}-case-{i}", sc.name);
                outln!(
                    "# run {i} of the sweep with seed {seed}: quadland run --file <this file> --seed {run_seed}"
                );
                out!("{}", one.to_toml_string()?);
                return Ok(ExitCode::SUCCESS);
            }
            let t0 = std::time::Instant::now();
            let rows = sweep(&sc, n, seed, threads, true)?;
            let el = t0.elapsed().as_secs_f64();
            outln!("scenario {}: {}", sc.name, sc.description);
            if !sets.is_empty() {
                outln!("overrides applied: {}", sets.join(", "));
            }
            out!("{}", quadland_sim::sweep::report(&rows, sc.controller));
            outln!("wall time: {el:.1} s");
            let ctl = format!("{:?}", sc.controller).to_lowercase();
            let csv = csv.unwrap_or_else(|| {
                PathBuf::from(format!("out/sweep-{}-{ctl}-{seed}.csv", sc.name))
            });
            if let Some(d) = csv.parent() {
                if !d.as_os_str().is_empty() {
                    std::fs::create_dir_all(d)?;
                }
            }
            let mut text = quadland_sim::SweepRow::csv_header() + "\n";
            for r in &rows {
                text += &r.csv_line();
                text.push('\n');
            }
            std::fs::write(&csv, text)?;
            outln!("csv: {}", csv.display());
            if let Some(f) = figure {
                for p in quadland_sim::figures::render_campaign(&rows, &f, &sc.name)? {
                    outln!("{}", p.display());
                }
            }
            let bad = rows.iter().any(|r| {
                matches!(
                    r.outcome,
                    quadland_sim::Outcome::Hard | quadland_sim::Outcome::NonFinite
                )
            });
            Ok(if bad {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            })
        }
        Cmd::Figures { out } => {
            let files = quadland_sim::figures::render_all(&out)?;
            for f in files {
                outln!("{}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Scenarios => {
            for n in Scenario::builtin_names() {
                let s = Scenario::builtin(n)?;
                let mark = if n == quadland_sim::scenario::DEFAULT_SCENARIO {
                    " (default)"
                } else {
                    ""
                };
                outln!("{n:<20} {}{mark}", s.description);
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::ShowScenario { name } => {
            out!("{}", Scenario::builtin(&name)?.to_toml_string()?);
            Ok(ExitCode::SUCCESS)
        }
    }
}
