//! Build script of the FMI layer: the project's own FMI 2.0 C declarations
//! (`src/fmi2.h`, written from the standard's function list) become
//! `$OUT_DIR/fmi2_bindings.rs` through bindgen. Without libclang (a fresh machine that has
//! not run `tools/setup.sh`) it stops with one line saying so.

use std::env;
use std::path::{Path, PathBuf};

fn main() {
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    let out = PathBuf::from(env::var("OUT_DIR").unwrap());
    generate_fmi_bindings(&manifest, &out);
}

/// Runs bindgen on the project's own FMI 2.0 declarations, `src/fmi2.h`, giving
/// `$OUT_DIR/fmi2_bindings.rs` (included by `src/ffi.rs`). Enumerations become plain
/// constants of the C enum's integer type (`fmi2OK: fmi2Status`), as the C side sees them;
/// the `fmi2XxxTYPE` pointer typedefs become `Option<unsafe extern "C" fn ..>`.
fn generate_fmi_bindings(manifest: &Path, out: &Path) {
    const HEADER: &str = "src/fmi2.h";
    println!("cargo:rerun-if-changed={HEADER}");
    let header = manifest.join(HEADER);
    // The header needs nothing but the compiler's own <stddef.h>: its bindings are the same
    // for every glibc. A cross build (cargo-zigbuild for the glibc
    // 2.17 binary) passes zig's own clang options through BINDGEN_EXTRA_CLANG_ARGS, and
    // libclang 14 then did not always find <stddef.h>; the host's libclang is used as it is.
    let target = env::var("TARGET").unwrap_or_default();
    for var in [
        "BINDGEN_EXTRA_CLANG_ARGS".to_string(),
        format!("BINDGEN_EXTRA_CLANG_ARGS_{target}"),
        format!("BINDGEN_EXTRA_CLANG_ARGS_{}", target.replace('-', "_")),
    ] {
        env::remove_var(var);
    }
    // bindgen panics (inside clang-sys) when it cannot load libclang; catch that and say
    // in one line what to do, instead of a page of backtrace.
    let generated = std::panic::catch_unwind(|| {
        bindgen::Builder::default()
            .header(header.to_string_lossy())
            .allowlist_type("fmi2.*")
            .allowlist_var("fmi2.*")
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
        .write_to_file(out.join("fmi2_bindings.rs"))
        .expect("cannot write fmi2_bindings.rs");
}

/// Stops the build with one line naming the problem and the fix.
fn fail(what: &str) -> ! {
    eprintln!("error: {what}; run `bash tools/setup.sh` once on this machine (it installs libclang and the Python test environment)");
    std::process::exit(1);
}
