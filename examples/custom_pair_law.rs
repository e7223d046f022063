//! A custom pair law plugged in through the `PairLaw` trait: Hertzian
//! contacts `V = (2 k/5) (1 - r/d)^(5/2)`, `F = (k/d) (1 - r/d)^(3/2)`,
//! sheared with the same driver and neighbour list as the harmonic model.
//!
//!     cargo run --release --example custom_pair_law

use jam::core::{Bidisperse, PairLaw, Request, VerletList};
use jam::integrate::{Frame, Heun, ObserverError, ShearDriver, ShearParams};

/// Hertzian contact with stiffness `k`.
struct Hertz {
    k: f64,
}

impl PairLaw for Hertz {
    fn cutoff(&self, d_ij: f64) -> f64 {
        d_ij
    }
    fn force(&self, r: f64, d_ij: f64) -> f64 {
        self.k / d_ij * (1.0 - r / d_ij).powf(1.5)
    }
    fn energy(&self, r: f64, d_ij: f64) -> f64 {
        0.4 * self.k * (1.0 - r / d_ij).powf(2.5)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (particles, bx) = Bidisperse::new(1024, 0.86).seed(3).build()?;
    let field = VerletList::new(Hertz { k: 1.0 }, 0.3)?;
    let mut driver = ShearDriver::new(
        particles,
        bx,
        ShearParams::new(1e-3),
        Box::new(field),
        Box::new(Heun::new()),
    )?;
    struct Energy;
    impl jam::integrate::Observer for Energy {
        fn request(&self) -> Request {
            Request {
                energy: true,
                ..Request::FORCES
            }
        }
        fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
            println!(
                "strain {:.4}  E/N = {:.4e}",
                f.strain,
                f.sums.energy / f.particles.len() as f64
            );
            Ok(())
        }
    }
    driver.run_steps(2500, 250, &mut Energy)?;
    Ok(())
}
