//! Saved instance states of a [`crate::store::Store`] and their byte form.
//!
//! A [`Snapshot`] is what the store needs to continue bit for bit: the state-machine
//! state, the importer's parameter and input values, the input derivatives set before
//! the end of initialization, the experiment, and the model's own record.
//!
//! Byte format: [`crate::codec`]'s header (the model's magic and version, the GUID,
//! payload length, FNV-1a checksum), then the payload, field by field: mode (u8), dirty
//! (u8), start (f64), stop (u8 flag, f64), tolerance (u8 flag, f64), last successful time
//! (f64), parameters, inputs, the pending input derivatives (only if the model declares
//! `canInterpolateInputs`), then the model's record ([`Model::write_record`]).
//! Parameters are a u32 count of (value reference u32, value f64) pairs in XML order;
//! inputs and rates a u32 count of values in the XML order of the generated `Inputs`.
//! The helpers below ([`write_params`], [`read_params`], ...) are the ones a model's
//! record uses for its own copies, so every FMU writes them one way; so are the codecs of
//! the co-simulation core's records: [`write_held`] / [`read_held`] (inputs, rates, the
//! inputs' time t_inputs) and [`write_solver`] / [`read_solver`] (h_next, the five
//! counters as u64), each read validated as the model's own restore validates it.
//!
//! Reading is as strict as setting through the API: a legal mode, finite times in order
//! (start, last successful time, the record's time), every parameter finite and in its
//! declared range, every input finite and in its declared range, every rate finite, and
//! whatever the model's [`Model::read_record`] checks.

use md_types::{InputValues, ParameterValues, VarType, VariableTable};

use crate::codec::{self, Reader, Writer};
use crate::model::{Inputs, Model, Params};
use crate::slave::Experiment;
use crate::state_machine::State;

/// A saved instance state.
pub struct Snapshot<M: Model> {
    pub mode: State,
    pub dirty: bool,
    /// Input derivatives set before the end of initialization.
    pub pending_du: Inputs<M>,
    pub params: Params<M>,
    pub inputs: Inputs<M>,
    pub experiment: Experiment,
    pub last_successful_time: f64,
    pub model: M::Record,
}

// By hand, not derived: a derive would ask the model type itself to be Clone, Debug and
// PartialEq; the fields are.
impl<M: Model> Clone for Snapshot<M> {
    fn clone(&self) -> Self {
        Snapshot {
            model: self.model.clone(),
            ..*self
        }
    }
}

impl<M: Model> PartialEq for Snapshot<M> {
    fn eq(&self, o: &Self) -> bool {
        (self.mode, self.dirty, self.experiment) == (o.mode, o.dirty, o.experiment)
            && (self.pending_du, self.params, self.inputs) == (o.pending_du, o.params, o.inputs)
            && self.last_successful_time == o.last_successful_time
            && self.model == o.model
    }
}

impl<M: Model> std::fmt::Debug for Snapshot<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Snapshot")
            .field("mode", &self.mode)
            .field("dirty", &self.dirty)
            .field("pending_du", &self.pending_du)
            .field("params", &self.params)
            .field("inputs", &self.inputs)
            .field("experiment", &self.experiment)
            .field("last_successful_time", &self.last_successful_time)
            .field("model", &self.model)
            .finish()
    }
}

/// Parameters, in XML order.
pub fn write_params<P: ParameterValues>(w: &mut Writer, p: &P) {
    w.parameters(&p.values());
}

/// Inputs (or their rates), in XML order.
pub fn write_inputs<U: InputValues>(w: &mut Writer, u: &U) {
    w.values(&u.named().iter().map(|(_, v)| *v).collect::<Vec<_>>());
}

/// Parameters, each finite and within its declared range.
pub fn read_params<T: VariableTable>(r: &mut Reader) -> Result<T::Parameters, String> {
    let mut p = T::Parameters::default();
    let count = p.values().len();
    r.parameters(T::variables(), count, |def, v| match def.ty {
        VarType::Real => p.set_real(def.vr, v),
        _ => p.set_integer(def.vr, v as i32),
    })?;
    Ok(p)
}

/// Inputs, each finite and within its declared range, in XML order.
pub fn read_inputs<T: VariableTable>(r: &mut Reader) -> Result<T::Inputs, String> {
    let mut u = T::Inputs::default();
    let names: Vec<&str> = u.named().iter().map(|(n, _)| *n).collect();
    r.inputs(T::variables(), &names, |name, v| {
        u.set(name, v);
    })?;
    Ok(u)
}

