//! The leakage calibration of a data set (moved from the comparison report, which the
//! diagnosis shares it with): every leakage curve fitted, the first one's fit applied.

use servovalve::params::Parameters;
use servovalve_data::data::Dataset;
use servovalve_data::files::file_name;

use super::{FitOptions, LeakageFit};

/// The spool metering parameters calibrated on the data set's (first) leakage curve,
/// starting from `p` (as the paper does): the calibrated set, the parameters that changed,
/// and each leakage curve's fit. `p` itself when there is no curve or its fit fails.
#[allow(clippy::type_complexity)]
pub fn leakage_calibrated(
    ds: &Dataset,
    p: &Parameters,
    log: &(dyn Fn(&str) + Sync),
) -> Result<
    (
        Parameters,
        Vec<(String, f64)>,
        Vec<Result<LeakageFit, String>>,
    ),
    String,
> {
    let mut leak = vec![];
    for lc in &ds.leakage {
        log(&format!(
            "fitting leakage parameters to {}",
            file_name(&lc.file)
        ));
        let model = super::model_leakage(ds.supply_pressure_Pa, ds.tank_pressure_Pa);
        leak.push(
            super::fit_leakage(
                &model,
                p,
                &lc.positions(p.x_s_max),
                &lc.q_leak_m3s,
                &FitOptions::default(),
            )
            .map_err(|e| {
                format!(
                    "{}: leakage fit: {e}",
                    servovalve_data::files::shown_path(&lc.file)
                )
            }),
        );
    }
    let mut cal = *p;
    let mut calibrated = vec![];
    if let Some(Ok(fit)) = leak.first() {
        for name in &FitOptions::default().names {
            let vr = servovalve::variables::by_name(name)
                .map(|d| d.vr)
                .ok_or_else(|| format!("fitted parameter {name} is unknown"))?;
            let v = fit.parameters.get_real(vr).expect("a real parameter");
            if v != p.get_real(vr).expect("a real parameter") {
                cal.set_real(vr, v);
                calibrated.push((name.clone(), v));
            }
        }
        servovalve::params::check(&cal)
            .map_err(|e| format!("the leakage-calibrated parameters are not usable: {e}"))?;
    }
    Ok((cal, calibrated, leak))
}
