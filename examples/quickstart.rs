//! Quick start: shear a random packing at phi = 0.8433 and print the strain,
//! the energy per particle and a progress line.
//!
//!     cargo run --release --example quickstart [N] [strain]

use jam::core::{Bidisperse, Harmonic, Request, VerletList};
use jam::integrate::{Frame, Heun, ObserverError, ShearDriver, ShearParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1024);
    let total_strain: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(0.5);
    let shear_rate = 1e-3;
    let (particles, bx) = Bidisperse::new(n, 0.8433).seed(1).build()?;
    let field = VerletList::new(Harmonic::default(), 0.3)?;
    let mut driver = ShearDriver::new(
        particles,
        bx,
        ShearParams::new(shear_rate),
        Box::new(field),
        Box::new(Heun::new()),
    )?;
    println!(
        "# N = {n}, phi = 0.8433, L = {:.3}, gammadot = {shear_rate}, Heun dt = 0.2",
        bx.length
    );
    println!("# strain  energy_per_particle  contacts_per_particle");
    let every = driver.steps_to_strain(total_strain / 20.0)?.max(1);
    let start = std::time::Instant::now();
    let mut print = |f: &Frame<'_>| -> Result<(), ObserverError> {
        let n = f.particles.len() as f64;
        println!(
            "{:.4}  {:.6e}  {:.4}",
            f.strain,
            f.sums.energy / n,
            2.0 * f.sums.contacts as f64 / n
        );
        Ok(())
    };
    struct Print<'a, F>(&'a mut F);
    impl<F: FnMut(&Frame<'_>) -> Result<(), ObserverError>> jam::integrate::Observer for Print<'_, F> {
        fn request(&self) -> Request {
            Request {
                energy: true,
                contacts: true,
                ..Request::FORCES
            }
        }
        fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
            (self.0)(f)
        }
    }
    let summary = driver.run_to_strain(total_strain, every, &mut Print(&mut print))?;
    let secs = start.elapsed().as_secs_f64();
    eprintln!(
        "done: {} steps in {:.2} s, {:.3e} particle-steps/s, {} neighbour rebuilds",
        summary.steps,
        secs,
        n as f64 * summary.steps as f64 / secs,
        summary.rebuilds
    );
    Ok(())
}
