//! `quadland`: run the paper's scenarios, Monte Carlo sweeps and figures.

use clap::{Parser, Subcommand};
use quadland_sim::{Scenario, Summary, simulate_with, sweep};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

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
    Run {
        /// Built-in scenario name (see `quadland scenarios`); default fig6-oscillating.
        scenario: Option<String>,
        /// Read the scenario from a TOML file instead of a built-in.
        #[arg(long, conflicts_with = "scenario")]
        file: Option<PathBuf>,
        /// Run seed (default: the scenario's `seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Override a (nested) scenario key, e.g. `--set lander.limits.v_max=1.0`; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// MCAP log path (default `out/<scenario>-<seed>.mcap`).
        #[arg(long, conflicts_with = "no_log")]
        log: Option<PathBuf>,
        /// Do not write a log.
        #[arg(long)]
        no_log: bool,
    },
    /// Monte Carlo over randomized platform (A, f, phase), mass ±20 % and rotor radius ±30 %.
    Sweep {
        /// Built-in scenario name (default fig6-oscillating).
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
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Override a scenario key before randomizing; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Per-run CSV (default `out/sweep-<scenario>-<seed>.csv`).
        #[arg(long)]
        csv: Option<PathBuf>,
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

fn print_summary(s: &Summary) {
    println!(
        "landed:                 {}",
        if s.landed { "yes" } else { "NO" }
    );
    println!("final mode:             {}", s.final_mode);
    println!("trigger at:             {:.3} s", s.trigger_time);
    println!(
        "landing time:           {:.3} s from the trigger (planned {:.3} s)",
        s.landing_time, s.planned_landing_time
    );
    println!(
        "touchdown velocity:     {:+.4} m/s (relative)",
        s.touchdown_velocity
    );
    println!(
        "min clearance:          {:.4} m (before contact)",
        s.min_clearance
    );
    println!(
        "max tracking error:     {:.4} m (|z - z_r| while landing; last 0.3 m: {:.4} m)",
        s.max_tracking_error, s.final_tracking_error
    );
    println!(
        "z_d estimation error:   rms {:.4} m, max {:.4} m (after the UKF starts)",
        s.zd_error_rms, s.zd_error_max
    );
    println!("attempts / go-arounds:  {} / {}", s.attempts, s.aborts);
    for r in &s.abort_reasons {
        println!("  go-around {r}");
    }
    if s.interrupted {
        println!("(interrupted at t = {:.2} s)", s.sim_time);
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
            println!("scenario {} (seed {seed}): {}", sc.name, sc.description);
            let t0 = std::time::Instant::now();
            let r = simulate_with(&sc, seed, log.as_deref(), Some(&stop))?;
            print_summary(&r.summary);
            println!(
                "wall time:              {:.2} s",
                t0.elapsed().as_secs_f64()
            );
            if let Some(l) = log {
                println!("log:                    {}", l.display());
            }
            Ok(if r.summary.landed {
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
            threads,
            sets,
            csv,
        } => {
            let sc = load(scenario, file, &sets)?;
            let t0 = std::time::Instant::now();
            let rows = sweep(&sc, n, seed, threads, true)?;
            let el = t0.elapsed().as_secs_f64();
            print!("{}", quadland_sim::sweep::report(&rows));
            println!("wall time: {el:.1} s");
            let csv =
                csv.unwrap_or_else(|| PathBuf::from(format!("out/sweep-{}-{seed}.csv", sc.name)));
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
            println!("csv: {}", csv.display());
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Figures { out } => {
            let files = quadland_sim::figures::render_all(&out)?;
            for f in files {
                println!("{}", f.display());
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
                println!("{n:<20} {}{mark}", s.description);
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::ShowScenario { name } => {
            print!("{}", Scenario::builtin(&name)?.to_toml_string()?);
            Ok(ExitCode::SUCCESS)
        }
    }
}