/// Input derivatives: each finite (rates have no declared range).
pub fn read_rates<T: VariableTable>(r: &mut Reader, what: &str) -> Result<T::Inputs, String> {
    let mut u = <T::Inputs as InputValues>::ZERO;
    let n = r.u32(what)? as usize;
    if n != T::Inputs::COUNT {
        return Err(format!(
            "{n} {what} stored, the model has {}",
            T::Inputs::COUNT
        ));
    }
    for (name, _) in u.named() {
        u.set(name, r.finite(&format!("d{name}/dt"))?);
    }
    Ok(u)
}

/// The held inputs of a model record: values, rates, their time.
pub fn write_held<U: InputValues>(w: &mut Writer, h: &cosim::HeldRecord<U>) {
    write_inputs(w, &h.values);
    write_inputs(w, &h.rates);
    w.f64(h.t);
}

/// The held inputs of a record whose model time is `t_model`: values finite and in their
/// declared ranges, rates finite, and the inputs' time consistent with `t_model`
/// ([`cosim::HeldInputs::restore`], the check the model's restore makes); for a model
/// that does not interpolate its inputs (`canInterpolateInputs = false`) every rate zero
/// ([`cosim::HeldInputs::restore_held`]).
pub fn read_held<T: VariableTable>(
    r: &mut Reader,
    t_model: f64,
) -> Result<cosim::HeldRecord<T::Inputs>, String> {
    let values = read_inputs::<T>(r)?;
    let rates = read_rates::<T>(r, "input derivatives")?;
    let t = r.finite("t_inputs")?;
    let rec = cosim::HeldRecord { values, rates, t };
    if T::CAPABILITIES.can_interpolate_inputs {
        cosim::HeldInputs::restore(T::variables(), &rec, t_model)
    } else {
        cosim::HeldInputs::restore_held(T::variables(), &rec, t_model)
    }
    .map_err(|e| e.to_string())?;
    Ok(rec)
}

/// The solver record: h_next, then the counters in [`cosim::SolverRecord::COUNTERS`] order.
pub fn write_solver(w: &mut Writer, s: &cosim::SolverRecord) {
    w.f64(s.h_next);
    for c in s.counters() {
        w.u64(c);
    }
}

/// The solver record, validated (h_next finite and not negative).
pub fn read_solver(r: &mut Reader) -> Result<cosim::SolverRecord, String> {
    let h_next = r.finite("h_next")?;
    let mut c = [0; 5];
    for (v, name) in c.iter_mut().zip(cosim::SolverRecord::COUNTERS) {
        *v = r.u64(name)?;
    }
    cosim::SolverRecord::from_fields(h_next, c).map_err(|e| e.to_string())
}

/// A coupling monitor's watch of one port ([`cosim::monitor::PortWatch`]): the last
/// pressure and flow (f64), the steps seen (u32), the last pressure and flow changes
/// (2 x 2 WINDOW f64).
pub fn write_watch(w: &mut Writer, p: &cosim::monitor::PortWatch) {
    w.f64(p.p_last);
    w.f64(p.q_last);
    w.u32(p.filled);
    for x in p.dp.iter().chain(&p.dq) {
        w.f64(*x);
    }
}

/// A port's watch, validated ([`cosim::monitor::PortWatch::validate`]); `name` names the
/// port in the message.
pub fn read_watch(r: &mut Reader, name: &str) -> Result<cosim::monitor::PortWatch, String> {
    let mut w = cosim::monitor::PortWatch {
        p_last: r.finite(&format!("monitor p_{name}"))?,
        q_last: r.finite(&format!("monitor q_{name}"))?,
        filled: r.u32(&format!("monitor steps {name}"))?,
        ..Default::default()
    };
    for x in w.dp.iter_mut() {
        *x = r.finite(&format!("monitor dp_{name}"))?;
    }
    for x in w.dq.iter_mut() {
        *x = r.finite(&format!("monitor dq_{name}"))?;
    }
    w.validate(name)?;
    Ok(w)
}

fn interpolates<M: Model>() -> bool {
    M::Table::CAPABILITIES.can_interpolate_inputs
}

