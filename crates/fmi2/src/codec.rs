//! The checked byte form of saved FMU states, shared by the project's FMUs.
//!
//! Header, all numbers little-endian: 8 bytes magic (the FMU's own), format version (u32),
//! GUID length (u32) and GUID bytes, payload length (u64), FNV-1a 64 checksum of the
//! payload (u64), then the payload, which each FMU writes field by field with [`Writer`]
//! and reads back with [`Reader`] (f64 as its IEEE bit pattern, so the round trip is exact).
//! [`open`] checks size, magic, version, GUID, length and checksum; the FMU's reader checks
//! every field and [`Reader::finish`] refuses trailing bytes. A checksum only detects
//! accidents: a forged state with a valid checksum must still be validated field by field.

use crate::state_machine::State;
use crate::vars::{self, Causality, VarDef, VarType};

/// The states an FMU state can be saved in (the call table allows fmi2GetFMUstate
/// there), with their byte codes.
const MODES: [(State, u8); 8] = [
    (State::Instantiated, 1),
    (State::InitializationMode, 2),
    (State::StepComplete, 3),
    (State::StepFailed, 4),
    (State::StepCanceled, 5),
    (State::Terminated, 6),
    (State::EventMode, 7),
    (State::ContinuousTimeMode, 8),
];

/// The byte code of a state-machine state (0 for one a state is never saved in).
pub fn mode_code(mode: State) -> u8 {
    MODES
        .iter()
        .find(|(m, _)| *m == mode)
        .map_or(0, |(_, c)| *c)
}

/// The state-machine state of a byte code.
pub fn mode_of(code: u8) -> Result<State, String> {
    MODES
        .iter()
        .find(|(_, c)| *c == code)
        .map(|(m, _)| *m)
        .ok_or(format!("unknown mode code {code}"))
}

/// The FNV-1a 64-bit hash.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A payload being written.
#[derive(Default)]
pub struct Writer(pub Vec<u8>);

impl Writer {
    pub fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    pub fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    pub fn opt_f64(&mut self, v: Option<f64>) {
        match v {
            Some(x) => {
                self.u8(1);
                self.f64(x);
            }
            None => {
                self.u8(0);
                self.f64(0.0);
            }
        }
    }
}

impl Writer {
    /// Parameters: a u32 count of (value reference u32, value f64) pairs.
    pub fn parameters(&mut self, values: &[(u32, f64)]) {
        self.u32(values.len() as u32);
        for &(vr, v) in values {
            self.u32(vr);
            self.f64(v);
        }
    }
    /// Values in a fixed order (inputs, their rates): a u32 count and the values.
    pub fn values(&mut self, values: &[f64]) {
        self.u32(values.len() as u32);
        for &v in values {
            self.f64(v);
        }
    }
}

/// A payload being read; every read names the field it wanted when the bytes run out.
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Reader<'a> {
        Reader { bytes, pos: 0 }
    }
    pub fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.bytes.len());
        let Some(end) = end else {
            return Err(format!(
                "truncated: {what} needs {n} bytes at offset {}, {} left",
                self.pos,
                self.bytes.len() - self.pos
            ));
        };
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    pub fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    pub fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    pub fn u64(&mut self, what: &str) -> Result<u64, String> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    pub fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    /// A finite f64 (NaN and infinities are refused with the field's name).
    pub fn finite(&mut self, what: &str) -> Result<f64, String> {
        let x = self.f64(what)?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("{what} = {x} is not finite"))
        }
    }
    pub fn bool(&mut self, what: &str) -> Result<bool, String> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("{what}: {b} is not a boolean (0 or 1)")),
        }
    }
    pub fn opt_f64(&mut self, what: &str) -> Result<Option<f64>, String> {
        let flag = self.bool(what)?;
        let x = self.f64(what)?;
        Ok(flag.then_some(x))
    }
    /// Parameters as [`Writer::parameters`] wrote them, `count` of them: each must be a Real
    /// or Integer parameter of `table` (each value reference once), finite, within its declared range (an Integer one a
    /// whole number), and `store` must take it.
    pub fn parameters(
        &mut self,
        table: &[VarDef],
        count: usize,
        mut store: impl FnMut(&VarDef, f64) -> bool,
    ) -> Result<(), String> {
        let n = self.u32("parameter count")? as usize;
        if n != count {
            return Err(format!("{n} parameters stored, the model has {count}"));
        }
        let mut seen: Vec<u32> = Vec::with_capacity(n);
        for _ in 0..n {
            let vr = self.u32("parameter value reference")?;
            let v = self.f64("parameter value")?;
            // Each parameter once (n equals the model's count, so none is then missing).
            if seen.contains(&vr) {
                return Err(format!(
                    "value reference {vr} is stored twice in the parameter list"
                ));
            }
            seen.push(vr);
            let def = table
                .iter()
                .find(|d| {
                    d.vr == vr && d.causality == Causality::Parameter && d.ty != VarType::Boolean
                })
                .ok_or(format!(
                    "value reference {vr} is not a parameter of this model"
                ))?;
            match def.ty {
                VarType::Real => vars::check_real(def, v).map_err(|e| e.0)?,
                _ => {
                    if !(v.fract() == 0.0 && v.abs() <= i32::MAX as f64) {
                        return Err(format!("{} = {v} is not an integer", def.name));
                    }
                    vars::check_integer(def, v as i32).map_err(|e| e.0)?
                }
            }
            if !store(def, v) {
                return Err(format!("{} cannot be stored", def.name));
            }
        }
        Ok(())
    }

    /// Inputs as [`Writer::values`] wrote them, in the order of `names`: each finite and
    /// within its declared range in `table`.
    pub fn inputs(
        &mut self,
        table: &[VarDef],
        names: &[&str],
        mut store: impl FnMut(&str, f64),
    ) -> Result<(), String> {
        let n = self.u32("input count")? as usize;
        if n != names.len() {
            return Err(format!("{n} inputs stored, the model has {}", names.len()));
        }
        for &name in names {
            let v = self.finite(name)?;
            let def = table
                .iter()
                .find(|d| d.name == name)
                .ok_or(format!("{name} is not a variable of this model"))?;
            if let Some(why) = vars::out_of_range(def, v) {
                return Err(why);
            }
            store(name, v);
        }
        Ok(())
    }

    /// Refuses bytes left over after the last field.
    pub fn finish(self) -> Result<(), String> {
        if self.pos == self.bytes.len() {
            Ok(())
        } else {
            Err(format!(
                "{} unexpected bytes after the state",
                self.bytes.len() - self.pos
            ))
        }
    }
}

