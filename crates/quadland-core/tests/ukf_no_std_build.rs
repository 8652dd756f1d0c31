//! The core builds for a real embedded target without `std`:
//! `cargo build -p quadland-core --no-default-features --target thumbv7em-none-eabihf`.
//! Ignored by default (it runs cargo); run with `cargo test --test ukf_no_std_build -- --ignored`.
use std::process::Command;

#[test]
#[ignore = "spawns cargo; needs the thumbv7em-none-eabihf target installed"]
fn builds_for_thumbv7em_without_std() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args([
            "build",
            "-p",
            "quadland-core",
            "--no-default-features",
            "--target",
            "thumbv7em-none-eabihf",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .status()
        .expect("run cargo");
    assert!(
        status.success(),
        "no_std build for thumbv7em-none-eabihf failed"
    );
}
