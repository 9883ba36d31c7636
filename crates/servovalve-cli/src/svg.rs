//! Hand-written SVG line plots for the reports (no plotting dependency): one or more series
//! on linear or logarithmic x axes, with ticks, grid, labels and a legend.
//!
//! A notice (the "SYNTHETIC DATA" banner) gets a band of its own above the panels, so it
//! never overlaps a title; a legend entry shows what its series draws (a line, or a marker
//! circle for a series of markers). Grids have at most [`MAX_TICKS`] lines per axis.

use std::fmt::Write;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Markers,
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub color: &'static str,
    pub style: Style,
    pub points: Vec<(f64, f64)>,
}

/// A plot panel.
#[derive(Debug, Clone)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub series: Vec<Series>,
    /// Horizontal reference lines (value, label).
    pub h_lines: Vec<(f64, String)>,
}

const W: f64 = 640.0;
const H: f64 = 300.0;
const L: f64 = 70.0;
const R: f64 = 20.0;
const T: f64 = 30.0;
const B: f64 = 45.0;
/// Height of the notice band above the panels.
pub const BANNER: f64 = 24.0;
/// Most grid lines of one axis (a bound on the loops, whatever the data).
pub const MAX_TICKS: usize = 50;

fn nice_step(span: f64) -> f64 {
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag)
}

