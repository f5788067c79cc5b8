//! The vector CPU backend: the bump events of a batch on SIMD lanes (`model::lanes`), f64 x 4
//! or f32 x 8, several lanes' worth of candidates per rayon task. The event loop is compiled
//! twice, for AVX2 (`model::simd::avx2`) and for the baseline instruction set, and the CPU
//! picks one at run time. The f64 lanes give the CPU reference's results bit for bit; the f32
//! lanes the f32 mirror's. Candidates with cars of their own (MODEL.md 2.1) run on the same
//! lanes, each lane on its candidate's car.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::cars::{Cars, any_own, own_evaluations};
use super::{Backend, BackendError, Evaluation, Precision, Progress};
use crate::model::dynamics::{Candidate, ModelT};
use crate::model::lanes::{Job, simulate_lanes};
use crate::model::real::Real;
use crate::model::simd::Simd;
#[cfg(target_arch = "x86_64")]
use crate::model::simd::avx2::{Avx2, Avx2Lanes};
use crate::model::{Design, Model, Outcome};

/// The instruction set the event loop runs in. Naming one is safe on any CPU: [`run`] takes
/// the AVX2 path only where it detects AVX2 and FMA.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// x86-64 with AVX2 and FMA: one 256-bit register per pack.
    Avx2,
    /// What the binary was compiled for (SSE2 on x86-64, NEON on aarch64): a pack in two
    /// 128-bit registers.
    Baseline,
}

impl Isa {
    /// The best this CPU supports.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        if Avx2::detect().is_some() {
            return Isa::Avx2;
        }
        Isa::Baseline
    }

    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx2 => "avx2",
            Isa::Baseline => "baseline",
        }
    }
}

/// Lanes per pack of each precision in instruction set `isa`.
pub fn lanes(precision: Precision, isa: Isa) -> usize {
    match precision {
        Precision::F64 => run_lanes::<f64>(isa),
        Precision::F32 => run_lanes::<f32>(isa),
    }
}

fn run_lanes<T: Lanes>(isa: Isa) -> usize {
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => T::AVX2_LANES,
        _ => T::Portable::LANES,
    }
}

/// A float type with its packs: on x86-64 the AVX2 one (intrinsics, one 256-bit register,
/// [`Avx2Lanes`]) and the one for the baseline instruction set, `Portable`. On x86-64 without
/// AVX2 that is the scalar itself, one lane through the same scheduler: SSE2's two f64 lanes
/// measured only 1.3x the scalar reference, and each pack type compiled is minutes of build.
/// Elsewhere (aarch64: NEON) it is the portable [`Pack`](crate::model::simd::Pack) of arrays
/// that LLVM vectorizes.
pub trait Lanes: WithAvx2 {
    type Portable: Simd<Scalar = Self>;
}

#[cfg(not(target_arch = "x86_64"))]
use crate::model::real::Real as WithAvx2;
/// The float types with an AVX2 pack; elsewhere than on x86-64 every float.
#[cfg(target_arch = "x86_64")]
use Avx2Lanes as WithAvx2;

impl Lanes for f64 {
    #[cfg(target_arch = "x86_64")]
    type Portable = f64;
    #[cfg(not(target_arch = "x86_64"))]
    type Portable = crate::model::simd::F64x4;
}

impl Lanes for f32 {
    #[cfg(target_arch = "x86_64")]
    type Portable = f32;
    #[cfg(not(target_arch = "x86_64"))]
    type Portable = crate::model::simd::F32x8;
}

/// Runs `cands`, all on the car and event of `m`, on the lanes of `T`'s pack for the
/// instruction set `isa` and returns the samples the pack took (`model::lanes::simulate_lanes`).
///
/// # Panics
/// For `Isa::Avx2` on a CPU without AVX2 and FMA (take the instruction set from
/// [`Isa::detect`]).
pub fn run<T: Lanes>(
    isa: Isa,
    m: &ModelT<T>,
    cands: &[Candidate<T>],
    finished: &mut dyn FnMut(usize, Outcome),
) -> u64 {
    let jobs: Vec<Job<T>> = cands.iter().map(|&cand| Job { car: m, cand }).collect();
    run_jobs::<T>(isa, &jobs, finished)
}

