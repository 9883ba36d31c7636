//! The variable store: one FMU instance over a [`Model`], as the FMI layer's [`Slave`].
//!
//! It holds the values the importer has set (parameters, inputs, input derivatives set
//! before the end of initialization), the experiment and the model, and applies every
//! rule that concerns a variable or a time, the same for every FMU of the project:
//!
//! - **Before initialization** parameters and inputs are only stored; the model is
//!   (re)built from them ([`Model::build`], which checks them and names what is wrong)
//!   when the importer leaves initialization mode, or reads an output or calculated
//!   parameter during it. Inputs and parameters are read back as stored, so reading them
//!   never judges a half-set combination. **After initialization** inputs go to the model
//!   at once and only tunable parameters may change.
//! - **Inputs outside their declared range** (the XML's min/max) are clamped into it: the
//!   model runs on the clamped value, fmi2GetReal reads it back, and the call returns
//!   fmi2Warning naming the input, the value given and the range. A non-finite value is
//!   an error and nothing is stored. **Parameters** outside their range are errors
//!   (nothing stored), Real and Integer alike, at the call. In one call every value is
//!   checked before any is stored.
//! - **Tolerance**: a tolerance given to fmi2SetupExperiment becomes the parameter `rtol`
//!   (if the model has one), clamped into its range with a warning.
//! - **DoStep**: the current communication point must be the instance's time (relative
//!   to the larger of the two times, never to the step size); the step positive, finite,
//!   not past the stop time. A step that needs more internal steps than the model's limit
//!   at its internal step bound ([`Model::step_limit`], the limit its solver stops a run
//!   at) is discarded before it starts, the message naming the limit. A step that ends with a
//!   non-finite output or a non-physical state ([`Model::non_physical`]) is discarded and
//!   the instance put back at its start; a solver failure is discarded (see
//!   [`Model::KEEP_PARTIAL_STEP`]). fmi2LastSuccessfulTime tells where the instance is.
//! - **No Real is ever returned non-finite with fmi2OK**, and an FMU state whose outputs
//!   are not finite, or that is non-physical, is refused.
//! - **Input derivatives** (order 1) and **directional derivatives** are accepted only if
//!   the XML declares them; otherwise the call is an error naming the capability. An
//!   input extrapolated with its derivative is clamped into its declared range by the
//!   model; the step in which it leaves the range returns fmi2Warning naming it
//!   ([`Model::inputs_leaving_range`]), as fmi2SetReal of an out-of-range value does.

use std::path::PathBuf;

use md_types::{
    Causality, ContinuousState, InputValues, OutputValues, ParameterValues, VarDef, VarType,
    VariableTable,
};

use crate::model::{Inputs, Model, Params, Stop};
use crate::slave::{Done, Experiment, FmiError, Slave};
use crate::snapshot::{self, Snapshot};
use crate::state_machine::State;
use crate::vars;

/// Relative tolerance within which `fmi2DoStep`'s current communication point must equal
/// the instance's time (relative to the larger magnitude of the two times, never to the
/// step size, so a wrong time is refused whatever the step).
pub const TIME_MATCH_RTOL: f64 = 1e-12;

macro_rules! fail {
    ($($arg:tt)*) => { return Err(FmiError(format!($($arg)*))) };
}

/// One FMU instance: the model and the values the importer has set.
pub struct Store<M: Model> {
    /// The parameters as set by the importer (the model's own once initialized).
    params: Params<M>,
    /// The inputs as set by the importer (the model's own once initialized).
    inputs: Inputs<M>,
    model: M,
    /// Parameters or inputs changed since the model was last built (before and during
    /// initialization only).
    dirty: bool,
    /// Input derivatives set before the end of initialization, applied when the model is
    /// built.
    pending_du: Inputs<M>,
    experiment: Experiment,
    last_successful_time: f64,
    resources: Option<PathBuf>,
    last_step: Option<M::Report>,
    /// A Model Exchange instance (fmi2Instantiate with fmi2ModelExchange).
    model_exchange: bool,
}