/// Renders panels stacked vertically into one SVG document.
pub fn render(panels: &[Plot], notice: Option<&str>) -> String {
    let mut s = String::new();
    let top = if notice.is_some() { BANNER } else { 0.0 };
    let total_h = top + H * panels.len() as f64;
    writeln!(s, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{total_h}" viewBox="0 0 {W} {total_h}" font-family="sans-serif" font-size="11">"#).unwrap();
    writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#).unwrap();
    if let Some(text) = notice {
        let text = text.replace('&', "&amp;").replace('<', "&lt;");
        writeln!(
            s,
            r##"<text x="6" y="{}" fill="#b00000" font-weight="bold" font-size="12">{text}</text>"##,
            BANNER - 8.0
        )
        .unwrap();
    }
    for (i, p) in panels.iter().enumerate() {
        panel(&mut s, p, top + i as f64 * H);
    }
    s.push_str("</svg>\n");
    s
}

fn panel(s: &mut String, p: &Plot, y0: f64) {
    let tx = |x: f64| if p.log_x { x.log10() } else { x };
    let pts = p
        .series
        .iter()
        .flat_map(|se| se.points.iter())
        .filter(|(x, y)| x.is_finite() && y.is_finite() && (!p.log_x || *x > 0.0));
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        x_lo = x_lo.min(tx(x));
        x_hi = x_hi.max(tx(x));
        y_lo = y_lo.min(y);
        y_hi = y_hi.max(y);
    }
    for (v, _) in &p.h_lines {
        y_lo = y_lo.min(*v);
        y_hi = y_hi.max(*v);
    }
    if !x_lo.is_finite() {
        (x_lo, x_hi, y_lo, y_hi) = (0.0, 1.0, 0.0, 1.0);
    }
    if x_hi - x_lo < 1e-12 {
        x_hi = x_lo + 1.0;
    }
    if y_hi - y_lo < 1e-12 * y_hi.abs().max(1e-300) {
        y_lo -= 0.5 * y_lo.abs().max(1e-300);
        y_hi += 0.5 * y_hi.abs().max(1e-300);
    }
    let ystep = nice_step(y_hi - y_lo);
    y_lo = (y_lo / ystep).floor() * ystep;
    y_hi = (y_hi / ystep).ceil() * ystep;
    let px = |x: f64| L + (tx(x) - x_lo) / (x_hi - x_lo) * (W - L - R);
    let py = |y: f64| y0 + T + (y_hi - y) / (y_hi - y_lo) * (H - T - B);
    writeln!(
        s,
        r##"<text x="{}" y="{}" text-anchor="middle" font-size="13">{}</text>"##,
        W / 2.0,
        y0 + 18.0,
        esc(&p.title)
    )
    .unwrap();
    writeln!(
        s,
        r##"<rect x="{L}" y="{}" width="{}" height="{}" fill="none" stroke="#444"/>"##,
        y0 + T,
        W - L - R,
        H - T - B
    )
    .unwrap();
    // y grid: the k-th line at y_lo + k ystep (a running sum could stall on huge values)
    for k in 0..MAX_TICKS {
        let y = y_lo + k as f64 * ystep;
        if y.is_nan() || y > y_hi + 1e-9 * ystep {
            break;
        }
        writeln!(s, r##"<line x1="{L}" x2="{0}" y1="{1:.1}" y2="{1:.1}" stroke="#ddd"/><text x="{2}" y="{3:.1}" text-anchor="end">{4}</text>"##, W - R, py(y), L - 4.0, py(y) + 4.0, fmt_tick(y)).unwrap();
    }
    // x grid: decades on a log axis, nice steps otherwise
    let ticks: Vec<f64> = if p.log_x {
        (x_lo.floor() as i32..=x_hi.ceil() as i32)
            .map(|d| 10f64.powi(d))
            .filter(|&v| v.log10() >= x_lo - 1e-9 && v.log10() <= x_hi + 1e-9)
            .take(MAX_TICKS)
            .collect()
    } else {
        let st = nice_step(x_hi - x_lo);
        let v0 = (x_lo / st).ceil() * st;
        (0..MAX_TICKS)
            .map(|k| v0 + k as f64 * st)
            .take_while(|v| *v <= x_hi + 1e-9 * st)
            .collect()
    };
    for x in ticks {
        writeln!(s, r##"<line x1="{0:.1}" x2="{0:.1}" y1="{1}" y2="{2}" stroke="#ddd"/><text x="{0:.1}" y="{3}" text-anchor="middle">{4}</text>"##, px(x), y0 + T, y0 + H - B, y0 + H - B + 14.0, fmt_tick(x)).unwrap();
    }
    writeln!(
        s,
        r##"<text x="{}" y="{}" text-anchor="middle">{}</text>"##,
        (L + W - R) / 2.0,
        y0 + H - 10.0,
        esc(&p.x_label)
    )
    .unwrap();
    writeln!(
        s,
        r##"<text x="14" y="{0}" text-anchor="middle" transform="rotate(-90 14 {0})">{1}</text>"##,
        y0 + (T + H - B) / 2.0,
        esc(&p.y_label)
    )
    .unwrap();
    for (v, label) in &p.h_lines {
        writeln!(s, r##"<line x1="{L}" x2="{0}" y1="{1:.1}" y2="{1:.1}" stroke="#999" stroke-dasharray="4 3"/><text x="{2}" y="{3:.1}" fill="#777">{4}</text>"##, W - R, py(*v), L + 4.0, py(*v) - 3.0, esc(label)).unwrap();
    }
    for (k, se) in p.series.iter().enumerate() {
        let good: Vec<(f64, f64)> = se
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!p.log_x || *x > 0.0))
            .collect();
        match se.style {
            Style::Line => {
                let d: Vec<String> = good
                    .iter()
                    .map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
                    .collect();
                writeln!(
                    s,
                    r##"<polyline fill="none" stroke="{}" stroke-width="1.6" points="{}"/>"##,
                    se.color,
                    d.join(" ")
                )
                .unwrap();
            }
            Style::Markers => {
                for &(x, y) in &good {
                    writeln!(
                        s,
                        r##"<circle cx="{:.1}" cy="{:.1}" r="2.5" fill="none" stroke="{}"/>"##,
                        px(x),
                        py(y),
                        se.color
                    )
                    .unwrap();
                }
            }
        }
        let ly = y0 + T + 12.0 + 13.0 * k as f64;
        let (sx, sy) = (W - R - 150.0, ly - 4.0);
        match se.style {
            Style::Line => writeln!(s, r##"<line class="swatch" x1="{sx}" x2="{}" y1="{sy:.1}" y2="{sy:.1}" stroke="{}" stroke-width="1.6"/>"##, sx + 10.0, se.color).unwrap(),
            Style::Markers => writeln!(s, r##"<circle class="swatch" cx="{}" cy="{sy:.1}" r="2.5" fill="none" stroke="{}"/>"##, sx + 5.0, se.color).unwrap(),
        }
        writeln!(
            s,
            r##"<text x="{}" y="{ly:.1}">{}</text>"##,
            W - R - 136.0,
            esc(&se.label)
        )
        .unwrap();
    }
}

fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e4 || v.abs() < 1e-2 {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
