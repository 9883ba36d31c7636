//! Build script of the FMI 3.0 layer: the project's own FMI 3.0 C declarations
//! (`src/fmi3.h`, written from the standard's function list) become
//! `$OUT_DIR/fmi3_bindings.rs` through bindgen, as crates/fmi2 does for FMI 2.0 (see its
//! build.rs for why the cross builds' clang options are removed).

use std::env;
use std::path::PathBuf;

fn main() {
    const HEADER: &str = "src/fmi3.h";
    println!("cargo:rerun-if-changed={HEADER}");
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    let out = PathBuf::from(env::var("OUT_DIR").unwrap());
    let target = env::var("TARGET").unwrap_or_default();
    for var in [
        "BINDGEN_EXTRA_CLANG_ARGS".to_string(),
        format!("BINDGEN_EXTRA_CLANG_ARGS_{target}"),
        format!("BINDGEN_EXTRA_CLANG_ARGS_{}", target.replace('-', "_")),
    ] {
        env::remove_var(var);
    }
    let generated = std::panic::catch_unwind(|| {
        bindgen::Builder::default()
            .header(manifest.join(HEADER).to_string_lossy())
            .allowlist_type("fmi3.*")
            .allowlist_var("fmi3.*")
            .default_enum_style(bindgen::EnumVariation::Consts)
            .prepend_enum_name(false)
            .generate_comments(false)
            .generate()
    });
    let bindings = match generated {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => fail(&format!("bindgen failed on {HEADER}: {e}")),
        Err(_) => fail("bindgen cannot load libclang, which this build needs"),
    };
    bindings
        .write_to_file(out.join("fmi3_bindings.rs"))
        .expect("cannot write fmi3_bindings.rs");
}

/// Stops the build with one line naming the problem and the fix.
fn fail(what: &str) -> ! {
    eprintln!("error: {what}; run `bash tools/setup.sh` once on this machine (it installs libclang and the Python test environment)");
    std::process::exit(1);
}
