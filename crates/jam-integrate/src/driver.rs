//! The shear driver: owns the particles, the force field and the stepper,
//! keeps the strain as exact bookkeeping of the integer step count, and calls
//! observers every `k` steps.

use glam::DVec2;
use jam_core::{
    BuildState, CoreError, ForceError, ForceField, LeesEdwardsBox, PairSums, Particles, Request,
    StepHint,
};
use thiserror::Error;

use crate::stepper::{StepContext, StepFailure, Stepper};

/// Default bound on the nonaffine displacement of any particle in one step
/// (units of the small diameter). Stable dynamics at `dt = 0.2` moves
/// particles by at most a few hundredths per step in steady shear and by up
/// to ~0.3 in the first steps from a random start; an unstable integration
/// grows geometrically and crosses this bound long before any NaN appears.
pub const DEFAULT_MAX_DISPLACEMENT: f64 = 0.5;

/// Parameters of the sheared dynamics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearParams {
    /// Shear rate `gammadot` (units of `1/t0`; positive, zero or negative).
    pub shear_rate: f64,
    /// Time step `dt` (units of `t0`; default 0.2).
    pub dt: f64,
    /// Drag coefficient `k_d` (default 1).
    pub k_d: f64,
    /// Instability bound on the nonaffine displacement per step.
    pub max_displacement: f64,
}

impl ShearParams {
    /// Shear at `shear_rate` with `dt = 0.2`, `k_d = 1` and the default bound.
    pub fn new(shear_rate: f64) -> Self {
        Self {
            shear_rate,
            dt: 0.2,
            k_d: 1.0,
            max_displacement: DEFAULT_MAX_DISPLACEMENT,
        }
    }

    /// Set the time step.
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// Check every field, naming the first bad one.
    ///
    /// # Errors
    /// [`RunError::InvalidParameter`].
    pub fn validate(&self) -> Result<(), RunError> {
        let bad = |name: &'static str, value: f64, expected: &'static str| {
            Err(RunError::InvalidParameter {
                name,
                value: value.to_string(),
                expected,
            })
        };
        if !self.shear_rate.is_finite() {
            return bad("shear_rate", self.shear_rate, "a finite shear rate");
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("dt", self.dt, "a finite time step > 0");
        }
        if !(self.k_d.is_finite() && self.k_d > 0.0) {
            return bad("k_d", self.k_d, "a finite drag coefficient > 0");
        }
        if !(self.max_displacement.is_finite() && self.max_displacement > 0.0) {
            return bad(
                "max_displacement",
                self.max_displacement,
                "a finite displacement bound > 0",
            );
        }
        Ok(())
    }
}

/// Why a run stopped early. The driver's state is the last good step.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RunError {
    /// The integration became unstable.
    #[error(
        "step {step} (strain {strain:.6}): a particle moved {displacement:.3e} (nonaffine) in one step, beyond the bound {bound}; the integration is unstable: use a smaller dt (now {dt})"
    )]
    Unstable {
        /// Step that failed (the state is that of the step before).
        step: u64,
        /// Strain at the start of the failed step.
        strain: f64,
        /// The displacement that crossed the bound (NaN for a non-finite coordinate).
        displacement: f64,
        /// The bound.
        bound: f64,
        /// The time step in use.
        dt: f64,
    },
    /// A parameter is out of range.
    #[error("invalid {name} = {value}: {expected}")]
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// Its value, printed.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// The configuration is unusable.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// The force field failed even after a rebuild.
    #[error("step {step}: {source}")]
    Force {
        /// The failing step.
        step: u64,
        /// The force-field error.
        source: ForceError,
    },
    /// An observer reported an error.
    #[error("observer failed at step {step}: {source}")]
    Observer {
        /// The step observed.
        step: u64,
        /// The observer's error.
        source: ObserverError,
    },
}

/// A number of steps as a whole count: the nearest integer when within
/// `1e-9` of it (so that `0.3 / (1e-4 * 0.2) = 14999.999...` is 15000), else
/// rounded up, so that an interval is never cut short. The one conversion
/// from strain (or time) to steps; see [`steps_for_interval`].
pub fn whole_steps(steps: f64) -> u64 {
    let nearest = steps.round();
    if (steps - nearest).abs() < 1e-9 * nearest.max(1.0) {
        nearest as u64
    } else {
        steps.ceil() as u64
    }
}

