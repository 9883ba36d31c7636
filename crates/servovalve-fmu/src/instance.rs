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
//! Inputs outside their declared range (modelDescription.xml's min/max) are **clamped**
//! into it: the model runs on the clamped value, `fmi2GetReal` reads it back, and the
//! call returns `fmi2Warning` with a message naming the input, the value given and the
//! range (a non-finite value is an error and nothing is stored). So no input, however
//! absurd, reaches the equations outside the range the model is declared for, and no output
//! can become non-finite through direct feed-through. Parameters outside their range are
//! errors (nothing stored), for Real and Integer parameters alike, at the call.
//!
//! No `unsafe` here: the FMI layer (crate fmi2) turns the C arguments into slices before
//! calling in.
#![forbid(unsafe_code)]

use std::path::PathBuf;

use fmi2::{vars, Done, Experiment, FmiError, Slave, State};
use servovalve::params::Parameters;
use servovalve::solver::StepReport;
use servovalve::valve::{Inputs, Outputs, Servovalve};
use servovalve::variables::{self, Causality, VarDef, VarType, VARIABLES};

use crate::state::{self, Snapshot};

/// Relative tolerance within which `fmi2DoStep`'s current communication point must equal
/// the instance's time (relative to the larger magnitude of the two times, never to the
/// step size, so a wrong time is refused whatever the step).
pub const TIME_MATCH_RTOL: f64 = 1e-12;

macro_rules! fail {
    ($($arg:tt)*) => { return Err(FmiError(format!($($arg)*))) };
}

/// The last step's solver report, for the logSolver line.
type LastStep = Option<StepReport>;

pub struct Instance {
    /// The parameters as set by the importer (the model's own once initialized).
    params: Parameters,
    /// The inputs as set by the importer (the model's own once initialized).
    inputs: Inputs,
    model: Servovalve,
    /// Parameters or inputs changed since the model was last rebuilt (before and during
    /// initialization only).
    dirty: bool,
    /// Input derivatives set before the end of initialization (`fmi2SetRealInputDerivatives`),
    /// applied when the model is built.
    pending_du: Inputs,
    experiment: Experiment,
    last_successful_time: f64,
    resources: Option<PathBuf>,
    last_step: LastStep,
}

