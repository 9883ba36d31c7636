//! The blind study of the diagnosis (`tools/bench/blind_diagnosis.sh`; the cases and the
//! acceptance in `servovalve_study::blind`): for each case a hidden true valve, its data
//! set made through another path than the fit, the diagnosis from the defaults. Prints one
//! line per case, writes `blind_study.md` and `blind_study.json` (and each case's
//! configuration and data set) to the output folder; exits 1 if a case fails its
//! acceptance, 2 on bad arguments or a failed run.
//!
//! Usage: `blind_study [--out DIR] [--cases NAME,NAME,...] [--reduced] [--amplitudes A,B,...]`
//! (default output `target/blind-study`, every case, the full 3 x 13 grid; `--amplitudes`
//! replaces the grid's amplitudes, % of the rated stroke, e.g. the low amplitudes that the
//! separating test of an amplitude-dependent effect asks for).

use std::path::PathBuf;

use servovalve_study::blind::{self, Grid, Outcome, CASES};

fn main() {
    let mut out = PathBuf::from("target/blind-study");
    let mut names: Option<Vec<String>> = None;
    let mut grid = Grid::full();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => {
                out = PathBuf::from(args.next().unwrap_or_else(|| usage("--out needs a folder")))
            }
            "--cases" => {
                let v = args.next().unwrap_or_else(|| usage("--cases needs a list"));
                names = Some(v.split(',').map(|s| s.trim().to_string()).collect());
            }
            "--reduced" => grid = Grid::reduced(),
            "--f-max" => {
                let v = args
                    .next()
                    .unwrap_or_else(|| usage("--f-max needs a frequency (Hz)"));
                grid.f_max_Hz = v
                    .parse::<f64>()
                    .ok()
                    .filter(|f| *f > grid.f_min_Hz && f.is_finite())
                    .unwrap_or_else(|| {
                        usage(&format!(
                            "--f-max: '{v}' is not a frequency above {} Hz",
                            grid.f_min_Hz
                        ))
                    });
            }
            "--amplitudes" => {
                let v = args
                    .next()
                    .unwrap_or_else(|| usage("--amplitudes needs a list of % values"));
                grid.amplitudes_pct = v
                    .split(',')
                    .map(|s| {
                        s.trim()
                            .parse::<f64>()
                            .ok()
                            .filter(|a| *a > 0.0 && *a <= 100.0)
                    })
                    .collect::<Option<Vec<_>>>()
                    .unwrap_or_else(|| {
                        usage(&format!(
                            "--amplitudes: '{v}' is not a list of values in (0, 100] %"
                        ))
                    });
            }
            other => usage(&format!("unknown argument '{other}'")),
        }
    }
    let cases: Vec<_> = match &names {
        None => CASES.to_vec(),
        Some(n) => n
            .iter()
            .map(|s| {
                *blind::case(s).unwrap_or_else(|| {
                    usage(&format!(
                        "unknown case '{s}' (known: {})",
                        CASES.iter().map(|c| c.name).collect::<Vec<_>>().join(", ")
                    ))
                })
            })
            .collect(),
    };
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("blind_study: {}: {e}", out.display());
        std::process::exit(2);
    }
    println!(
        "blind study: {} cases, {} amplitudes x {} frequencies; output {}",
        cases.len(),
        grid.amplitudes_pct.len(),
        grid.points,
        out.display()
    );
    let t0 = std::time::Instant::now();
    let mut outcomes: Vec<Outcome> = vec![];
    for c in &cases {
        let dir = out.join(c.name.replace([' ', '%', '+'], "_"));
        match blind::run(c, &grid, &dir) {
            Ok(o) => {
                println!("{}", blind::line(&o));
                println!("    ranking: {}", blind::ranking_text(&o.diagnosis, 6));
                outcomes.push(o);
            }
            Err(e) => {
                eprintln!("blind_study: {}: {e}", c.name);
                std::process::exit(2);
            }
        }
        // The report so far, so an interrupted study leaves its results.
        write(&out, &outcomes, &grid);
    }
    println!(
        "verdicts against the truth:\n{}",
        blind::confusion_table(&outcomes)
    );
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    println!(
        "{passed} of {} cases pass; {:.0} s in all; {}",
        outcomes.len(),
        t0.elapsed().as_secs_f64(),
        out.join("blind_study.md").display()
    );
    if passed < outcomes.len() {
        std::process::exit(1);
    }
}

fn write(out: &std::path::Path, outcomes: &[Outcome], grid: &Grid) {
    let md = blind::markdown(outcomes, grid);
    let js = serde_json::to_string_pretty(&blind::to_json(outcomes)).expect("JSON");
    for (name, text) in [("blind_study.md", md), ("blind_study.json", js + "\n")] {
        if let Err(e) = std::fs::write(out.join(name), text) {
            eprintln!("blind_study: {}: {e}", out.join(name).display());
            std::process::exit(2);
        }
    }
}

fn usage(msg: &str) -> ! {
    eprintln!(
        "blind_study: {msg}\nusage: blind_study [--out DIR] [--cases NAME,NAME,...] [--reduced] [--amplitudes A,B,...]"
    );
    std::process::exit(2);
}
