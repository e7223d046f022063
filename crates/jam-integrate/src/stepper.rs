//! Steppers for the overdamped equation of motion (docs/model.md, "Integrators"):
//! `dr_i/dt = u(y_i) + F_i / k_d`, `u(y) = gammadot (y - L/2) x̂`.

use glam::DVec2;
use jam_core::geometry::affine_flow_x;
use jam_core::{BlockUpdate, ForceError, ForceField, LeesEdwardsBox, Particles, max_ignoring_nan};

/// Everything a stepper needs to know about one step besides the particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepContext {
    /// The box at the start of the step (strain `gamma(t)`).
    pub box_start: LeesEdwardsBox,
    /// The box at the end of the step (strain `gamma(t + dt)`).
    pub box_end: LeesEdwardsBox,
    /// Shear rate `gammadot` (any sign, or 0).
    pub shear_rate: f64,
    /// Time step `dt` (units of `t0 = k_d d_s^2 / k_e`).
    pub dt: f64,
    /// Drag coefficient `k_d`.
    pub k_d: f64,
}

/// What a successful step reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Largest nonaffine displacement `|dt dv_i|` of any particle in the step
    /// (units of the small diameter).
    pub max_displacement: f64,
    /// Upper bound on any particle's displacement in the step relative to
    /// the host flow at its starting height,
    /// `max_i |r_i(t+dt) - r_i(t) - dt gammadot (y_i(t) - L/2) x|`, or `None`
    /// when the stepper cannot bound it. The driver passes it on as
    /// [`StepHint::moved_since_prepare`](jam_core::StepHint::moved_since_prepare),
    /// which lets a neighbour list skip measuring displacements at most steps.
    pub flow_displacement: Option<f64>,
}

/// Why a step did not complete. The particles are left as they were at the
/// start of the step.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum StepFailure {
    /// The force field could not evaluate (e.g. a stale neighbour list).
    Force(ForceError),
    /// A coordinate became non-finite or a particle moved (nonaffinely) more
    /// than the bound in one step.
    Unstable {
        /// The offending nonaffine displacement (may be NaN or infinite).
        displacement: f64,
    },
}

impl From<ForceError> for StepFailure {
    fn from(e: ForceError) -> Self {
        StepFailure::Force(e)
    }
}

/// An integration scheme for the overdamped dynamics.
///
/// A stepper owns its scratch buffers (allocated on the first step, reused
/// afterwards) and advances `particles.pos` by one step of `ctx.dt`, or
/// leaves them unchanged and reports a [`StepFailure`].
pub trait Stepper: Send {
    /// Short name (`"euler"`, `"heun"`).
    fn name(&self) -> &'static str;
    /// Force evaluations per step.
    fn force_evaluations(&self) -> usize;
    /// Advance one step. `max_displacement` is the instability bound on the
    /// nonaffine displacement of any particle in one step.
    ///
    /// # Errors
    /// [`StepFailure`], with the particles unchanged.
    fn step(
        &mut self,
        ctx: &StepContext,
        particles: &mut Particles,
        field: &mut dyn ForceField,
        max_displacement: f64,
    ) -> Result<StepReport, StepFailure>;
}

/// Forward Euler: `r(t+dt) = r(t) + dt [u(y) + F(r, t)/k_d]`.
#[derive(Clone, Debug, Default)]
pub struct Euler {
    forces: Vec<DVec2>,
    next: Vec<DVec2>,
}

impl Euler {
    /// A new Euler stepper.
    pub fn new() -> Self {
        Self::default()
    }
}

/// Heun (explicit trapezoid): predictor `r* = r + dt v(r, t)`, corrector
/// `r(t+dt) = r + dt/2 [v(r, t) + v(r*, t+dt)]`, the second force evaluated
/// at the Lees–Edwards offset of `t + dt` and the affine term at the
/// predictor's *unwrapped* `y*` (positions are never wrapped mid-step).
#[derive(Clone, Debug, Default)]
pub struct Heun {
    forces: Vec<DVec2>,
    forces_star: Vec<DVec2>,
    star: Vec<DVec2>,
}

