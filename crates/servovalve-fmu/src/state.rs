//! Saved instance states (`fmi2GetFMUstate` / `fmi2SetFMUstate`) and their byte form
//! (`fmi2SerializeFMUstate` / `fmi2DeSerializeFMUstate`).
//!
//! A [`Snapshot`] holds everything an instance needs to continue bit for bit: the
//! state-machine state, the importer's parameter and input values, the experiment set-up,
//! and the model's [`StateRecord`].
//!
//! Byte format, version 1, all numbers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `SVFMUST\0` |
//! | 4 | format version (u32) |
//! | 4 + n | GUID length (u32) and GUID bytes (UTF-8) |
//! | 8 | payload length (u64) |
//! | 8 | FNV-1a 64 checksum of the payload |
//! | ... | payload |
//!
//! Payload, field by field (f64 as its IEEE bit pattern, so the round trip is exact):
//! mode (u8), dirty (u8), start (f64), stop (u8 flag, f64), tolerance (u8 flag, f64),
//! last successful time (f64), parameters, inputs, then the model record: t, x (u32 count
//! and values), inputs, parameters, energy_audit (u8), h_next, the five solver counters
//! (u64). Parameters are a u32 count of (value reference u32, value f64) pairs, in XML
//! order; inputs the six values of `Inputs::named`. Reading checks size, magic, version,
//! GUID, length and checksum, then every field, and refuses trailing bytes.

use crate::state_machine::State;
use servovalve::params::Parameters;
use servovalve::solver::{SolverStats, N_MAX};
use servovalve::valve::{Inputs, StateRecord};
use servovalve::variables::GUID;

use crate::instance::Experiment;

const MAGIC: &[u8; 8] = b"SVFMUST\0";
pub const FORMAT_VERSION: u32 = 1;

/// A saved instance state.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub mode: State,
    pub dirty: bool,
    pub params: Parameters,
    pub inputs: Inputs,
    pub experiment: Experiment,
    pub last_successful_time: f64,
    pub model: StateRecord,
}

/// The states a snapshot can be taken in (the call table allows fmi2GetFMUstate there),
/// with their byte codes.
const MODES: [(State, u8); 6] = [
    (State::Instantiated, 1),
    (State::InitializationMode, 2),
    (State::StepComplete, 3),
    (State::StepFailed, 4),
    (State::StepCanceled, 5),
    (State::Terminated, 6),
];

/// FNV-1a, 64 bit.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, v: u8) {
        self.0.push(v)
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes())
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes())
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits())
    }
    fn opt_f64(&mut self, v: Option<f64>) {
        self.u8(v.is_some() as u8);
        self.f64(v.unwrap_or(0.0));
    }
    fn params(&mut self, p: &Parameters) {
        let values = p.values();
        self.u32(values.len() as u32);
        for (vr, v) in values {
            self.u32(vr);
            self.f64(v);
        }
    }
    fn inputs(&mut self, u: &Inputs) {
        for (_, v) in u.named() {
            self.f64(v);
        }
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if self.bytes.len() - self.pos < n {
            return Err(format!(
                "truncated: {what} needs {n} bytes at offset {}, {} left",
                self.pos,
                self.bytes.len() - self.pos
            ));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn bool(&mut self, what: &str) -> Result<bool, String> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("{what}: {b} is not a boolean")),
        }
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().unwrap()))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().unwrap()))
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    fn opt_f64(&mut self, what: &str) -> Result<Option<f64>, String> {
        let some = self.bool(what)?;
        let v = self.f64(what)?;
        Ok(some.then_some(v))
    }
    fn params(&mut self) -> Result<Parameters, String> {
        let mut p = Parameters::default();
        let n = self.u32("parameter count")? as usize;
        if n != p.values().len() {
            return Err(format!(
                "{n} parameters stored, the model has {}",
                p.values().len()
            ));
        }
        for _ in 0..n {
            let vr = self.u32("parameter value reference")?;
            let v = self.f64("parameter value")?;
            let stored = p.set_real(vr, v)
                || (v.fract() == 0.0 && v.abs() <= i32::MAX as f64 && p.set_integer(vr, v as i32));
            if !stored {
                return Err(format!(
                    "value reference {vr} = {v} is not a parameter of this model"
                ));
            }
        }
        Ok(p)
    }
    fn inputs(&mut self) -> Result<Inputs, String> {
        Ok(Inputs {
            u_cmd: self.f64("u_cmd")?,
            i_in: self.f64("i_in")?,
            p_S: self.f64("p_S")?,
            p_T: self.f64("p_T")?,
            p_A: self.f64("p_A")?,
            p_B: self.f64("p_B")?,
        })
    }
}

fn payload(s: &Snapshot) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(1024));
    let mode = MODES
        .iter()
        .find(|(m, _)| *m == s.mode)
        .map(|(_, c)| *c)
        .expect("snapshots are only taken in a table state");
    w.u8(mode);
    w.u8(s.dirty as u8);
    w.f64(s.experiment.start);
    w.opt_f64(s.experiment.stop);
    w.opt_f64(s.experiment.tolerance);
    w.f64(s.last_successful_time);
    w.params(&s.params);
    w.inputs(&s.inputs);
    let r = &s.model;
    w.f64(r.t);
    w.u32(r.x.len() as u32);
    for v in r.x {
        w.f64(v);
    }
    w.inputs(&r.inputs);
    w.params(&r.parameters);
    w.u8(r.energy_audit as u8);
    w.f64(r.h_next);
    for c in [
        r.stats.steps,
        r.stats.rejected,
        r.stats.rhs_evals,
        r.stats.jac_evals,
        r.stats.lu_decomps,
    ] {
        w.u64(c);
    }
    w.0
}

