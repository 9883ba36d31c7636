//! fmu-pack: builds the project's FMI 2.0 co-simulation archives.
//!
//!     cargo run -p fmu-pack --release -- --lib target/release/libservovalve_fmu.so \
//!         --out target/fmu/servovalve.fmu
//!     cargo run -p fmu-pack --release -- --model cylinder \
//!         --lib target/release/libcylinder_fmu.so --out target/fmu/cylinder.fmu
//!
//! `--model` names the FMU (`servovalve`, the default, `cylinder`, `supply` or
//! `controller`: see `model.rs`).
//! The archive holds `modelDescription.xml` (verbatim, the crate's single source of truth),
//! the library as `binaries/linux64/<modelIdentifier>.so`, `documentation/index.html`
//! (generated from the variable table) and `documentation/crosscheck/` (input, settings and
//! the library's own result, produced by driving the library through its C API before it is
//! packed). The archive is written to a temporary file and renamed, so a failed run never
//! leaves a half-written .fmu behind.
//!
//! Bad arguments, a library that does not load or an FMU that fails its run give one error
//! line on stderr and exit status 1 (2 for usage errors).

mod crosscheck;
mod doc;
mod doc_controller;
mod doc_cylinder;
mod doc_supply;
mod model;
mod run;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use model::Model;
use zip::write::SimpleFileOptions;

const USAGE: &str =
    "usage: fmu-pack [--model servovalve|cylinder|supply|controller] --lib <path to the FMU's cdylib, e.g. libservovalve_fmu.so> --out <path of the .fmu to write>";

struct Args {
    model: &'static Model,
    lib: PathBuf,
    out: PathBuf,
}

fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Args, String> {
    let (mut lib, mut out, mut model) = (None, None, None);
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        let slot = match a.as_str() {
            "--lib" => &mut lib,
            "--out" => &mut out,
            "--model" => &mut model,
            "-h" | "--help" => return Err(String::new()),
            other => return Err(format!("unknown argument '{other}'")),
        };
        let value = it.next().filter(|v| !v.starts_with("--")).ok_or_else(|| {
            format!(
                "{a} needs a {}",
                if a == "--model" { "name" } else { "path" }
            )
        })?;
        if slot.replace(PathBuf::from(value)).is_some() {
            return Err(format!("{a} given twice"));
        }
    }
    let model = match model {
        None => &model::SERVOVALVE,
        Some(m) => {
            let m = m.to_string_lossy().into_owned();
            model::by_name(&m).ok_or(format!(
                "--model {m}: not one of servovalve, cylinder, supply, controller"
            ))?
        }
    };
    let lib = lib.ok_or("missing --lib")?;
    let out = out.ok_or("missing --out")?;
    if !lib.is_file() {
        return Err(format!("--lib {}: no such file", lib.display()));
    }
    if out.extension().and_then(|e| e.to_str()) != Some("fmu") {
        return Err(format!(
            "--out {}: the archive's name must end in .fmu",
            out.display()
        ));
    }
    Ok(Args { model, lib, out })
}

