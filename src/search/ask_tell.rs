//! The one interface of every optimizer: ask for points of the unit cube, tell their scores.
//!
//! An optimizer owns nothing but its state: it proposes points of [0,1]^d, each tagged with
//! the instance (CMA-ES run, NSGA-II island, SLSQP start) that wants it, and is told one
//! [`Score`] (or a failure) per point, in ask order. What a point means and how its score is
//! made is the caller's: the run layer maps points to designs and evaluations to scores.

use serde::{Deserialize, Serialize};

pub use super::error::SearchError;

/// The evaluation of one point, as an optimizer sees it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// Objective values, all minimized.
    pub objectives: Vec<f64>,
    /// Total constraint violation: 0 (or less) is feasible, more is worse.
    pub violation: f64,
}

impl Score {
    /// A feasible score.
    pub fn feasible(objectives: Vec<f64>) -> Self {
        Score {
            objectives,
            violation: 0.0,
        }
    }
}

/// An ask/tell optimizer over the unit cube.
pub trait AskTell {
    /// The next points to evaluate, each with the instance that asked it. Asking again
    /// before telling returns the same points; none means there is nothing left to ask.
    fn ask(&mut self) -> Vec<(usize, Vec<f64>)>;

    /// The scores of `asked` (the last ask's points, in order); `None` is a failed
    /// evaluation.
    fn tell(
        &mut self,
        asked: &[(usize, Vec<f64>)],
        scores: &[Option<Score>],
    ) -> Result<(), SearchError>;

    /// Whether the optimizer has nothing more to ask (the budget usually ends a run first).
    fn finished(&self) -> bool {
        false
    }
}

/// Independent instances of one optimizer side by side, sharing each batch: instance `i`'s
/// points are tagged `i`, and each instance is told the scores of its own points in order.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Instances<T>(pub Vec<T>);

impl<T: AskTell> AskTell for Instances<T> {
    fn ask(&mut self) -> Vec<(usize, Vec<f64>)> {
        self.0
            .iter_mut()
            .enumerate()
            .flat_map(|(i, o)| o.ask().into_iter().map(move |(_, p)| (i, p)))
            .collect()
    }

    fn tell(
        &mut self,
        asked: &[(usize, Vec<f64>)],
        scores: &[Option<Score>],
    ) -> Result<(), SearchError> {
        if asked.len() != scores.len() {
            return Err(SearchError::WrongCount {
                method: "instances",
                asked: asked.len(),
                got: scores.len(),
            });
        }
        for (i, o) in self.0.iter_mut().enumerate() {
            let mine = |k: &usize| asked[*k].0 == i;
            let ks: Vec<usize> = (0..asked.len()).filter(mine).collect();
            let points: Vec<(usize, Vec<f64>)> =
                ks.iter().map(|&k| (0, asked[k].1.clone())).collect();
            let told: Vec<Option<Score>> = ks.iter().map(|&k| scores[k].clone()).collect();
            o.tell(&points, &told)?;
        }
        Ok(())
    }

    fn finished(&self) -> bool {
        self.0.iter().all(AskTell::finished)
    }
}

/// A seed for instance `i` of a run seeded `seed` (SplitMix64 of both).
pub fn instance_seed(seed: u64, i: usize) -> u64 {
    let mut z = seed.wrapping_add((i as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
