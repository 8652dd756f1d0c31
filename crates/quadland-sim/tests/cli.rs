//! The `quadland` binary as a user meets it: exit codes, error messages, the summary's
//! wording for runs that did not land, the overrides line.

use std::process::Command;

fn quadland(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_quadland"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn missing_file_names_the_path() {
    let (code, _, err) = quadland(&["run", "--file", "/nonexistent-quadland.toml", "--no-log"]);
    assert_eq!(code, 1);
    assert!(err.contains("/nonexistent-quadland.toml"), "{err}");
}

#[test]
fn bad_set_names_the_key() {
    let (code, _, err) = quadland(&["run", "--set", "lander.limits.bogus=1", "--no-log"]);
    assert_eq!(code, 1);
    assert!(err.contains("lander.limits.bogus"), "{err}");
    let (code, _, err) = quadland(&["run", "--set", "plant.mass=abc", "--no-log"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("plant.mass") && err.contains("invalid type"),
        "{err}"
    );
}

#[test]
fn estimation_only_scenario_exits_zero_and_prints_no_nan() {
    let (code, out, err) = quadland(&["run", "fig5-estimation", "--no-log"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(!out.contains("NaN"), "{out}");
    assert!(out.contains("trigger at:             never"), "{out}");
}

#[test]
fn a_landing_that_does_not_happen_exits_two_and_overrides_are_printed() {
    // 3 s is too short for the hover window: the request cannot be served.
    let (code, out, _) = quadland(&["run", "--set", "duration=3", "--no-log"]);
    assert_eq!(code, 2, "{out}");
    assert!(out.contains("landed:                 NO"), "{out}");
    assert!(out.contains("overrides applied:      duration=3"), "{out}");
    assert!(!out.contains("NaN"), "{out}");
}

#[test]
fn default_run_lands_and_exits_zero() {
    let (code, out, _) = quadland(&["run", "--no-log"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("landed:                 yes"), "{out}");
}
