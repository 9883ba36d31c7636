//! `system-reference SPEC.json OUT.csv`: the monolithic reference of a system description
//! (see `hydraulic_system::spec`), sampled every `dt_out`, as CSV with a header row
//! (SI units). One error line and exit status 1 on a bad description or a failed run.

use std::process::ExitCode;

use hydraulic_system::{simulate, Sample, Spec};

fn run(args: &[String]) -> Result<String, String> {
    let [spec_path, out_path] = args else {
        return Err("usage: system-reference SPEC.json OUT.csv".into());
    };
    let text = std::fs::read_to_string(spec_path).map_err(|e| format!("{spec_path}: {e}"))?;
    let spec = Spec::from_json(&text).map_err(|e| format!("{spec_path}: {e}"))?;
    let started = std::time::Instant::now();
    let run = simulate(&spec).map_err(|e| e.to_string())?;
    let mut csv = Sample::COLUMNS.join(",") + "\n";
    for s in &run.samples {
        let row: Vec<String> = s.row().iter().map(|v| format!("{v:e}")).collect();
        csv += &row.join(",");
        csv.push('\n');
    }
    let tmp = format!("{out_path}.partial");
    std::fs::write(&tmp, csv)
        .and_then(|_| std::fs::rename(&tmp, out_path))
        .map_err(|e| format!("{out_path}: {e}"))?;
    let s = run.stats;
    Ok(format!(
        "system-reference: {} samples to t = {} s in {:.2} s ({} steps, {} rejected, {} rhs) -> {out_path}",
        run.samples.len(),
        spec.stop,
        started.elapsed().as_secs_f64(),
        s.steps,
        s.rejected,
        s.rhs_evals
    ))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(msg) => {
            eprintln!("{msg}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("system-reference: {e}");
            ExitCode::FAILURE
        }
    }
}