/// The full byte form: header then `payload`.
pub fn seal(magic: &[u8; 8], version: u32, guid: &str, payload: &[u8]) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(payload.len() + 40 + guid.len()));
    w.0.extend_from_slice(magic);
    w.u32(version);
    w.u32(guid.len() as u32);
    w.0.extend_from_slice(guid.as_bytes());
    w.u64(payload.len() as u64);
    w.u64(fnv1a64(payload));
    w.0.extend_from_slice(payload);
    w.0
}

/// Checks the header of `bytes` and returns the payload; the error says what is wrong.
pub fn open<'a>(
    bytes: &'a [u8],
    magic: &[u8; 8],
    version: u32,
    guid: &str,
    what: &str,
) -> Result<&'a [u8], String> {
    let mut r = Reader::new(bytes);
    if r.take(magic.len(), "magic")? != magic {
        return Err(format!("not a {what} FMU state (bad magic)"));
    }
    let v = r.u32("format version")?;
    if v != version {
        return Err(format!(
            "format version {v}, this FMU reads version {version}"
        ));
    }
    let guid_len = r.u32("GUID length")? as usize;
    let saved = r.take(guid_len, "GUID")?;
    if saved != guid.as_bytes() {
        return Err(format!(
            "saved by the FMU with GUID {}, this FMU is {guid}",
            String::from_utf8_lossy(saved)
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
    Ok(body)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 18, F4: a parameter list naming one value reference twice (and so missing
    /// another) is refused, naming it.
    #[test]
    fn a_parameter_list_with_a_duplicated_value_reference_is_refused() {
        use md_types::Variability;
        let def = |name: &'static str, vr: u32| VarDef {
            index: vr as usize,
            name,
            vr,
            ty: VarType::Real,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            unit: None,
            display_unit: None,
            start: None,
            min: Some(0.0),
            max: Some(10.0),
            description: "",
        };
        let table = [def("a", 1), def("b", 2)];
        let read = |pairs: &[(u32, f64)]| {
            let mut w = Writer(vec![]);
            w.parameters(pairs);
            let mut got = vec![];
            Reader::new(&w.0)
                .parameters(&table, 2, |d, v| {
                    got.push((d.vr, v));
                    true
                })
                .map(|_| got)
        };
        assert_eq!(read(&[(1, 1.0), (2, 2.0)]).unwrap(), [(1, 1.0), (2, 2.0)]);
        let e = read(&[(1, 1.0), (1, 2.0)]).unwrap_err();
        assert!(e.contains("value reference 1 is stored twice"), "{e}");
    }

    #[test]
    fn fnv1a64_matches_the_published_test_vectors() {
        // From the FNV reference (Fowler, Noll, Vo): "" and "a".
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn a_sealed_payload_opens_and_every_header_defect_is_named() {
        let b = seal(b"TESTST\0\0", 3, "{g}", b"payload");
        assert_eq!(
            open(&b, b"TESTST\0\0", 3, "{g}", "test").unwrap(),
            b"payload"
        );
        assert!(open(&b, b"OTHER\0\0\0", 3, "{g}", "test")
            .unwrap_err()
            .contains("magic"));
        assert!(open(&b, b"TESTST\0\0", 4, "{g}", "test")
            .unwrap_err()
            .contains("version"));
        assert!(open(&b, b"TESTST\0\0", 3, "{h}", "test")
            .unwrap_err()
            .contains("GUID"));
        assert!(open(&b[..b.len() - 1], b"TESTST\0\0", 3, "{g}", "test")
            .unwrap_err()
            .contains("truncated"));
        let mut c = b.clone();
        *c.last_mut().unwrap() ^= 1;
        assert!(open(&c, b"TESTST\0\0", 3, "{g}", "test")
            .unwrap_err()
            .contains("checksum"));
    }

    #[test]
    fn the_reader_refuses_non_finite_values_bad_booleans_and_trailing_bytes() {
        let mut w = Writer::default();
        w.f64(f64::NAN);
        w.u8(2);
        w.u8(0);
        let mut r = Reader::new(&w.0);
        assert!(r.finite("B_f").unwrap_err().contains("B_f"));
        assert!(r.bool("flag").is_err());
        assert!(r.finish().unwrap_err().contains("1 unexpected"));
    }
}
