//! One FMU instance in safe Rust: the [`Servovalve`] model, the values the importer has set,
//! and the experiment set-up, with every FMI rule that concerns a variable or a time
//! (the per-variable footnotes of the call table in `state_machine.rs`).
//!
//! Before initialization, parameters and inputs are only stored; the model is rebuilt from
//! them (checked with `params::check`, so an out-of-range value is reported with its name
//! and range) and put at its null equilibrium at the start time when the importer leaves
//! initialization mode, or reads an output or calculated parameter during it. After
//! initialization, inputs go to the model at once (the port flows follow the port
//! pressures directly) and only tunable parameters may change.
//!
//! No `unsafe` here: `exports.rs` turns the C arguments into slices before calling in.

use std::path::PathBuf;

use crate::state::Snapshot;
use crate::state_machine::State;
use servovalve::params::Parameters;
use servovalve::solver::StepReport;
use servovalve::valve::{Inputs, Outputs, Servovalve};
use servovalve::variables::{self, vr, Causality, VarDef, VarType, Variability, VARIABLES};

/// Relative tolerance within which `fmi2DoStep`'s current communication point must equal
/// the instance's time (scaled by the larger of the time and the step).
pub const TIME_MATCH_RTOL: f64 = 1e-12;

/// An error to report with `fmi2Error`; the text names what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct FmiError(pub String);

impl<E: std::fmt::Display> From<E> for FmiError {
    fn from(e: E) -> Self {
        FmiError(e.to_string())
    }
}

macro_rules! fail {
    ($($arg:tt)*) => { return Err(FmiError(format!($($arg)*))) };
}

/// What `fmi2SetupExperiment` said.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub stop: Option<f64>,
    pub tolerance: Option<f64>,
}

/// How a communication step ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// The step reached its end time.
    Complete(StepReport),
    /// The solver could not complete it (`fmi2Discard`); the model stays at `t`, its last
    /// accepted point.
    Discarded { t: f64, reason: String },
}

pub struct Instance {
    /// The parameters as set by the importer (the model's own once initialized).
    params: Parameters,
    /// The inputs as set by the importer (the model's own once initialized).
    inputs: Inputs,
    model: Servovalve,
    /// Parameters or inputs changed since the model was last rebuilt (before and during
    /// initialization only).
    dirty: bool,
    experiment: Experiment,
    last_successful_time: f64,
    resources: Option<PathBuf>,
}

impl Instance {
    /// A fresh instance: default parameters and inputs, start time 0.
    pub fn new(resources: Option<PathBuf>) -> Result<Instance, FmiError> {
        let params = Parameters::default();
        let model = Servovalve::new(params)?;
        let inputs = model.inputs();
        let experiment = Experiment {
            start: 0.0,
            stop: None,
            tolerance: None,
        };
        Ok(Instance {
            params,
            inputs,
            model,
            dirty: true,
            experiment,
            last_successful_time: 0.0,
            resources,
        })
    }

    pub fn resources(&self) -> Option<&PathBuf> {
        self.resources.as_ref()
    }

    pub fn time(&self) -> f64 {
        self.model.time()
    }

    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    pub fn model(&self) -> &Servovalve {
        &self.model
    }