/// The continuous states the table declares (none without `<ModelExchange>`).
fn states<M: Model>() -> &'static [ContinuousState] {
    M::Table::MODEL_EXCHANGE.map_or(&[], |me| me.states)
}

/// The number of event indicators the table declares.
fn n_indicators<M: Model>() -> usize {
    M::Table::MODEL_EXCHANGE.map_or(0, |me| me.event_indicators)
}

fn table<M: Model>() -> &'static [VarDef] {
    M::Table::variables()
}

fn zero<M: Model>() -> Inputs<M> {
    <Inputs<M> as InputValues>::ZERO
}

impl<M: Model> Store<M> {
    /// A fresh instance: default parameters and inputs, start time 0.
    pub fn new(resources: Option<PathBuf>) -> Result<Self, FmiError> {
        let (params, inputs) = (Params::<M>::default(), Inputs::<M>::default());
        Ok(Store {
            model: M::build(&params, &inputs, 0.0)?,
            params,
            inputs,
            dirty: true,
            pending_du: zero::<M>(),
            experiment: Experiment::default(),
            last_successful_time: 0.0,
            resources,
            last_step: None,
            model_exchange: false,
        })
    }

    /// A vector of the continuous states' length, checked.
    fn check_len(n: usize, what: &str) -> Result<(), FmiError> {
        let expected = states::<M>().len();
        if n != expected {
            fail!("{what} = {n}, but this FMU has {expected} continuous states");
        }
        Ok(())
    }

    /// Where `r` is in the continuous states: `(k, false)` for state `k`, `(k, true)` for
    /// its derivative.
    fn state_slot(r: u32) -> Option<(usize, bool)> {
        states::<M>().iter().enumerate().find_map(|(k, s)| {
            if s.vr == r {
                Some((k, false))
            } else if s.der_vr == r {
                Some((k, true))
            } else {
                None
            }
        })
    }

    /// The states and their derivatives now, with a non-finite derivative refused by name.
    fn states_and_derivatives(&self) -> Result<(Vec<f64>, Vec<f64>), FmiError> {
        let n = states::<M>().len();
        let (mut x, mut dx) = (vec![0.0; n], vec![0.0; n]);
        self.model.continuous_states(&mut x);
        self.model.state_derivatives(&mut dx);
        if let Some(k) = dx.iter().position(|v| !v.is_finite()) {
            fail!(
                "der({}) = {} at t = {} s: the model's state is non-physical",
                states::<M>()[k].name,
                dx[k],
                self.model.time()
            );
        }
        Ok((x, dx))
    }

