//! Frequency-response estimators for sampled signals.
//!
//! - [`sine_fit`]: least-squares fit of `c + a cos(wt) + b sin(wt)` at a known frequency,
//!   over the samples given (pass an integer number of periods after the transient). The
//!   ratio of two such fits is the response at that frequency ([`sine_response`]).
//! - [`h1_estimate`]: the H1 estimator `H = S_uy / S_uu` with the coherence
//!   `|S_uy|^2 / (S_uu S_yy)`, from Welch-averaged cross spectra (Hann window, 50 % overlap,
//!   mean removed per segment), for sweeps, multisines and noise.
//! - [`fft`]: an in-place radix-2 FFT (segment lengths are powers of two).
//!
//! Both estimators agree on a stepped sine whose frequency sits on an FFT bin.

use std::f64::consts::PI;

/// A complex number (re, im), enough for spectra.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

#[allow(clippy::should_implement_trait)]
impl Complex {
    pub fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    pub fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }
    pub fn conj(self) -> Self {
        Complex::new(self.re, -self.im)
    }
    pub fn mul(self, o: Complex) -> Self {
        Complex::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    pub fn div(self, o: Complex) -> Self {
        let d = o.re * o.re + o.im * o.im;
        Complex::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    pub fn add(self, o: Complex) -> Self {
        Complex::new(self.re + o.re, self.im + o.im)
    }
    /// Gain in dB.
    pub fn db(self) -> f64 {
        20.0 * self.abs().log10()
    }
}

/// In-place radix-2 decimation-in-time FFT, `X_k = sum_n x_n exp(-2 pi i k n / N)`.
/// Panics if the length is not a power of two (a programming error, not a data error).
pub fn fft(x: &mut [Complex]) {
    let n = x.len();
    assert!(n.is_power_of_two(), "fft length {n} is not a power of two");
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            x.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let w = Complex::new((ang * k as f64).cos(), (ang * k as f64).sin());
                let a = x[start + k];
                let b = x[start + k + len / 2].mul(w);
                x[start + k] = a.add(b);
                x[start + k + len / 2] = Complex::new(a.re - b.re, a.im - b.im);
            }
        }
        len <<= 1;
    }
}

/// A fitted sinusoid `offset + amplitude sin(w t + phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineFit {
    pub amplitude: f64,
    /// Phase (rad) of the sine term.
    pub phase: f64,
    pub offset: f64,
    /// RMS of the residual.
    pub rms_residual: f64,
}

impl SineFit {
    /// The phasor `amplitude exp(i phase)`.
    pub fn phasor(&self) -> Complex {
        Complex::new(
            self.amplitude * self.phase.cos(),
            self.amplitude * self.phase.sin(),
        )
    }
}

/// Least-squares fit of `c + a cos(2 pi f t) + b sin(2 pi f t)` to the samples (normal
/// equations of the 3-parameter model, solved directly). `None` with fewer than 3 samples
/// or a singular system (samples too short to separate sine from cosine).
pub fn sine_fit(t: &[f64], y: &[f64], frequency_hz: f64) -> Option<SineFit> {
    if t.len() < 3 || t.len() != y.len() {
        return None;
    }
    let w = 2.0 * PI * frequency_hz;
    let mut m = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for (&tk, &yk) in t.iter().zip(y) {
        let phi = [1.0, (w * tk).cos(), (w * tk).sin()];
        for i in 0..3 {
            r[i] += phi[i] * yk;
            for j in 0..3 {
                m[i][j] += phi[i] * phi[j];
            }
        }
    }
    let c = solve3(m, r)?;
    let (off, a, b) = (c[0], c[1], c[2]);
    let ss: f64 = t
        .iter()
        .zip(y)
        .map(|(&tk, &yk)| (yk - off - a * (w * tk).cos() - b * (w * tk).sin()).powi(2))
        .sum();
    // a cos + b sin = A sin(wt + phi) with A cos(phi) = b, A sin(phi) = a.
    Some(SineFit {
        amplitude: a.hypot(b),
        phase: a.atan2(b),
        offset: off,
        rms_residual: (ss / t.len() as f64).sqrt(),
    })
}

fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    let scale = m.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
    for c in 0..3 {
        let p = (c..3).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[p][c].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap(c, p);
        r.swap(c, p);
        for i in c + 1..3 {
            let f = m[i][c] / m[c][c];
            for j in c..3 {
                m[i][j] -= f * m[c][j];
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = [0.0; 3];
    for i in (0..3).rev() {
        x[i] = (r[i] - (i + 1..3).map(|j| m[i][j] * x[j]).sum::<f64>()) / m[i][i];
    }
    Some(x)
}

/// The response `Y/U` at `frequency_hz` from sine fits of input and output.
pub fn sine_response(t: &[f64], u: &[f64], y: &[f64], frequency_hz: f64) -> Option<Complex> {
    let fu = sine_fit(t, u, frequency_hz)?;
    let fy = sine_fit(t, y, frequency_hz)?;
    if fu.amplitude == 0.0 {
        return None;
    }
    Some(fy.phasor().div(fu.phasor()))
}

/// An H1 estimate on the FFT bins of one segment length.
#[derive(Debug, Clone, PartialEq)]
pub struct H1Estimate {
    /// Bin frequencies (Hz), from 0 to the Nyquist frequency.
    pub frequency_hz: Vec<f64>,
    pub h: Vec<Complex>,
    pub coherence: Vec<f64>,
    /// Input auto-spectrum (unnormalised), to find the excited bins.
    pub s_uu: Vec<f64>,
    pub segments: usize,
}

/// Welch H1 estimate of `y/u` sampled at `fs` (Hz), segments of `nperseg` samples (a power
/// of two, at most the signal length), Hann window, 50 % overlap.
pub fn h1_estimate(u: &[f64], y: &[f64], fs: f64, nperseg: usize) -> Result<H1Estimate, String> {
    if u.len() != y.len() {
        return Err(format!(
            "input and output lengths differ ({} and {})",
            u.len(),
            y.len()
        ));
    }
    if !nperseg.is_power_of_two() || nperseg < 8 || nperseg > u.len() {
        return Err(format!(
            "segment length {nperseg} must be a power of two from 8 to the signal length {}",
            u.len()
        ));
    }
    let win: Vec<f64> = (0..nperseg)
        .map(|n| 0.5 - 0.5 * (2.0 * PI * n as f64 / nperseg as f64).cos())
        .collect();
    let nb = nperseg / 2 + 1;
    let (mut suu, mut syy, mut suy) = (vec![0.0; nb], vec![0.0; nb], vec![Complex::default(); nb]);
    let hop = nperseg / 2;
    let mut segments = 0;
    let mut start = 0;
    while start + nperseg <= u.len() {
        let seg = |s: &[f64]| {
            let mean = s.iter().sum::<f64>() / s.len() as f64;
            let mut v: Vec<Complex> = s
                .iter()
                .zip(&win)
                .map(|(x, w)| Complex::new((x - mean) * w, 0.0))
                .collect();
            fft(&mut v);
            v
        };
        let (fu, fy) = (
            seg(&u[start..start + nperseg]),
            seg(&y[start..start + nperseg]),
        );
        for k in 0..nb {
            suu[k] += fu[k].abs().powi(2);
            syy[k] += fy[k].abs().powi(2);
            suy[k] = suy[k].add(fu[k].conj().mul(fy[k]));
        }
        segments += 1;
        start += hop;
    }
    let h = (0..nb)
        .map(|k| {
            if suu[k] > 0.0 {
                suy[k].div(Complex::new(suu[k], 0.0))
            } else {
                Complex::default()
            }
        })
        .collect();
    let coherence = (0..nb)
        .map(|k| {
            if suu[k] > 0.0 && syy[k] > 0.0 {
                suy[k].abs().powi(2) / (suu[k] * syy[k])
            } else {
                0.0
            }
        })
        .collect();
    let frequency_hz = (0..nb).map(|k| k as f64 * fs / nperseg as f64).collect();
    Ok(H1Estimate {
        frequency_hz,
        h,
        coherence,
        s_uu: suu,
        segments,
    })
}

/// An H1 estimate at one frequency, with its coherence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct H1Point {
    pub h: Complex,
    pub coherence: f64,
    /// Number of (non-overlapping) segments averaged.
    pub segments: usize,
}

/// H1 estimate of `y/u` at exactly `frequency_hz`, for a stepped sine sampled at `fs`:
/// the record is cut into `segments` non-overlapping pieces of a whole number of periods
/// each (rectangular window, no leakage), the DFT of each piece is taken at the test
/// frequency, and `H1 = sum(conj(U) Y) / sum(|U|^2)`, coherence
/// `|sum(conj(U) Y)|^2 / (sum |U|^2 sum |Y|^2)`. With one segment the coherence is 1 by
/// construction; at least 8 are needed for it to mean anything, and fewer is an error.
pub fn h1_at_frequency(
    u: &[f64],
    y: &[f64],
    fs: f64,
    frequency_hz: f64,
    segments: usize,
) -> Result<H1Point, String> {
    if u.len() != y.len() {
        return Err(format!(
            "input and output lengths differ ({} and {})",
            u.len(),
            y.len()
        ));
    }
    if segments < 8 {
        return Err(format!(
            "{segments} segments: at least 8 are needed for a meaningful coherence"
        ));
    }
    let per_period = fs / frequency_hz;
    let periods = (u.len() as f64 / per_period).floor() as usize;
    let per_segment = periods / segments;
    if per_segment == 0 {
        return Err(format!(
            "{periods} periods cannot make {segments} segments of whole periods"
        ));
    }
    let len = (per_segment as f64 * per_period).round() as usize;
    let w = 2.0 * PI * frequency_hz / fs;
    let dft = |x: &[f64]| {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        x.iter()
            .enumerate()
            .fold(Complex::default(), |acc, (n, v)| {
                acc.add(Complex::new(
                    (v - mean) * (w * n as f64).cos(),
                    -(v - mean) * (w * n as f64).sin(),
                ))
            })
    };
    let (mut suu, mut syy, mut suy) = (0.0, 0.0, Complex::default());
    for k in 0..segments {
        let (a, b) = (k * len, (k + 1) * len);
        let (fu, fy) = (dft(&u[a..b]), dft(&y[a..b]));
        suu += fu.abs().powi(2);
        syy += fy.abs().powi(2);
        suy = suy.add(fu.conj().mul(fy));
    }
    if suu <= 0.0 || syy <= 0.0 {
        return Err("no signal at the test frequency".into());
    }
    Ok(H1Point {
        h: suy.div(Complex::new(suu, 0.0)),
        coherence: suy.abs().powi(2) / (suu * syy),
        segments,
    })
}

/// Unwraps a phase sequence (deg) so that no step exceeds 180 deg: the fewest whole turns
/// are added to each value, in one operation (a loop of single turns would never end on a
/// huge value, where adding 360 changes nothing).
pub fn unwrap_deg(phase: &mut [f64]) {
    for k in 1..phase.len() {
        let d = phase[k] - phase[k - 1];
        if d > 180.0 {
            phase[k] -= 360.0 * ((d - 180.0) / 360.0).ceil();
        } else if d < -180.0 {
            phase[k] += 360.0 * ((-180.0 - d) / 360.0).ceil();
        }
    }
}

/// The first frequency at which `values` is at or below `level`: the interpolated crossing
/// (linear in log frequency) where it falls through it between two points, the first
/// frequency itself when the response is already at or below the level there (the
/// crossing is then at or below the lowest tested frequency); None if it never reaches the
/// level within the tested band (the crossing is above the highest frequency).
pub fn first_crossing(freq: &[f64], values: &[f64], level: f64) -> Option<f64> {
    if freq.is_empty() || values.is_empty() {
        return None;
    }
    if values[0] <= level {
        return Some(freq[0]);
    }
    for k in 1..freq.len().min(values.len()) {
        let (a, b) = (values[k - 1] - level, values[k] - level);
        if a > 0.0 && b == 0.0 {
            return Some(freq[k]);
        }
        if a > 0.0 && b < 0.0 {
            let s = a / (a - b);
            let (la, lb) = (freq[k - 1].ln(), freq[k].ln());
            return Some((la + s * (lb - la)).exp());
        }
    }
    None
}

/// Simulated minus measured phase, wrapped to (-180, 180].
pub fn phase_error(sim: f64, meas: f64) -> f64 {
    let mut d = (sim - meas) % 360.0;
    if d > 180.0 {
        d -= 360.0;
    }
    if d <= -180.0 {
        d += 360.0;
    }
    d
}