/// Steps for a strain `interval` at `shear_rate` and `dt` (time units at
/// zero rate), by [`whole_steps`]: at least 1 for a positive interval, 0 for
/// an interval `<= 0` (never taken).
///
/// ```
/// use jam_integrate::steps_for_interval;
/// assert_eq!(steps_for_interval(0.3, 1e-4, 0.2), 15000); // not 14999
/// assert_eq!(steps_for_interval(0.01, 1e-3, 0.3), 34); // 33.3 rounded up
/// assert_eq!(steps_for_interval(1e-9, 1e-3, 0.2), 1);
/// assert_eq!(steps_for_interval(0.0, 1e-3, 0.2), 0);
/// assert_eq!(steps_for_interval(2.0, 0.0, 0.5), 4); // time at zero rate
/// ```
pub fn steps_for_interval(interval: f64, shear_rate: f64, dt: f64) -> u64 {
    // NaN counts as no interval, like a non-positive one.
    if interval.is_nan() || interval <= 0.0 {
        return 0;
    }
    whole_steps(interval / strain_per_step(shear_rate, dt)).max(1)
}

/// The strain one step advances, `|shear_rate| dt` (the time `dt` at zero
/// rate): what [`steps_for_interval`] divides an interval by, and what a
/// count of steps is multiplied by to give the strain it covered.
///
/// ```
/// use jam_integrate::{steps_for_interval, strain_per_step};
/// // 0.01 strain at 3e-4 is 166.67 steps, taken as 167: 0.01002 strain.
/// let covered = steps_for_interval(0.01, 3e-4, 0.2) as f64 * strain_per_step(3e-4, 0.2);
/// assert!((covered - 0.01002).abs() < 1e-12);
/// assert_eq!(strain_per_step(0.0, 0.5), 0.5);
/// ```
pub fn strain_per_step(shear_rate: f64, dt: f64) -> f64 {
    if shear_rate == 0.0 {
        dt
    } else {
        (shear_rate * dt).abs()
    }
}

/// Error type observers return.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// A configuration as handed to observers, with the forces of one evaluation.
#[derive(Debug)]
pub struct Frame<'a> {
    /// Steps taken since the driver's strain origin.
    pub step: u64,
    /// Strain `gamma`.
    pub strain: f64,
    /// Time `t` (units of `t0`).
    pub time: f64,
    /// The box at this strain.
    pub bx: LeesEdwardsBox,
    /// Shear rate `gammadot`.
    pub shear_rate: f64,
    /// Drag `k_d`, so that `dv_i = forces[i] / k_d`.
    pub k_d: f64,
    /// The particles (memory order; `particles.pos` may be unwrapped).
    pub particles: &'a Particles,
    /// Positions wrapped into `[0, L)^2`, in the same order.
    pub positions: &'a [DVec2],
    /// Elastic forces `F_i` at this configuration.
    pub forces: &'a [DVec2],
    /// The pair sums the observers asked for.
    pub sums: &'a PairSums,
}

impl Frame<'_> {
    /// Nonaffine velocity `dv_i = F_i / k_d` of particle at memory index `i`.
    pub fn nonaffine_velocity(&self, i: usize) -> DVec2 {
        self.forces[i] / self.k_d
    }

    /// Full velocity `v_i = u(y_i) + dv_i`, with `y_i` wrapped.
    pub fn velocity(&self, i: usize) -> DVec2 {
        self.bx
            .affine_velocity(self.shear_rate, self.positions[i].y)
            + self.nonaffine_velocity(i)
    }
}

/// Something that looks at the configuration every few steps.
pub trait Observer {
    /// The pair sums this observer needs from the force evaluation it sees.
    fn request(&self) -> Request {
        Request::FORCES
    }
    /// Look at one frame.
    ///
    /// # Errors
    /// Any error stops the run with [`RunError::Observer`].
    fn observe(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError>;
}

/// An observer that does nothing (for runs without observation).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _frame: &Frame<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
}

impl<F: FnMut(&Frame<'_>) -> Result<(), ObserverError>> Observer for F {
    fn observe(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self(frame)
    }
}