    /// The model (for tests and diagnosis).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The variable of type `ty` with value reference `r`, or an error naming `r`.
    fn lookup(ty: VarType, r: u32) -> Result<&'static VarDef, FmiError> {
        table::<M>()
            .iter()
            .find(|v| v.ty == ty && v.vr == r)
            .ok_or_else(|| vars::not_of_type(table::<M>(), &format!("{ty:?}"), r))
    }

    /// Builds the model from the stored values at the start time if anything changed.
    fn rebuild(&mut self) -> Result<(), FmiError> {
        if self.dirty {
            let mut model = M::build(&self.params, &self.inputs, self.experiment.start)?;
            if self.pending_du != zero::<M>() {
                model.set_input_derivatives(&self.pending_du)?;
            }
            self.model = model;
            self.last_successful_time = self.experiment.start;
            self.dirty = false;
        }
        Ok(())
    }

    /// In Initialization Mode, a read of an output or calculated parameter builds the
    /// model first; in the other states the model is what it is (in StepFailed and
    /// Error, for diagnosis).
    fn prepare_read(&mut self, state: State, ty: VarType, vrs: &[u32]) -> Result<(), FmiError> {
        let computed = |r: &u32| {
            Self::lookup(ty, *r).is_ok_and(|d| {
                matches!(
                    d.causality,
                    Causality::Output | Causality::CalculatedParameter | Causality::Local
                )
            })
        };
        if state == State::InitializationMode && vrs.iter().any(computed) {
            self.rebuild()?;
        }
        Ok(())
    }

    /// The name of a Real output that is not finite now, if any.
    fn non_finite_output(&self) -> Option<&'static str> {
        let o = self.model.outputs();
        table::<M>()
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .find(|v| o.real(v.vr).is_some_and(|x| !x.is_finite()))
            .map(|v| v.name)
    }

    /// Why the model's state cannot be reported, if it cannot.
    fn unreportable(&self) -> Option<String> {
        self.model.non_physical().or_else(|| {
            self.non_finite_output()
                .map(|bad| format!("output {bad} is not finite"))
        })
    }

    /// Stores checked values: before the end of initialization for the next build,
    /// afterwards in the model (on error nothing is stored). Setting an input resets the
    /// input derivatives, as fmi2SetReal does.
    fn commit(
        &mut self,
        state: State,
        params: Params<M>,
        inputs: Inputs<M>,
        inputs_set: bool,
    ) -> Result<(), FmiError> {
        match state {
            State::Instantiated | State::InitializationMode => {
                if params != self.params || inputs != self.inputs {
                    self.dirty = true;
                }
                if inputs_set && self.pending_du != zero::<M>() {
                    self.pending_du = zero::<M>();
                    self.dirty = true;
                }
            }
            _ => {
                if params != self.params {
                    self.model.set_parameters(&params)?;
                }
                if inputs != self.inputs
                    || (inputs_set && self.model.input_derivatives() != zero::<M>())
                {
                    self.model.set_inputs(&inputs)?;
                }
            }
        }
        self.params = params;
        self.inputs = inputs;
        Ok(())
    }

    /// The step's discard for a state that cannot be reported: back to its start.
    fn discard_back(
        &mut self,
        before: &M::Record,
        t: f64,
        h: f64,
        why: String,
    ) -> Result<Done, FmiError> {
        self.model.restore(before)?;
        self.last_successful_time = t;
        Ok(Done::Discard(format!(
            "step from t = {t} s by {h:e} s discarded: {why}; the instance stays at t = {t} s (last successful time)"
        )))
    }
}

impl<M: Model> Store<M> {
    /// fmi2GetDirectionalDerivative of a Model Exchange instance: the unknowns are state
    /// derivatives or outputs, the knowns states or inputs (section 3.2.2). Derivatives
    /// along any known come from the model's analytic tangent
    /// ([`Model::state_derivative_derivative`]); outputs along inputs from
    /// [`Model::output_derivative`]; outputs along states are refused by name.
    fn me_directional_derivative(
        &mut self,
        state: State,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<Done, FmiError> {
        if !M::Table::MODEL_EXCHANGE.is_some_and(|me| me.provides_directional_derivative) {
            fail!(
                "not provided by this FMU (<ModelExchange> providesDirectionalDerivative = false)"
            );
        }
        let n = states::<M>().len();
        let mut dx = vec![0.0; n];
        let mut du = zero::<M>();
        let mut along_states = false;
        for (r, v) in known.iter().zip(dv_known) {
            if !v.is_finite() {
                fail!("dvKnown = {v} for value reference {r} is not finite");
            }
            match Self::state_slot(*r) {
                Some((k, false)) => {
                    dx[k] += v;
                    along_states = true;
                }
                _ => {
                    let def = Self::lookup(VarType::Real, *r)?;
                    if def.causality != Causality::Input {
                        fail!("vKnown_ref: {} (value reference {r}) is neither a continuous state nor an input; in Model Exchange the knowns of a directional derivative are states and inputs", def.name);
                    }
                    let before = du.get(def.name).unwrap_or(0.0);
                    du.set(def.name, before + v);
                }
            }
        }
        let mut wants_outputs = false;
        for r in unknown {
            match Self::state_slot(*r) {
                Some((_, true)) => {}
                _ => {
                    let def = Self::lookup(VarType::Real, *r)?;
                    if def.causality != Causality::Output {
                        fail!("vUnknown_ref: {} (value reference {r}) is neither a state derivative nor an output", def.name);
                    }
                    if along_states {
                        fail!("vUnknown_ref: the derivative of the output {} along a continuous state is not provided (only the state derivatives' along states and inputs, and the outputs' along inputs)", def.name);
                    }
                    wants_outputs = true;
                }
            }
        }
        if state == State::InitializationMode {
            self.rebuild()?;
        }
        let mut ddx = vec![0.0; n];
        self.model.state_derivative_derivative(&dx, &du, &mut ddx)?;
        let dy = if wants_outputs {
            Some(self.model.output_derivative(&du)?)
        } else {
            None
        };
        for (r, slot) in unknown.iter().zip(dv_unknown.iter_mut()) {
            *slot = match Self::state_slot(*r) {
                Some((k, true)) => ddx[k],
                _ => dy.as_ref().and_then(|y| y.real(*r)).ok_or_else(|| {
                    FmiError(format!("value reference {r} has no derivative in this FMU"))
                })?,
            };
            if !slot.is_finite() {
                fail!("the derivative of value reference {r} is {slot} at t = {} s: the model's state is non-physical", self.model.time());
            }
        }
        Ok(Done::Ok)
    }
}

impl<M: Model> Slave for Store<M> {
    const GUID: &'static str = M::Table::GUID;
    const TEST_PANIC_ENV: &'static str = M::TEST_PANIC_ENV;
    type Snapshot = Snapshot<M>;

