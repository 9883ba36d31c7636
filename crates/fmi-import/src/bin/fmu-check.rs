//! fmu-check: loads one platform's binary of an unzipped .fmu with the project's importer
//! and checks it as an importing tool would meet it:
//!
//!     fmu-check <unzipped FMU folder> [--platform linux64|win64] [--tolerance <scaled>]
//!
//! 1. `binaries/<platform>/<modelIdentifier>.so|.dll` loads and exports the 44 FMI 2.0
//!    functions under their plain names; fmi2GetVersion is "2.0", fmi2GetTypesPlatform
//!    "default".
//! 2. Bad calls are refused: fmi2Instantiate with a wrong GUID returns NULL, fmi2DoStep
//!    before initialisation and fmi2SetReal of an output return fmi2Error.
//! 3. The FMU's own cross-check experiment (`documentation/crosscheck/<id>_in.csv` and
//!    `_ref.opt`) reproduces `<id>_ref.csv`, the result that fmu-pack recorded from the
//!    Linux binary: every value within `tolerance` times its column's largest magnitude
//!    (default 0: bit for bit). The report says how many values are identical and where
//!    the largest difference is.
//!
//! The platform defaults to the one fmu-check runs on (win64 when built for Windows, so
//! that under wine it checks the DLL). Exit status 0 if every check passes, 1 if one
//! fails, 2 for bad arguments.

use std::path::PathBuf;
use std::process::ExitCode;

use fmi_import::crosscheck::{self, Csv};
use fmi_import::description::{ModelDescription, Type};
use fmi_import::{Fmu, ERROR, NAMES};

const USAGE: &str =
    "usage: fmu-check <unzipped FMU folder> [--platform linux64|win64] [--tolerance <scaled difference, default 0>]";

struct Args {
    dir: PathBuf,
    platform: String,
    tolerance: f64,
}

fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Args, String> {
    let mut it = args.into_iter();
    let (mut dir, mut platform, mut tolerance) = (None, None, 0.0);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--platform" => {
                let p = it.next().ok_or("--platform needs linux64 or win64")?;
                if p != "linux64" && p != "win64" {
                    return Err(format!("--platform {p}: not linux64 or win64"));
                }
                platform = Some(p);
            }
            "--tolerance" => {
                let t = it.next().ok_or("--tolerance needs a number")?;
                tolerance = t
                    .parse::<f64>()
                    .ok()
                    .filter(|t| t.is_finite() && *t >= 0.0)
                    .ok_or(format!("--tolerance {t}: not a finite number >= 0"))?;
            }
            other if other.starts_with("--") => return Err(format!("unknown argument '{other}'")),
            other if dir.is_none() => dir = Some(PathBuf::from(other)),
            other => return Err(format!("a second folder '{other}'")),
        }
    }
    let default_platform = if cfg!(windows) { "win64" } else { "linux64" };
    Ok(Args {
        dir: dir.ok_or("missing the unzipped FMU folder")?,
        platform: platform.unwrap_or_else(|| default_platform.into()),
        tolerance,
    })
}

fn check(args: &Args) -> Result<(), String> {
    let md = ModelDescription::read(&args.dir.join("modelDescription.xml"))
        .map_err(|e| e.to_string())?;
    let id = &md.model_identifier;
    let ext = if args.platform == "win64" {
        "dll"
    } else {
        "so"
    };
    let binary = args
        .dir
        .join("binaries")
        .join(&args.platform)
        .join(format!("{id}.{ext}"));

    // 1. Load, the 44 exports (Fmu::open looks up every one and names the missing).
    let fmu = Fmu::open(&binary, &md.guid).map_err(|e| e.to_string())?;
    println!(
        "fmu-check {id}: {} loads and exports the {} FMI 2.0 functions",
        binary.display(),
        NAMES.len()
    );
    let (version, platform) = (fmu.version(), fmu.types_platform());
    if version != "2.0" || platform != "default" {
        return Err(format!(
            "fmi2GetVersion \"{version}\", fmi2GetTypesPlatform \"{platform}\" (want \"2.0\", \"default\")"
        ));
    }

    // 2. Bad calls refused.
    bad_calls_are_refused(&fmu, &md)?;
    println!("fmu-check {id}: a wrong GUID, fmi2DoStep before initialisation and fmi2SetReal of an output are refused");

    // 3. The cross-check experiment against the recorded (Linux) result.
    let cc = args.dir.join("documentation").join("crosscheck");
    let experiment =
        crosscheck::read_opt(&cc.join(format!("{id}_ref.opt"))).map_err(|e| e.to_string())?;
    let input = Csv::read(&cc.join(format!("{id}_in.csv"))).map_err(|e| e.to_string())?;
    let reference = Csv::read(&cc.join(format!("{id}_ref.csv"))).map_err(|e| e.to_string())?;
    let input_vrs = real_vrs(&md, &input.names[1..], "input")?;
    let table: Vec<(f64, Vec<f64>)> = input.rows.iter().map(|r| (r[0], r[1..].to_vec())).collect();
    // The reference's columns after time, split into the reals and the booleans.
    let mut reals = Vec::new();
    let mut booleans = Vec::new();
    let mut column_of = Vec::new(); // (is boolean, index among its kind)
    for name in &reference.names[1..] {
        let v = md
            .variable(name)
            .ok_or(format!("{id}_ref.csv column \"{name}\" is no variable"))?;
        match v.ty {
            Type::Real => {
                column_of.push((false, reals.len()));
                reals.push(v.value_reference);
            }
            Type::Boolean => {
                column_of.push((true, booleans.len()));
                booleans.push(v.value_reference);
            }
            t => return Err(format!("{id}_ref.csv column \"{name}\" is of type {t:?}")),
        }
    }
    let instance = fmu
        .try_instantiate_cs("fmu-check", None, false)
        .map_err(|e| e.to_string())?;
    let samples = crosscheck::run(
        &instance,
        &experiment,
        &input_vrs,
        &table,
        &reals,
        &booleans,
    )
    .map_err(|e| format!("the cross-check run: {e}"))?;
    let got: Vec<Vec<f64>> = samples
        .iter()
        .map(|s| {
            let mut row = vec![s.time];
            row.extend(column_of.iter().map(|&(b, k)| {
                if b {
                    s.booleans[k] as u8 as f64
                } else {
                    s.reals[k]
                }
            }));
            row
        })
        .collect();
    let c = crosscheck::compare(&reference, &got, experiment.step)
        .map_err(|e| format!("the cross-check result against {id}_ref.csv: {e}"))?;
    let worst = match &c.worst_at {
        None => String::new(),
        Some((name, t, g, w)) => {
            format!("; the largest difference {name} at t = {t} s: {g:e}, the reference {w:e}")
        }
    };
    println!(
        "fmu-check {id}: the cross-check run ({} steps): {} of {} values bit for bit {id}_ref.csv's, the largest difference {:.3e} of its column's magnitude{worst}",
        experiment.steps(),
        c.identical,
        c.values,
        c.worst_scaled
    );
    if c.worst_scaled > args.tolerance {
        return Err(format!(
            "the cross-check result differs from {id}_ref.csv by {:.3e} of a column's magnitude, more than the tolerance {:e}",
            c.worst_scaled, args.tolerance
        ));
    }
    Ok(())
}

