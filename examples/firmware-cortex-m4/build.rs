//! Puts memory.x on the linker search path (cortex-m-rt's link.x includes it), and an empty
//! device.x (link.x includes it with cortex-m-rt's "device" feature, for weak aliases of
//! named interrupt handlers: src/main.rs's table names none, every vector is the default
//! handler).
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    fs::copy("memory.x", out.join("memory.x")).expect("copy memory.x");
    fs::write(
        out.join("device.x"),
        "/* No named interrupt handlers: every vector of __INTERRUPTS is DefaultHandler. */\n",
    )
    .expect("write device.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
}
