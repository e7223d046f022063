//! An observer that samples the statics every given strain interval after a
//! transient, keeping a time series, and its averages with blocking errors.

use jam_core::Request;
use jam_integrate::{Frame, Observer, ObserverError};

use crate::blocking::{BlockingEstimate, StatsError, block_average};
use crate::statics::{STATICS_REQUEST, Statics};
use crate::transport::{Measurement, transport_coefficient};

/// One sample of the time series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Steps since the driver's origin.
    pub step: u64,
    /// Strain `gamma`.
    pub strain: f64,
    /// Time `t`.
    pub time: f64,
    /// The statics at this configuration.
    pub statics: Statics,
}

/// Samples [`Statics`] whenever the driver shows it a frame at strain
/// `>= transient` (use it with `every` = [`steps_per_sample`]).
#[derive(Clone, Debug, Default)]
pub struct StaticsSampler {
    /// Strain below which frames are ignored (the transient).
    pub transient: f64,
    /// The samples taken so far.
    pub samples: Vec<Sample>,
}

impl StaticsSampler {
    /// A sampler that ignores frames below strain `transient`.
    pub fn new(transient: f64) -> Self {
        Self {
            transient,
            samples: Vec::new(),
        }
    }

    /// The series of one quantity, e.g. `|s| s.pressure`.
    pub fn series(&self, f: impl Fn(&Statics) -> f64) -> Vec<f64> {
        self.samples.iter().map(|s| f(&s.statics)).collect()
    }

    /// Blocking average of one quantity.
    ///
    /// # Errors
    /// [`StatsError`] for too few samples or non-finite values.
    pub fn average(&self, f: impl Fn(&Statics) -> f64) -> Result<BlockingEstimate, StatsError> {
        block_average(&self.series(f))
    }

    /// The averages of every static with blocking errors, and the transport
    /// coefficients `eta_p = p/gammadot`, `eta = sigma/gammadot`.
    ///
    /// # Errors
    /// [`StatsError`] for too few samples, non-finite values, or a zero rate.
    pub fn summary(&self, shear_rate: f64) -> Result<StaticsSummary, StatsError> {
        let pressure = self.average(|s| s.pressure)?;
        let shear_stress = self.average(|s| s.shear_stress)?;
        let m = |e: &BlockingEstimate| Measurement {
            value: e.mean,
            error: e.std_error,
        };
        Ok(StaticsSummary {
            energy: self.average(|s| s.energy)?,
            z: self.average(|s| s.z)?,
            z_nr: self.average(|s| s.z_nr)?,
            eta_p: transport_coefficient(m(&pressure), shear_rate).ok(),
            eta: transport_coefficient(m(&shear_stress), shear_rate).ok(),
            pressure,
            shear_stress,
        })
    }
}

/// Averages of a steady state.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticsSummary {
    /// Energy per particle `E`.
    pub energy: BlockingEstimate,
    /// Pressure `p`.
    pub pressure: BlockingEstimate,
    /// Shear stress `sigma`.
    pub shear_stress: BlockingEstimate,
    /// Contact number `z`.
    pub z: BlockingEstimate,
    /// Rattler-free contact number `z_nr`.
    pub z_nr: BlockingEstimate,
    /// `eta_p = p/gammadot` (None at zero rate).
    pub eta_p: Option<Measurement>,
    /// `eta = sigma/gammadot` (None at zero rate).
    pub eta: Option<Measurement>,
}

impl Observer for StaticsSampler {
    fn request(&self) -> Request {
        STATICS_REQUEST
    }

    fn observe(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        if frame.strain < self.transient {
            return Ok(());
        }
        let statics = Statics::from_sums(frame.sums, frame.particles.len(), frame.bx.area())?;
        self.samples.push(Sample {
            step: frame.step,
            strain: frame.strain,
            time: frame.time,
            statics,
        });
        Ok(())
    }
}

/// Steps between samples for a strain interval at a shear rate and time step
/// (at least 1; `interval` is taken as a number of time units at zero rate):
/// [`jam_integrate::steps_for_interval`], the conversion every part of jam uses.
pub fn steps_per_sample(interval: f64, shear_rate: f64, dt: f64) -> u64 {
    jam_integrate::steps_for_interval(interval, shear_rate, dt).max(1)
}