impl Heun {
    /// A new Heun stepper.
    pub fn new() -> Self {
        Self::default()
    }
}

fn ensure_len(v: &mut Vec<DVec2>, n: usize) {
    if v.len() != n {
        v.clear();
        v.resize(n, DVec2::ZERO);
    }
}

/// Check a step's largest displacement and all new coordinates.
fn check_stable(max_disp: f64, bound: f64) -> Result<StepReport, StepFailure> {
    if max_disp.is_finite() && max_disp <= bound {
        Ok(StepReport {
            max_displacement: max_disp,
            flow_displacement: Some(max_disp),
        })
    } else {
        Err(StepFailure::Unstable {
            displacement: max_disp,
        })
    }
}

/// `m2`, or NaN when a coordinate in `out` is not finite: one vectorisable
/// pass over the block (in L1), not a branch per particle.
fn flag_non_finite(m2: f64, out: &[DVec2]) -> f64 {
    if out.iter().fold(true, |ok, p| ok & p.is_finite()) {
        m2
    } else {
        f64::NAN
    }
}

/// The explicit Euler update `r + dt [u(y) + F/k_d]` from `pos` (the Euler
/// step and the Heun predictor), run by the force field on each block as
/// soon as its forces are known ([`ForceField::compute_then_update`]).
#[derive(Clone, Copy)]
struct EulerUpdate<'a> {
    pos: &'a [DVec2],
    dt: f64,
    shear_rate: f64,
    inv_kd: f64,
    half_l: f64,
}

impl<'a> EulerUpdate<'a> {
    fn new(pos: &'a [DVec2], ctx: &StepContext) -> Self {
        Self {
            pos,
            dt: ctx.dt,
            shear_rate: ctx.shear_rate,
            inv_kd: 1.0 / ctx.k_d,
            half_l: 0.5 * ctx.box_start.length,
        }
    }
}

impl BlockUpdate for EulerUpdate<'_> {
    fn update(&self, start: usize, forces: &[DVec2], out: &mut [DVec2]) -> f64 {
        let Self {
            dt,
            shear_rate,
            inv_kd,
            half_l,
            ..
        } = *self;
        let pos = &self.pos[start..start + out.len()];
        let m2 = max_ignoring_nan(out.iter_mut().zip(pos).zip(forces).map(|((slot, &r), &f)| {
            let step_nonaffine = f * (dt * inv_kd);
            *slot =
                r + DVec2::new(affine_flow_x(dt * shear_rate, r.y, half_l), 0.0) + step_nonaffine;
            step_nonaffine.length_squared()
        }));
        flag_non_finite(m2, out)
    }
}

/// The Heun corrector `r + dt/2 [v(r, t) + v(r*, t+dt)]`, run by the force
/// field on each block of the corrector's evaluation as soon as its forces
/// `F(r*)` are known. `out` holds the block's `F(r, t)` on entry and is
/// overwritten entry by entry, after each is read, with the new positions
/// (the predictor positions cannot take them: the force loop still reads
/// them for other blocks). The affine term uses the predictor's unwrapped
/// `y*`.
struct HeunCorrector<'a> {
    /// `pos` (r(t)) and the step's constants.
    euler: EulerUpdate<'a>,
    /// The predictor positions r*.
    star: &'a [DVec2],
}

impl BlockUpdate for HeunCorrector<'_> {
    fn update(&self, start: usize, forces_star: &[DVec2], out: &mut [DVec2]) -> f64 {
        let EulerUpdate {
            pos,
            dt,
            shear_rate: rate,
            inv_kd,
            half_l,
        } = self.euler;
        let half_dt = 0.5 * dt;
        let range = start..start + out.len();
        let m2 = max_ignoring_nan(
            out.iter_mut()
                .zip(&pos[range.clone()])
                .zip(&self.star[range])
                .zip(forces_star)
                .map(|(((slot, &r), &r_star), &f_star)| {
                    let f = *slot;
                    // The trapezoid of the affine flow at r and r* (one
                    // factor for both heights: affine_flow_x(rate dt/2, .)
                    // summed would round differently).
                    let affine = half_dt * rate * ((r.y - half_l) + (r_star.y - half_l));
                    let step_nonaffine = (f + f_star) * (half_dt * inv_kd);
                    *slot = r + DVec2::new(affine, 0.0) + step_nonaffine;
                    step_nonaffine.length_squared()
                }),
        );
        flag_non_finite(m2, out)
    }
}

