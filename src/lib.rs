//! # jam — athermal, shear-driven jamming of frictionless disks in two dimensions
//!
//! This facade re-exports the workspace crates so that a research code can
//! depend on one crate:
//!
//! - [`core`] (`jam-core`): particles, the Lees–Edwards box, pair laws, force
//!   evaluation, the sheared cell grid and neighbour lists, extended-XYZ I/O;
//! - [`integrate`] (`jam-integrate`): Euler and Heun steppers, the shear driver
//!   and its observer hook;
//! - [`observables`] (`jam-observables`): stress, pressure, energy, contacts,
//!   rattlers and time averages with blocking errors;
//! - [`corr`] (`jam-corr`): grid-binned velocity correlations, `C_rot`, `C_div`;
//! - [`fit`] (`jam-fit`): exponential and power-law fits with honest errors.
//!
//! The model and every convention are in `docs/model.md`.

pub use jam_core as core;
pub use jam_corr as corr;
pub use jam_fit as fit;
pub use jam_integrate as integrate;
pub use jam_observables as observables;
pub use jam_run as run;