    fn instantiate(resources: Option<PathBuf>) -> Result<Self, FmiError> {
        Store::new(resources)
    }

    fn resources(&self) -> Option<PathBuf> {
        self.resources.clone()
    }

    /// A defined tolerance becomes the parameter `rtol`, clamped into its declared range
    /// (a warning if it was).
    fn setup_experiment(&mut self, e: Experiment) -> Result<Done, FmiError> {
        let mut done = Done::Ok;
        let rtol = table::<M>()
            .iter()
            .find(|v| v.name == "rtol" && v.causality == Causality::Parameter);
        if let (Some(tol), Some(def)) = (e.tolerance, rtol) {
            let (min, max) = (def.min.unwrap_or(0.0), def.max.unwrap_or(f64::INFINITY));
            // The importer's tolerance is a wish: one outside what the solver accepts is
            // brought into range, with a warning.
            let used = tol.clamp(min, max);
            if used != tol {
                done = Done::Warning(format!("tolerance = {tol:e} is outside the solver's range [{min:e}, {max:e}]; using rtol = {used:e}"));
            }
            self.params.set_real(def.vr, used);
        }
        self.experiment = e;
        self.last_successful_time = e.start;
        self.dirty = true;
        Ok(done)
    }

    /// Nothing is checked yet: the importer may go on setting parameters in
    /// Initialization Mode; a combination is judged when it is complete.
    fn enter_initialization(&mut self) -> Result<Done, FmiError> {
        Ok(Done::Ok)
    }

    fn exit_initialization(&mut self) -> Result<Done, FmiError> {
        self.rebuild()?;
        Ok(Done::Ok)
    }

    fn terminate(&mut self) -> String {
        format!(
            "terminated at t = {} s ({})",
            self.model.time(),
            self.model.work_summary()
        )
    }

    fn time(&self) -> f64 {
        self.model.time()
    }

    fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    fn get_real(&mut self, state: State, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        self.prepare_read(state, VarType::Real, vrs)?;
        let mut outputs = None;
        let mut me = None;
        for (r, slot) in vrs.iter().zip(out.iter_mut()) {
            let def = Self::lookup(VarType::Real, *r)?;
            *slot = match def.causality {
                Causality::Input => self.inputs.get(def.name),
                Causality::Parameter => self.params.get_real(*r),
                Causality::CalculatedParameter => self.model.calculated(*r),
                Causality::Output => outputs.get_or_insert_with(|| self.model.outputs()).real(*r),
                Causality::Local => match Self::state_slot(*r) {
                    Some((k, der)) => {
                        if me.is_none() {
                            me = Some(self.states_and_derivatives()?);
                        }
                        let (x, dx) = me.as_ref().unwrap();
                        Some(if der { dx[k] } else { x[k] })
                    }
                    None => None,
                },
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

    fn get_integer(&mut self, state: State, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.prepare_read(state, VarType::Integer, vrs)?;
        for (r, slot) in vrs.iter().zip(out.iter_mut()) {
            let def = Self::lookup(VarType::Integer, *r)?;
            *slot = self.params.get_integer(*r).ok_or_else(|| {
                FmiError(format!("{} (value reference {r}) has no value", def.name))
            })?;
        }
        Ok(())
    }

    fn get_boolean(&mut self, state: State, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiError> {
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

    /// Real inputs and parameters: every value checked first (known, settable now,
    /// finite, a parameter within its range); if one fails none is stored. An input
    /// outside its declared range is clamped into it, with a warning.
    fn set_real(&mut self, state: State, vrs: &[u32], values: &[f64]) -> Result<Done, FmiError> {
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

    /// Integer parameters, checked as Real ones, the range at once.
    fn set_integer(&mut self, state: State, vrs: &[u32], values: &[i32]) -> Result<Done, FmiError> {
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

    /// The project's models have no Boolean inputs or parameters: the error names the
    /// variable.
    fn set_boolean(
        &mut self,
        state: State,
        vrs: &[u32],
        _values: &[bool],
    ) -> Result<Done, FmiError> {
        for r in vrs {
            let def = Self::lookup(VarType::Boolean, *r)?;
            vars::check_settable(def, state)?;
        }
        Ok(Done::Ok)
    }

    fn string_variable(&self, vr: u32) -> FmiError {
        vars::not_of_type(table::<M>(), "String (this FMU has none)", vr)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<Done, FmiError> {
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
        // The work of one step is bounded before it starts: a step that needs more
        // internal steps than the limit (a tiny tunable h_max) is discarded at once, not
        // after seconds of computing.
        let bound = self.model.step_bound();
        let need = ((t_end - now) / bound).ceil();
        let limit = self.model.step_limit();
        if need > limit.steps as f64 {
            self.last_successful_time = now;
            return Ok(Done::Discard(format!(
                "step from t = {t} s by {h:e} s discarded before it started: at the internal step bound h_max = {bound:e} s it needs at least {need:e} internal steps, more than the limit of {limit}; raise h_max or shorten the communication step; last successful time {now} s"
            )));
        }
        let leaving = self.model.inputs_leaving_range(t_end);
        let before = self.model.save();
        match self.model.advance_to(t_end) {
            Ok(report) => {
                if let Some(why) = self.unreportable() {
                    return self.discard_back(&before, t, h, format!("at t = {t_end:?} s {why}"));
                }
                self.last_successful_time = t_end;
                self.last_step = Some(report);
                let said: Vec<String> = leaving
                    .into_iter()
                    .chain(self.model.after_step(h))
                    .collect();
                Ok(if said.is_empty() {
                    Done::Ok
                } else {
                    Done::Warning(format!("step to t = {t_end:?} s: {}", said.join("; ")))
                })
            }
            Err(Stop::Failed(e)) => {
                if M::KEEP_PARTIAL_STEP && self.unreportable().is_none() {
                    let last = self.model.time();
                    self.last_successful_time = last;
                    return Ok(Done::Discard(format!(
                        "step from t = {t} s by {h:e} s discarded: {e}; last successful time {last} s"
                    )));
                }
                self.discard_back(&before, t, h, e)
            }
            Err(Stop::Error(e)) => Err(e),
        }
    }

    fn step_log(&self) -> String {
        match &self.last_step {
            Some(r) => r.to_string(),
            None => "no step completed yet".into(),
        }
    }

    fn directional_derivative(
        &mut self,
        state: State,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<Done, FmiError> {
        if self.model_exchange {
            return self.me_directional_derivative(state, unknown, known, dv_known, dv_unknown);
        }
        if !M::Table::CAPABILITIES.provides_directional_derivative {
            fail!("not provided by this FMU (providesDirectionalDerivative = false)");
        }
        for r in unknown {
            let def = Self::lookup(VarType::Real, *r)?;
            if def.causality != Causality::Output {
                fail!("vUnknown_ref: {} (value reference {r}) is not an output; in co-simulation the unknowns of a directional derivative are outputs", def.name);
            }
        }
        for r in known {
            let def = Self::lookup(VarType::Real, *r)?;
            if def.causality != Causality::Input {
                fail!("vKnown_ref: {} (value reference {r}) is not an input; in co-simulation the knowns of a directional derivative are inputs", def.name);
            }
        }
        if let Some((r, v)) = known.iter().zip(dv_known).find(|(_, v)| !v.is_finite()) {
            fail!("dvKnown = {v} for value reference {r} is not finite");
        }
        if state == State::InitializationMode {
            self.rebuild()?;
        }
        // The direction: a seed per input (a value reference listed twice adds up).
        let mut dir = zero::<M>();
        for (r, dv) in known.iter().zip(dv_known) {
            let name = Self::lookup(VarType::Real, *r)?.name;
            let before = dir.get(name).unwrap_or(0.0);
            dir.set(name, before + dv);
        }
        let dy = self.model.output_derivative(&dir)?;
        for (r, slot) in unknown.iter().zip(dv_unknown.iter_mut()) {
            *slot = dy.real(*r).ok_or_else(|| {
                FmiError(format!("value reference {r} has no derivative in this FMU"))
            })?;
        }
        if let Some((r, v)) = unknown
            .iter()
            .zip(dv_unknown.iter())
            .find(|(_, v)| !v.is_finite())
        {
            fail!("the derivative of value reference {r} is {v} at t = {} s: the model's state is non-physical", self.model.time());
        }
        Ok(Done::Ok)
    }

    /// First derivatives (order 1) of Real inputs, used to extrapolate the inputs linearly
    /// over the following steps (until the input is set again). Order 0 or above 1, a
    /// value reference that is not an input, or a non-finite rate is an error and nothing
    /// is stored.
    fn set_input_derivatives(
        &mut self,
        state: State,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Done, FmiError> {
        if !M::Table::CAPABILITIES.can_interpolate_inputs {
            fail!("input derivatives are not supported (canInterpolateInputs = false)");
        }
        let before_init = matches!(state, State::Instantiated | State::InitializationMode);
        let mut du = if before_init {
            self.pending_du
        } else {
            self.model.input_derivatives()
        };
        for ((r, order), v) in vrs.iter().zip(orders).zip(values) {
            let def = Self::lookup(VarType::Real, *r)?;
            if def.causality != Causality::Input {
                fail!(
                    "{} (value reference {r}) is not an input: it has no input derivative",
                    def.name
                );
            }
            if *order != 1 {
                fail!("derivative order {order} of {}: this FMU interpolates inputs to first order only (order 1)", def.name);
            }
            if !v.is_finite() {
                fail!(
                    "the derivative of {} = {v} is not finite; nothing was stored",
                    def.name
                );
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

    fn supports_model_exchange() -> bool {
        M::Table::MODEL_EXCHANGE.is_some()
    }

    fn set_model_exchange(&mut self, on: bool) {
        self.model_exchange = on;
    }

    fn model_exchange_sizes(&self) -> (usize, usize) {
        (states::<M>().len(), n_indicators::<M>())
    }

    /// A finite time, not before the start time.
    fn set_time(&mut self, t: f64) -> Result<Done, FmiError> {
        let start = self.experiment.start;
        if !t.is_finite() || t < start {
            fail!("time = {t} s must be finite and not before the start time {start} s");
        }
        self.model.set_time(t)?;
        self.last_successful_time = t;
        Ok(Done::Ok)
    }

    /// Every state finite (else fmi2Error naming it, nothing stored); a combination that
    /// is not physical is refused with fmi2Discard (nothing stored), never accepted.
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<Done, FmiError> {
        Self::check_len(x.len(), "nx")?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            fail!(
                "state {} (x[{k}]) = {} is not finite; the states were not stored",
                states::<M>()[k].name,
                x[k]
            );
        }
        let before = self.model.save();
        self.model.set_continuous_states(x)?;
        if let Some(why) = self.unreportable() {
            self.model.restore(&before)?;
            return Ok(Done::Discard(format!(
                "the states are not physical ({why}): not stored, the instance keeps its states"
            )));
        }
        Ok(Done::Ok)
    }

    fn continuous_states(&mut self, state: State, x: &mut [f64]) -> Result<Done, FmiError> {
        Self::check_len(x.len(), "nx")?;
        if state == State::InitializationMode {
            self.rebuild()?;
        }
        self.model.continuous_states(x);
        Ok(Done::Ok)
    }

    fn derivatives(&mut self, state: State, dx: &mut [f64]) -> Result<Done, FmiError> {
        Self::check_len(dx.len(), "nx")?;
        if state == State::InitializationMode {
            self.rebuild()?;
        }
        let (_, d) = self.states_and_derivatives()?;
        dx.copy_from_slice(&d);
        Ok(Done::Ok)
    }

    fn event_indicators(&mut self, state: State, z: &mut [f64]) -> Result<Done, FmiError> {
        let n = n_indicators::<M>();
        if z.len() != n {
            fail!("ni = {}, but this FMU has {n} event indicators", z.len());
        }
        if state == State::InitializationMode {
            self.rebuild()?;
        }
        self.model.event_indicators(z);
        if let Some(k) = z.iter().position(|v| !v.is_finite()) {
            fail!(
                "event indicator {k} = {} at t = {} s: the model's state is non-physical",
                z[k],
                self.model.time()
            );
        }
        Ok(Done::Ok)
    }

    /// The `nominal` attributes of the states in the XML.
    fn nominals(&self, out: &mut [f64]) -> Result<Done, FmiError> {
        Self::check_len(out.len(), "nx")?;
        for (o, s) in out.iter_mut().zip(states::<M>()) {
            *o = s.nominal;
        }
        Ok(Done::Ok)
    }

    /// Nothing to do at an accepted integrator step (no step events); a state that cannot
    /// be reported is an error, never fmi2OK.
    fn completed_integrator_step(&mut self) -> Result<(Done, bool, bool), FmiError> {
        if let Some(why) = self.unreportable() {
            fail!("at t = {} s {why}", self.model.time());
        }
        Ok((Done::Ok, false, false))
    }

    fn snapshot(&self, mode: State) -> Snapshot<M> {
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

    /// Restores a snapshot (on error nothing changes). A state that cannot be reported
    /// (a forged one: its values each in range, their combination non-physical) is
    /// refused.
    fn restore(&mut self, s: &Snapshot<M>) -> Result<State, FmiError> {
        // The check fmi2DeSerializeFMUstate makes, so that the two paths agree.
        snapshot::check(s).map_err(|e| FmiError(format!("the FMU state is refused: {e}")))?;
        if (s.mode.is_model_exchange_only() && !self.model_exchange)
            || (s.mode.is_co_simulation_only() && self.model_exchange)
        {
            fail!(
                "the FMU state was saved in state {} by an instance of the other interface (this one is {}): refused, nothing changed",
                s.mode.name(),
                if self.model_exchange { "Model Exchange" } else { "co-simulation" }
            );
        }
        let before = self.model.save();
        self.model.restore(&s.model)?;
        if let Some(why) = self.model.non_physical() {
            self.model.restore(&before)?;
            fail!("the FMU state is non-physical ({why}): refused, nothing changed");
        }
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

    fn serialize(s: &Snapshot<M>) -> Vec<u8> {
        snapshot::serialize(s)
    }

    fn deserialize(bytes: &[u8]) -> Result<Snapshot<M>, String> {
        snapshot::deserialize(bytes)
    }
}
