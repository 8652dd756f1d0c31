//! `include/quadland.h` is what cbindgen generates from this crate now: a C caller never
//! compiles against a header that disagrees with the library it links. Regenerate with
//! `QUADLAND_BLESS=1 cargo test -p quadland-ffi --test header`.

use std::path::Path;

#[test]
fn committed_header_is_fresh() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml"))
        .expect("crates/quadland-ffi/cbindgen.toml parses");
    let bindings = cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let generated = String::from_utf8(generated).expect("the header is UTF-8");
    let path = crate_dir.join("../../include/quadland.h");
    if std::env::var_os("QUADLAND_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("include/quadland.h is writable");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/quadland.h is stale: regenerate it with \
         `QUADLAND_BLESS=1 cargo test -p quadland-ffi --test header` and commit it"
    );
}
