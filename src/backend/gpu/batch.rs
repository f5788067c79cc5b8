//! One batch of (design, event) pairs on the device, any mix of cars in it: the pairs whose
//! car has a solution, event by event, cut into sub-batches that fit the device (candidates,
//! car records, rays), and their evaluations joined with what the host computes beside the
//! device (K&C under progression, brake_band) and with the rows of the cars that have none.

use std::ops::Range;

use rayon::prelude::*;

use super::buffers::Capacity;
use super::car::CarTable;
use super::layout::{GpuKc, GpuReach, GpuState};
use crate::backend::cars::{Cars, no_car};
use crate::model::brake::{self, BrakeBand};
use crate::model::kc::{self, KcResult};
use crate::model::{Design, Evaluation, Model};

/// One (design, event) pair the device runs.
pub(super) struct Pair<'a> {
    /// Its event, an index into the events uploaded with its group.
    pub event: u32,
    /// Its design, an index into the batch's designs.
    pub design: usize,
    /// The design's car on that event.
    pub car: &'a Model,
    /// The car's record in the batch's [`CarTable`], and the event's reach on it.
    pub record: u32,
    pub reach: GpuReach,
}

/// The pairs of the events `group` (indices into `cars`, one per event) whose car has a
/// solution, event by event (neighbouring invocations on one road take the same branches),
/// each design in order.
pub(super) fn pairs<'a>(group: &[usize], cars: &'a [Cars], table: &CarTable) -> Vec<Pair<'a>> {
    let mut out = Vec::new();
    for (local, &e) in group.iter().enumerate() {
        for (design, &c) in cars[e].of.iter().enumerate() {
            if let (Ok(car), Some((record, reach))) = (cars[e].car(design), table.of[e][c]) {
                out.push(Pair {
                    event: local as u32,
                    design,
                    car,
                    record,
                    reach,
                });
            }
        }
    }
    out
}

/// `pairs` cut into consecutive sub-batches of at most `fit.candidates` pairs whose distinct
/// records fit `fit.cars` and whose distinct ray tables fit `fit.rays`.
pub(super) fn cut(pairs: &[Pair], table: &CarTable, fit: Capacity) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    let mut used = vec![false; table.len()];
    let mut used_sets = vec![false; table.ray_sets()];
    let mut list: Vec<usize> = Vec::new();
    let mut sets: Vec<usize> = Vec::new();
    let mut rays = 0;
    for (i, p) in pairs.iter().enumerate() {
        let r = p.record as usize;
        let s = table.ray_set(p.record);
        let more = if used_sets[s as usize] {
            0
        } else {
            table.set_rays(s)
        };
        let full = i - start == fit.candidates
            || (!used[r] && (list.len() == fit.cars || rays + more > fit.rays));
        if full && i > start {
            out.push(start..i);
            start = i;
            list.drain(..).for_each(|r| used[r] = false);
            sets.drain(..).for_each(|s| used_sets[s] = false);
            rays = 0;
        }
        if !used[r] {
            used[r] = true;
            list.push(r);
        }
        if !used_sets[s as usize] {
            used_sets[s as usize] = true;
            sets.push(s as usize);
            rays += table.set_rays(s);
        }
    }
    if start < pairs.len() {
        out.push(start..pairs.len());
    }
    out
}

/// The records `pairs` use, in the order of their first use, and each pair's index among
/// them (its car in the sub-batch's table).
pub(super) fn local_records(pairs: &[Pair], records: usize) -> (Vec<u32>, Vec<u32>) {
    let mut index = vec![u32::MAX; records];
    let mut used = Vec::new();
    let local = pairs
        .iter()
        .map(|p| {
            let slot = &mut index[p.record as usize];
            if *slot == u32::MAX {
                *slot = used.len() as u32;
                used.push(p.record);
            }
            *slot
        })
        .collect();
    (used, local)
}

/// What the host computes in f64 beside the device, once per design on its car of the
/// first event: the K&C rig where the bushings are progressive (its Newton at the load:
/// f32 cannot reach its residual bound, 1e-10 |w|; docs/architecture.md), and brake_band
/// where the study asks for it. None where not asked; a design's None where its car has no
/// solution there.
pub(super) struct Host {
    pub kc: Option<Vec<Option<KcResult>>>,
    pub brake: Option<Vec<Option<BrakeBand>>>,
}

impl Host {
    pub fn new(models: &[&Model], designs: &[Design], cars: &[Cars]) -> Self {
        let Some(first) = models.first() else {
            return Self {
                kc: None,
                brake: None,
            };
        };
        Self {
            kc: first
                .progressive()
                .then(|| on_first_car(designs, cars, |m, d| Some(kc::evaluate(m, d)))),
            brake: first
                .computes_brake_band()
                .then(|| on_first_car(designs, cars, brake::asked)),
        }
    }
}

/// `f` of every design on its car of the first event (in parallel), None where it has none.
fn on_first_car<T: Send>(
    designs: &[Design],
    cars: &[Cars],
    f: impl Fn(&Model, &Design) -> Option<T> + Sync,
) -> Vec<Option<T>> {
    designs
        .par_iter()
        .enumerate()
        .map(|(d, design)| cars[0].car(d).ok().and_then(|m| f(m, design)))
        .collect()
}

/// The outcome of one sub-batch: its range of its group's pairs, and what the device gave.
pub(super) struct Ran {
    pub range: Range<usize>,
    pub states: Vec<GpuState>,
    pub kc: Vec<GpuKc>,
}

/// The evaluations `[e][d]` of `designs` on the events of `models`: each pair the device ran
/// (`groups[g]`' events, their `pairs[g]` and sub-batches `ran[g]`) joined with the host's
/// K&C and brake_band, and a pair whose car has no solution flagged by [`no_car`].
pub(super) fn join(
    models: &[&Model],
    designs: &[Design],
    cars: &[Cars],
    host: &Host,
    groups: &[Vec<usize>],
    pairs: &[Vec<Pair>],
    ran: Vec<Vec<Ran>>,
) -> Vec<Vec<Evaluation>> {
    let mut out: Vec<Vec<Option<Evaluation>>> = vec![vec![None; designs.len()]; models.len()];
    for ((group, pairs), ran) in groups.iter().zip(pairs).zip(ran) {
        for sub in ran {
            let evaluated = sub.states.iter().zip(&sub.kc);
            for (p, (state, gpu_kc)) in pairs[sub.range].iter().zip(evaluated) {
                let design = &designs[p.design];
                let mut kc = match &host.kc {
                    Some(kcs) => kcs[p.design].unwrap_or_else(|| kc::evaluate(p.car, design)),
                    None => gpu_kc.result(p.car),
                };
                if let Some(brake) = &host.brake {
                    kc.brake = brake[p.design];
                }
                out[group[p.event as usize]][p.design] = Some(Evaluation {
                    design: design.clone(),
                    kc,
                    dynamic: state.outcome(p.car),
                });
            }
        }
    }
    out.into_iter()
        .zip(models.iter().zip(cars))
        .map(|(per, (model, cs))| {
            per.into_iter()
                .enumerate()
                .map(|(d, ev)| {
                    ev.unwrap_or_else(|| match cs.car(d) {
                        Err(err) => no_car(model, &designs[d], err),
                        Ok(_) => unreachable!("every pair with a car ran"),
                    })
                })
                .collect()
        })
        .collect()
}
