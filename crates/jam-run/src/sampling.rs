//! What a run samples: the statics' time series, the line correlations
//! and windows by jackknife block, frames, and the series of registered
//! [`Observable`]s, composed into the one [`Observer`] the driver calls.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::Path;

use glam::DVec2;
use jam_core::{Particles, Request, XyzFrame, write_frame};
use jam_corr::{LineAccumulator, LineCorrelator, WindowAccumulator, WindowCorrelator};
use jam_integrate::{Frame, Observer, ObserverError};
use jam_observables::{STATICS_REQUEST, Statics};
use serde::{Deserialize, Serialize};

use crate::schedule::{Due, Schedule, block_of};

/// One sampled row of the time series.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct SampleRow {
    /// Step since the run's origin.
    pub step: u64,
    /// Strain.
    pub strain: f64,
    /// Time.
    pub time: f64,
    /// Energy per particle.
    pub energy: f64,
    /// Pressure.
    pub pressure: f64,
    /// `P_xx`.
    pub p_xx: f64,
    /// `P_yy`.
    pub p_yy: f64,
    /// `P_xy`.
    pub p_xy: f64,
    /// Shear stress.
    pub sigma: f64,
    /// Contact number.
    pub z: f64,
    /// Rattler-free contact number.
    pub z_nr: f64,
    /// Rattlers.
    pub rattlers: usize,
}

impl SampleRow {
    /// The row of the statics `s` at `step`, `strain`, `time`.
    pub fn new(step: u64, strain: f64, time: f64, s: &Statics) -> Self {
        Self {
            step,
            strain,
            time,
            energy: s.energy,
            pressure: s.pressure,
            p_xx: s.pressure_tensor[0][0],
            p_yy: s.pressure_tensor[1][1],
            p_xy: s.pressure_tensor[0][1],
            sigma: s.shear_stress,
            z: s.z,
            z_nr: s.z_nr,
            rattlers: s.rattlers,
        }
    }

    /// CSV header of [`csv`](Self::csv).
    pub const HEADER: &'static str = "step,strain,time,E,p,P_xx,P_yy,P_xy,sigma,z,z_nr,rattlers";

    /// One CSV line.
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            self.step,
            self.strain,
            self.time,
            self.energy,
            self.pressure,
            self.p_xx,
            self.p_yy,
            self.p_xy,
            self.sigma,
            self.z,
            self.z_nr,
            self.rattlers
        )
    }
}

/// A per-frame quantity a run samples beside the statics: one type and
/// one registration ([`Run::observe`](crate::Run::observe)).
///
/// It is measured at every sample of the statics after the transient; the
/// run writes its series to `observables.csv` (`step,strain,` then one
/// column per observable), keeps it in every checkpoint (a resume
/// continues the series) and summarises it in `summary.json`'s
/// `observables` with a blocking error, as the statics.
///
/// ```
/// use jam_run::Observable;
/// use jam_integrate::{Frame, ObserverError};
/// /// Mean nonaffine speed `<|dv_i|>`, `dv_i = F_i / k_d` (docs/model.md, "Observables").
/// struct MeanNonaffineSpeed;
/// impl Observable for MeanNonaffineSpeed {
///     fn name(&self) -> &str { "mean_nonaffine_speed" }
///     fn measure(&mut self, f: &Frame<'_>) -> Result<f64, ObserverError> {
///         let n = f.forces.len() as f64;
///         Ok(f.forces.iter().map(|x| x.length()).sum::<f64>() / (f.k_d * n))
///     }
/// }
/// ```
pub trait Observable: Send {
    /// Its name: the column of `observables.csv` and the key in `summary.json`.
    fn name(&self) -> &str;
    /// The pair sums it needs from the force evaluation of the frame
    /// (default: forces only).
    fn request(&self) -> Request {
        Request::FORCES
    }
    /// Its value at one frame.
    ///
    /// # Errors
    /// Any error stops the run (with the checkpoints written so far kept).
    fn measure(&mut self, frame: &Frame<'_>) -> Result<f64, ObserverError>;
}

/// The sampled values of one observable, in sample order.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct ObservableSeries {
    /// [`Observable::name`].
    pub name: String,
    /// One value per sample of the statics.
    pub values: Vec<f64>,
}

/// What the samplers have accumulated; saved in checkpoints.
#[derive(Clone, Debug, Default)]
pub(crate) struct Accumulated {
    pub samples: Vec<SampleRow>,
    pub line_blocks: Vec<LineAccumulator>,
    pub window_blocks: Vec<WindowAccumulator>,
    pub corr_frames: u64,
    pub window_frames: u64,
    pub corr_skipped: u64,
    pub frames_bytes: u64,
    pub observables: Vec<ObservableSeries>,
}

/// The open outputs of a run's session.
pub(crate) struct Outputs {
    pub timeseries: File,
    pub observables: Option<File>,
    pub frames: std::path::PathBuf,
}

