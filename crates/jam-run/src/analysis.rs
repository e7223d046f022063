//! The statics of a stored frame (extended XYZ or a LAMMPS dump): what
//! `jam analyze` and the Python module compute, in one place.

use glam::DVec2;
use jam_core::{CellGridForces, CoreError, ForceField, Harmonic, LeesEdwardsBox, XyzFrame};
use jam_observables::{STATICS_REQUEST, Statics};

/// Statics of one frame with the model's harmonic law (`k_e = 1`) through
/// the cell grid, and the forces (for the nonaffine velocities `F/k_d`).
///
/// # Errors
/// One line: invalid particles, or a box below two largest diameters
/// (refused as `jam run` refuses it: the minimum image is ambiguous; the
/// readers already refuse such files, this guards frames made otherwise).
pub fn frame_statics(frame: &XyzFrame) -> Result<(Statics, Vec<DVec2>), String> {
    let p = &frame.particles;
    p.validate().map_err(|e| e.to_string())?;
    let max_diameter = p.max_diameter();
    if frame.length < 2.0 * max_diameter {
        return Err(CoreError::BoxTooSmall {
            length: frame.length,
            max_diameter,
        }
        .to_string());
    }
    let bx = LeesEdwardsBox::new(frame.length, frame.strain);
    let mut forces = vec![DVec2::ZERO; p.len()];
    let sums = CellGridForces::new(Harmonic::default())
        .compute(p, &p.pos, &bx, STATICS_REQUEST, &mut forces)
        .map_err(|e| e.to_string())?;
    let statics = Statics::from_sums(&sums, p.len(), bx.area()).map_err(|e| e.to_string())?;
    Ok((statics, forces))
}
