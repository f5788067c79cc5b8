//! A whole scenario file read: its sections by the field reader ([`super::parse`]), the
//! rules over them, whether they build a model, and then its `[[events]]`
//! ([`super::events`]).

use super::Scenario;
use super::buildable;
use super::error::ScenarioError;
use super::events;
use super::factors;
use super::fields::Draft;
use super::parse::{Reader, key_span, located, tree};
use super::relations;

/// Parses `text` (the file `origin`) into a scenario; the top-level tables named in
/// `extensions` are left to the caller (a sweep file's `[sweep]`).
pub(super) fn read(
    text: &str,
    origin: &str,
    extensions: &[&str],
) -> Result<Scenario, ScenarioError> {
    let tree = tree(text, origin)?;
    let root = tree.get_ref();
    let mut reader = Reader::new(text, origin, Draft::default(), extensions);
    reader.root(root)?;
    let Reader {
        mut draft,
        mut findings,
        unstored,
        ..
    } = reader;
    relations::follow(&mut draft, |k| key_span(root, k).is_some());
    findings.extend(relations::check(&draft, &unstored));
    if findings.is_empty() {
        findings.extend(buildable::model_finding(&draft));
    }
    if findings.is_empty() {
        let events = events::read(text, origin, root, &draft)?;
        let factors = factors::read(text, origin, root, &draft)?;
        let mut s = draft.into_scenario();
        s.events = events;
        s.params.design.factors = factors;
        return Ok(s);
    }
    Err(ScenarioError::Invalid {
        origin: origin.into(),
        violations: findings
            .into_iter()
            .map(|f| located(f, text, root))
            .collect(),
    })
}