/// Several observers seen as one: the request is the union, each observes in turn.
pub struct Observers<'a>(pub Vec<&'a mut dyn Observer>);

impl Observer for Observers<'_> {
    fn request(&self) -> Request {
        self.0
            .iter()
            .fold(Request::FORCES, |r, o| r.union(o.request()))
    }
    fn observe(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        for o in &mut self.0 {
            o.observe(frame)?;
        }
        Ok(())
    }
}

/// Summary of a call to [`ShearDriver::run_steps`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunSummary {
    /// Steps taken.
    pub steps: u64,
    /// Force evaluations made by the stepper (observation excluded).
    pub force_evaluations: u64,
    /// Neighbour rebuilds during the call.
    pub rebuilds: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Wall-clock seconds of those spent in neighbour rebuilds
    /// ([`ForceField::build_seconds`]; 0 for fields without a list).
    pub build_seconds: f64,
}

/// Drives a sheared simulation.
///
/// The strain after `step` steps is `strain_origin + shear_rate * dt * step`,
/// computed from the integer count, never accumulated.
///
/// ```
/// use jam_core::{Bidisperse, Harmonic, VerletList};
/// use jam_integrate::{Heun, NoObserver, ShearDriver, ShearParams};
/// let (particles, bx) = Bidisperse::new(128, 0.8433).seed(1).build()?;
/// let field = VerletList::new(Harmonic::default(), 0.3)?;
/// let mut driver = ShearDriver::new(
///     particles, bx, ShearParams::new(1e-3), Box::new(field), Box::new(Heun::new()),
/// )?;
/// driver.run_steps(100, 0, &mut NoObserver)?;
/// assert!((driver.strain() - 100.0 * 1e-3 * 0.2).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct ShearDriver {
    /// The particles (memory order may change at neighbour rebuilds). After
    /// moving them between steps, call
    /// [`rebuild_barrier`](Self::rebuild_barrier): the next step's neighbour
    /// check would otherwise trust the last step's displacement bound (a
    /// stale list is still caught by the force evaluation and rebuilt, but
    /// the trajectory may then differ in its last bits).
    pub particles: Particles,
    /// Box side `L`.
    pub length: f64,
    /// Strain at step 0.
    pub strain_origin: f64,
    /// Time at step 0.
    pub time_origin: f64,
    /// Steps taken since the origin.
    pub step: u64,
    params: ShearParams,
    field: Box<dyn ForceField>,
    stepper: Box<dyn Stepper>,
    last_displacement: f64,
    /// The last step's [`StepReport::flow_displacement`], while nothing else
    /// has moved the particles since.
    flow_displacement: Option<f64>,
    forces: Vec<DVec2>,
    wrapped: Vec<DVec2>,
}

impl ShearDriver {
    /// A driver starting from `particles` in `bx` (its strain is the origin).
    ///
    /// # Errors
    /// [`RunError::InvalidParameter`] or [`RunError::Core`] for bad input.
    pub fn new(
        particles: Particles,
        bx: LeesEdwardsBox,
        params: ShearParams,
        field: Box<dyn ForceField>,
        stepper: Box<dyn Stepper>,
    ) -> Result<Self, RunError> {
        params.validate()?;
        particles.validate()?;
        if !(bx.length.is_finite() && bx.length > 0.0 && bx.strain.is_finite()) {
            return Err(RunError::InvalidParameter {
                name: "box",
                value: format!("L = {}, strain = {}", bx.length, bx.strain),
                expected: "a finite box side > 0 and a finite strain",
            });
        }
        if bx.length < 2.0 * particles.max_diameter() {
            return Err(CoreError::BoxTooSmall {
                length: bx.length,
                max_diameter: particles.max_diameter(),
            }
            .into());
        }
        Ok(Self {
            particles,
            length: bx.length,
            strain_origin: bx.strain,
            time_origin: 0.0,
            step: 0,
            params,
            field,
            stepper,
            last_displacement: 0.0,
            flow_displacement: None,
            forces: Vec::new(),
            wrapped: Vec::new(),
        })
    }

    /// The dynamics parameters.
    pub fn params(&self) -> ShearParams {
        self.params
    }

