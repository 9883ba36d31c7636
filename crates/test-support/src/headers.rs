//! The C-header check's machinery, shared by the FMI 2.0 layer's test
//! (`crates/fmi2/tests/fmi_header.rs`) and the FMI 3.0 layer's
//! (`crates/fmi3/tests/fmi3_header.rs`): where fmpy's standard headers are, which
//! identifiers and enumerations a header of ours declares, and the C compiler run.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root (where tools/setup.sh puts `.venv`), from a crate two levels down.
pub fn workspace(manifest: &Path) -> PathBuf {
    manifest.join("..").join("..")
}

/// fmpy's C headers in the venv (`.venv/lib/python3.*/site-packages/fmpy/c-code`), the
/// folder that holds `marker` (e.g. `fmi2FunctionTypes.h`).
pub fn fmpy_headers(manifest: &Path, marker: &str) -> PathBuf {
    let venv = workspace(manifest).join(".venv");
    let mut tried = vec![];
    for lib in ["lib", "lib64", "Lib"] {
        let Ok(entries) = std::fs::read_dir(venv.join(lib)) else {
            tried.push(venv.join(lib));
            continue;
        };
        let mut dirs: Vec<PathBuf> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        dirs.push(venv.join(lib)); // Windows: Lib/site-packages directly
        for d in dirs {
            let c = d.join("site-packages").join("fmpy").join("c-code");
            if c.join(marker).exists() {
                return c;
            }
            tried.push(c);
        }
    }
    panic!("fmpy's standard headers ({marker}) not found; looked in {tried:?}. Set up the venv with tools/setup.sh.");
}

/// Every identifier starting with `prefix` declared in a header's text (not the macros).
pub fn our_identifiers(text: &str, prefix: &str) -> Vec<String> {
    let macros: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("#define "))
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    let mut ids: Vec<String> = vec![];
    let bytes = text.as_bytes();
    let mut i = 0;
    while let Some(k) = text[i..].find(prefix) {
        let start = i + k;
        let mut end = start;
        while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_') {
            end += 1;
        }
        let before_ok =
            start == 0 || !(bytes[start - 1].is_ascii_alphanumeric() || bytes[start - 1] == b'_');
        let id = &text[start..end];
        if before_ok && id != prefix && !macros.contains(&id) && !ids.iter().any(|x| x == id) {
            ids.push(id.to_string());
        }
        i = end.max(start + 1);
    }
    ids
}

/// (enum type, its enumerators) of a header's text.
pub fn our_enums(text: &str) -> Vec<(String, Vec<String>)> {
    let mut out = vec![];
    for block in text.split("typedef enum {").skip(1) {
        let close = block.find('}').unwrap();
        let members = block[..close]
            .split(',')
            .map(|m| m.trim().to_string())
            .filter(|m| !m.is_empty())
            .collect();
        let name = block[close + 1..]
            .split(';')
            .next()
            .unwrap()
            .trim()
            .to_string();
        out.push((name, members));
    }
    out
}

/// Compiles `source` (written to `dir/name`) with `cc -std=c11 -fsyntax-only -Wall
/// -Werror -I include`; the error holds the compiler's messages.
pub fn compile(dir: &Path, name: &str, source: &str, include: &Path) -> Result<(), String> {
    let file = dir.join(name);
    std::fs::write(&file, source).unwrap();
    let out = Command::new("cc")
        .args(["-std=c11", "-fsyntax-only", "-Wall", "-Werror"])
        .arg("-I")
        .arg(include)
        .arg(&file)
        .output()
        .expect("cannot run the C compiler cc: run `bash tools/setup.sh` once on this machine");
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{}:\n{}",
            file.display(),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}