impl Outputs {
    /// Rewrite `timeseries.csv` (and `observables.csv`) from what `acc`
    /// holds, then open them for appending.
    pub fn open(dir: &Path, acc: &Accumulated) -> Result<Self, String> {
        let mut text = String::from(SampleRow::HEADER);
        text.push('\n');
        for r in &acc.samples {
            text.push_str(&r.csv());
            text.push('\n');
        }
        let timeseries = rewrite(&dir.join("timeseries.csv"), &text)?;
        let observables = if acc.observables.is_empty() {
            None
        } else {
            let mut text = String::from("step,strain");
            for s in &acc.observables {
                text.push(',');
                text.push_str(&s.name);
            }
            text.push('\n');
            for (k, r) in acc.samples.iter().enumerate() {
                let values: Vec<f64> = acc.observables.iter().map(|s| s.values[k]).collect();
                text.push_str(&observables_line(r, &values));
            }
            Some(rewrite(&dir.join("observables.csv"), &text)?)
        };
        Ok(Self {
            timeseries,
            observables,
            frames: dir.join("frames.xyz"),
        })
    }
}

fn rewrite(path: &Path, text: &str) -> Result<File, String> {
    crate::files::write_atomic(path, |w| w.write_all(text.as_bytes()))?;
    OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| format!("cannot open {}: {e}", path.display()))
}

fn observables_line(row: &SampleRow, values: &[f64]) -> String {
    let mut line = format!("{},{}", row.step, row.strain);
    for v in values {
        line.push_str(&format!(",{v}"));
    }
    line.push('\n');
    line
}

/// The observer of one observation step: the samplers that are due.
pub(crate) struct Sampler<'a> {
    pub due: Due,
    pub schedule: &'a Schedule,
    pub acc: &'a mut Accumulated,
    pub line: &'a mut LineCorrelator,
    pub windows: &'a mut WindowCorrelator,
    pub observables: &'a mut [Box<dyn Observable>],
    pub out: &'a mut Outputs,
    pub phi: f64,
}

impl Observer for Sampler<'_> {
    fn request(&self) -> Request {
        self.observables
            .iter()
            .fold(STATICS_REQUEST, |r, o| r.union(o.request()))
    }

    fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        if self.due.sample {
            self.sample(f)?;
        }
        if self.due.corr || self.due.window {
            self.correlations(f)?;
        }
        if self.due.frame {
            self.write_frame(f)?;
        }
        Ok(())
    }
}

impl Sampler<'_> {
    /// The statics' row and every observable's value.
    fn sample(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        let s = Statics::from_sums(f.sums, f.particles.len(), f.bx.area())?;
        let row = SampleRow::new(f.step, f.strain, f.time, &s);
        writeln!(self.out.timeseries, "{}", row.csv())?;
        self.out.timeseries.flush()?;
        self.acc.samples.push(row);
        if !self.observables.is_empty() {
            let mut values = Vec::with_capacity(self.observables.len());
            for (o, series) in self.observables.iter_mut().zip(&mut self.acc.observables) {
                let v = o.measure(f)?;
                series.values.push(v);
                values.push(v);
            }
            if let Some(file) = &mut self.out.observables {
                file.write_all(observables_line(&row, &values).as_bytes())?;
                file.flush()?;
            }
        }
        Ok(())
    }

    /// A line-correlation and/or a window frame of the nonaffine velocities.
    fn correlations(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        let dv: Vec<DVec2> = f.forces.iter().map(|&x| x / f.k_d).collect();
        let mut window = self.due.window;
        if self.due.corr {
            let b = block_of(
                self.acc.corr_frames,
                self.schedule.corr_frames,
                self.acc.line_blocks.len(),
            );
            // Two centres in one grid box (a strong overlap) cannot be binned
            // on the run's grid: that frame is left out of both correlations
            // and counted, not silently dropped and not fatal to a long run.
            match self
                .line
                .add_frame(&mut self.acc.line_blocks[b], f.positions, &dv, &f.bx)
            {
                Ok(()) => self.acc.corr_frames += 1,
                Err(jam_corr::CorrError::Collision { .. }) => {
                    self.acc.corr_skipped += 1;
                    window = false;
                }
                Err(e) => return Err(e.into()),
            }
        }
        if window {
            let b = block_of(
                self.acc.window_frames,
                self.schedule.window_frames,
                self.acc.window_blocks.len(),
            );
            self.windows
                .add_frame(&mut self.acc.window_blocks[b], f.positions, &dv, &f.bx)?;
            self.acc.window_frames += 1;
        }
        Ok(())
    }

    /// One frame with velocities appended to `frames.xyz`, in id order.
    fn write_frame(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        let order = f.particles.index_of_ids();
        let particles = Particles {
            pos: order.iter().map(|&k| f.positions[k]).collect(),
            diameter: order.iter().map(|&k| f.particles.diameter[k]).collect(),
            species: order.iter().map(|&k| f.particles.species[k]).collect(),
            id: order.iter().map(|&k| f.particles.id[k]).collect(),
        };
        let velocity = order.iter().map(|&k| f.velocity(k)).collect();
        let mut frame = XyzFrame::new(particles, f.bx.length, f.strain);
        frame.shear_rate = f.shear_rate;
        frame.time = f.time;
        frame.step = f.step;
        frame.phi = self.phi;
        frame.velocity = Some(velocity);
        let mut buf = Vec::new();
        write_frame(&mut buf, &frame)?;
        let mut file = OpenOptions::new()
            .append(true)
            .create(true)
            .open(&self.out.frames)?;
        file.write_all(&buf)?;
        file.flush()?;
        self.acc.frames_bytes += buf.len() as u64;
        Ok(())
    }
}
