//! The checked-in C header is what cbindgen generates from the crate now.
//! `AIAUV_BLESS_HEADER=1 cargo test -p aiauv-capi --test header` rewrites it.

use std::path::Path;

#[test]
fn the_checked_in_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut builder = cbindgen::Builder::new().with_config(config);
    for f in [
        "lib.rs",
        "message.rs",
        "types.rs",
        "scenario.rs",
        "controller.rs",
        "sim.rs",
    ] {
        builder = builder.with_src(dir.join("src").join(f));
    }
    let mut generated = Vec::new();
    builder
        .generate()
        .expect("cbindgen parses the crate")
        .write(&mut generated);
    let path = dir.join("include/aiauv.h");
    if std::env::var_os("AIAUV_BLESS_HEADER").is_some() {
        std::fs::write(&path, &generated).expect("write include/aiauv.h");
    }
    let current = std::fs::read(&path).unwrap_or_default();
    let text = String::from_utf8_lossy(&generated);
    // Every exported function is declared (the generator saw every module).
    for f in [
        "aiauv_controller_update",
        "aiauv_controller_from_toml",
        "aiauv_controller_certificate",
        "aiauv_controller_filter_report",
        "aiauv_sim_advance",
        "aiauv_trajectory_column",
        "aiauv_last_error_message",
        "AIAUV_STATUS_NON_FINITE",
        "AIAUV_SHAPE_CAPSULE",
    ] {
        assert!(text.contains(f), "{f} is missing from the generated header");
    }
    assert!(
        current == generated,
        "crates/aiauv-capi/include/aiauv.h is not the header cbindgen generates from the crate; \
         regenerate it with `AIAUV_BLESS_HEADER=1 cargo test -p aiauv-capi --test header`"
    );
}