/// The serialized form of `s`.
pub fn serialize<M: Model>(s: &Snapshot<M>) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(1024));
    w.u8(codec::mode_code(s.mode));
    w.bool(s.dirty);
    w.f64(s.experiment.start);
    w.opt_f64(s.experiment.stop);
    w.opt_f64(s.experiment.tolerance);
    w.f64(s.last_successful_time);
    write_params(&mut w, &s.params);
    write_inputs(&mut w, &s.inputs);
    if interpolates::<M>() {
        write_inputs(&mut w, &s.pending_du);
    }
    M::write_record(&s.model, &mut w);
    codec::seal(M::STATE_MAGIC, M::STATE_VERSION, M::Table::GUID, &w.0)
}

/// Reads a serialized state; the error says what is wrong with the bytes or which field
/// is not acceptable.
pub fn deserialize<M: Model>(bytes: &[u8]) -> Result<Snapshot<M>, String> {
    let body = codec::open(
        bytes,
        M::STATE_MAGIC,
        M::STATE_VERSION,
        M::Table::GUID,
        M::Table::MODEL_IDENTIFIER,
    )?;
    let mut r = Reader::new(body);
    let mode = codec::mode_of(r.u8("mode")?)?;
    let dirty = r.bool("dirty")?;
    let start = r.finite("start time")?;
    let stop = r.opt_f64("stop time")?;
    let tolerance = r.opt_f64("tolerance")?;
    let experiment =
        Experiment::checked(tolerance, start, stop).map_err(|e| format!("experiment: {}", e.0))?;
    let last_successful_time = r.finite("last successful time")?;
    let params = read_params::<M::Table>(&mut r)?;
    let inputs = read_inputs::<M::Table>(&mut r)?;
    let pending_du = if interpolates::<M>() {
        read_rates::<M::Table>(&mut r, "pending input derivatives")?
    } else {
        <Inputs<M> as InputValues>::ZERO
    };
    let model = M::read_record(&mut r)?;
    r.finish()?;
    let s = Snapshot {
        mode,
        dirty,
        pending_du,
        params,
        inputs,
        experiment,
        last_successful_time,
        model,
    };
    check(&s)?;
    Ok(s)
}

/// The modes a state can be saved in: fmi2GetFMUstate is refused in Error, Fatal and
/// StartAndEnd, and this FMI layer never enters StepInProgress or StepCanceled (DoStep
/// never returns fmi2Pending).
pub const SAVED_MODES: [State; 7] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::StepFailed,
    State::Terminated,
    State::EventMode,
    State::ContinuousTimeMode,
];

/// What every state the store saves satisfies, checked alike by fmi2DeSerializeFMUstate
/// and fmi2SetFMUstate (so that the two agree): a mode a state can be saved in; while the
/// model is to be rebuilt (`dirty`, before the end of initialization) the last successful
/// time is the start time and the record's time does not matter (the model is built anew
/// at the start time before it is used); otherwise the record's time is the last
/// successful time, not before the start, and the record's own parameters (if it carries
/// them) are the store's.
pub fn check<M: Model>(s: &Snapshot<M>) -> Result<(), String> {
    if !SAVED_MODES.contains(&s.mode) {
        return Err(format!(
            "mode {:?} is not one a state can be saved in (one of {SAVED_MODES:?})",
            s.mode
        ));
    }
    let (start, last) = (s.experiment.start, s.last_successful_time);
    let t = M::record_time(&s.model);
    if s.dirty {
        if !matches!(s.mode, State::Instantiated | State::InitializationMode) {
            return Err(format!(
                "a model still to be built (dirty) in mode {:?}: only before the end of initialization",
                s.mode
            ));
        }
        if last != start || !t.is_finite() {
            return Err(format!(
                "times out of order: start {start} s, last successful {last} s, model {t} s (before initialization the last successful time is the start time)"
            ));
        }
        return Ok(());
    }
    if t < start || last != t {
        return Err(format!(
            "times out of order: start {start} s, last successful {last} s, model {t} s (the model is at the last successful time, not before the start)"
        ));
    }
    if let Some(p) = M::record_parameters(&s.model) {
        if p != s.params {
            let differ: Vec<String> = s
                .params
                .values()
                .into_iter()
                .zip(p.values())
                .filter(|(a, b)| a.1.to_bits() != b.1.to_bits())
                .map(|((vr, a), (_, b))| {
                    let name = M::Table::variables()
                        .iter()
                        .find(|d| d.vr == vr && d.causality == md_types::Causality::Parameter)
                        .map_or("?", |d| d.name);
                    format!("{name} (value reference {vr}): {a} in the store, {b} in the model")
                })
                .collect();
            return Err(format!(
                "the store's and the model's copies of the parameters differ: {}",
                differ.join("; ")
            ));
        }
    }
    Ok(())
}