    /// Change the shear rate from now on: the current strain becomes the new
    /// origin, so bookkeeping stays exact in the step count.
    ///
    /// # Errors
    /// [`RunError::InvalidParameter`] for a non-finite rate.
    pub fn set_shear_rate(&mut self, shear_rate: f64) -> Result<(), RunError> {
        let params = ShearParams {
            shear_rate,
            ..self.params
        };
        params.validate()?;
        self.strain_origin = self.strain();
        self.time_origin = self.time();
        self.step = 0;
        self.params = params;
        Ok(())
    }

    /// Strain after `step` steps: `strain_origin + gammadot dt step`.
    pub fn strain_at(&self, step: u64) -> f64 {
        self.strain_origin + self.params.shear_rate * self.params.dt * step as f64
    }

    /// Current strain `gamma`.
    pub fn strain(&self) -> f64 {
        self.strain_at(self.step)
    }

    /// Current time `t = time_origin + dt * step`.
    pub fn time(&self) -> f64 {
        self.time_origin + self.params.dt * self.step as f64
    }

    /// The box at the current strain.
    pub fn current_box(&self) -> LeesEdwardsBox {
        LeesEdwardsBox::new(self.length, self.strain())
    }

    /// The stepper's name.
    pub fn stepper_name(&self) -> &'static str {
        self.stepper.name()
    }

    /// Largest nonaffine displacement of the last step (it sizes the
    /// neighbour-list look-ahead, so a checkpoint must keep it for a
    /// bit-exact restart).
    pub fn last_displacement(&self) -> f64 {
        self.last_displacement
    }

    /// Restore the value of [`last_displacement`](Self::last_displacement)
    /// from a checkpoint.
    pub fn set_last_displacement(&mut self, d: f64) {
        self.last_displacement = d;
    }

    /// Make the force field rebuild its neighbour structures at the next
    /// step. A run whose checkpoints cannot carry a [`RestartState`] (a
    /// field without build state) calls this at every checkpoint, so that a
    /// restart (which then necessarily rebuilds) follows the same bits as
    /// the run that was never interrupted.
    pub fn rebuild_barrier(&mut self) {
        self.field.invalidate();
        self.flow_displacement = None;
    }

    /// Neighbour rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.field.rebuilds()
    }

    /// Advance one step, rebuilding neighbour structures as needed.
    ///
    /// # Errors
    /// [`RunError::Unstable`] (state unchanged), [`RunError::Force`].
    pub fn step_once(&mut self) -> Result<(), RunError> {
        let ctx = StepContext {
            box_start: self.current_box(),
            box_end: LeesEdwardsBox::new(self.length, self.strain_at(self.step + 1)),
            shear_rate: self.params.shear_rate,
            dt: self.params.dt,
            k_d: self.params.k_d,
        };
        let mut hint = StepHint {
            strain_ahead: ctx.box_end.strain,
            displacement_ahead: 1.5 * self.last_displacement,
            moved_since_prepare: self.flow_displacement.take(),
        };
        for attempt in 0..3 {
            self.field
                .prepare(&mut self.particles, &ctx.box_start, hint)?;
            match self.stepper.step(
                &ctx,
                &mut self.particles,
                self.field.as_mut(),
                self.params.max_displacement,
            ) {
                Ok(report) => {
                    self.last_displacement = report.max_displacement;
                    self.flow_displacement = report.flow_displacement;
                    self.step += 1;
                    return Ok(());
                }
                Err(StepFailure::Unstable { displacement }) => {
                    return Err(RunError::Unstable {
                        step: self.step + 1,
                        strain: ctx.box_start.strain,
                        displacement,
                        bound: self.params.max_displacement,
                        dt: self.params.dt,
                    });
                }
                Err(StepFailure::Force(ForceError::StaleNeighbourList { moved, .. }))
                    if attempt < 2 =>
                {
                    // The step moved particles further than foreseen: rebuild
                    // at the accepted positions with room for that motion.
                    self.field.invalidate();
                    hint.moved_since_prepare = None;
                    let moved = if moved.is_finite() { moved } else { 0.0 };
                    hint.displacement_ahead = hint
                        .displacement_ahead
                        .max(2.0 * moved)
                        .max(1.5 * self.last_displacement);
                }
                Err(StepFailure::Force(source)) => {
                    return Err(RunError::Force {
                        step: self.step + 1,
                        source,
                    });
                }
            }
        }
        Err(RunError::Force {
            step: self.step + 1,
            source: ForceError::StaleNeighbourList {
                moved: f64::NAN,
                strain: 0.0,
            },
        })
    }

    /// Take `steps` steps, calling `observer` after every step whose count is
    /// a multiple of `every` (never when `every = 0`).
    ///
    /// # Errors
    /// The first [`RunError`]; steps already taken stay taken.
    pub fn run_steps(
        &mut self,
        steps: u64,
        every: u64,
        observer: &mut dyn Observer,
    ) -> Result<RunSummary, RunError> {
        let start = std::time::Instant::now();
        let rebuilds0 = self.rebuilds();
        let build_seconds0 = self.field.build_seconds();
        for _ in 0..steps {
            self.step_once()?;
            if every > 0 && self.step.is_multiple_of(every) {
                self.observe(observer)?;
            }
        }
        Ok(RunSummary {
            steps,
            force_evaluations: steps * self.stepper.force_evaluations() as u64,
            rebuilds: self.rebuilds() - rebuilds0,
            seconds: start.elapsed().as_secs_f64(),
            build_seconds: self.field.build_seconds() - build_seconds0,
        })
    }

    /// Steps needed from now to reach `target` strain (rounded up).
    ///
    /// # Errors
    /// [`RunError::InvalidParameter`] when the rate is zero or points away
    /// from the target.
    pub fn steps_to_strain(&self, target: f64) -> Result<u64, RunError> {
        let per_step = self.params.shear_rate * self.params.dt;
        let remaining = (target - self.strain()) / per_step;
        if !remaining.is_finite() || remaining < 0.0 {
            return Err(RunError::InvalidParameter {
                name: "target strain",
                value: target.to_string(),
                expected: "a strain reachable at the current (non-zero) shear rate",
            });
        }
        Ok(whole_steps(remaining))
    }

    /// Run until the strain reaches `target`, observing every `every` steps.
    ///
    /// # Errors
    /// As [`run_steps`](Self::run_steps) and [`steps_to_strain`](Self::steps_to_strain).
    pub fn run_to_strain(
        &mut self,
        target: f64,
        every: u64,
        observer: &mut dyn Observer,
    ) -> Result<RunSummary, RunError> {
        let steps = self.steps_to_strain(target)?;
        self.run_steps(steps, every, observer)
    }

    /// Evaluate forces at the current configuration and show them to `observer`.
    ///
    /// # Errors
    /// [`RunError::Force`] or [`RunError::Observer`].
    pub fn observe(&mut self, observer: &mut dyn Observer) -> Result<(), RunError> {
        let bx = self.current_box();
        let n = self.particles.len();
        self.forces.resize(n, DVec2::ZERO);
        let request = observer.request();
        // The particles have not moved since the last step's prepare (by
        // more than that step's flow displacement).
        let hint = StepHint {
            strain_ahead: bx.strain,
            displacement_ahead: 0.0,
            moved_since_prepare: self.flow_displacement,
        };
        self.field.prepare(&mut self.particles, &bx, hint)?;
        let sums = self
            .field
            .compute(
                &self.particles,
                &self.particles.pos,
                &bx,
                request,
                &mut self.forces,
            )
            .map_err(|source| RunError::Force {
                step: self.step,
                source,
            })?;
        self.wrapped.clear();
        self.wrapped
            .extend(self.particles.pos.iter().map(|&p| bx.wrap(p)));
        let frame = Frame {
            step: self.step,
            strain: bx.strain,
            time: self.time(),
            bx,
            shear_rate: self.params.shear_rate,
            k_d: self.params.k_d,
            particles: &self.particles,
            positions: &self.wrapped,
            forces: &self.forces,
            sums: &sums,
        };
        observer
            .observe(&frame)
            .map_err(|source| RunError::Observer {
                step: self.step,
                source,
            })
    }

    /// What a checkpoint needs to continue this run bit for bit from the
    /// current step (see [`restore`](Self::restore)); `None` when the force
    /// field keeps no build state or has not built yet.
    pub fn restart_state(&self) -> Option<RestartState> {
        let build = self.field.build_state()?;
        let order = self.particles.index_of_ids();
        let by_id = |v: &[DVec2]| order.iter().map(|&k| v[k]).collect::<Vec<_>>();
        Some(RestartState {
            build: BuildState {
                positions: by_id(&build.positions),
                ..build
            },
            positions: by_id(&self.particles.pos),
        })
    }

    /// Put the particles and the field back into a saved
    /// [`RestartState`]: the build is repeated from its positions, then each
    /// particle takes its saved (unwrapped) position. With the step count,
    /// time origin and [`set_last_displacement`](Self::set_last_displacement)
    /// also restored, the run continues with the bits of the run that was
    /// never stopped. The driver's particles must carry the same ids
    /// (`0..N`), diameters and species as the saved run.
    ///
    /// # Errors
    /// [`RunError::InvalidParameter`] for a state of the wrong size or
    /// non-finite values; [`RunError::Core`] when the field refuses it.
    pub fn restore(&mut self, state: &RestartState) -> Result<(), RunError> {
        let n = self.particles.len();
        let ids_ok = self.particles.id.iter().all(|&id| (id as usize) < n);
        let finite = state.positions.iter().all(|p| p.is_finite())
            && state.build.positions.iter().all(|p| p.is_finite());
        if state.positions.len() != n || state.build.positions.len() != n || !ids_ok || !finite {
            return Err(RunError::InvalidParameter {
                name: "restart state",
                value: format!(
                    "{} positions, {} build positions for {n} particles",
                    state.positions.len(),
                    state.build.positions.len()
                ),
                expected: "finite positions for every particle, ids 0..N",
            });
        }
        for k in 0..n {
            self.particles.pos[k] = state.build.positions[self.particles.id[k] as usize];
        }
        self.field
            .restore_build(&mut self.particles, self.length, &state.build)?;
        for k in 0..n {
            self.particles.pos[k] = state.positions[self.particles.id[k] as usize];
        }
        self.flow_displacement = None;
        Ok(())
    }

    /// The particles with positions wrapped into the box, sorted by id (for
    /// writing frames and checkpoints).
    pub fn snapshot(&self) -> Particles {
        let mut p = self.particles.clone();
        p.wrap(&self.current_box());
        p.sort_by_id();
        p
    }
}

