//! The field table's own rules: every key once, inline tables of one level, keys ending in
//! their unit, a doc and the default for every field, relations naming real fields, and every
//! field reaching its own target.

use super::*;
use crate::scenario::relations::{RELATIONS, Relation};

#[test]
fn no_key_twice() {
    let mut seen: Vec<Key> = Vec::new();
    for (s, f) in all() {
        let key = (s.name, f.key);
        assert!(!seen.contains(&key), "[{}] {} twice", s.name, f.key);
        seen.push(key);
    }
    for (i, s) in sections().iter().enumerate() {
        assert!(
            sections()[..i].iter().all(|t| t.name != s.name),
            "[{}] twice",
            s.name
        );
    }
}

#[test]
fn inline_tables_are_one_level_and_together() {
    for s in sections() {
        for (i, f) in s.fields.iter().enumerate() {
            assert!(f.key.matches('.').count() <= 1, "{}", f.key);
            // A field's key is not also the head of an inline table.
            assert!(
                s.fields.iter().all(|g| g.key == f.key || g.head() != f.key),
                "{}",
                f.key
            );
            // The fields of an inline table are adjacent, so it is written as one.
            if f.key.contains('.') && i > 0 && s.fields[i - 1].head() != f.head() {
                assert!(
                    s.fields[..i].iter().all(|g| g.head() != f.head()),
                    "{}",
                    f.key
                );
            }
        }
    }
}

#[test]
fn keys_end_in_their_unit() {
    for (s, f) in all() {
        let parts: Vec<&str> = f.key.split('.').collect();
        match f.unit.suffix() {
            Some(suffix) => assert!(
                parts.iter().any(|p| p.ends_with(suffix)),
                "[{}] {} is in {:?}: its key should end in {suffix}",
                s.name,
                f.key,
                f.unit
            ),
            None => {
                for u in Unit::ALL.iter().filter_map(|u| u.suffix()) {
                    // A dimensionless key carries no unit (`interradial_ratio`, `r1_goal`).
                    assert!(
                        !parts.iter().any(|p| p.ends_with(u)),
                        "[{}] {}",
                        s.name,
                        f.key
                    );
                }
            }
        }
    }
}

#[test]
fn every_field_has_a_doc_and_keeps_its_default() {
    let d = Draft::default();
    for (s, f) in all() {
        assert!(
            !f.doc().is_empty() && !f.doc().contains('\n'),
            "[{}] {}",
            s.name,
            f.key
        );
        assert_eq!(
            f.check(&d),
            Ok(()),
            "[{}] {}: the default breaks its rule",
            s.name,
            f.key
        );
    }
}

#[test]
fn relations_name_fields_of_the_table() {
    let known = |k: Key| under(k).next().is_some();
    for r in RELATIONS {
        match r {
            Relation::Holds { keys, rule } => {
                assert!(!keys.is_empty());
                for &k in *keys {
                    assert!(known(k), "{k:?}");
                }
                assert_eq!(
                    rule(&Draft::default()),
                    Ok(()),
                    "{keys:?}: the default breaks it"
                );
            }
            Relation::Derived { keys, rule } => {
                // On every kind of road: the keys it names are fields.
                for kind in 0..crate::model::road::kinds::KINDS.len() {
                    let mut d = Draft::default();
                    d.road.kind = kind;
                    for k in keys(&d) {
                        assert!(known(k), "{k:?}");
                    }
                }
                assert_eq!(rule(&Draft::default()), Ok(()), "the default breaks it");
            }
            Relation::Follows { key, from, .. } => {
                assert!(known(*key) && known(*from), "{key:?} {from:?}");
            }
        }
    }
}

#[test]
fn every_field_reaches_its_target() {
    // Setting a field changes the scenario, and only through that field: two fields that
    // share a place (a copy-paste slip in `at!`) would fail here.
    for (s, f) in all() {
        let mut d = Draft::default();
        let before = f.text(&d);
        match &f.kind {
            Kind::Num { set, .. } => *set(&mut d) += 1.0,
            Kind::PerCriterion {
                part, criterion, ..
            } => *part.set(&mut d, *criterion) += 1.0,
            Kind::Nums { set, .. } => set(&mut d)[0] += 1.0,
            Kind::Whole { set, .. } => *set(&mut d) += 2,
            Kind::Names { set, .. } => set(&mut d, vec![0]),
            Kind::Choice { set, .. } => *set(&mut d) += 1,
            Kind::RoadParam { slot } => d.road.values[*slot] = Some(1.0),
            Kind::Points { set, .. } => set(&mut d).push([0.0, 0.0]),
            Kind::PerRod { set, .. } => set(&mut d, [1.0; RODS]),
            // Its field's place: tested there.
            Kind::Alias { .. } => continue,
        }
        assert_ne!(f.text(&d), before, "[{}] {}", s.name, f.key);
        let changed: Vec<&str> = all()
            .filter(|(_, g)| !matches!(g.kind, Kind::Alias { .. }))
            .filter(|(_, g)| g.text(&d) != g.text(&Draft::default()))
            .map(|(_, g)| g.key)
            .collect();
        assert_eq!(changed, [f.key], "[{}] {}", s.name, f.key);
    }
}
