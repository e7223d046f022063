//! Pair laws written outside jam, plugged in through the `PairLaw` trait and
//! run in the same neighbour-list kernels as the built-in law:
//!
//! - `MyHarmonic`, a copy of the model's harmonic contact with the hot
//!   loop's form (`constants`, `force_over_r`): the same bits as
//!   `jam::core::Harmonic`, at the same speed
//!   (`cargo bench --bench step -- custom_law` compares the two);
//! - `Hertz`, `V = (2 k/5) (1 - r/d)^(5/2)`, `F = (k/d) (1 - r/d)^(3/2)`,
//!   with only the three required methods (the hot loop then derives
//!   `F/r` from `force`).
//!
//!     cargo run --release --example custom_pair_law

use jam::core::{Bidisperse, Harmonic, PairConstants, PairLaw, Request, VerletList};
use jam::integrate::{Frame, Heun, ObserverError, ShearDriver, ShearParams};

/// The harmonic contact `V = (k_e/2)(1 - r/d_ij)^2`, written as a user would.
#[derive(Clone, Copy, Debug)]
pub struct MyHarmonic {
    /// Contact stiffness.
    pub k_e: f64,
}

impl PairLaw for MyHarmonic {
    fn cutoff(&self, d_ij: f64) -> f64 {
        d_ij
    }
    fn force(&self, r: f64, d_ij: f64) -> f64 {
        self.k_e / d_ij * (1.0 - r / d_ij)
    }
    fn energy(&self, r: f64, d_ij: f64) -> f64 {
        0.5 * self.k_e * (1.0 - r / d_ij).powi(2)
    }
    /// Per class pair, once per neighbour build: `k_e/d_ij` and `1/d_ij`.
    fn constants(&self, d_ij: f64) -> PairConstants {
        [self.k_e / d_ij, 1.0 / d_ij]
    }
    /// Per listed pair: `F/r = (k_e/d_ij)(1/r - 1/d_ij)`.
    #[inline(always)]
    fn force_over_r(&self, _r2: f64, inv_r: f64, _d_ij: f64, c: &PairConstants) -> f64 {
        c[0] * (inv_r - c[1])
    }
}

/// Hertzian contact with stiffness `k`.
pub struct Hertz {
    /// Contact stiffness.
    pub k: f64,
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

/// Prints the energy per particle of the frames it sees.
struct EnergyPrinter;

impl jam::integrate::Observer for EnergyPrinter {
    fn request(&self) -> Request {
        Request {
            energy: true,
            ..Request::FORCES
        }
    }
    fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        let n = f.particles.len() as f64;
        println!("strain {:.4}  E/N = {:.4e}", f.strain, f.sums.energy / n);
        Ok(())
    }
}

/// Shear `steps` steps at 1e-3 with `law` and return the positions.
pub fn shear<P: PairLaw + 'static>(
    law: P,
    steps: u64,
) -> Result<Vec<jam::core::DVec2>, Box<dyn std::error::Error>> {
    let (particles, bx) = Bidisperse::new(1024, 0.86).seed(3).build()?;
    // Relax the random start's near-coincident pairs (as `jam run` does).
    let relax = Box::new(VerletList::new(Harmonic::default(), 0.3)?);
    let (particles, _) = jam::integrate::relax_overlaps(particles, bx, relax, 0.2, 0.1, 20_000)?;
    let mut driver = ShearDriver::new(
        particles,
        bx,
        ShearParams::new(1e-3),
        Box::new(VerletList::new(law, 0.3)?),
        Box::new(Heun::new()),
    )?;
    driver.run_steps(steps, steps / 4, &mut EnergyPrinter)?;
    Ok(driver.particles.pos.clone())
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mine = shear(MyHarmonic { k_e: 1.0 }, 2000)?;
    let builtin = shear(Harmonic::default(), 2000)?;
    assert_eq!(
        mine, builtin,
        "the copy follows the built-in law bit for bit"
    );
    println!("MyHarmonic: the same bits as Harmonic after 2000 steps");
    shear(Hertz { k: 1.0 }, 2000)?;
    Ok(())
}
