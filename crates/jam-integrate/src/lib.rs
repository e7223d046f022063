//! # jam-integrate
//!
//! Time integration of the overdamped, sheared dynamics of docs/model.md ("Integrators"):
//! the [`Stepper`] trait with [`Euler`] and [`Heun`], and the
//! [`ShearDriver`] that owns a configuration, keeps the strain as exact
//! bookkeeping of the step count, detects instability and calls
//! [`Observer`]s every `k` steps.

pub mod driver;
pub mod stepper;

pub use driver::{
    DEFAULT_MAX_DISPLACEMENT, Frame, NoObserver, Observer, ObserverError, Observers, RestartState,
    RunError, RunSummary, ShearDriver, ShearParams, relax_overlaps, steps_for_interval,
    strain_per_step, whole_steps,
};
pub use stepper::{
    Euler, Heun, STEPPER_NAMES, StepContext, StepFailure, StepReport, Stepper, stepper_by_name,
};
