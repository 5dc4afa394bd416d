//! Helpers shared by the integration tests.
#![allow(dead_code)]

use lbrmt::Simulation;

/// Seeded pseudo-randomness for test inputs: the same values on every run.
pub struct Rng(rand::rngs::Xoshiro256PlusPlus);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(rand::SeedableRng::seed_from_u64(seed))
    }

    /// Uniform in [−1, 1).
    pub fn signed(&mut self) -> f64 {
        rand::RngExt::random_range(&mut self.0, -1.0..1.0)
    }

    pub fn field(&mut self, n: usize, amplitude: f64) -> Vec<f64> {
        (0..n).map(|_| amplitude * self.signed()).collect()
    }
}

/// Runs until the velocity changes by less than `tolerance` (relative, L²) over 1 000
/// steps (SPEC §7's criterion for "steady"); panics after `max_steps`.
pub fn run_to_steady(sim: &mut Simulation, tolerance: f64, max_steps: u64) {
    let mut before = sim.ux().to_vec();
    while sim.steps() < max_steps {
        sim.run(1000);
        let now = sim.ux().to_vec();
        if relative_l2(&before, &now) < tolerance {
            return;
        }
        before = now;
    }
    panic!("not steady to {tolerance:e} after {max_steps} steps");
}

/// ‖a − b‖₂ / ‖b‖₂.
pub fn relative_l2(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

/// Least-squares slope of y against x.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}