/// The value references of the Real variables `names` (of `causality`).
fn real_vrs(md: &ModelDescription, names: &[String], causality: &str) -> Result<Vec<u32>, String> {
    names
        .iter()
        .map(|n| match md.variable(n) {
            Some(v) if v.ty == Type::Real && v.causality == causality => Ok(v.value_reference),
            Some(_) => Err(format!("\"{n}\" is not a Real {causality}")),
            None => Err(format!("\"{n}\" is no variable of the model description")),
        })
        .collect()
}

fn bad_calls_are_refused(fmu: &Fmu, md: &ModelDescription) -> Result<(), String> {
    match fmu.try_instantiate_cs("bad", None, false) {
        Ok(_) => {}
        Err(e) => return Err(format!("fmi2Instantiate with the right GUID: {e}")),
    }
    let wrong = "{00000000-0000-0000-0000-000000000000}";
    let log = match fmu.try_instantiate("bad guid", fmi_import::CO_SIMULATION, wrong, None, false) {
        Ok(_) => return Err(format!("fmi2Instantiate accepted the GUID {wrong}")),
        Err(log) => log,
    };
    if !log
        .iter()
        .any(|e| e.message.to_lowercase().contains("guid"))
    {
        return Err(format!(
            "fmi2Instantiate refused the GUID {wrong} without saying why: {log:?}"
        ));
    }
    let inst = fmu
        .try_instantiate_cs("bad step", None, false)
        .map_err(|e| e.to_string())?;
    let s = inst.do_step(0.0, 1e-4);
    if s != ERROR {
        return Err(format!(
            "fmi2DoStep before initialisation returned {s}, not fmi2Error ({ERROR})"
        ));
    }
    let output = md
        .variables
        .iter()
        .find(|v| v.causality == "output" && v.ty == Type::Real)
        .ok_or("the model has no Real output")?;
    let inst = fmu
        .try_instantiate_cs("bad set", None, false)
        .map_err(|e| e.to_string())?;
    let s = inst.set_real(&[output.value_reference], &[0.0]);
    if s != ERROR {
        return Err(format!(
            "fmi2SetReal of the output {} returned {s}, not fmi2Error ({ERROR})",
            output.name
        ));
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("fmu-check: {e} ({USAGE})");
            return ExitCode::from(2);
        }
    };
    match check(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-check {}: {e}", args.dir.display());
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
    fn the_arguments_are_read_and_bad_ones_named() {
        let a = parse(&["x", "--platform", "win64", "--tolerance", "1e-9"]).unwrap();
        assert_eq!(
            (a.dir, a.platform.as_str(), a.tolerance),
            (PathBuf::from("x"), "win64", 1e-9)
        );
        let d = parse(&["x"]).unwrap();
        let here = if cfg!(windows) { "win64" } else { "linux64" };
        assert_eq!((d.platform.as_str(), d.tolerance), (here, 0.0));
        let e = |a: &[&str]| parse(a).err().unwrap();
        assert_eq!(e(&[]), "missing the unzipped FMU folder");
        assert_eq!(
            e(&["x", "--platform", "mac"]),
            "--platform mac: not linux64 or win64"
        );
        assert_eq!(
            e(&["x", "--tolerance", "-1"]),
            "--tolerance -1: not a finite number >= 0"
        );
        assert_eq!(
            e(&["x", "--tolerance", "NaN"]),
            "--tolerance NaN: not a finite number >= 0"
        );
        assert_eq!(e(&["x", "y"]), "a second folder 'y'");
        assert_eq!(e(&["x", "--tol"]), "unknown argument '--tol'");
    }
}
