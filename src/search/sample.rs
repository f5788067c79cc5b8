//! Seeded samplers of the design box, uniform in the normalized logarithmic variable u.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::model::Design;
use crate::model::params::{DesignSpace, RODS};

/// `n` designs drawn uniformly in u = ln(k/lo)/ln(hi/lo) in [0,1]^5 (so each decade of
/// stiffness is equally likely). The same seed gives the same designs on any machine.
pub fn uniform_log(space: &DesignSpace, n: usize, seed: u64) -> Vec<Design> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let u: [f64; RODS] = std::array::from_fn(|_| rng.random::<f64>());
            Design::from_unit(&u, space)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_and_inside_the_box() {
        let s = DesignSpace::default();
        let a = uniform_log(&s, 100, 7);
        assert_eq!(a, uniform_log(&s, 100, 7));
        assert_ne!(a, uniform_log(&s, 100, 8));
        for d in &a {
            for &k in d.k() {
                assert!(k >= s.bounds[0] && k <= s.bounds[1]);
            }
        }
    }
}