/// The serialized form of `s`.
pub fn serialize(s: &Snapshot) -> Vec<u8> {
    let body = payload(s);
    let mut w = Writer(Vec::with_capacity(body.len() + 64));
    w.0.extend_from_slice(MAGIC);
    w.u32(FORMAT_VERSION);
    w.u32(GUID.len() as u32);
    w.0.extend_from_slice(GUID.as_bytes());
    w.u64(body.len() as u64);
    w.u64(fnv1a64(&body));
    w.0.extend_from_slice(&body);
    w.0
}

/// Reads a serialized state; the error says what is wrong with the bytes.
pub fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
    let mut r = Reader { bytes, pos: 0 };
    if r.take(MAGIC.len(), "magic")? != MAGIC {
        return Err("not a servovalve FMU state (bad magic)".into());
    }
    let version = r.u32("format version")?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "format version {version}, this FMU reads version {FORMAT_VERSION}"
        ));
    }
    let guid_len = r.u32("GUID length")? as usize;
    let guid = r.take(guid_len, "GUID")?;
    if guid != GUID.as_bytes() {
        return Err(format!(
            "saved by the FMU with GUID {}, this FMU is {GUID}",
            String::from_utf8_lossy(guid)
        ));
    }
    let len = r.u64("payload length")?;
    let sum = r.u64("checksum")?;
    let left = (bytes.len() - r.pos) as u64;
    if len != left {
        return Err(format!(
            "payload length {len} bytes, but {left} bytes follow the header (truncated or padded)"
        ));
    }
    let body = &bytes[r.pos..];
    if fnv1a64(body) != sum {
        return Err("checksum mismatch: the state is corrupted".into());
    }
    let mut r = Reader {
        bytes: body,
        pos: 0,
    };
    let code = r.u8("mode")?;
    let mode = MODES
        .iter()
        .find(|(_, c)| *c == code)
        .map(|(m, _)| *m)
        .ok_or(format!("unknown mode code {code}"))?;
    let dirty = r.bool("dirty")?;
    let experiment = Experiment {
        start: r.f64("start time")?,
        stop: r.opt_f64("stop time")?,
        tolerance: r.opt_f64("tolerance")?,
    };
    let last_successful_time = r.f64("last successful time")?;
    let params = r.params()?;
    let inputs = r.inputs()?;
    let t = r.f64("t")?;
    let n = r.u32("state count")? as usize;
    if n != N_MAX {
        return Err(format!("{n} states stored, the model has {N_MAX}"));
    }
    let mut x = [0.0; N_MAX];
    for v in x.iter_mut() {
        *v = r.f64("state")?;
    }
    let rec_inputs = r.inputs()?;
    let parameters = r.params()?;
    let energy_audit = r.bool("energy_audit")?;
    let h_next = r.f64("h_next")?;
    let stats = SolverStats {
        steps: r.u64("steps")?,
        rejected: r.u64("rejected")?,
        rhs_evals: r.u64("rhs_evals")?,
        jac_evals: r.u64("jac_evals")?,
        lu_decomps: r.u64("lu_decomps")?,
    };
    if r.pos != body.len() {
        return Err(format!(
            "{} unexpected bytes after the state",
            body.len() - r.pos
        ));
    }
    let model = StateRecord {
        t,
        x,
        inputs: rec_inputs,
        parameters,
        energy_audit,
        h_next,
        stats,
    };
    Ok(Snapshot {
        mode,
        dirty,
        params,
        inputs,
        experiment,
        last_successful_time,
        model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Snapshot {
        let params = Parameters {
            drive_mode: 1,
            B_s: 1.25,
            ..Parameters::default()
        };
        let mut x = [0.0; N_MAX];
        x[3] = -1.0e-300;
        x[5] = f64::MIN_POSITIVE;
        Snapshot {
            mode: State::StepComplete,
            dirty: false,
            params,
            inputs: Inputs {
                u_cmd: 1.5,
                ..Inputs::default()
            },
            experiment: Experiment {
                start: 0.1,
                stop: Some(2.0),
                tolerance: None,
            },
            last_successful_time: 0.3,
            model: StateRecord {
                t: 0.3,
                x,
                inputs: Inputs::default(),
                parameters: params,
                energy_audit: true,
                h_next: 1e-7,
                stats: SolverStats {
                    steps: 1,
                    rejected: 2,
                    rhs_evals: 3,
                    jac_evals: 4,
                    lu_decomps: 5,
                },
            },
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let s = sample();
        assert_eq!(deserialize(&serialize(&s)).unwrap(), s);
    }

    #[test]
    fn every_corruption_is_refused() {
        let good = serialize(&sample());
        let mut bad = good.clone();
        let last = bad.len() - 1;
        bad[last] ^= 1;
        assert!(deserialize(&bad).unwrap_err().contains("checksum"));
        assert!(deserialize(&good[..good.len() - 3])
            .unwrap_err()
            .contains("truncated"));
        assert!(deserialize(&good[..10]).unwrap_err().contains("truncated"));
        let mut bad = good.clone();
        bad[8] = 9;
        assert!(deserialize(&bad).unwrap_err().contains("version"));
        let mut bad = good.clone();
        bad[17] ^= 0x20;
        assert!(deserialize(&bad).unwrap_err().contains("GUID"));
        assert!(deserialize(b"definitely not a state")
            .unwrap_err()
            .contains("magic"));
    }
}