/// Runs `jobs` (candidates each on its own car, all of one event) on the lanes of `T`'s pack
/// for the instruction set `isa`, as [`run`].
///
/// # Panics
/// As [`run`].
pub fn run_jobs<T: Lanes>(
    isa: Isa,
    jobs: &[Job<'_, T>],
    finished: &mut dyn FnMut(usize, Outcome),
) -> u64 {
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => {
            let avx2 = Avx2::detect().expect("Isa::Avx2 on a CPU without AVX2 and FMA");
            T::simulate_avx2(avx2, jobs, finished)
        }
        _ => simulate_lanes::<T::Portable>(jobs, finished),
    }
}

/// Bump events of a batch on lanes of `V`, in instruction set `isa`: the batch is cut into
/// chunks of whole packs, about four per thread, and each chunk is one rayon task whose lanes
/// are refilled from it.
pub fn simulate_batch_lanes<T: Lanes>(
    isa: Isa,
    model: &Model,
    designs: &[Design],
    progress: &dyn Progress,
) -> Vec<Outcome> {
    let mut out = simulate_events_lanes::<T>(isa, &[model], designs, progress);
    out.pop().expect("one event")
}

/// The cars of one event's candidates: each distinct car with its constants in `T` (None
/// where it has no solution), and each design's.
struct EventCars<'a, T: Real> {
    cars: Vec<Option<(&'a Model, ModelT<T>)>>,
    /// Each design's car, an index into `cars`.
    of: Vec<usize>,
}

impl<'a, T: Real> EventCars<'a, T> {
    /// `n` designs on the car of `model`.
    fn one(model: &'a Model, n: usize) -> Self {
        Self {
            cars: vec![Some((model, ModelT::new(model)))],
            of: vec![0; n],
        }
    }

    /// The designs' own cars (`cars::Cars`), each one's constants formed once.
    fn own(cars: &'a Cars<'_>) -> Self {
        Self {
            cars: cars
                .cars
                .par_iter()
                .map(|c| c.as_deref().ok().map(|m| (m, ModelT::new(m))))
                .collect(),
            of: cars.of.clone(),
        }
    }
}

/// One rayon task of a batch of pairs: an event, where its chunk starts among the designs,
/// its chunk of outcomes and their designs.
type Task<'a> = (usize, usize, &'a mut [Option<Outcome>], &'a [Design]);

/// The bump events of every design of `designs` on every event of `models`, `[e][d]`, as one
/// batch: each event's designs are cut into chunks of whole packs as in its own batch, and
/// the chunks of every event share one rayon pool, so no event waits for another's
/// stragglers. A candidate's outcome does not depend on the chunk it ran in.
pub fn simulate_events_lanes<T: Lanes>(
    isa: Isa,
    models: &[&Model],
    designs: &[Design],
    progress: &dyn Progress,
) -> Vec<Vec<Outcome>> {
    let events: Vec<EventCars<T>> = models
        .iter()
        .map(|m| EventCars::one(m, designs.len()))
        .collect();
    on_lanes(isa, &events, designs, progress)
        .into_iter()
        .map(|o| {
            o.into_iter()
                .map(|o| o.expect("every candidate of a chunk finishes"))
                .collect()
        })
        .collect()
}

/// The bump events of every design on every event of `events`, `[e][d]`, each on its car
/// there (None where that has no solution), chunked as [`simulate_events_lanes`] says.
fn on_lanes<T: Lanes>(
    isa: Isa,
    events: &[EventCars<T>],
    designs: &[Design],
    progress: &dyn Progress,
) -> Vec<Vec<Option<Outcome>>> {
    let total = (designs.len() * events.len()) as u64;
    let done = AtomicU64::new(0);
    let lanes = run_lanes::<T>(isa);
    // Each event is cut as its own batch would be: the events' costs a step differ (a
    // plateau's rays cost more than the flat road's), and chunks cut across all pairs left
    // one costly event's chunk as the tail.
    let tasks = rayon::current_num_threads() * 4;
    let chunk = designs.len().div_ceil(tasks).div_ceil(lanes).max(1) * lanes;
    let mut out: Vec<Vec<Option<Outcome>>> = vec![vec![None; designs.len()]; events.len()];
    let work: Vec<Task<'_>> = out
        .iter_mut()
        .enumerate()
        .flat_map(|(e, out)| {
            out.chunks_mut(chunk)
                .zip(designs.chunks(chunk))
                .enumerate()
                .map(move |(k, (o, d))| (e, k * chunk, o, d))
        })
        .collect();
    work.into_par_iter().for_each(|(e, start, out, designs)| {
        let ev = &events[e];
        let mut at = Vec::with_capacity(designs.len());
        let jobs: Vec<Job<T>> = (0..designs.len())
            .filter_map(|i| {
                let (car, m) = ev.cars[ev.of[start + i]].as_ref()?;
                at.push(i);
                Some(Job {
                    car: m,
                    cand: Candidate::new(car, &designs[i]),
                })
            })
            .collect();
        // A candidate whose car has no solution runs no event: done at once.
        let skipped = (designs.len() - jobs.len()) as u64;
        if skipped > 0 {
            let n = done.fetch_add(skipped, Ordering::Relaxed) + skipped;
            progress.update(n, total);
        }
        run_jobs::<T>(isa, &jobs, &mut |j, o| {
            out[at[j]] = Some(o);
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress.update(n, total);
        });
    });
    out
}

