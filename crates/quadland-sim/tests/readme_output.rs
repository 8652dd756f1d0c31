//! The README's printed default-run output is what the binary prints: the block that
//! follows "The first prints" in `README.md` is compared, line by line, with a fresh
//! `quadland run` of the default scenario. Only the lines that cannot be reproduced are
//! skipped: `wall time` (a timing) and `log` (the path the test chose). The simulation is
//! deterministic from (scenario, seed) — Rust does not fuse or reorder float operations across
//! optimisation levels — so every other line must match to the printed digit.

use std::path::Path;
use std::process::Command;

fn readme_block() -> Vec<String> {
    let readme = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
    let text = std::fs::read_to_string(&readme).expect("README.md is readable");
    let after = text
        .split_once("The first prints")
        .expect("README.md has the sentence 'The first prints'")
        .1;
    let block = after
        .split_once("```\n")
        .expect("a code block follows 'The first prints'")
        .1
        .split_once("```")
        .expect("the code block is closed")
        .0;
    block.lines().map(str::to_string).collect()
}

fn comparable(lines: &[String]) -> Vec<String> {
    lines
        .iter()
        .filter(|l| !l.starts_with("wall time:") && !l.starts_with("log:") && !l.trim().is_empty())
        .cloned()
        .collect()
}

#[test]
fn readme_default_run_output_matches_the_binary() {
    let dir = std::env::temp_dir().join(format!("quadland-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let log = dir.join("run.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_quadland"))
        .args(["run", "--log"])
        .arg(&log)
        .output()
        .expect("the quadland binary runs");
    let _ = std::fs::remove_dir_all(&dir);
    let stdout = String::from_utf8(out.stdout).expect("utf-8 output");
    let printed: Vec<String> = stdout.lines().map(str::to_string).collect();
    assert!(
        out.status.success(),
        "the default run lands: exit code {:?}",
        out.status.code()
    );
    let printed = comparable(&printed);
    let expected = comparable(&readme_block());
    assert_eq!(
        printed, expected,
        "README.md's default-run block differs from `quadland run` (update the README from the binary's output)"
    );
}
