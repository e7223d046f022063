//! # jam-core
//!
//! The model of docs/model.md: bidisperse soft disks in a square Lees–Edwards
//! box, the pair-law trait and the harmonic contact, force evaluation (a
//! brute-force reference, a simple cell-grid path and the fast Verlet list),
//! and extended-XYZ frames.
//!
//! ```
//! use jam_core::{Bidisperse, BruteForce, ForceField, Harmonic, Request};
//! use glam::DVec2;
//! let (particles, bx) = Bidisperse::new(64, 0.9).seed(3).build()?;
//! let mut field = BruteForce::new(Harmonic::default());
//! let mut forces = vec![DVec2::ZERO; particles.len()];
//! let sums = field.compute(&particles, &particles.pos, &bx, Request::ALL, &mut forces)?;
//! // Newton's third law: the net force vanishes to round-off.
//! let net: DVec2 = forces.iter().sum();
//! assert!(net.length() < 1e-12);
//! assert!(sums.energy > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod cells;
pub mod error;
pub mod forces;
pub mod geometry;
pub mod gsd;
pub mod lammps;
pub mod neighbour;
pub mod pair;
pub mod particles;
pub mod reduce;
pub mod spin;
mod text;
pub mod xyz;

pub use cells::{CellGrid, CellGridForces};
pub use error::{CoreError, ForceError};
pub use forces::{
    BlockUpdate, BruteForce, BuildState, ForceField, PairSums, Request, StepHint, UPDATE_BLOCK,
    pair_force, update_blocks,
};
pub use geometry::{LeesEdwardsBox, offset_for_strain, wrap_coordinate};
pub use glam::DVec2;
pub use neighbour::VerletList;
pub use pair::{Harmonic, PairConstants, PairLaw};
pub use particles::{Bidisperse, Particles, Species};
pub use reduce::max_ignoring_nan;
pub use xyz::{XyzError, XyzFrame, read_frames, write_frame};
