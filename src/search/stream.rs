//! The optimizers' random stream: ChaCha8, saved and restored exactly through serde.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A seeded ChaCha8 stream. It serializes as its seed, stream number and position in words,
/// so a restored stream continues with exactly the draws the saved one would have made.
/// Draws are portable: the same seed gives the same numbers on every machine.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(into = "SavedStream", from = "SavedStream")]
pub struct Stream {
    rng: ChaCha8Rng,
}

/// The serialized form: the position is a u128, kept as two u64 so that any serde format
/// carries it.
#[derive(Serialize, Deserialize)]
struct SavedStream {
    seed: [u8; 32],
    stream: u64,
    word_pos_hi: u64,
    word_pos_lo: u64,
}

impl From<Stream> for SavedStream {
    fn from(s: Stream) -> Self {
        let pos = s.rng.get_word_pos();
        SavedStream {
            seed: s.rng.get_seed(),
            stream: s.rng.get_stream(),
            word_pos_hi: (pos >> 64) as u64,
            word_pos_lo: pos as u64,
        }
    }
}

impl From<SavedStream> for Stream {
    fn from(s: SavedStream) -> Self {
        let mut rng = ChaCha8Rng::from_seed(s.seed);
        rng.set_stream(s.stream);
        rng.set_word_pos((u128::from(s.word_pos_hi) << 64) | u128::from(s.word_pos_lo));
        Stream { rng }
    }
}

impl Stream {
    /// The stream of seed `seed`.
    pub fn new(seed: u64) -> Self {
        Stream {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.rng.random::<f64>()
    }

    /// Uniform integer in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        self.rng.random_range(0..n as u64) as usize
    }

    /// Standard normal, by Box-Muller (one of the pair is used, so no state is carried
    /// between calls).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // in (0, 1]: the log is finite
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip_continues_the_stream() {
        let mut a = Stream::new(42);
        // stop mid-block (ChaCha8 makes 64 words at a time) to test the buffered words
        for _ in 0..37 {
            a.uniform();
        }
        a.normal();
        let json = serde_json::to_string(&a).unwrap();
        let mut b: Stream = serde_json::from_str(&json).unwrap();
        for _ in 0..200 {
            assert_eq!(a.uniform().to_bits(), b.uniform().to_bits());
            assert_eq!(a.below(7), b.below(7));
        }
    }

    #[test]
    fn normal_has_unit_moments() {
        let mut s = Stream::new(1);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| s.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.02, "{var}");
        assert!(xs.iter().all(|x| x.is_finite()));
    }
}
