//! Input checks shared by the correlators.

use glam::DVec2;
use jam_core::LeesEdwardsBox;

use crate::error::{CorrError, Result};

/// `value` must be finite and positive.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(CorrError::InvalidParameter {
            name,
            value: format!("{value}"),
            expected: "a finite positive number",
        })
    }
}

/// A finite positive side and a finite strain.
pub(crate) fn check_box(bx: &LeesEdwardsBox) -> Result<()> {
    check_positive("L", bx.length)?;
    if !bx.strain.is_finite() {
        return Err(CorrError::InvalidParameter {
            name: "strain",
            value: format!("{}", bx.strain),
            expected: "a finite number",
        });
    }
    Ok(())
}

/// Equal lengths, finite `dv`, at most `u32::MAX - 1` particles (positions
/// are checked while they are wrapped).
pub(crate) fn check_inputs(pos: &[DVec2], dv: &[DVec2]) -> Result<()> {
    if pos.len() != dv.len() {
        return Err(CorrError::LengthMismatch {
            positions: pos.len(),
            dv: dv.len(),
        });
    }
    if pos.len() >= u32::MAX as usize {
        return Err(CorrError::InvalidParameter {
            name: "N",
            value: format!("{}", pos.len()),
            expected: "fewer than 2^32 - 1 particles",
        });
    }
    if let Some((index, v)) = dv.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(CorrError::NonFinite {
            what: "dv",
            index,
            x: v.x,
            y: v.y,
        });
    }
    Ok(())
}
