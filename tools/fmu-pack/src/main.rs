//! fmu-pack: builds the project's FMI 2.0 co-simulation archives.
//!
//!     cargo run -p fmu-pack --release -- --lib target/release/libservovalve_fmu.so \
//!         --out target/fmu/servovalve.fmu
//!     cargo run -p fmu-pack --release -- --model cylinder \
//!         --lib target/release/libcylinder_fmu.so --out target/fmu/cylinder.fmu \
//!         --win64-lib target/x86_64-pc-windows-gnu/release/cylinder_fmu.dll
//!
//! `--model` names the FMU (`servovalve`, the default, `cylinder`, `supply` or
//! `controller`: see `model.rs`).
//! The archive holds `modelDescription.xml` (verbatim, the crate's single source of truth),
//! the icon `model.png` (FMI 2.0's block icon, `icons/<model>.png`, drawn by tools/icon.py),
//! the library as `binaries/linux64/<modelIdentifier>.so` (and, with `--win64-lib`, the
//! same crate built for Windows as `binaries/win64/<modelIdentifier>.dll`: checked to be a
//! PE32+ x86-64 DLL; tools/win64_check.sh loads it under wine), `documentation/index.html`
//! (generated from the variable table) and `documentation/crosscheck/` (input, settings and
//! the library's own result, produced by driving the library through its C API before it is
//! packed). The archive is written to a temporary file and renamed, so a failed run never
//! leaves a half-written .fmu behind.
//!
//! Bad arguments, a library that does not load or an FMU that fails its run give one error
//! line on stderr and exit status 1 (2 for usage errors).

#![forbid(unsafe_code)]

mod crosscheck;
mod doc;
mod doc_controller;
mod doc_cylinder;
mod doc_supply;
mod fmi3;
mod model;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use model::Model;
use zip::write::SimpleFileOptions;

const USAGE: &str =
    "usage: fmu-pack [--model servovalve|cylinder|supply|controller] [--fmi3 (the FMI 3.0 archive, from the model's -fmu3 crate, e.g. libservovalve_fmu3.so)] --lib <path to the FMU's cdylib, e.g. libservovalve_fmu.so> [--win64-lib <the same built for x86_64-pc-windows-gnu, e.g. servovalve_fmu.dll>] --out <path of the .fmu to write>";

struct Args {
    model: &'static Model,
    lib: PathBuf,
    win64: Option<PathBuf>,
    out: PathBuf,
    /// `--fmi3`: the FMI 3.0 archive (see `fmi3.rs`).
    fmi3: bool,
}

fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Args, String> {
    let (mut lib, mut out, mut model, mut win64) = (None, None, None, None);
    let mut fmi3 = false;
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        let slot = match a.as_str() {
            "--fmi3" => {
                fmi3 = true;
                continue;
            }
            "--lib" => &mut lib,
            "--out" => &mut out,
            "--model" => &mut model,
            "--win64-lib" => &mut win64,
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
    if let Some(w) = &win64 {
        if !w.is_file() {
            return Err(format!("--win64-lib {}: no such file", w.display()));
        }
    }
    Ok(Args {
        model,
        lib,
        win64,
        out,
        fmi3,
    })
}

/// Ok if `bytes` are a PE32+ image for x86-64 that is a DLL (the PE headers: "MZ", the
/// offset of "PE\0\0" at 0x3c, then the COFF header's Machine 0x8664 and the
/// Characteristics bit IMAGE_FILE_DLL 0x2000), else what it is not.
pub(crate) fn check_win64_dll(bytes: &[u8]) -> Result<(), String> {
    let u16_at = |i: usize| {
        bytes
            .get(i..i + 2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
    };
    if bytes.get(..2) != Some(b"MZ") {
        return Err("not a Windows binary (no MZ header)".into());
    }
    let pe = bytes
        .get(0x3c..0x40)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
        .filter(|&pe| bytes.get(pe..pe + 4) == Some(b"PE\0\0"))
        .ok_or("no PE header")?;
    match (u16_at(pe + 4), u16_at(pe + 22)) {
        (Some(0x8664), Some(c)) if c & 0x2000 != 0 => Ok(()),
        (Some(0x8664), Some(_)) => Err("an x86-64 Windows executable, not a DLL".into()),
        (Some(m), Some(_)) => Err(format!("a Windows binary for machine {m:#06x}, not x86-64")),
        _ => Err("a truncated PE header".into()),
    }
}

/// The archive's entries, in order: (path in the archive, content).
fn entries(m: &Model, lib: &Path, win64: Option<&Path>) -> Result<Vec<(String, Vec<u8>)>, String> {
    let binary = std::fs::read(lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
    let dll = match win64 {
        None => None,
        Some(w) => {
            let bytes =
                std::fs::read(w).map_err(|e| format!("cannot read {}: {e}", w.display()))?;
            check_win64_dll(&bytes).map_err(|e| format!("--win64-lib {}: {e}", w.display()))?;
            Some(bytes)
        }
    };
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
    let mut binaries = vec![(format!("binaries/linux64/{id}.so"), binary)];
    if let Some(dll) = dll {
        binaries.push((format!("binaries/win64/{id}.dll"), dll));
    }
    let mut entries = vec![("modelDescription.xml".into(), m.xml.as_bytes().to_vec())];
    entries.extend(binaries);
    entries.push(("model.png".into(), m.icon.to_vec()));
    entries.extend([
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
    ]);
    Ok(entries)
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
    let made = if args.fmi3 {
        fmi3::entries(args.model, &args.lib, args.win64.as_deref())
    } else {
        entries(args.model, &args.lib, args.win64.as_deref())
    };
    match made.and_then(|e| write_archive(&args.out, &e)) {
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
        let e = entries(&model::SERVOVALVE, &fake, None).err().unwrap();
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
        let e = entries(m, &lib, None).unwrap();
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
        let wrong = entries(&model::SERVOVALVE, &lib, None).err().unwrap();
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
        write_archive(&out, &entries(&model::SERVOVALVE, &lib, None).unwrap()).unwrap();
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

    /// The smallest file the PE check reads: "MZ", the PE offset 0x40 at 0x3c, "PE\0\0",
    /// the COFF header's Machine and Characteristics (the PE/COFF specification, 3.2/3.3).
    fn pe_header(machine: u16, characteristics: u16) -> Vec<u8> {
        let mut b = vec![0u8; 0x40 + 24];
        b[..2].copy_from_slice(b"MZ");
        b[0x3c..0x40].copy_from_slice(&0x40u32.to_le_bytes());
        b[0x40..0x44].copy_from_slice(b"PE\0\0");
        b[0x44..0x46].copy_from_slice(&machine.to_le_bytes());
        b[0x56..0x58].copy_from_slice(&characteristics.to_le_bytes());
        b
    }

    #[test]
    fn the_win64_check_takes_an_x86_64_dll_and_names_what_else_it_is() {
        assert_eq!(check_win64_dll(&pe_header(0x8664, 0x2022)), Ok(()));
        let e = |b: &[u8]| check_win64_dll(b).unwrap_err();
        assert!(e(&pe_header(0x8664, 0x0022)).contains("not a DLL"));
        assert!(e(&pe_header(0x014c, 0x2102)).contains("0x014c, not x86-64"));
        assert!(e(b"\x7fELF....").contains("no MZ header"));
        let mut no_pe = pe_header(0x8664, 0x2022);
        no_pe[0x40] = b'X';
        assert!(e(&no_pe).contains("no PE header"));
        assert!(e(&pe_header(0x8664, 0x2022)[..0x46]).contains("truncated"));
    }

    #[test]
    fn a_win64_dll_is_packed_beside_the_linux_binary_and_a_non_dll_refused() {
        let lib = built("libcylinder_fmu.so");
        let dir = std::env::temp_dir().join(format!("fmu-pack-win64-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let dll = dir.join("cylinder_fmu.dll");
        std::fs::write(&dll, pe_header(0x8664, 0x2022)).unwrap();
        let e = entries(&model::CYLINDER, &lib, Some(&dll)).unwrap();
        let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names[..3],
            [
                "modelDescription.xml",
                "binaries/linux64/cylinder.so",
                "binaries/win64/cylinder.dll"
            ]
        );
        assert_eq!(e[2].1, std::fs::read(&dll).unwrap());
        std::fs::write(&dll, b"MZ but nothing else").unwrap();
        let wrong = entries(&model::CYLINDER, &lib, Some(&dll)).unwrap_err();
        assert!(
            wrong.contains("--win64-lib") && wrong.contains("no PE header"),
            "{wrong}"
        );
        let this = std::env::current_exe().unwrap();
        let this = this.to_str().unwrap();
        let dll_s = dll.to_str().unwrap();
        let a = parse(&["--lib", this, "--win64-lib", dll_s, "--out", "c.fmu"]).unwrap();
        assert_eq!(a.win64.as_deref(), Some(dll.as_path()));
        assert!(
            parse(&["--lib", this, "--win64-lib", "/no/x.dll", "--out", "c.fmu"])
                .err()
                .unwrap()
                .contains("--win64-lib /no/x.dll: no such file")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_wrong_guid_is_refused_with_the_fmus_own_message() {
        let fmu = fmi_import::Fmu::open(&built_library(), "{not-the-guid}").unwrap();
        let e = fmu
            .try_instantiate_cs("fmu-pack", None, false)
            .err()
            .unwrap()
            .to_string();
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
        let e = entries(&model::SERVOVALVE, libm, None).err().unwrap();
        assert!(e.contains("does not export fmi2"), "{e}");
        assert!(
            e.contains("fmi2Instantiate") && e.contains("44 of the 44"),
            "{e}"
        );
    }
}
