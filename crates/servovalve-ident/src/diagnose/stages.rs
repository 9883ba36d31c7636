//! The stages of [`super::diagnose`], in the order it runs them (issue 17, item 7): calibrate,
//! scan, singles, pairs, intervals, held-out, decide (`decide.rs`), final estimates,
//! confirm, base uncertainty, advice, report. Each stage is a method of [`Run`], which holds
//! what every stage needs (the sine-test setup on the training points, the options, the
//! progress log and the clock, the held-out points); what a stage produces is its return
//! value, what it refines (the fits, sorted best criterion first) it takes `&mut`.

use rayon::prelude::*;

use super::decide::{base_fit, confirm_on_held_out, fit_of, Decision, Ruling};
use super::fit::{self, fit_candidate, simulate, Coord, Scanned, Setup};
use super::tuning::{FIT_RATIO, INTERVAL_MARGINS, MIN_SENSITIVITY, PAIR_POOL, SCAN};
use super::{
    adequacy, calibrate, consider, describe_values, design, differing, limits, output, pairs,
    rank_per_amplitude, restart, BaseSensitivity, Calibration, CandidateFit, DetectionLimit,
    DiagnoseError, DiagnoseOptions, Diagnosis, Effect, Failed, Hypothesis, Point, PointError,
    TestAdvice, BASE_CANDIDATES,
};
use servovalve::params::Parameters;
use servovalve::variables::by_name;
use servovalve_bench::frf::SineTestConfig;
use servovalve_data::data::Dataset;

/// How a final estimate's termination text starts.
const FINAL: &str = "final estimate";

/// What every stage needs.
pub(super) struct Run<'a> {
    /// The sine tests on the training points.
    pub setup: Setup<'a>,
    pub held: &'a [Point],
    pub opts: &'a DiagnoseOptions,
    pub log: &'a (dyn Fn(&str) + Sync),
    pub t0: std::time::Instant,
}

/// The calibrated base model: the start set after the leakage curve, the calibration and
/// the calibrated base parameters' coordinates (which every joint fit frees).
pub(super) struct Base {
    pub start: Parameters,
    pub calibration: Calibration,
    pub coords: Vec<Coord>,
}

/// The final estimates that replaced their fits: (index in the fits, coordinates).
pub(super) type Finals = Vec<(usize, Vec<Coord>)>;

