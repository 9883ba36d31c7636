//! Which coordinates are fitted, and whether the curve determines them.
//!
//! Laps that close together (x_10 and x_30 with -x_s, x_20 and x_40 with +x_s) limit the two
//! leakage paths alike, so they are fitted as their mean and half-difference: exchanging
//! ports A and B (`(x_10, x_20) <-> (x_30, x_40)`, both half-differences reversed) leaves
//! the blocked-port curve unchanged exactly, and reversing one half-difference alone changes
//! it only where all four edges are close to null. The mean is what the curve determines
//! best; the half-difference may be resolved, resolved only in size, or not at all.

use nalgebra::DMatrix;

use super::problem::{Coord, Scale};
use super::FitError;
use servovalve::params::Parameters;
use servovalve::variables::{by_name, Causality, VarType};

/// The lap pairs that close together.
pub(super) const PAIRS: [(&str, &str); 2] = [("x_10", "x_30"), ("x_20", "x_40")];

/// Half-difference magnitude (m) the multi-start begins with when the start has none: both
/// signs are tried, and a symmetric start (every lap equal) would leave the half-difference's
/// Jacobian column zero.
pub(super) const HALF_DIFFERENCE_START: f64 = 0.5e-6;

pub(super) fn is_lap(name: &str) -> bool {
    PAIRS.iter().any(|(a, b)| *a == name || *b == name)
}

fn real_parameter(name: &str) -> Result<u32, FitError> {
    by_name(name)
        .filter(|d| d.causality == Causality::Parameter && d.ty == VarType::Real)
        .map(|d| d.vr)
        .ok_or_else(|| FitError::BadInput(format!("'{name}' is not a real model parameter")))
}

/// The coordinates for the parameters `names` (in their order; a pair whose both members
/// are named becomes its mean, at the place of its first member, and its half-difference,
/// after every other coordinate: the fit holds later coordinates first).
pub(super) fn build(names: &[String], start: &Parameters) -> Result<Vec<Coord>, FitError> {
    let mut coords = vec![];
    let mut halves = vec![];
    let value = |vr: u32| start.get_real(vr).expect("a real parameter");
    for (i, name) in names.iter().enumerate() {
        if names[..i].contains(name) {
            return Err(FitError::BadInput(format!(
                "parameter {name} is named twice"
            )));
        }
        let vr = real_parameter(name)?;
        let v = value(vr);
        let pair = PAIRS.iter().find(|(a, b)| {
            (a == name || b == name) && names.iter().any(|n| n == a) && names.iter().any(|n| n == b)
        });
        match pair {
            Some((a, b)) if a == name => {
                let (va, vb) = (real_parameter(a)?, real_parameter(b)?);
                let (xa, xb) = (value(va), value(vb));
                let m = 0.5 * (xa + xb);
                coords.push(Coord {
                    label: format!("({a} + {b})/2"),
                    start: m,
                    scale: Scale::Linear(m.abs().max(1e-6)),
                    members: vec![(va, 1.0), (vb, 1.0)],
                    half_difference: false,
                });
                halves.push(Coord {
                    label: format!("({a} - {b})/2"),
                    start: 0.5 * (xa - xb),
                    scale: Scale::Linear(1e-6),
                    members: vec![(va, 1.0), (vb, -1.0)],
                    half_difference: true,
                });
            }
            Some(_) => {}
            None if is_lap(name) => coords.push(Coord {
                label: name.clone(),
                start: v,
                scale: Scale::Linear(v.abs().max(1e-6)),
                members: vec![(vr, 1.0)],
                half_difference: false,
            }),
            None if v > 0.0 => coords.push(Coord {
                label: name.clone(),
                start: v,
                scale: Scale::Log,
                members: vec![(vr, 1.0)],
                half_difference: false,
            }),
            None => {
                return Err(FitError::BadInput(format!(
                    "parameter {name} = {v} must be positive to be fitted on a log scale"
                )))
            }
        }
    }
    coords.extend(halves);
    Ok(coords)
}

/// The multi-start points (every coordinate's theta): zero, except each free
/// half-difference at `+-max(|start|, HALF_DIFFERENCE_START)`, every sign pattern.
pub(super) fn starts(coords: &[Coord], held: &[Option<f64>]) -> Vec<Vec<f64>> {
    let hs: Vec<usize> = (0..coords.len())
        .filter(|&i| coords[i].half_difference && held[i].is_none())
        .collect();
    (0..1usize << hs.len())
        .map(|pattern| {
            let mut t: Vec<f64> = held.iter().map(|h| h.unwrap_or(0.0)).collect();
            for (bit, &i) in hs.iter().enumerate() {
                let c = &coords[i];
                let sign = if pattern >> bit & 1 == 0 { 1.0 } else { -1.0 };
                t[i] = c.theta_of(sign * c.start.abs().max(HALF_DIFFERENCE_START));
            }
            t
        })
        .collect()
}