/// The state that, with the step count, lets a run restart bit for bit at
/// any step: the force field's last neighbour build and the particles'
/// positions as they are in memory (unwrapped since that build), both
/// indexed by particle id. From [`ShearDriver::restart_state`], for
/// [`ShearDriver::restore`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RestartState {
    /// The last build, its positions indexed by id.
    pub build: BuildState,
    /// Current positions (not wrapped), indexed by id.
    pub positions: Vec<DVec2>,
}

/// Relax the large overlaps of a random packing before it is sheared.
///
/// A uniformly random start has pairs at almost zero distance, whose forces
/// move particles by up to `dt |F|` ~ 0.6 d_s in the first step at
/// `dt = 0.2`: beyond the instability bound at large N, where the worst pair
/// is worse. This runs the unsheared dynamics with Heun at `dt / 10` until
/// one step at `dt` would move no particle by more than `max_step`
/// (nonaffinely), or for at most `max_steps` small steps, and returns the
/// relaxed particles (wrapped, in id order) with the small steps taken.
/// The strain is untouched; the relaxation time is not counted as run time.
///
/// # Errors
/// [`RunError`] if the relaxation itself fails.
pub fn relax_overlaps(
    particles: Particles,
    bx: LeesEdwardsBox,
    field: Box<dyn ForceField>,
    dt: f64,
    max_step: f64,
    max_steps: u64,
) -> Result<(Particles, u64), RunError> {
    let small = dt / 10.0;
    let params = ShearParams::new(0.0).dt(small);
    let mut d = ShearDriver::new(particles, bx, params, field, Box::new(crate::Heun::new()))?;
    let mut steps = 0;
    while steps < max_steps {
        d.run_steps(10, 0, &mut NoObserver)?;
        steps += 10;
        // One step at dt moves a particle by ~ (dt / small) times what a small step did.
        if d.last_displacement() * (dt / small) <= max_step {
            break;
        }
    }
    Ok((d.snapshot(), steps))
}