/// The archive's entries, in order: (path in the archive, content).
fn entries(m: &Model, lib: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let binary = std::fs::read(lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
    let table = crosscheck::input_table(m);
    let reference = crosscheck::reference_csv(m, lib, &table).map_err(|e| {
        format!(
            "running {} as the {} FMU (expected: {}) for the cross-check result: {e}",
            lib.display(),
            m.name,
            m.library
        )
    })?;
    let id = m.identifier;
    Ok(vec![
        ("modelDescription.xml".into(), m.xml.as_bytes().to_vec()),
        (format!("binaries/linux64/{id}.so"), binary),
        ("documentation/index.html".into(), (m.html)().into_bytes()),
        (
            format!("documentation/crosscheck/{id}_in.csv"),
            crosscheck::input_csv(m, &table).into_bytes(),
        ),
        (
            format!("documentation/crosscheck/{id}_ref.csv"),
            reference.into_bytes(),
        ),
        (
            format!("documentation/crosscheck/{id}_ref.opt"),
            crosscheck::opt_text(m).into_bytes(),
        ),
    ])
}

fn write_archive(out: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("writing {}: {e}", out.display());
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(&e))?;
    }
    let tmp = out.with_extension("fmu.partial");
    let file = std::fs::File::create(&tmp).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, data) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| err(&e))?;
        zip.write_all(data).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    std::fs::rename(&tmp, out).map_err(|e| err(&e))
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) if e.is_empty() => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("fmu-pack: {e} ({USAGE})");
            return ExitCode::from(2);
        }
    };
    match entries(args.model, &args.lib).and_then(|e| write_archive(&args.out, &e)) {
        Ok(()) => {
            println!("fmu-pack: wrote {}", args.out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("fmu-pack: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(a: &[&str]) -> Result<Args, String> {
        parse_args(a.iter().map(|s| s.to_string()))
    }

    #[test]
    fn bad_arguments_are_named() {
        let this = std::env::current_exe().unwrap();
        let lib = this.to_str().unwrap();
        assert_eq!(
            parse(&["--lob", "x"]).err().unwrap(),
            "unknown argument '--lob'"
        );
        assert_eq!(parse(&["--lib"]).err().unwrap(), "--lib needs a path");
        assert_eq!(
            parse(&["--lib", "--out", "a.fmu"]).err().unwrap(),
            "--lib needs a path"
        );
        assert_eq!(parse(&["--out", "a.fmu"]).err().unwrap(), "missing --lib");
        assert_eq!(parse(&["--lib", lib]).err().unwrap(), "missing --out");
        assert_eq!(
            parse(&["--lib", lib, "--lib", lib]).err().unwrap(),
            "--lib given twice"
        );
        assert!(parse(&["--lib", "/no/such.so", "--out", "a.fmu"])
            .err()
            .unwrap()
            .contains("/no/such.so: no such file"));
        assert!(parse(&["--lib", lib, "--out", "a.zip"])
            .err()
            .unwrap()
            .contains("must end in .fmu"));
        let ok = parse(&["--out", "t/x.fmu", "--lib", lib]).unwrap();
        assert_eq!(ok.out, PathBuf::from("t/x.fmu"));
        assert_eq!(ok.model.name, "servovalve", "the default model");
        let cyl = parse(&["--model", "cylinder", "--out", "c.fmu", "--lib", lib]).unwrap();
        assert_eq!(cyl.model.name, "cylinder");
        assert!(parse(&["--model", "pump", "--out", "c.fmu", "--lib", lib])
            .err()
            .unwrap()
            .contains("--model pump: not one of servovalve, cylinder, supply, controller"));
        assert_eq!(parse(&["--model"]).err().unwrap(), "--model needs a name");
    }

    #[test]
    fn a_library_that_is_not_an_fmu_is_refused_and_no_archive_is_left() {
        let dir = std::env::temp_dir().join(format!("fmu-pack-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fake = dir.join("libfake.so");
        std::fs::write(&fake, b"not an ELF file").unwrap();
        let e = entries(&model::SERVOVALVE, &fake).err().unwrap();
        assert!(e.contains("cannot load"), "{e}");
        assert!(!dir.join("x.fmu").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The servovalve FMU's cdylib (see [`built`]).
    fn built_library() -> PathBuf {
        built("libservovalve_fmu.so")
    }

    /// An FMU cdylib (crates servovalve-fmu, cylinder-fmu), which cargo builds next to this
    /// test binary (target/<profile>/deps) as a dev-dependency of fmu-pack.
    fn built(name: &str) -> PathBuf {
        let exe = std::env::current_exe().unwrap();
        let lib = exe.parent().unwrap().join(name);
        assert!(lib.is_file(), "{} not built", lib.display());
        lib
    }

    #[test]
    fn the_cylinder_archive_holds_its_own_xml_binary_page_and_reference_run() {
        let lib = built("libcylinder_fmu.so");
        let m = &model::CYLINDER;
        let e = entries(m, &lib).unwrap();
        let get = |name: &str| {
            &e.iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("{name}"))
                .1
        };
        assert_eq!(
            get("modelDescription.xml"),
            cylinder::variables::MODEL_DESCRIPTION_XML.as_bytes()
        );
        assert_eq!(
            get("binaries/linux64/cylinder.so"),
            &std::fs::read(&lib).unwrap()
        );
        let html = String::from_utf8(get("documentation/index.html").clone()).unwrap();
        assert!(html.contains("Cylinder") && html.contains("p = c + Zc q"));
        let reference =
            String::from_utf8(get("documentation/crosscheck/cylinder_ref.csv").clone()).unwrap();
        let header: Vec<&str> = reference.lines().next().unwrap().split(',').collect();
        let col = |n: &str| {
            header
                .iter()
                .position(|h| *h == format!("\"{n}\""))
                .unwrap()
        };
        let rows: Vec<Vec<f64>> = reference
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 1001);
        // At rest until the flow starts at 10 ms; then the piston displaces the volume fed
        // into A (compression of the chambers and the lightly damped 168 Hz mode: < 1 %).
        let (x, v) = (col("x_p"), col("v_p"));
        assert!(
            rows[100][v].abs() < 1e-9 && (rows[100][x] - 0.1).abs() < 1e-12,
            "{:?}",
            rows[100]
        );
        let dx_expected = 5.0 / 60000.0 * 0.04 / (std::f64::consts::PI * 0.04 * 0.04 / 4.0);
        let dx = rows[500][x] - rows[100][x];
        assert!(
            (dx / dx_expected - 1.0).abs() < 0.02,
            "{dx} m from 10 to 50 ms, {dx_expected} m fed"
        );
        // The same library refused as the other model: its GUID is not the servovalve's.
        let wrong = entries(&model::SERVOVALVE, &lib).err().unwrap();
        assert!(
            wrong.contains("GUID") && wrong.contains("libservovalve_fmu.so"),
            "{wrong}"
        );
    }

    #[test]
    fn the_archive_of_the_built_library_holds_every_entry_and_a_live_reference_run() {
        let lib = built_library();
        let dir = std::env::temp_dir().join(format!("fmu-pack-e2e-{}", std::process::id()));
        let out = dir.join("sub").join("servovalve.fmu");
        write_archive(&out, &entries(&model::SERVOVALVE, &lib).unwrap()).unwrap();
        assert!(!out.with_extension("fmu.partial").exists());
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
        let mut read = |name: &str| {
            let mut s = Vec::new();
            std::io::Read::read_to_end(
                &mut zip.by_name(name).unwrap_or_else(|e| panic!("{name}: {e}")),
                &mut s,
            )
            .unwrap();
            s
        };
        assert_eq!(
            read("modelDescription.xml"),
            servovalve::variables::MODEL_DESCRIPTION_XML.as_bytes()
        );
        assert_eq!(
            read("binaries/linux64/servovalve.so"),
            std::fs::read(&lib).unwrap()
        );
        assert!(String::from_utf8(read("documentation/index.html"))
            .unwrap()
            .contains("<h2>Outputs</h2>"));
        let reference =
            String::from_utf8(read("documentation/crosscheck/servovalve_ref.csv")).unwrap();
        let header: Vec<&str> = reference.lines().next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "\"x_s_rel\"").unwrap();
        let rows: Vec<Vec<f64>> = reference
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 201);
        assert!(rows.iter().all(|r| r.len() == header.len()));
        // The run is the FMU's: at rest before the step, near full stroke 7 ms after it.
        assert!(
            rows[10][col].abs() < 1e-9,
            "x_s_rel at 1 ms = {}",
            rows[10][col]
        );
        assert!(
            rows[79][col] > 0.95,
            "x_s_rel at 7.9 ms = {}",
            rows[79][col]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_wrong_guid_is_refused_with_the_fmus_own_message() {
        let e = run::Instance::load(&built_library(), "{not-the-guid}")
            .err()
            .unwrap();
        assert!(
            e.starts_with("fmi2Instantiate returned NULL; FMU log: "),
            "{e}"
        );
        assert!(e.to_lowercase().contains("guid"), "{e}");
    }

    #[test]
    fn a_shared_library_without_the_fmi_functions_is_refused_by_name() {
        // The C maths library loads, but is no FMU.
        let libm = [
            "/lib/x86_64-linux-gnu/libm.so.6",
            "/usr/lib/x86_64-linux-gnu/libm.so.6",
            "/lib64/libm.so.6",
        ]
        .into_iter()
        .map(Path::new)
        .find(|p| p.exists())
        .expect("libm.so.6 not found");
        let e = entries(&model::SERVOVALVE, libm).err().unwrap();
        assert!(e.contains("does not export fmi2Instantiate"), "{e}");
    }
}
