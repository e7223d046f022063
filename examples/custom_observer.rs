//! A custom observer: track the largest nonaffine speed and the shear stress
//! every 100 steps, using the observer hook of the shear driver.
//!
//!     cargo run --release --example custom_observer

use jam::core::{Bidisperse, Harmonic, Request, VerletList};
use jam::integrate::{Frame, Heun, Observer, ObserverError, ShearDriver, ShearParams};

/// Records `(strain, max |dv|, sigma)`.
#[derive(Default)]
struct MaxSpeed {
    rows: Vec<(f64, f64, f64)>,
}

impl Observer for MaxSpeed {
    fn request(&self) -> Request {
        // Only what we need: the virial for sigma; forces always come.
        Request {
            virial: true,
            ..Request::FORCES
        }
    }

    fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        let max_dv = (0..f.particles.len())
            .map(|i| f.nonaffine_velocity(i).length())
            .fold(0.0, f64::max);
        let sigma = -f.sums.virial[0][1] / f.bx.area();
        self.rows.push((f.strain, max_dv, sigma));
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (particles, bx) = Bidisperse::new(1024, 0.8433).seed(2).build()?;
    let mut driver = ShearDriver::new(
        particles,
        bx,
        ShearParams::new(1e-3),
        Box::new(VerletList::new(Harmonic::default(), 0.3)?),
        Box::new(Heun::new()),
    )?;
    let mut obs = MaxSpeed::default();
    driver.run_steps(2000, 100, &mut obs)?;
    println!("# strain  max|dv|  sigma");
    for (g, v, s) in obs.rows {
        println!("{g:.4}  {v:.4e}  {s:.4e}");
    }
    Ok(())
}