    /// `fmi2SetupExperiment`. A defined tolerance becomes the solver's relative tolerance
    /// `rtol`, clamped into rtol's declared range; returns a warning text if it was clamped.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<Option<String>, FmiError> {
        if !start.is_finite() {
            fail!("startTime = {start} is not finite");
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                fail!("stopTime = {stop} must be finite and not before startTime = {start}");
            }
        }
        let mut note = None;
        if let Some(tol) = tolerance {
            let def = variables::by_name("rtol").expect("rtol is a parameter");
            let (min, max) = (def.min.unwrap_or(0.0), def.max.unwrap_or(f64::INFINITY));
            if !tol.is_finite() {
                fail!("tolerance = {tol} is not finite");
            }
            // The importer's tolerance is a wish: one outside what the solver accepts is
            // brought into range, with a warning.
            let used = tol.clamp(min, max);
            if used != tol {
                note = Some(format!("tolerance = {tol:e} is outside the solver's range [{min:e}, {max:e}]; using rtol = {used:e}"));
            }
            self.params.rtol = used;
        }
        self.experiment = Experiment {
            start,
            stop,
            tolerance,
        };
        self.last_successful_time = start;
        self.dirty = true;
        Ok(note)
    }

    /// Rebuilds the model from the stored parameters and inputs and puts it at its null
    /// equilibrium at the start time, if anything changed since the last time.
    fn rebuild(&mut self) -> Result<(), FmiError> {
        if self.dirty {
            let mut model = Servovalve::new(self.params)?;
            model.set_inputs(self.inputs)?;
            model.initialize(self.experiment.start);
            self.model = model;
            self.last_successful_time = self.experiment.start;
            self.dirty = false;
        }
        Ok(())
    }

    /// `fmi2EnterInitializationMode`. Nothing is checked yet: the importer may go on setting
    /// parameters in Initialization Mode, and a combination is judged only when it is
    /// complete (at fmi2ExitInitializationMode) or when a value that depends on it is read.
    pub fn enter_initialization(&mut self) -> Result<(), FmiError> {
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: checks the parameters, equilibrium at the start time.
    pub fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.rebuild()
    }

    /// The variable of type `ty` with value reference `r`, or an error naming `r`.
    fn lookup(ty: VarType, r: u32) -> Result<&'static VarDef, FmiError> {
        if let Some(def) = variables::find(ty, r) {
            return Ok(def);
        }
        match VARIABLES.iter().find(|v| v.vr == r) {
            Some(other) => fail!(
                "value reference {r} ({}) is of type {:?}, not {ty:?}",
                other.name,
                other.ty
            ),
            None => fail!("value reference {r} is not a {ty:?} variable of this FMU"),
        }
    }

    /// Whether `def` may be set in `state` (the call table's footnote (b)).
    fn check_settable(def: &VarDef, state: State) -> Result<(), FmiError> {
        let name = def.name;
        match def.causality {
            Causality::Input => Ok(()),
            Causality::Parameter => match state {
                State::Instantiated | State::InitializationMode => Ok(()),
                _ if def.variability == Variability::Tunable => Ok(()),
                _ => fail!("{name} (value reference {}) is a fixed parameter: it cannot be set after initialization (state {})", def.vr, state.name()),
            },
            Causality::Output => fail!("{name} (value reference {}) is an output: it cannot be set", def.vr),
            Causality::CalculatedParameter => fail!("{name} (value reference {}) is a calculated parameter: it cannot be set", def.vr),
            Causality::Local => fail!("{name} (value reference {}) is a local variable: it cannot be set", def.vr),
        }
    }

    /// Brings the model up to date for reading a value computed from the parameters (an
    /// output or a calculated parameter) during initialization; inputs and parameters are
    /// read as stored, so reading them back never judges a half-set parameter combination.
    /// In the other states the model is what it is (in StepFailed and Error, for diagnosis).
    fn prepare_read(&mut self, state: State, ty: VarType, vrs: &[u32]) -> Result<(), FmiError> {
        let computed = |r: &u32| {
            variables::find(ty, *r).is_some_and(|d| {
                matches!(
                    d.causality,
                    Causality::Output | Causality::CalculatedParameter
                )
            })
        };
        if state == State::InitializationMode && vrs.iter().any(computed) {
            self.rebuild()?;
        }
        Ok(())
    }

    pub fn get_real(&mut self, state: State, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        self.prepare_read(state, VarType::Real, vrs)?;
        let mut outputs: Option<Outputs> = None;
        for (r, slot) in vrs.iter().zip(out.iter_mut()) {
            let def = Self::lookup(VarType::Real, *r)?;
            *slot = match def.causality {
                Causality::Input => input(&self.inputs, *r),
                Causality::Parameter => self.params.get_real(*r),
                Causality::CalculatedParameter => self.model.derived().calculated(*r),
                Causality::Output => outputs.get_or_insert_with(|| self.model.outputs()).real(*r),
                Causality::Local => None,
            }
            .ok_or_else(|| {
                FmiError(format!(
                    "{} (value reference {r}) has no value in this FMU",
                    def.name
                ))
            })?;
        }
        Ok(())
    }

    pub fn get_integer(
        &mut self,
        state: State,
        vrs: &[u32],
        out: &mut [i32],
    ) -> Result<(), FmiError> {
        self.prepare_read(state, VarType::Integer, vrs)?;
        for (r, slot) in vrs.iter().zip(out.iter_mut()) {
            let def = Self::lookup(VarType::Integer, *r)?;
            *slot = self.params.get_integer(*r).ok_or_else(|| {
                FmiError(format!("{} (value reference {r}) has no value", def.name))
            })?;
        }
        Ok(())
    }

    pub fn get_boolean(
        &mut self,
        state: State,
        vrs: &[u32],
        out: &mut [bool],
    ) -> Result<(), FmiError> {
        self.prepare_read(state, VarType::Boolean, vrs)?;
        let outputs = self.model.outputs();
        for (r, slot) in vrs.iter().zip(out.iter_mut()) {
            let def = Self::lookup(VarType::Boolean, *r)?;
            *slot = outputs.boolean(*r).ok_or_else(|| {
                FmiError(format!("{} (value reference {r}) has no value", def.name))
            })?;
        }
        Ok(())
    }

    /// The FMU has no String variables: any value reference is an error.
    pub fn string_variable(&self, r: u32) -> FmiError {
        match VARIABLES.iter().find(|v| v.vr == r) {
            Some(other) => FmiError(format!(
                "value reference {r} ({}) is of type {:?}, not String",
                other.name, other.ty
            )),
            None => FmiError(format!(
                "value reference {r} is not a String variable of this FMU (it has none)"
            )),
        }
    }

    /// Sets Real inputs and parameters. Every value is checked first (known, settable now,
    /// finite); if one fails, none is stored.
    pub fn set_real(&mut self, state: State, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        let (mut params, mut inputs) = (self.params, self.inputs);
        for (r, v) in vrs.iter().zip(values) {
            let def = Self::lookup(VarType::Real, *r)?;
            Self::check_settable(def, state)?;
            if !v.is_finite() {
                fail!(
                    "{} (value reference {r}) = {v} is not finite; the value was not stored",
                    def.name
                );
            }
            if def.causality == Causality::Parameter {
                let (min, max) = (
                    def.min.unwrap_or(f64::NEG_INFINITY),
                    def.max.unwrap_or(f64::INFINITY),
                );
                if *v < min || *v > max {
                    fail!("parameter {} (value reference {r}) = {v:e} is outside its allowed range [{min:e}, {max:e}]; the value was not stored", def.name);
                }
            }
            let stored = match def.causality {
                Causality::Input => input_mut(&mut inputs, *r).map(|s| *s = *v).is_some(),
                _ => params.set_real(*r, *v),
            };
            if !stored {
                fail!("{} (value reference {r}) cannot be stored", def.name);
            }
        }
        self.commit(state, params, inputs)
    }

    /// Sets Integer parameters (drive_mode), checked as [`Instance::set_real`].
    pub fn set_integer(
        &mut self,
        state: State,
        vrs: &[u32],
        values: &[i32],
    ) -> Result<(), FmiError> {
        let mut params = self.params;
        for (r, v) in vrs.iter().zip(values) {
            let def = Self::lookup(VarType::Integer, *r)?;
            Self::check_settable(def, state)?;
            if !params.set_integer(*r, *v) {
                fail!("{} (value reference {r}) cannot be stored", def.name);
            }
        }
        self.commit(state, params, self.inputs)
    }

    /// The FMU has no Boolean inputs or parameters: the error names the variable.
    pub fn set_boolean(&mut self, state: State, vrs: &[u32]) -> Result<(), FmiError> {
        for r in vrs {
            let def = Self::lookup(VarType::Boolean, *r)?;
            Self::check_settable(def, state)?;
        }
        Ok(())
    }

    /// Stores checked values: before the end of initialization for the next rebuild,
    /// afterwards in the model (which checks the parameters again; on error nothing is
    /// stored).
    fn commit(&mut self, state: State, params: Parameters, inputs: Inputs) -> Result<(), FmiError> {
        match state {
            State::Instantiated | State::InitializationMode => {
                if params != self.params || inputs != self.inputs {
                    self.dirty = true;
                }
            }
            _ => {
                if params != self.params {
                    self.model.set_parameters(params)?;
                }
                if inputs != self.inputs {
                    self.model.set_inputs(inputs)?;
                }
            }
        }
        self.params = params;
        self.inputs = inputs;
        Ok(())
    }

    /// `fmi2DoStep`: from `t` (which must be the current time) to `t + h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, FmiError> {
        let now = self.model.time();
        if !t.is_finite() || !h.is_finite() {
            fail!("currentCommunicationPoint = {t} and communicationStepSize = {h} must be finite");
        }
        if h <= 0.0 {
            fail!("communicationStepSize = {h:e} must be positive");
        }
        if (t - now).abs() > TIME_MATCH_RTOL * now.abs().max(h) {
            fail!("currentCommunicationPoint = {t:?} s is not the instance's time {now:?} s");
        }
        let t_end = t + h;
        if t_end <= now {
            fail!("communicationStepSize = {h:e} s is too small to advance from t = {now:?} s");
        }
        if let Some(stop) = self.experiment.stop {
            if t_end > stop + TIME_MATCH_RTOL * stop.abs().max(h) {
                fail!("the step to t = {t_end:?} s goes past the stop time {stop:?} s");
            }
        }
        let before = self.model.save();
        match self.model.advance_to(t_end) {
            Ok(report) => {
                let o = self.model.outputs();
                if let Some(bad) = VARIABLES
                    .iter()
                    .filter(|v| v.causality == Causality::Output)
                    .find(|v| o.real(v.vr).is_some_and(|x| !x.is_finite()))
                {
                    // Back to the start of the step: the last point with finite outputs.
                    self.model.restore(&before)?;
                    self.last_successful_time = t;
                    return Ok(StepOutcome::Discarded {
                        t,
                        reason: format!("output {} is not finite at t = {t_end:?} s", bad.name),
                    });
                }
                self.last_successful_time = t_end;
                Ok(StepOutcome::Complete(report))
            }
            Err(servovalve::valve::ModelError::Solver(e)) => {
                self.last_successful_time = self.model.time();
                Ok(StepOutcome::Discarded {
                    t: self.model.time(),
                    reason: e.to_string(),
                })
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Everything needed to continue from here, with the state-machine state `mode`.
    pub fn snapshot(&self, mode: State) -> Snapshot {
        Snapshot {
            mode,
            dirty: self.dirty,
            params: self.params,
            inputs: self.inputs,
            experiment: self.experiment,
            last_successful_time: self.last_successful_time,
            model: self.model.save(),
        }
    }

    /// Restores a snapshot (on error nothing changes); returns its state-machine state.
    pub fn restore(&mut self, s: &Snapshot) -> Result<State, FmiError> {
        self.model.restore(&s.model)?;
        self.params = s.params;
        self.inputs = s.inputs;
        self.dirty = s.dirty;
        self.experiment = s.experiment;
        self.last_successful_time = s.last_successful_time;
        Ok(s.mode)
    }
}

fn input(u: &Inputs, r: u32) -> Option<f64> {
    let mut copy = *u;
    input_mut(&mut copy, r).map(|x| *x)
}

fn input_mut(u: &mut Inputs, r: u32) -> Option<&mut f64> {
    Some(match r {
        vr::u_cmd => &mut u.u_cmd,
        vr::i_in => &mut u.i_in,
        vr::p_S => &mut u.p_S,
        vr::p_T => &mut u.p_T,
        vr::p_A => &mut u.p_A,
        vr::p_B => &mut u.p_B,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_slots_follow_the_variable_names() {
        let mut u = Inputs::default();
        for (k, (name, _)) in Inputs::default().named().iter().enumerate() {
            let r = variables::by_name(name).unwrap().vr;
            *input_mut(&mut u, r).unwrap() = k as f64 + 0.5;
        }
        for (k, (name, x)) in u.named().iter().enumerate() {
            assert_eq!(*x, k as f64 + 0.5, "{name}");
            assert_eq!(input(&u, variables::by_name(name).unwrap().vr), Some(*x));
        }
    }
}
