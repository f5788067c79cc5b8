//! What the optimizers refuse: each optimizer's own errors and [`SearchError`], the one an
//! ask/tell caller sees. A leaf: the optimizers and the ask/tell trait take their errors from
//! here.

use thiserror::Error;

/// What CMA-ES refuses.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CmaesError {
    /// The search space has no coordinates.
    #[error("the search space has no dimensions")]
    NoDimensions,
    /// A setting out of its range.
    #[error("invalid setting {name}: {why}")]
    InvalidSetting {
        /// Which setting.
        name: &'static str,
        /// What is wrong with it.
        why: String,
    },
    /// `tell` without a pending `ask`.
    #[error("tell without a pending ask")]
    NotAsked,
    /// `tell` with a number of values other than the number of points asked.
    #[error("{got} values told for {expected} points asked")]
    WrongCount {
        /// Points asked.
        expected: usize,
        /// Values told.
        got: usize,
    },
}

/// What NSGA-II refuses.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Nsga2Error {
    /// The design has no coordinates.
    #[error("the search space has no dimensions")]
    NoDimensions,
    /// The population is smaller than 2 (a tournament needs two).
    #[error("population {0} is below 2")]
    PopulationTooSmall(usize),
    /// A probability outside [0,1], or a distribution index that is not finite and >= 0.
    #[error("invalid setting {name} = {value}")]
    InvalidSetting {
        /// Which setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// `tell` without a pending `ask`.
    #[error("tell without a pending ask")]
    NotAsked,
    /// `tell` with a number of scores other than the number of points asked.
    #[error("{got} scores told for {expected} points asked")]
    WrongCount {
        /// Points asked.
        expected: usize,
        /// Scores told.
        got: usize,
    },
    /// A score's number of objectives differs from earlier scores' (or is zero).
    #[error("score {index} has {got} objectives, expected {expected}")]
    ObjectiveCount {
        /// Index in the told batch.
        index: usize,
        /// Objectives of the first score ever told (or 1 when none was, for an empty score).
        expected: usize,
        /// Its number of objectives.
        got: usize,
    },
}

/// What an optimizer refuses when told.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SearchError {
    #[error(transparent)]
    Cmaes(#[from] CmaesError),
    #[error(transparent)]
    Nsga2(#[from] Nsga2Error),
    /// A score with another number of objectives than the optimizer takes.
    #[error("{method}: score {index} has {got} objectives, expected {expected}")]
    Objectives {
        method: &'static str,
        /// Index in the told batch.
        index: usize,
        expected: usize,
        got: usize,
    },
    /// Scores told for other points than the ones asked.
    #[error("{method}: {got} outcomes for {asked} points asked")]
    WrongCount {
        method: &'static str,
        asked: usize,
        got: usize,
    },
}
