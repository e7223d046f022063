//! # jam-observables
//!
//! The observables of docs/model.md ("Observables") from one force evaluation — pressure tensor,
//! pressure, shear stress, energy per particle, contact number, rattlers and
//! the rattler-free contact number — an observer that samples them in a
//! steady state, and time averages with honest error bars by blocking.

pub mod blocking;
pub mod error;
pub mod rattlers;
pub mod sampler;
pub mod statics;
pub mod transport;

pub use blocking::{BlockingEstimate, block_average};
pub use error::StatsError;
pub use rattlers::{RattlerAnalysis, remove_rattlers};
pub use sampler::{Sample, StaticsSampler, StaticsSummary, steps_per_sample};
pub use statics::{STATICS_REQUEST, Statics};
pub use transport::{Measurement, ratio, transport_coefficient};
