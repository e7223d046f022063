//! Error types of jam-core.

use thiserror::Error;

/// Invalid parameters for building a packing or a force field.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CoreError {
    /// A parameter is out of its allowed range (NaN, infinite, zero or negative).
    #[error("invalid {name} = {value}: {expected}")]
    InvalidParameter {
        /// Parameter name as the user spells it (`phi`, `n`, `ratio`, `skin`, ...).
        name: &'static str,
        /// The offending value, printed.
        value: String,
        /// What was expected instead.
        expected: &'static str,
    },
    /// The box is too small for the minimum-image convention (`L < 2 d_max`).
    #[error(
        "box side L = {length} is smaller than two largest diameters (2 x {max_diameter}); use more particles or a lower phi"
    )]
    BoxTooSmall {
        /// Box side `L`.
        length: f64,
        /// Largest particle diameter.
        max_diameter: f64,
    },
    /// Per-particle arrays of different lengths.
    #[error("inconsistent particle arrays: {0}")]
    Inconsistent(String),
}

/// A force evaluation that could not be carried out as asked.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ForceError {
    /// The neighbour list no longer covers every pair that may be in contact
    /// at the positions and strain asked for; call
    /// [`ForceField::prepare`](crate::ForceField::prepare) again (it rebuilds).
    #[error(
        "neighbour list is stale: particles moved {moved:.4} (nonaffine) and strain changed {strain:.3e} since the last build, beyond the skin"
    )]
    StaleNeighbourList {
        /// Largest nonaffine displacement since the build.
        moved: f64,
        /// Strain change since the build.
        strain: f64,
    },
    /// `pos` and `forces` do not match the number of particles.
    #[error("force evaluation given {got} entries for {expected} particles")]
    LengthMismatch {
        /// Number of particles.
        expected: usize,
        /// Length of the offending slice.
        got: usize,
    },
}