impl Instance {
    /// A fresh instance: default parameters and inputs, start time 0.
    pub fn new(resources: Option<PathBuf>) -> Result<Instance, FmiError> {
        let params = Parameters::default();
        let model = Servovalve::new(params)?;
        let inputs = model.inputs();
        let experiment = Experiment::default();
        Ok(Instance {
            params,
            inputs,
            model,
            dirty: true,
            pending_du: Inputs::ZERO,
            experiment,
            last_successful_time: 0.0,
            resources,
            last_step: None,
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

    /// `fmi2SetupExperiment` (times already checked by the FMI layer). A defined tolerance
    /// becomes the solver's relative tolerance `rtol`, clamped into rtol's declared range;
    /// returns a warning text if it was clamped.
    pub fn setup_experiment(&mut self, e: Experiment) -> Result<Option<String>, FmiError> {
        let mut note = None;
        if let Some(tol) = e.tolerance {
            let def = variables::by_name("rtol").expect("rtol is a parameter");
            let (min, max) = (def.min.unwrap_or(0.0), def.max.unwrap_or(f64::INFINITY));
            // The importer's tolerance is a wish: one outside what the solver accepts is
            // brought into range, with a warning.
            let used = tol.clamp(min, max);
            if used != tol {
                note = Some(format!("tolerance = {tol:e} is outside the solver's range [{min:e}, {max:e}]; using rtol = {used:e}"));
            }
            self.params.rtol = used;
        }
        self.experiment = e;
        self.last_successful_time = e.start;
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
            model.set_input_derivatives(&self.pending_du)?;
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
        variables::find(ty, r)
            .ok_or_else(|| vars::not_of_type(VARIABLES.iter(), &format!("{ty:?}"), r))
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
                Causality::Input => self.inputs.get(def.name),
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
            // Never a non-finite value with fmi2OK: the state behind it is non-physical.
            if !slot.is_finite() {
                fail!(
                    "{} (value reference {r}) is {slot} at t = {} s: the model's state is non-physical",
                    def.name,
                    self.model.time()
                );
            }
        }
        Ok(())
    }

    /// The name of a Real output that is not finite now, if any.
    fn non_finite_output(&self) -> Option<&'static str> {
        let o = self.model.outputs();
        VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .find(|v| o.real(v.vr).is_some_and(|x| !x.is_finite()))
            .map(|v| v.name)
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
        vars::not_of_type(VARIABLES.iter(), "String (this FMU has none)", r)
    }

    /// Sets Real inputs and parameters. Every value is checked first (known, settable now,
    /// finite, a parameter within its range); if one fails, none is stored. An input outside
    /// its declared range is clamped into it, with a warning (the module's policy).
    pub fn set_real(
        &mut self,
        state: State,
        vrs: &[u32],
        values: &[f64],
    ) -> Result<Done, FmiError> {
        let (mut params, mut inputs) = (self.params, self.inputs);
        let mut clamped = vec![];
        let mut inputs_set = false;
        for (r, v) in vrs.iter().zip(values) {
            let def = Self::lookup(VarType::Real, *r)?;
            vars::check_settable(def, state)?;
            vars::check_real(def, *v)?;
            let stored = match def.causality {
                Causality::Input => {
                    inputs_set = true;
                    let (lo, hi) = (
                        def.min.unwrap_or(f64::NEG_INFINITY),
                        def.max.unwrap_or(f64::INFINITY),
                    );
                    if let Some(why) = vars::out_of_range(def, *v) {
                        clamped.push(format!("{why}: clamped to {:e}", v.clamp(lo, hi)));
                    }
                    inputs.set(def.name, v.clamp(lo, hi))
                }
                _ => params.set_real(*r, *v),
            };
            if !stored {
                fail!("{} (value reference {r}) cannot be stored", def.name);
            }
        }
        self.commit(state, params, inputs, inputs_set)?;
        Ok(if clamped.is_empty() {
            Done::Ok
        } else {
            Done::Warning(format!(
                "input outside its declared range: {}",
                clamped.join("; ")
            ))
        })
    }

    /// Sets Integer parameters (drive_mode), checked as [`Instance::set_real`], the range
    /// at once.
    pub fn set_integer(
        &mut self,
        state: State,
        vrs: &[u32],
        values: &[i32],
    ) -> Result<Done, FmiError> {
        let mut params = self.params;
        for (r, v) in vrs.iter().zip(values) {
            let def = Self::lookup(VarType::Integer, *r)?;
            vars::check_settable(def, state)?;
            vars::check_integer(def, *v)?;
            if !params.set_integer(*r, *v) {
                fail!("{} (value reference {r}) cannot be stored", def.name);
            }
        }
        self.commit(state, params, self.inputs, false)?;
        Ok(Done::Ok)
    }

    /// The FMU has no Boolean inputs or parameters: the error names the variable.
    pub fn set_boolean(&mut self, state: State, vrs: &[u32]) -> Result<Done, FmiError> {
        for r in vrs {
            let def = Self::lookup(VarType::Boolean, *r)?;
            vars::check_settable(def, state)?;
        }
        Ok(Done::Ok)
    }

    /// Stores checked values: before the end of initialization for the next rebuild,
    /// afterwards in the model (which checks the parameters again; on error nothing is
    /// stored).
    /// Setting an input (`inputs_set`) resets the input derivatives, as `fmi2SetReal` does.
    fn commit(
        &mut self,
        state: State,
        params: Parameters,
        inputs: Inputs,
        inputs_set: bool,
    ) -> Result<(), FmiError> {
        match state {
            State::Instantiated | State::InitializationMode => {
                if params != self.params || inputs != self.inputs {
                    self.dirty = true;
                }
                if inputs_set && self.pending_du != Inputs::ZERO {
                    self.pending_du = Inputs::ZERO;
                    self.dirty = true;
                }
            }
            _ => {
                if params != self.params {
                    self.model.set_parameters(params)?;
                }
                if inputs != self.inputs || (inputs_set && self.model.input_derivatives() != Inputs::ZERO) {
                    self.model.set_inputs(inputs)?;
                }
            }
        }
        self.params = params;
        self.inputs = inputs;
        Ok(())
    }

    /// `fmi2SetRealInputDerivatives`: first derivatives (order 1) of Real inputs, used to
    /// extrapolate the inputs linearly over the following steps (until the input is set
    /// again). Order 0 or above 1, a value reference that is not an input, or a non-finite
    /// rate is an error and nothing is stored.
    pub fn set_input_derivatives(
        &mut self,
        state: State,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Done, FmiError> {
        let before_init = matches!(state, State::Instantiated | State::InitializationMode);
        let mut du = if before_init {
            self.pending_du
        } else {
            self.model.input_derivatives()
        };
        for ((r, order), v) in vrs.iter().zip(orders).zip(values) {
            let def = Self::lookup(VarType::Real, *r)?;
            if def.causality != Causality::Input {
                fail!("{} (value reference {r}) is not an input: it has no input derivative", def.name);
            }
            if *order != 1 {
                fail!("derivative order {order} of {}: this FMU interpolates inputs to first order only (order 1)", def.name);
            }
            if !v.is_finite() {
                fail!("the derivative of {} = {v} is not finite; nothing was stored", def.name);
            }
            du.set(def.name, *v);
        }
        if before_init {
            if du != self.pending_du {
                self.pending_du = du;
                self.dirty = true;
            }
        } else {
            self.model.set_input_derivatives(&du)?;
        }
        Ok(Done::Ok)
    }

    /// `fmi2DoStep`: from `t` (which must be the current time) to `t + h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Done, FmiError> {
        let now = self.model.time();
        if !t.is_finite() || !h.is_finite() {
            fail!("currentCommunicationPoint = {t} and communicationStepSize = {h} must be finite");
        }
        if h <= 0.0 {
            fail!("communicationStepSize = {h:e} must be positive");
        }
        if (t - now).abs() > TIME_MATCH_RTOL * now.abs().max(t.abs()) {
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
        // The work of one step is bounded before it starts: a step that needs more internal
        // steps than the solver's limit (a tiny tunable h_max) is discarded at once, not
        // after seconds of computing.
        let need = self.model.min_steps_for(t_end - now);
        if need > servovalve::valve::MAX_STEPS_PER_CALL as f64 {
            self.last_successful_time = now;
            return Ok(Done::Discard(format!(
                "step from t = {t} s by {h:e} s discarded before it started: at h_max = {:e} s it needs at least {need:e} internal steps, more than the limit {} per step; raise h_max (0 = no bound) or shorten the communication step; last successful time {now} s",
                self.params.h_max,
                servovalve::valve::MAX_STEPS_PER_CALL
            )));
        }
        let before = self.model.save();
        match self.model.advance_to(t_end) {
            Ok(report) => {
                if let Some(bad) = self.non_finite_output() {
                    // Back to the start of the step: the last point with finite outputs.
                    self.model.restore(&before)?;
                    self.last_successful_time = t;
                    return Ok(Done::Discard(format!(
                        "step from t = {t} s by {h:e} s discarded: output {bad} is not finite at t = {t_end:?} s; last successful time {t} s"
                    )));
                }
                self.last_successful_time = t_end;
                self.last_step = Some(report);
                Ok(Done::Ok)
            }
            Err(servovalve::valve::ModelError::Solver(e)) => {
                let last = self.model.time();
                self.last_successful_time = last;
                Ok(Done::Discard(format!(
                    "step from t = {t} s by {h:e} s discarded: {e}; last successful time {last} s"
                )))
            }
            Err(e) => Err(e.into()),
        }
    }

    /// The logSolver line of the last completed step.
    pub fn step_log(&self) -> String {
        match &self.last_step {
            Some(r) => {
                let w = r.work;
                format!(
                    "step to t = {} s: {} steps, {} rejected, {} rhs, {} Jacobians, h in [{:e}, {:e}] s",
                    r.t, w.steps, w.rejected, w.rhs_evals, w.jac_evals, r.h_min_used, r.h_max_used
                )
            }
            None => "no step completed yet".into(),
        }
    }

    /// Everything needed to continue from here, with the state-machine state `mode`.
    pub fn snapshot(&self, mode: State) -> Snapshot {
        Snapshot {
            mode,
            dirty: self.dirty,
            pending_du: self.pending_du,
            params: self.params,
            inputs: self.inputs,
            experiment: self.experiment,
            last_successful_time: self.last_successful_time,
            model: self.model.save(),
        }
    }

    /// Restores a snapshot (on error nothing changes); returns its state-machine state.
    /// A state whose outputs are not finite (a forged one: its values each in range, their
    /// combination non-physical) is refused.
    pub fn restore(&mut self, s: &Snapshot) -> Result<State, FmiError> {
        let before = self.model.save();
        self.model.restore(&s.model)?;
        if let Some(bad) = self.non_finite_output() {
            self.model.restore(&before)?;
            fail!("the FMU state gives a non-finite output {bad}: refused, nothing changed");
        }
        self.params = s.params;
        self.inputs = s.inputs;
        self.dirty = s.dirty;
        self.pending_du = s.pending_du;
        self.experiment = s.experiment;
        self.last_successful_time = s.last_successful_time;
        Ok(s.mode)
    }
}

/// The FMI layer's entry points: [`Instance`] is this FMU's [`Slave`].
impl Slave for Instance {
    const GUID: &'static str = variables::GUID;
    const TEST_PANIC_ENV: &'static str = "SERVOVALVE_FMI_TEST_PANIC";
    type Snapshot = Snapshot;

    fn instantiate(resources: Option<PathBuf>) -> Result<Self, FmiError> {
        Instance::new(resources)
    }
    fn resources(&self) -> Option<PathBuf> {
        self.resources.clone()
    }
    fn setup_experiment(&mut self, e: Experiment) -> Result<Done, FmiError> {
        Ok(match Instance::setup_experiment(self, e)? {
            None => Done::Ok,
            Some(note) => Done::Warning(note),
        })
    }
    fn enter_initialization(&mut self) -> Result<Done, FmiError> {
        Instance::enter_initialization(self)?;
        Ok(Done::Ok)
    }
    fn exit_initialization(&mut self) -> Result<Done, FmiError> {
        Instance::exit_initialization(self)?;
        Ok(Done::Ok)
    }
    fn terminate(&mut self) -> String {
        let s = self.model.stats();
        format!(
            "terminated at t = {} s ({} steps, {} rejected)",
            self.time(),
            s.steps,
            s.rejected
        )
    }
    fn time(&self) -> f64 {
        Instance::time(self)
    }
    fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }
    fn get_real(&mut self, state: State, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        Instance::get_real(self, state, vrs, out)
    }
    fn get_integer(&mut self, state: State, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        Instance::get_integer(self, state, vrs, out)
    }
    fn get_boolean(&mut self, state: State, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiError> {
        Instance::get_boolean(self, state, vrs, out)
    }
    fn set_real(&mut self, state: State, vrs: &[u32], values: &[f64]) -> Result<Done, FmiError> {
        Instance::set_real(self, state, vrs, values)
    }
    fn set_integer(&mut self, state: State, vrs: &[u32], values: &[i32]) -> Result<Done, FmiError> {
        Instance::set_integer(self, state, vrs, values)
    }
    fn set_boolean(
        &mut self,
        state: State,
        vrs: &[u32],
        _values: &[bool],
    ) -> Result<Done, FmiError> {
        Instance::set_boolean(self, state, vrs)
    }
    fn string_variable(&self, vr: u32) -> FmiError {
        Instance::string_variable(self, vr)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<Done, FmiError> {
        Instance::do_step(self, t, h)
    }
    fn step_log(&self) -> String {
        Instance::step_log(self)
    }
    fn set_input_derivatives(
        &mut self,
        state: State,
        vrs: &[u32],
        order: &[i32],
        values: &[f64],
    ) -> Result<Done, FmiError> {
        Instance::set_input_derivatives(self, state, vrs, order, values)
    }
    fn snapshot(&self, mode: State) -> Snapshot {
        Instance::snapshot(self, mode)
    }
    fn restore(&mut self, s: &Snapshot) -> Result<State, FmiError> {
        Instance::restore(self, s)
    }
    fn serialize(s: &Snapshot) -> Vec<u8> {
        state::serialize(s)
    }
    fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
        state::deserialize(bytes)
    }
}