impl Run<'_> {
    /// A progress line with the elapsed time.
    fn say(&self, what: &str) {
        (self.log)(&format!("{:.1} s: {what}", self.t0.elapsed().as_secs_f64()));
    }

    /// Calibrate: the metering parameters from the leakage curve first (as `compare` does),
    /// then the base parameters the data determine, on the lower part of the training band
    /// (where the effects of effects.md, which grow with frequency, matter least, so that
    /// the base does not absorb an effect; the effects are then fitted on the whole band).
    pub fn calibrate(&self, ds: &Dataset, start: &Parameters) -> Result<Base, DiagnoseError> {
        let (start, leakage_calibrated) = if self.opts.use_leakage {
            let (p, changed, _) = crate::leakage::leakage_calibrated(ds, start, self.log)
                .map_err(DiagnoseError::BadInput)?;
            (p, changed)
        } else {
            (*start, vec![])
        };
        (self.log)(&format!(
            "base calibration: {} sweeps of the training points for the sensitivities",
            1 + BASE_CANDIDATES.len()
        ));
        let cal_points = super::calibration_points(self.setup.train);
        let cal_setup = Setup {
            cfg: self.setup.cfg,
            train: &cal_points,
            deg_per_db: self.setup.deg_per_db,
        };
        let (mut calibration, coords) =
            calibrate::calibrate(&cal_setup, &self.setup, &start, self.opts, self.log)?;
        calibration.leakage = leakage_calibrated;
        Ok(Base {
            start,
            calibration,
            coords,
        })
    }

    /// Scan: every candidate at its scanned magnitudes on the calibrated base (one batch);
    /// each candidate's start, the candidates the model could not run, and the detection
    /// limits the scan gives (`diagnose/limits.rs`).
    pub fn scan(
        &self,
        base: &Base,
        effects: &[&'static Effect],
    ) -> (Vec<Scanned>, Failed, Vec<DetectionLimit>) {
        self.say(&format!(
            "scan, {} sweeps of the training points",
            SCAN.len() * effects.len()
        ));
        let cal = &base.calibration.fit;
        let (scanned, failed, runs) = super::scan(&self.setup, &cal.model, effects, self.opts);
        let limits = limits::detection_limits(&runs, cal, self.opts.criterion, self.opts.margin);
        (scanned, failed, limits)
    }

    /// Singles: each effect jointly with the calibrated base parameters, from the scan's
    /// start and the calibration (the calibrated base may have absorbed part of an effect:
    /// on the lower band a lag looks like a lower pilot gain; and each effect needs base
    /// values of its own: a delay and a sensor filter that look alike in phase want
    /// different pilot gains). Sorted best first.
    pub fn singles(&self, base: &Base, scanned: Vec<Scanned>) -> Vec<CandidateFit> {
        self.say(&format!("fitting {} candidates", scanned.len()));
        // Progress of the fits, with an ETA from the candidates done so far (their work is
        // not known ahead, only bounded by the patience).
        let fitting = servovalve_bench::progress::Progress::with_terminal(
            "fits",
            "candidates",
            scanned.len(),
            false,
        );
        let (t_fit, done) = (
            std::time::Instant::now(),
            std::sync::atomic::AtomicUsize::new(0),
        );
        let cal = &base.calibration.fit;
        let mut scanned: Vec<Scanned> = scanned
            .into_iter()
            .map(|s| super::with_base(&base.coords, cal, s))
            .collect();
        fit::seed_jacobians(
            &self.setup,
            &base.start,
            &mut scanned,
            cal.jacobian.as_ref(),
        );
        let mut fits: Vec<CandidateFit> = scanned
            .par_iter()
            .map(|s| {
                let mut f = fit_candidate(&self.setup, &base.start, s, self.opts, 0, false);
                calibrate::set_start_values(&mut f, &base.start);
                let k = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
                (self.log)(&fitting.text(k, t_fit.elapsed()));
                f
            })
            .collect();
        sort(&mut fits);
        self.restart(base, &mut fits);
        fits
    }

    /// Global fits (`diagnose/restart.rs`, issue 17 item 3): the single effects' fits that
    /// matter and look stuck (a base parameter on its bound, or far from the noise) fitted
    /// again from the calibrated base and from the start set, each with the effect at its
    /// fitted value (one batch of start sweeps, then the fits side by side); the best of
    /// the three kept. Sorted again.
    fn restart(&self, base: &Base, fits: &mut [CandidateFit]) {
        let cal = &base.calibration.fit;
        let Some(best) = fits.iter().find(|f| !f.id.is_pair()).map(|f| f.criterion) else {
            return;
        };
        let calibrated: Vec<f64> = base
            .coords
            .iter()
            .map(|c| pairs::found_theta(c, &[cal]).unwrap_or(0.0))
            .collect();
        let chosen: Vec<(usize, String, [Vec<f64>; 2])> = fits
            .iter()
            .enumerate()
            .filter_map(|(i, f)| {
                let why =
                    restart::needs_restart(f, &base.coords, cal.criterion, best, self.opts.margin)?;
                Some((
                    i,
                    why,
                    restart::restart_thetas(f, &base.coords, &calibrated),
                ))
            })
            .collect();
        if chosen.is_empty() {
            return;
        }
        self.say(&format!(
            "global fits: restarting {}",
            chosen
                .iter()
                .map(|(i, why, _)| format!("{} ({why})", fits[*i].id))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        let mut coords_of = vec![];
        let mut sets = vec![];
        for (i, _, thetas) in &chosen {
            let mut coords = base.coords.clone();
            coords.extend(fits[*i].id.coords());
            for t in thetas {
                sets.push(self.setup.params_at(&base.start, &coords, t));
            }
            coords_of.push(coords);
        }
        let mut runs = self.setup.try_residuals(&sets).into_iter();
        let mut starts: Vec<(usize, Scanned)> = vec![];
        for ((i, _, thetas), coords) in chosen.into_iter().zip(&coords_of) {
            let r: Vec<Option<nalgebra::DVector<f64>>> = thetas
                .iter()
                .map(|_| runs.next().and_then(|r| r.ok()))
                .collect();
            for s in restart::starts(&fits[i], coords, thetas.to_vec(), r) {
                starts.push((i, s));
            }
        }
        let (idx, mut scanned): (Vec<usize>, Vec<Scanned>) = starts.into_iter().unzip();
        fit::seed_jacobians(
            &self.setup,
            &base.start,
            &mut scanned,
            cal.jacobian.as_ref(),
        );
        let refits: Vec<CandidateFit> = scanned
            .par_iter()
            .map(|s| {
                let mut f = fit_candidate(&self.setup, &base.start, s, self.opts, 0, false);
                calibrate::set_start_values(&mut f, &base.start);
                f
            })
            .collect();
        let mut better = vec![];
        for (i, mut r) in idx.into_iter().zip(refits) {
            let f = &mut fits[i];
            let evaluations = r.evaluations + f.evaluations;
            f.evaluations = evaluations;
            if r.criterion < f.criterion {
                r.evaluations = evaluations;
                better.push(format!("{} by {:.1}", f.id, f.criterion - r.criterion));
                r.termination = format!(
                    "restarted (global fit; the first fit: {}, criterion {:.1}): {}",
                    f.termination, f.criterion, r.termination
                );
                *f = r;
            }
        }
        self.say(&format!(
            "global fits: {}",
            if better.is_empty() {
                "no restart improved its fit".to_string()
            } else {
                format!("improved {}", better.join(", "))
            }
        ));
        sort(fits);
    }

    /// Pairs (`diagnose/pairs.rs`), on the base parameters of the best single effect's
    /// (joint) fit: the calibrated base may have absorbed part of an effect. Adds the pairs'
    /// fits to `fits` (sorted again) and returns the pairs not fitted, with their predicted
    /// gain. (No single effect could be fitted at all when every scan failed: then no
    /// pairs.)
    pub fn pairs(&self, base: &Base, fits: &mut Vec<CandidateFit>) -> Vec<(Hypothesis, f64)> {
        if self.opts.pairs == 0 {
            return vec![];
        }
        // The best single effect's intervals now: its Jacobian screens its pairs.
        if let Some(best) = fits.first_mut() {
            let coords = super::coords_of_fit(best, &base.coords);
            fit::add_intervals(
                &self.setup,
                self.opts,
                coords.map(|c| (best, c.0, c.1)).into_iter().collect(),
            );
        }
        let Some(best_single) = fits.first().cloned() else {
            return vec![];
        };
        let cal = &base.calibration.fit;
        let pair_base = super::base_of(&best_single, &cal.model);
        let (pair_runs, skipped) =
            pairs::pair_starts(&self.setup, &pair_base, fits, cal.criterion, self.opts);
        if !skipped.is_empty() {
            self.say(&format!(
                "pairs not fitted, predicted to gain nothing over {}: {}",
                best_single.id,
                skipped
                    .iter()
                    .map(|(id, g)| format!("{id} ({g:+.1})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if pair_runs.is_empty() {
            return skipped;
        }
        self.say(&format!(
            "fitting {} pairs ({})",
            pair_runs.len(),
            pair_runs
                .iter()
                .map(|s| s.id.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        let k_base = base.coords.len();
        let pair_fits: Vec<CandidateFit> = pair_runs
            .par_iter()
            .map(|s| {
                let mut f = fit_candidate(&self.setup, &pair_base, s, self.opts, k_base, false);
                calibrate::set_start_values(&mut f, &base.start);
                f
            })
            .collect();
        fits.extend(pair_fits);
        sort(fits);
        // If a pair is the best hypothesis: the best PAIR_POOL pairs jointly with the base
        // parameters, and the best pair's look-alike (a member swapped for one of its
        // class), which the data cannot tell from it. On the best single effect's base a
        // pair can be handicapped (that base was bent to make up for the missing member:
        // with a 2 kHz band, the sensor filter's K_r at its bound left the true
        // delay+sensor 80 behind eddy+sensor, and 0.08 against 0.39 in SSR once refitted
        // with the base).
        if let Some(p) = fits.first().filter(|f| f.id.is_pair()).map(|f| f.id) {
            let top: Vec<Hypothesis> = fits
                .iter()
                .filter(|q| q.id.is_pair())
                .take(PAIR_POOL)
                .map(|q| q.id)
                .collect();
            let joint: Vec<Scanned> = fits
                .iter()
                .filter(|q| top.contains(&q.id) || q.id.look_alike_pair(p))
                .filter_map(|q| super::joint_from(&base.coords, &[q, &best_single, cal], q.id))
                .collect();
            self.refit_jointly(&base.start, &joint, fits, k_base);
        }
        skipped
    }

    /// Fits the starts `joint` jointly with the base parameters (their coordinates include
    /// them) from the start set, and keeps each refit that improves its candidate's
    /// criterion.
    fn refit_jointly(
        &self,
        start: &Parameters,
        joint: &[Scanned],
        fits: &mut [CandidateFit],
        k_base: usize,
    ) {
        if joint.is_empty() {
            return;
        }
        self.say(&format!(
            "joint fits of {} with the {} base parameters",
            joint
                .iter()
                .map(|s| s.id.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            k_base
        ));
        let refits: Vec<CandidateFit> = joint
            .par_iter()
            .map(|s| fit_candidate(&self.setup, start, s, self.opts, 0, false))
            .collect();
        for mut r in refits {
            calibrate::set_start_values(&mut r, start);
            if let Some(f) = fits.iter_mut().find(|f| f.id == r.id) {
                if r.criterion <= f.criterion {
                    *f = r;
                }
            }
        }
        sort(fits);
    }

    /// Intervals: standard errors and intervals of the fits within [`INTERVAL_MARGINS`]
    /// margins of the best (`fits` sorted best first), in one batch of sweeps. A fit's
    /// coordinates follow from its parameters: the calibrated base parameters (jointly
    /// fitted; none held) and its effects' (a pair on a fixed base holds the base's).
    pub fn intervals(&self, base: &Base, fits: &mut [CandidateFit]) {
        let Some(best) = fits.first().map(|f| f.criterion) else {
            return;
        };
        let limit = best + INTERVAL_MARGINS * self.opts.margin;
        let jobs: Vec<(&mut CandidateFit, Vec<Coord>, usize)> = fits
            .iter_mut()
            .filter(|f| f.criterion <= limit && !f.intervals)
            .filter_map(|f| {
                let (coords, k_held) = super::coords_of_fit(f, &base.coords)?;
                Some((f, coords, k_held))
            })
            .collect();
        self.say(&format!(
            "intervals of the {} hypotheses within {} of the best",
            jobs.len(),
            INTERVAL_MARGINS * self.opts.margin
        ));
        fit::add_intervals(&self.setup, self.opts, jobs);
    }

    /// Held-out: the calibrated base model joins the fits, and every fitted model is
    /// simulated on the held-out points (one batch); a candidate that fails there is dropped
    /// and listed as failed. Sorted best first again.
    pub fn held_out(
        &self,
        base: &Base,
        fits: &mut Vec<CandidateFit>,
        failed: &mut Failed,
    ) -> Result<(), DiagnoseError> {
        fits.push(base.calibration.fit.clone());
        self.say("simulating the held-out points");
        let models: Vec<Parameters> = fits.iter().map(|f| f.model).collect();
        for (f, r) in fits
            .iter_mut()
            .zip(simulate(&self.setup.cfg, &models, self.held))
        {
            match r {
                Ok(errs) => set_held_out(f, errs),
                Err(e) if f.id.is_base() => {
                    return Err(DiagnoseError::Model(format!(
                        "the base model on the held-out points: {e}"
                    )))
                }
                Err(e) => failed.push((f.id, format!("held-out points: {e}"))),
            }
        }
        fits.retain(|f| !f.held_out.is_empty());
        sort(fits);
        Ok(())
    }

    /// Final estimates of the ranking's pick and of the base model: every base parameter
    /// that matters ([`MIN_SENSITIVITY`]) fitted with the hypothesis's effect parameters,
    /// each under a prior of [`DiagnoseOptions::base_uncertainty`] about its start-set value
    /// (`fit::fit_with_prior`). The data determine some base parameters only together with
    /// an effect (the hysteresis' width trades against the feedback spring, which the base
    /// model alone cannot tell from the torque motor's gain), so holding them at the start
    /// set biases the effect. The verdict is made on the fits before (the hypotheses
    /// compared with the same freedom, each keeping its criterion); the values, the extended
    /// model and the held-out errors are the final estimate's. Each replaces its fit (with
    /// its held-out errors and predictive uncertainties there: the held-out test weighs
    /// errors by them where the extension is worse in RMS, and the verdict's model is judged
    /// against them, `diagnose/adequacy.rs`); a final estimate the model cannot run on the
    /// held-out points is not used.
    pub fn final_estimates(
        &self,
        base: &Base,
        fits: &mut [CandidateFit],
        pick: Hypothesis,
    ) -> Finals {
        let finals = self.fit_finals(
            &base.start,
            fits,
            &[pick, Hypothesis::Base],
            &base.calibration.sensitivities,
        );
        let models: Vec<Parameters> = finals.iter().map(|f| f.0.model).collect();
        let mut out = vec![];
        for ((mut g, coords), r) in
            finals
                .into_iter()
                .zip(simulate(&self.setup.cfg, &models, self.held))
        {
            if let (Ok(errs), Some(i)) = (r, fits.iter().position(|f| f.id == g.id)) {
                set_held_out(&mut g, errs);
                out.push((i, coords));
                fits[i] = g;
            }
        }
        for (i, coords) in &out {
            fits[*i].held_sd =
                fit::predictive_sd(&self.setup, &fits[*i], coords, self.held).unwrap_or_default();
        }
        out
    }

    /// The final-estimate fits of the hypotheses `ids` (see [`Run::final_estimates`]), each
    /// with its coordinates.
    fn fit_finals(
        &self,
        start: &Parameters,
        fits: &[CandidateFit],
        ids: &[Hypothesis],
        sensitivities: &[BaseSensitivity],
    ) -> Vec<(CandidateFit, Vec<Coord>)> {
        let opts = self.opts;
        if opts.base_uncertainty <= 0.0 {
            return vec![];
        }
        // The base parameters that matter at all: a 10 % change moves the training residuals
        // by at least MIN_SENSITIVITY RMS (the others stay at their start values).
        let base: Vec<Coord> = sensitivities
            .iter()
            .filter(|b| b.effect_10pct >= MIN_SENSITIVITY)
            .filter_map(|b| BASE_CANDIDATES.iter().find(|n| **n == b.name))
            .filter(|n| {
                by_name(n)
                    .and_then(|d| start.get_real(d.vr))
                    .is_some_and(|v| v > 0.0)
            })
            .map(|n| calibrate::base_coord(n, start))
            .collect();
        let mut targets: Vec<&CandidateFit> = vec![];
        for id in ids {
            if let Some(f) = fits
                .iter()
                .find(|f| f.id == *id && !targets.iter().any(|t| t.id == f.id))
            {
                targets.push(f);
            }
        }
        self.say(&format!(
            "final estimates of {} with {} under a {:.0} % prior",
            targets
                .iter()
                .map(|f| f.id.to_string())
                .collect::<Vec<_>>()
                .join(" and "),
            base.iter()
                .map(|c| c.par.name)
                .collect::<Vec<_>>()
                .join(", "),
            100.0 * opts.base_uncertainty
        ));
        targets
            .par_iter()
            .map(|f| {
                let effect = f.id.coords();
                let mut g =
                    fit::fit_with_prior(&self.setup, f, &base, &effect, opts.base_uncertainty, opts);
                calibrate::set_start_values(&mut g, start);
                g.criterion = f.criterion;
                g.termination = format!(
                    "{FINAL}, every base parameter that matters under a {:.0} % prior (ranked by the fit before: {}): {}",
                    100.0 * opts.base_uncertainty,
                    f.termination,
                    g.termination
                );
                g.evaluations += f.evaluations;
                let mut coords = base.clone();
                coords.extend(effect);
                (g, coords)
            })
            .collect()
    }

    /// Confirm: the ranking's decision checked on the held-out part (an effect that predicts
    /// it worse than the base model is not named), then against the noise (the model the
    /// verdict rests on must fit: the noise on the training band, its predictive uncertainty
    /// on the held-out band; else the verdict is "partly explained"), and the pick's final
    /// estimate in words.
    pub fn confirm(&self, ranked: Decision, fits: &[CandidateFit], finals: &Finals) -> Decision {
        let opts = self.opts;
        let pick = ranked.ruling.pick();
        let Decision {
            ruling,
            explanation,
            separating_test,
        } = confirm_on_held_out(ranked, fits, opts);
        let judged = ruling.pick();
        let (ruling, mut explanation) = match fit_of(fits, judged) {
            Some(f) => {
                match adequacy::remainder(f, self.setup.train, fits, opts.deg_per_db, ruling.kind())
                {
                    Some(r) => {
                        let e = format!(
                            "{}; the ranking alone said: {explanation}",
                            adequacy::text(&r)
                        );
                        (Ruling::PartlyExplained(Box::new(r)), e)
                    }
                    None => {
                        let e = format!(
                        "{explanation}; {} fits to the noise (training scatter {:.2} x the noise, held-out errors {:.2} x their predictive uncertainty; at most {FIT_RATIO} each)",
                        if judged.is_base() { "the calibrated base model" } else { "its extended model" },
                        adequacy::train_ratio(f),
                        adequacy::held_ratio(f, opts.deg_per_db)
                    );
                        (ruling, e)
                    }
                }
            }
            None => (ruling, explanation),
        };
        if let Some(f) = finals.iter().map(|(i, _)| &fits[*i]).find(|f| f.id == pick) {
            explanation += &format!(
                "; {FINAL} of {} with every base parameter that matters under a {:.0} % prior about the start set: {}",
                f.id,
                100.0 * opts.base_uncertainty,
                describe_values(f)
            );
        }
        Decision {
            ruling,
            explanation,
            separating_test,
        }
    }

    /// Base uncertainty: the extended model's (`chosen`'s) intervals that include the
    /// uncertainty of the base parameters not calibrated (`diagnose/consider.rs`); returns
    /// its index in the fits and its coordinates.
    pub fn base_uncertainty(
        &self,
        base: &Base,
        fits: &mut [CandidateFit],
        chosen: Hypothesis,
        finals: &Finals,
    ) -> (Option<usize>, Option<Vec<Coord>>) {
        let at = fits.iter().position(|f| f.id == chosen);
        let coords = at.and_then(|i| chosen_coords(&fits[i], i, finals, &base.coords));
        if let (Some(i), Some(coords)) = (at, &coords) {
            consider::add_base_uncertainty(&self.setup, &mut fits[i], coords, self.opts);
        }
        (at, coords)
    }

    /// Advice (`diagnose/design.rs`): a further test when an effect parameter of the
    /// extended model (at `at` in the fits, coordinates `coords`) is loosely determined;
    /// and for every verdict that names no effect (issue 17, item 4): for look-alikes, the
    /// test that tells them apart, else the test that lowers the loosest detection limit.
    pub fn advice(
        &self,
        ruling: &Ruling,
        fits: &[CandidateFit],
        (at, coords): (Option<usize>, Option<Vec<Coord>>),
        detection_limits: &[DetectionLimit],
    ) -> Option<TestAdvice> {
        let train = self.setup.train;
        let all_points: Vec<Point> = train.iter().chain(self.held).copied().collect();
        let own = match (at, &coords) {
            (Some(i), Some(coords)) if !fits[i].id.is_base() => {
                advice_for(&self.setup, &fits[i], coords, &all_points)
            }
            _ => None,
        };
        let (criterion, margin) = (self.opts.criterion, self.opts.margin);
        let test_advice = match (ruling, own) {
            (_, Some(a)) => Some(a),
            (Ruling::Named(_), None) => None,
            (Ruling::Ambiguous(ids), None) => {
                let fit_of = |id: &Hypothesis| fit_of(fits, *id);
                match (fit_of(&ids[0]), ids.get(1).and_then(fit_of)) {
                    (Some(a), Some(b)) => design::advise_look_alikes(
                        &self.setup,
                        a,
                        b,
                        &all_points,
                        criterion,
                        margin,
                    ),
                    _ => None,
                }
            }
            (_, None) => at.and_then(|i| {
                design::advise_detection(
                    &self.setup,
                    &fits[i],
                    detection_limits,
                    &all_points,
                    criterion,
                    margin,
                )
            }),
        };
        if let Some(a) = &test_advice {
            self.say(&format!("a further test: {}", a.test));
        }
        test_advice
    }

    /// Report: what of the start set is off (in the extended model's own fit of the base
    /// parameters if it is a joint fit, else in the calibrated base it was fitted on), the
    /// explanation's last sentences, the ranking per amplitude, and the diagnosis.
    pub fn report(
        &self,
        ds: &Dataset,
        base: Base,
        fits: Vec<CandidateFit>,
        r: Report,
    ) -> Diagnosis {
        let opts = self.opts;
        let Base {
            start,
            mut calibration,
            ..
        } = base;
        let Decision {
            ruling,
            mut explanation,
            separating_test,
        } = r.decision;
        let base = base_fit(&fits);
        let ext = fit_of(&fits, r.chosen).expect("a fit");
        let joint = ext
            .parameters
            .iter()
            .any(|p| BASE_CANDIDATES.contains(&p.name.as_str()));
        let own = if joint { ext } else { &calibration.fit };
        calibration.off = calibrate::off_in(own, &start, true);
        calibration.off_if_others_nominal = calibrate::off_in(own, &start, false)
            .into_iter()
            .filter(|o| !calibration.off.iter().any(|p| p.0 == o.0))
            .collect();
        if !calibration.off.is_empty() {
            explanation += &format!(
                "; the start set is off in {} (calibrated; {}: {})",
                calibration
                    .off
                    .iter()
                    .map(|o| o.0.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                if opts.base_uncertainty > 0.0 {
                    format!("{:.0} % intervals that include a {:.0} % uncertainty of each uncalibrated base parameter", 100.0 * opts.confidence, 100.0 * opts.base_uncertainty)
                } else {
                    format!("{:.0} % intervals", 100.0 * opts.confidence)
                },
                output::off_list(&calibration.off)
            );
        }
        if !calibration.off_if_others_nominal.is_empty() {
            explanation += &format!(
                "; {} would be off if the uncalibrated base parameters were at their start values ({}), but with their assumed {:.0} % uncertainty it may stand in for one of them",
                calibration.off_if_others_nominal.iter().map(|o| o.0.as_str()).collect::<Vec<_>>().join(", "),
                output::off_list(&calibration.off_if_others_nominal),
                100.0 * opts.base_uncertainty
            );
        }
        let per_amplitude = rank_per_amplitude(self.setup.train, &fits, opts);
        if !matches!(ruling, Ruling::Named(_)) && !r.detection_limits.is_empty() {
            explanation += &format!("; {}", limits::text(&r.detection_limits));
        }
        Diagnosis {
            detection_limits: r.detection_limits,
            per_amplitude,
            test_advice: r.test_advice,
            data_name: ds.name.clone(),
            synthetic: ds.synthetic,
            warnings: ds.warnings.clone(),
            split: r.split,
            n_train: self.setup.train.len(),
            n_held: self.held.len(),
            criterion: opts.criterion,
            margin: opts.margin,
            deg_per_db: opts.deg_per_db,
            base_uncertainty: opts.base_uncertainty,
            held_rms_base: (base.held_rms_dB, base.held_rms_deg),
            held_rms_extended: (ext.held_rms_dB, ext.held_rms_deg),
            parameter_set: differing(&ext.model),
            held_out: before_and_after(base, ext),
            calibration,
            chosen: r.chosen.to_string(),
            verdict: ruling.verdict(),
            explanation,
            separating_test,
            failed: r.failed,
            pairs_not_fitted: r.pairs_not_fitted,
            candidates: fits,
            elapsed_s: self.t0.elapsed().as_secs_f64(),
            sine_tests: 0,
            sensitivity_runs: 0,
        }
    }
}

/// What the report stage gathers from the stages before.
pub(super) struct Report {
    pub split: String,
    pub failed: Failed,
    pub pairs_not_fitted: Vec<(Hypothesis, f64)>,
    pub detection_limits: Vec<DetectionLimit>,
    pub decision: Decision,
    pub chosen: Hypothesis,
    pub test_advice: Option<TestAdvice>,
}

/// The sine-test setup of a data set on the training points `train`.
pub(super) fn setup<'a>(ds: &Dataset, opts: &DiagnoseOptions, train: &'a [Point]) -> Setup<'a> {
    Setup {
        cfg: SineTestConfig {
            settle_cycles: opts.settle_cycles.max(1),
            fit_cycles: opts.fit_cycles.max(1),
            ..SineTestConfig::fast(ds.supply_pressure_Pa, ds.tank_pressure_Pa)
        },
        train,
        deg_per_db: opts.deg_per_db,
    }
}

/// Sorts fits best criterion first (stable: ties keep their order).
fn sort(fits: &mut [CandidateFit]) {
    fits.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
}

/// A fit's held-out errors and their RMS.
fn set_held_out(f: &mut CandidateFit, errs: Vec<PointError>) {
    f.held_rms_dB = super::rms(errs.iter().map(|e| e.gain_error_dB));
    f.held_rms_deg = super::rms(errs.iter().map(|e| e.phase_error_deg));
    f.held_out = errs;
}

/// The coordinates of the extended model's fit `f` (at index `i` of the fits): its final
/// estimate's (`finals`, by index; its base set is the sensitive parameters', not the
/// calibration's), else the calibrated base parameters `base` (for the base model) or its
/// fit's with them.
fn chosen_coords(
    f: &CandidateFit,
    i: usize,
    finals: &Finals,
    base: &[Coord],
) -> Option<Vec<Coord>> {
    match finals.iter().find(|(k, _)| *k == i) {
        Some((_, c)) => Some(c.clone()),
        None if f.id.is_base() => Some(base.to_vec()),
        None => super::coords_of_fit(f, base).map(|c| c.0),
    }
}

/// The further test for the extended model's fit `f` (an effect, coordinates `coords`, its
/// effects' last), from all measured points.
fn advice_for(
    setup: &Setup,
    f: &CandidateFit,
    coords: &[Coord],
    all: &[Point],
) -> Option<TestAdvice> {
    let k_base = coords.len().checked_sub(f.id.coords().len())?;
    design::advise(setup, f, coords, k_base, all)
}

/// Base and extended model's errors side by side at each held-out point.
fn before_and_after(base: &CandidateFit, ext: &CandidateFit) -> Vec<super::HeldOutPoint> {
    base.held_out
        .iter()
        .zip(&ext.held_out)
        .map(|(b, e)| super::HeldOutPoint {
            amplitude_pct: b.amplitude_pct,
            supply_Pa: b.supply_Pa,
            frequency_Hz: b.frequency_Hz,
            base_gain_dB: b.gain_error_dB,
            base_phase_deg: b.phase_error_deg,
            extended_gain_dB: e.gain_error_dB,
            extended_phase_deg: e.phase_error_deg,
        })
        .collect()
}