impl Stepper for Euler {
    fn name(&self) -> &'static str {
        "euler"
    }

    fn force_evaluations(&self) -> usize {
        1
    }

    fn step(
        &mut self,
        ctx: &StepContext,
        particles: &mut Particles,
        field: &mut dyn ForceField,
        max_displacement: f64,
    ) -> Result<StepReport, StepFailure> {
        let n = particles.len();
        ensure_len(&mut self.forces, n);
        ensure_len(&mut self.next, n);
        // The update runs inside the force loop, block by block.
        let worst2 = field.compute_then_update(
            particles,
            &particles.pos,
            &ctx.box_start,
            &mut self.forces,
            &mut self.next,
            &EulerUpdate::new(&particles.pos, ctx),
        )?;
        let report = check_stable(worst2.sqrt(), max_displacement)?;
        std::mem::swap(&mut particles.pos, &mut self.next);
        Ok(report)
    }
}

impl Stepper for Heun {
    fn name(&self) -> &'static str {
        "heun"
    }

    fn force_evaluations(&self) -> usize {
        2
    }

    fn step(
        &mut self,
        ctx: &StepContext,
        particles: &mut Particles,
        field: &mut dyn ForceField,
        max_displacement: f64,
    ) -> Result<StepReport, StepFailure> {
        let n = particles.len();
        ensure_len(&mut self.forces, n);
        ensure_len(&mut self.forces_star, n);
        ensure_len(&mut self.star, n);
        // Predictor: an Euler step (inside the force loop), held to the same
        // bound, so that a wildly unstable step stops here.
        let worst2 = field.compute_then_update(
            particles,
            &particles.pos,
            &ctx.box_start,
            &mut self.forces,
            &mut self.star,
            &EulerUpdate::new(&particles.pos, ctx),
        )?;
        let predictor = check_stable(worst2.sqrt(), max_displacement)?;
        // Corrector: its update runs inside the second force loop, block by
        // block, writing the new positions over F(r, t) (each block's own
        // forces, no longer needed once read).
        let corrector = HeunCorrector {
            euler: EulerUpdate::new(&particles.pos, ctx),
            star: &self.star,
        };
        let worst2 = field.compute_then_update(
            particles,
            &self.star,
            &ctx.box_end,
            &mut self.forces_star,
            &mut self.forces,
            &corrector,
        )?;
        let mut report = check_stable(worst2.sqrt(), max_displacement)?;
        // The corrector's flow term uses the mean of y and y*, which differ
        // by the predictor's nonaffine step s*: relative to the flow at y the
        // step moves by s + dt gammadot (y* - y)/2.
        report.flow_displacement = Some(
            report.max_displacement
                + 0.5 * (ctx.dt * ctx.shear_rate).abs() * predictor.max_displacement,
        );
        // The new positions are in `forces`; the old buffer becomes the
        // next step's force buffer.
        std::mem::swap(&mut particles.pos, &mut self.forces);
        Ok(report)
    }
}

/// The names [`stepper_by_name`] knows, the one list that the CLI offers and
/// the run validates against: add a stepper here and in the match below.
pub const STEPPER_NAMES: [&str; 2] = ["euler", "heun"];

/// The stepper named `name` (one of [`STEPPER_NAMES`]), boxed.
///
/// ```
/// use jam_integrate::{STEPPER_NAMES, stepper_by_name};
/// for name in STEPPER_NAMES {
///     assert_eq!(stepper_by_name(name).unwrap().name(), name);
/// }
/// assert!(stepper_by_name("rk4").is_none());
/// ```
pub fn stepper_by_name(name: &str) -> Option<Box<dyn Stepper>> {
    match name {
        "euler" => Some(Box::new(Euler::new())),
        "heun" => Some(Box::new(Heun::new())),
        _ => None,
    }
}