/// Index of the coordinate that loads the weakest singular direction of `j` most, with
/// the ratio of smallest to largest singular value.
pub(super) fn weakest(j: &DMatrix<f64>) -> (usize, f64) {
    // Bounded: nalgebra's plain svd() iterates without limit and never ends on some
    // non-finite or extreme matrices; one that does not converge counts as singular.
    let svd = j
        .iter()
        .all(|v| v.is_finite())
        .then(|| j.clone().try_svd(false, true, f64::EPSILON, 10_000))
        .flatten();
    let Some(svd) = svd else {
        return (j.ncols().saturating_sub(1), 0.0);
    };
    let v_t = svd.v_t.expect("requested");
    let (mut kmin, mut smin, mut smax) = (0, f64::INFINITY, 0.0f64);
    for (k, &s) in svd.singular_values.iter().enumerate() {
        smax = smax.max(s);
        if s < smin {
            smin = s;
            kmin = k;
        }
    }
    let row = v_t.row(kmin);
    // Ties (identical columns) go to the later coordinate: the earlier one is kept.
    let mut best = 0;
    for i in 0..row.len() {
        if row[i].abs() >= row[best].abs() - 1e-9 {
            best = i;
        }
    }
    (best, if smax > 0.0 { smin / smax } else { 0.0 })
}

/// The other column most aligned with column `k` of `j`, with the cosine of their angle.
pub(super) fn partner(j: &DMatrix<f64>, k: usize) -> Option<(usize, f64)> {
    let ck = j.column(k);
    (0..j.ncols())
        .filter(|&i| i != k)
        .map(|i| {
            let ci = j.column(i);
            let c = ck.dot(&ci) / (ck.norm() * ci.norm()).max(f64::MIN_POSITIVE);
            (i, c)
        })
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
}

/// Limits of what counts as determined.
pub(super) struct Limits {
    pub rel_sv_min: f64,
    pub max_correlation: f64,
    pub max_theta_sd: f64,
}

/// What to hold at the optimum, if anything: (index among the free columns, reason). A too
/// strong correlation holds the later member of the pair (coordinates are ordered by
/// importance); a singular Jacobian or a too large standard error holds the weakest
/// direction's coordinate. `cov` is `s^2 (J^T J)^-1`, or None when singular.
pub(super) fn undetermined(
    j: &DMatrix<f64>,
    cov: Option<&DMatrix<f64>>,
    labels: &[&str],
    half_difference: &[bool],
    lim: &Limits,
) -> Option<(usize, String)> {
    let (k, ratio) = weakest(j);
    if ratio < lim.rel_sv_min {
        return Some((
            k,
            format!("scaled Jacobian singular value ratio {ratio:.1e} at the optimum"),
        ));
    }
    let Some(c) = cov else {
        return Some((k, "J^T J is singular at the optimum".to_string()));
    };
    let np = labels.len();
    let sd: Vec<f64> = (0..np).map(|i| c[(i, i)].max(0.0).sqrt()).collect();
    let mut worst: Option<(f64, usize, usize)> = None;
    for a in 0..np {
        for b in a + 1..np {
            let rho = c[(a, b)] / (sd[a] * sd[b]);
            if rho.abs() > lim.max_correlation && worst.map_or(true, |w| rho.abs() > w.0.abs()) {
                worst = Some((rho, a, b));
            }
        }
    }
    if let Some((rho, a, b)) = worst {
        return Some((
            b,
            format!("correlation {rho:+.3} with {} at the optimum", labels[a]),
        ));
    }
    // A half-difference is never held for its standard error alone: holding it at the
    // start would bias the pair's mean with a narrow, wrong interval; its profile interval
    // says how little the curve knows of it.
    (0..np)
        .filter(|&i| !half_difference[i])
        .max_by(|&a, &b| sd[a].total_cmp(&sd[b]))
        .filter(|&i| sd[i] > lim.max_theta_sd)
        .map(|i| {
            (
                i,
                format!(
                    "standard error {:.2} in scaled units at the optimum (limit {})",
                    sd[i], lim.max_theta_sd
                ),
            )
        })
}
