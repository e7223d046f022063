//! Stored frames (extended XYZ or a LAMMPS dump) and what is computed from
//! them: their statics and pooled correlations, as `jam analyze` and the
//! Python module compute them, in one place.

use std::io::{self, BufRead};

use glam::DVec2;
use jam_core::gsd::{GsdError, is_gsd, read_gsd};
use jam_core::lammps::{DumpError, DumpOptions, is_dump, read_dump};
use jam_core::{
    CellGridForces, CoreError, ForceField, Harmonic, LeesEdwardsBox, XyzError, XyzFrame,
    read_frames,
};
use jam_corr::{
    Centres, GridSpec, LineAccumulator, LineCorrelations, LineCorrelator, WindowAccumulator,
    WindowCorrelations, WindowCorrelator, WindowSpec,
};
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

/// Why the frames of a stored file could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StoredFramesError {
    /// The first bytes could not be read.
    #[error("{0}")]
    Io(#[from] io::Error),
    /// A gzip-compressed file.
    #[error("a gzip-compressed file; decompress it first (gunzip)")]
    Gzip,
    /// Malformed extended XYZ (or one jam's model cannot hold).
    #[error("{0}")]
    Xyz(#[from] XyzError),
    /// A malformed LAMMPS dump (or one jam's model cannot hold).
    #[error("{0}")]
    Dump(#[from] DumpError),
    /// A malformed GSD file (or one jam's model cannot hold).
    #[error("{0}")]
    Gsd(#[from] GsdError),
}

/// Every frame of a stored file: a LAMMPS dump when it starts with an
/// `ITEM:` line (`ITEM: TIMESTEP`), a GSD file (HOOMD-blue's) when it starts
/// with GSD's magic number, extended XYZ otherwise
/// (docs/interop/lammps_analyze.md). A dump's or GSD file's strain is its
/// offset over `L` and its velocities the nonaffine ones
/// ([`DumpOptions::default`]; [`read_stored_frames_with`] takes others).
///
/// # Errors
/// [`StoredFramesError`]: gzip refused, the reader's line-numbered (GSD:
/// byte-numbered) error.
pub fn read_stored_frames<R: BufRead>(reader: R) -> Result<Vec<XyzFrame>, StoredFramesError> {
    read_stored_frames_with(reader, &DumpOptions::default())
}

/// [`read_stored_frames`] with what a dump or GSD file does not say: the
/// strain of each timestep and the shear rate of its velocities. A GSD
/// file is read into memory first (its index is at its end).
///
/// # Errors
/// As [`read_stored_frames`].
pub fn read_stored_frames_with<R: BufRead>(
    mut reader: R,
    options: &DumpOptions,
) -> Result<Vec<XyzFrame>, StoredFramesError> {
    let head = reader.fill_buf()?;
    if head.starts_with(&[0x1f, 0x8b]) {
        return Err(StoredFramesError::Gzip);
    }
    if is_gsd(head) {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes)?;
        Ok(read_gsd(io::Cursor::new(bytes), options)?)
    } else if is_dump(head) {
        Ok(read_dump(reader, options)?)
    } else {
        Ok(read_frames(reader)?)
    }
}

/// The nonaffine velocities `dv = v - u(y)` of a frame, `u(y)` the affine
/// flow at the frame's shear rate; `None` without velocities.
pub fn nonaffine_velocities(frame: &XyzFrame) -> Option<Vec<DVec2>> {
    let v = frame.velocity.as_ref()?;
    let bx = LeesEdwardsBox::new(frame.length, frame.strain);
    Some(
        frame
            .particles
            .pos
            .iter()
            .zip(v)
            .map(|(p, v)| *v - bx.affine_velocity(frame.shear_rate, bx.wrap(*p).y))
            .collect(),
    )
}

/// Line correlations (`g_x`, `g_y`, `g(x)`) and windows (`C_rot`, `C_div`)
/// of the nonaffine velocities of stored frames, pooled over frames, with
/// the correlators of a run (grid boxes of side at most `grid_h`, windows
/// of annulus width 1 around `centres x centres` centres): what
/// `jam analyze --corr --windows` writes to `corr.csv` and `windows.csv`.
pub struct FrameCorrelations {
    line: LineCorrelator,
    windows: WindowCorrelator,
    line_acc: LineAccumulator,
    window_acc: WindowAccumulator,
    with_line: bool,
    with_windows: bool,
    frames: usize,
}

impl FrameCorrelations {
    /// Empty pools; `line` and `windows` say which correlations to compute.
    ///
    /// # Errors
    /// A window spec the correlator refuses (`centres` = 0).
    pub fn new(grid_h: f64, centres: usize, line: bool, windows: bool) -> Result<Self, String> {
        let window_correlator = WindowCorrelator::new(WindowSpec {
            dr: 1.0,
            centres: Centres::Grid(centres),
        })
        .map_err(|e| e.to_string())?;
        Ok(Self {
            line: LineCorrelator::new(GridSpec::with_h_max(grid_h)),
            windows: window_correlator,
            line_acc: LineAccumulator::new(),
            window_acc: WindowAccumulator::new(),
            with_line: line,
            with_windows: windows,
            frames: 0,
        })
    }

    /// Pool one frame; `Ok(false)` (and nothing pooled) when it has no
    /// velocities.
    ///
    /// # Errors
    /// The correlators' refusal (a frame of another box side or grid, two
    /// centres in one grid box).
    pub fn add(&mut self, frame: &XyzFrame) -> Result<bool, String> {
        let Some(dv) = nonaffine_velocities(frame) else {
            return Ok(false);
        };
        let bx = LeesEdwardsBox::new(frame.length, frame.strain);
        let pos = &frame.particles.pos;
        if self.with_line {
            self.line
                .add_frame(&mut self.line_acc, pos, &dv, &bx)
                .map_err(|e| e.to_string())?;
        }
        if self.with_windows {
            self.windows
                .add_frame(&mut self.window_acc, pos, &dv, &bx)
                .map_err(|e| e.to_string())?;
        }
        self.frames += 1;
        Ok(true)
    }

    /// Frames pooled (those with velocities).
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The pooled line correlations.
    ///
    /// # Errors
    /// No frame pooled.
    pub fn line(&self) -> Result<LineCorrelations, String> {
        self.line_acc.result().map_err(|e| e.to_string())
    }

    /// The pooled window correlations.
    ///
    /// # Errors
    /// No frame pooled.
    pub fn windows(&self) -> Result<WindowCorrelations, String> {
        self.window_acc.result().map_err(|e| e.to_string())
    }
}
