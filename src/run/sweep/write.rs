//! The parts of a sweep as the backend's batches hand them over: each part's evaluations
//! (and the reference's criteria, where the sweep has a reference design) sent to a writer
//! thread, which builds the part's rows and writes its file, so that the backend goes on
//! meanwhile.

use std::path::Path;
use std::sync::mpsc;

use super::{Manifest, SweepError, SweepFile, block_of, dir, layout, part_name, relative};
use crate::backend::Evaluation;
use crate::model::criteria::Criteria;
use crate::model::road::kinds::Place;
use crate::run::row::{ResultRow, Source};
use crate::run::store::{Cell, Layout, StoreError};

/// One part for the writer: its batch, its evaluations (one list per event), and where the
/// sweep has a reference design, the reference's criteria for each of its designs, likewise.
pub(super) struct Part {
    batch: usize,
    per_event: Vec<Vec<Evaluation>>,
    reference: Option<Vec<Vec<Criteria>>>,
}

/// Hands each part of a backend batch (`group`'s parts of `sizes` designs, in order;
/// `by_event` the batch's evaluations, one list per event, and `reference` the reference's
/// criteria alike) to the writer; false where the writer has stopped.
pub(super) fn send_parts(
    send: &mpsc::SyncSender<Part>,
    group: &[usize],
    sizes: &[usize],
    by_event: &[Vec<Evaluation>],
    reference: Option<&[Vec<Criteria>]>,
) -> bool {
    let mut start = 0;
    for (&b, &n) in group.iter().zip(sizes) {
        let part = Part {
            batch: b,
            per_event: by_event
                .iter()
                .map(|evals| evals[start..start + n].to_vec())
                .collect(),
            reference: reference.map(|r| r.iter().map(|c| c[start..start + n].to_vec()).collect()),
        };
        start += n;
        if send.send(part).is_err() {
            return false;
        }
    }
    true
}

/// Writes every part received, `_manifest.json`'s copy in each part's metadata; returns
/// how many.
pub(super) fn write_parts(
    file: &SweepFile,
    dir: &Path,
    manifest: &Manifest,
    source: &Source,
    receive: mpsc::Receiver<Part>,
) -> Result<usize, SweepError> {
    let metadata = vec![
        (
            dir::MANIFEST_KEY.to_string(),
            serde_json::to_string(manifest).expect("a manifest serializes"),
        ),
        ("silentblock.backend".to_string(), source.backend.clone()),
    ];
    let layout = part_layout(file);
    let mut n = 0;
    for part in receive {
        let b = part.batch;
        let rows = batch_rows(file, b, &part.per_event, part.reference.as_deref(), source);
        let table = layout.table(&rows).map_err(|message| StoreError::Format {
            path: dir.join(part_name(b)),
            message,
        })?;
        layout.write_part(&dir.join(part_name(b)), &table, &metadata)?;
        n += 1;
    }
    Ok(n)
}

/// The layout of `file`'s parts: the bushings', brake_band's, the factors' and the relative
/// values' columns where the study has them.
fn part_layout(file: &SweepFile) -> Layout {
    let relative = match file.spec.reference {
        Some(_) => relative::names(&file.scenario.objectives),
        None => Vec::new(),
    };
    layout()
        .with_bushings(file.models[0].progressive())
        .with_brake(file.models[0].computes_brake_band())
        .with_factors(
            &file
                .spec
                .factors
                .iter()
                .map(|f| f.name.clone())
                .collect::<Vec<_>>(),
        )
        .with_relative(&relative)
}

/// The rows of batch `b`: sample by sample, each on every event; with the reference's
/// criteria (`reference[e][i]`, sample i of the batch on event e) each row also relative to
/// them.
pub(super) fn batch_rows(
    file: &SweepFile,
    b: usize,
    per_event: &[Vec<Evaluation>],
    reference: Option<&[Vec<Criteria>]>,
    source: &Source,
) -> Vec<(Vec<Cell>, ResultRow)> {
    let space = &file.scenario.params.design;
    let range = file.spec.batch_range(b);
    let mut rows = Vec::with_capacity(range.len() * per_event.len());
    for (i, sample) in range.enumerate() {
        for (e, evals) in per_event.iter().enumerate() {
            let ev = &file.spec.events[e];
            // The bump's height and base where the road has them (a trapezoid its height).
            let road = file.models[e].params.event.road.kind();
            let height = road.shares(Place::Height).then_some(ev.bump_height_mm);
            let base = road.shares(Place::Base).then_some(ev.bump_base_mm);
            let keys = vec![
                Cell::U64(Some(e as u64)),
                Cell::Str(ev.name.clone()),
                Cell::F64(Some(ev.speed_km_h)),
                Cell::F64(height),
                Cell::F64(base),
                Cell::Str(block_of(&file.spec, sample)),
            ];
            let mut row = ResultRow::new(sample as u64, &evals[i], space, source);
            if let Some(reference) = reference {
                let r = crate::model::criteria::every(&evals[i], &file.models[e]);
                row.relative = Some(relative::relative(
                    &file.scenario.objectives,
                    &r,
                    &reference[e][i],
                ));
            }
            rows.push((keys, row));
        }
    }
    rows
}
