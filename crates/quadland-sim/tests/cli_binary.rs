//! The real `quadland` binary, run as a user runs it: its exit codes (0 landed, 2 not
//! landed, 1 bad input), `--help`, `figures` into a fresh directory and `sweep --csv`.
//! Where the binary prints a number the library computes, the test computes it with the
//! library too and compares at the printed precision, so the CLI cannot print something
//! else than the run it made. Every run here is one default run or shorter (a few seconds
//! in the test profile).

use assert_cmd::Command;
use quadland_sim::scenario::DEFAULT_SCENARIO;
use quadland_sim::{Scenario, SweepRow, simulate, sweep};
use std::path::Path;

/// Runs the binary with `args`; returns (exit code, stdout, stderr).
fn quadland(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_quadland"))
        .args(args)
        .output()
        .expect("the binary starts");
    (
        out.status.code().expect("exited, not killed by a signal"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The value printed after `label` on its line of the summary (e.g. `trigger at:`).
fn field<'a>(out: &'a str, label: &str) -> &'a str {
    out.lines()
        .find_map(|l| l.strip_prefix(label))
        .unwrap_or_else(|| panic!("no `{label}` line in:\n{out}"))
        .trim()
}

#[test]
fn a_landing_exits_0_prints_the_library_run_and_writes_an_mcap_log() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let (code, out, err) = quadland(&["run", "--log", log.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    // The same run through the library: the default scenario at its own seed.
    let sc = Scenario::builtin(DEFAULT_SCENARIO).unwrap();
    let s = simulate(&sc, sc.seed, None).unwrap().summary;
    assert!(s.landed, "the library's default run lands");
    assert_eq!(field(&out, "landed:"), "yes");
    assert_eq!(field(&out, "final mode:"), s.final_mode);
    assert_eq!(
        field(&out, "trigger at:"),
        format!("{:.3} s", s.trigger_time)
    );
    assert_eq!(
        field(&out, "touchdown velocity:"),
        format!("{:+.4} m/s (relative)", s.touchdown_velocity)
    );
    // The log: an MCAP file (magic 0x89 "MCAP0" CR LF at both ends, per the MCAP spec).
    let bytes = std::fs::read(&log).expect("the log was written where --log said");
    let magic = b"\x89MCAP0\r\n";
    assert!(bytes.len() > 2 * magic.len(), "log of {} B", bytes.len());
    assert!(bytes.starts_with(magic) && bytes.ends_with(magic));
}

#[test]
fn a_landing_that_does_not_happen_exits_2() {
    // 3 s is shorter than the 12.5 s hover window: the request cannot be served.
    let (code, out, err) = quadland(&["run", "--set", "duration=3", "--no-log"]);
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(field(&out, "landed:"), "NO");
    let mut sc = Scenario::builtin(DEFAULT_SCENARIO).unwrap();
    sc.duration = 3.0;
    assert!(!simulate(&sc, sc.seed, None).unwrap().summary.landed);
}

/// Bad input: exit 1, nothing run (no summary on stdout), an error on stderr that
/// contains every one of `needles`.
fn refused(args: &[&str], needles: &[&str]) {
    let (code, out, err) = quadland(args);
    assert_eq!(code, 1, "{args:?}: {out}{err}");
    assert!(out.is_empty(), "{args:?} ran something:\n{out}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` not in {err}");
    }
}

#[test]
fn bad_input_exits_1_and_says_what_is_wrong() {
    // A value outside its bound: the error names the key and the bound.
    refused(
        &["run", "--set", "lander.limits.v_max=-1", "--no-log"],
        &["lander.limits.v_max", "> 0"],
    );
    refused(&["run", "--set", "v_max", "--no-log"], &["KEY=VALUE"]);
    let dir = tempfile::tempdir().unwrap();
    // A file that is not TOML.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "duration = [\n").unwrap();
    refused(
        &["run", "--file", bad.to_str().unwrap(), "--no-log"],
        &["TOML parse error"],
    );
    // TOML, but a value of the wrong type: the error names the key.
    let wrong = dir.path().join("wrong.toml");
    std::fs::write(&wrong, "duration = \"long\"\n").unwrap();
    refused(
        &["run", "--file", wrong.to_str().unwrap(), "--no-log"],
        &["duration"],
    );
    // A file that does not exist.
    let missing = dir.path().join("missing.toml");
    refused(
        &["run", "--file", missing.to_str().unwrap(), "--no-log"],
        &[],
    );
    refused(
        &["run", "no-such-scenario", "--no-log"],
        &["no-such-scenario"],
    );
    // A usage error is clap's: non-zero, with the usage on stderr. (Its code is clap's 2,
    // the same as "not landed".)
    let (code, out, err) = quadland(&["run", "--bogus"]);
    assert_ne!(code, 0, "{out}{err}");
    assert!(out.is_empty() && err.contains("Usage:"), "{err}");
}

#[test]
fn help_lists_the_commands_and_their_options() {
    let (code, out, err) = quadland(&["--help"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Usage: quadland <COMMAND>"), "{out}");
    for cmd in ["run", "sweep", "figures", "scenarios", "show-scenario"] {
        assert!(
            out.lines().any(|l| l.trim_start().starts_with(cmd)),
            "`{cmd}` not listed:\n{out}"
        );
    }
    let (code, out, _) = quadland(&["run", "--help"]);
    assert_eq!(code, 0);
    for opt in ["--file", "--seed", "--set", "--log", "--no-log"] {
        assert!(out.contains(opt), "`run --help` lacks {opt}:\n{out}");
    }
    let (code, out, _) = quadland(&["sweep", "--help"]);
    assert_eq!(code, 0);
    for opt in ["-n", "--seed", "--csv", "--threads"] {
        assert!(out.contains(opt), "`sweep --help` lacks {opt}:\n{out}");
    }
}

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR", "IHDR is the first chunk");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

#[test]
fn figures_writes_every_figure_as_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("figs"); // does not exist yet
    let (code, out, err) = quadland(&["figures", "--out", out_dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    for fig in ["fig3", "fig4", "fig5", "fig6"] {
        let svg = out_dir.join(format!("{fig}.svg"));
        let png = out_dir.join(format!("{fig}.png"));
        for p in [&svg, &png] {
            assert!(out.contains(&p.display().to_string()), "{p:?} not listed");
        }
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.contains("<svg") && text.trim_end().ends_with("</svg>"),
            "{svg:?} is not a complete SVG"
        );
        // A plot has axes, lines and labels: more than an empty canvas.
        assert!(
            text.contains("<polyline") || text.contains("<path"),
            "{svg:?}"
        );
        assert!(text.contains("<text"), "{svg:?} has no labels");
        let (w, h) = png_size(&std::fs::read(&png).unwrap());
        assert!(w >= 100 && h >= 100, "{png:?} is {w}x{h}");
    }
}

#[test]
fn sweep_csv_has_the_header_and_one_row_per_run_as_the_library_computes() {
    const N: usize = 8;
    const SEED: u64 = 3;
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sub").join("sweep.csv");
    let (code, out, err) = quadland(&[
        "sweep",
        "-n",
        &N.to_string(),
        "--seed",
        &SEED.to_string(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    // 0: no run was hard or non-finite; 2: some were (the campaign's verdict, not an error).
    assert!(code == 0 || code == 2, "exit {code}: {out}{err}");
    assert!(out.contains(&format!("campaign: {N} runs")), "{out}");
    let text = std::fs::read_to_string(Path::new(&csv)).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + N, "header + {N} rows:\n{text}");
    let header: Vec<&str> = lines[0].split(',').collect();
    for col in [
        "index",
        "seed",
        "hs",
        "tp",
        "outcome",
        "landed",
        "landing_time",
        "touchdown_velocity",
        "final_mode",
    ] {
        assert!(header.contains(&col), "no `{col}` column in {header:?}");
    }
    for (i, row) in lines[1..].iter().enumerate() {
        // The last cell (the reason) is quoted and may hold commas.
        let (head, reason) = row.rsplit_once(",\"").unwrap_or((row, ""));
        assert!(
            reason.ends_with('"'),
            "row {i}: the reason is quoted: {row}"
        );
        let cells: Vec<&str> = head.split(',').collect();
        assert_eq!(cells.len() + 1, header.len(), "row {i}: {row}");
        assert_eq!(cells[0], i.to_string(), "rows in index order");
    }
    // The same sweep through the library (the CLI's default campaign), written the same way.
    let sc = Scenario::builtin(quadland_sim::scenario::DEFAULT_CAMPAIGN).unwrap();
    let rows = sweep(&sc, N, SEED, None, false).unwrap();
    assert_eq!(lines[0], SweepRow::csv_header());
    for (line, r) in lines[1..].iter().zip(&rows) {
        assert_eq!(*line, r.csv_line());
    }
}

/// `sweep --case I` prints run I's drawn scenario and the command that reproduces it; the
/// run it names gives the campaign's row I (same outcome, same minimum clearance).
#[test]
fn sweep_case_reproduces_a_row_of_the_campaign() {
    const I: usize = 2;
    let sets = ["--set", "duration=20", "--set", "platform.n_components=16"];
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["sweep", "--case", "2"];
    args.extend_from_slice(&sets);
    let (code, toml, err) = quadland(&args);
    assert_eq!(code, 0, "{err}");
    let first = toml.lines().next().unwrap();
    let seed = first
        .rsplit_once("--seed ")
        .map(|(_, s)| s.trim().to_string())
        .unwrap_or_else(|| panic!("no --seed in the first line: {first}"));
    let file = dir.path().join("case.toml");
    std::fs::write(&file, &toml).unwrap();
    let (_, out, err) = quadland(&[
        "run",
        "--file",
        file.to_str().unwrap(),
        "--seed",
        &seed,
        "--no-log",
    ]);
    let min_clearance = field(&out, "min clearance:").to_string();
    assert!(!min_clearance.is_empty(), "{out}{err}");
    // The same row from the library's campaign.
    let mut base = Scenario::builtin(quadland_sim::scenario::DEFAULT_CAMPAIGN).unwrap();
    base.set("duration", "20").unwrap();
    base.set("platform.n_components", "16").unwrap();
    let row = quadland_sim::sweep::run_case(&base, I, 1).unwrap();
    assert_eq!(row.seed.to_string(), seed);
    let printed: f64 = min_clearance
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (printed - row.summary.min_clearance).abs() <= 5e-5,
        "min clearance {printed} (printed to 0.1 mm) vs the campaign's {}",
        row.summary.min_clearance
    );
}

/// `quadland sweep … | head`: the reader closes the pipe before the sweep prints (a sweep
/// prints only once it has run). The binary must not panic on the closed pipe, must exit
/// as the campaign says (0: nothing hard), and must still write its CSV.
#[test]
fn a_closed_output_pipe_neither_panics_nor_stops_the_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("runs.csv");
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(r#"set -o pipefail; "$0" sweep fig6-oscillating -n 2 --threads 1 --csv "$1" | head -c 0"#)
        .arg(env!("CARGO_BIN_EXE_quadland"))
        .arg(&csv)
        .output()
        .expect("bash starts");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
    let rows = std::fs::read_to_string(&csv).expect("the CSV is written");
    assert_eq!(rows.lines().count(), 3, "{rows}");
}