/// Every design of `designs` on every event of `models`, `[e][d]`, each on its own car
/// (MODEL.md 2.1) on the lanes of `T`, a lane's car its candidate's: each distinct car
/// derived once per event; a design whose car has no solution is flagged in its own
/// evaluation (`cars::own_evaluations`).
fn evaluate_own_cars<T: Lanes>(
    isa: Isa,
    models: &[&Model],
    designs: &[Design],
    precision: Precision,
    progress: &dyn Progress,
) -> Vec<Vec<Evaluation>> {
    let cars: Vec<Cars> = models.iter().map(|m| Cars::of(m, designs)).collect();
    let events: Vec<EventCars<T>> = cars.iter().map(EventCars::own).collect();
    let dynamic = on_lanes(isa, &events, designs, progress);
    own_evaluations(models, designs, &cars, dynamic, precision)
}

/// The vector CPU backend in one precision.
#[derive(Clone, Debug)]
pub struct VectorBackend {
    pub precision: Precision,
    pub isa: Isa,
}

impl VectorBackend {
    /// The best instruction set of this CPU.
    pub fn new(precision: Precision) -> Self {
        Self::with_isa(precision, Isa::detect())
    }

    /// A given instruction set; `Isa::Avx2` only where `Isa::detect` gives it.
    pub fn with_isa(precision: Precision, isa: Isa) -> Self {
        assert!(
            isa == Isa::Baseline || Isa::detect() == Isa::Avx2,
            "this CPU has no AVX2"
        );
        Self { precision, isa }
    }

    /// The pack it runs, e.g. `f64x4 (avx2)`.
    pub fn pack(&self) -> String {
        format!(
            "{}x{} ({})",
            self.precision.name(),
            lanes(self.precision, self.isa),
            self.isa.name()
        )
    }

    /// Bump events of a batch on every event of `models`, `[e][d]`, in this backend's
    /// precision and instruction set.
    pub fn simulate_events(
        &self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Vec<Vec<Outcome>> {
        match self.precision {
            Precision::F64 => simulate_events_lanes::<f64>(self.isa, models, designs, progress),
            Precision::F32 => simulate_events_lanes::<f32>(self.isa, models, designs, progress),
        }
    }
}

impl Backend for VectorBackend {
    fn describe(&self) -> String {
        // Neither the thread count nor the instruction set: the text goes into every result
        // row, and the rows are the same whatever computed them.
        format!("cpu (rayon, {} lanes)", self.precision.name())
    }

    fn threads(&self) -> Option<usize> {
        Some(rayon::current_num_threads())
    }

    fn precision(&self) -> Precision {
        self.precision
    }

    fn evaluate_events(
        &mut self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<Evaluation>>, BackendError> {
        if models.first().is_some_and(|m| any_own(m, designs)) {
            let (isa, p) = (self.isa, self.precision);
            return Ok(match p {
                Precision::F64 => evaluate_own_cars::<f64>(isa, models, designs, p, progress),
                Precision::F32 => evaluate_own_cars::<f32>(isa, models, designs, p, progress),
            });
        }
        let dynamic = self.simulate_events(models, designs, progress);
        Ok(super::with_kc(models, designs, dynamic, self.precision))
    }
}
