//! The store's column names, spelled once: every reader and writer of a results directory
//! takes them from here. The result row's own fields are named by its serde names (see
//! [`crate::run::row`]), its arrays numbered from 1 ([`numbered`]); the key columns a sweep or
//! an optimization puts before them are declared with these constants.

/// The sample's (or the generation's design's) number: a result row's first field.
pub const INDEX: &str = "index";
/// The bump event's status, [`crate::run::row::Status`] as its lower-case name.
pub const STATUS: &str = "status";
/// The result row's design stiffnesses, kN/mm, stored as `design_kN_per_mm_1` ..
/// `design_kN_per_mm_5` ([`design_k`]).
pub const DESIGN_K: &str = "design_kN_per_mm";
/// Which event of the study a row is of (from 0).
pub const EVENT: &str = "event";
/// The event's name, where it has one.
pub const EVENT_NAME: &str = "event_name";
/// A sweep's event speed, km/h.
pub const EVENT_SPEED: &str = "event_speed_km_h";
/// A sweep's bump height, mm (roads that have one).
pub const EVENT_BUMP_HEIGHT: &str = "event_bump_height_mm";
/// A sweep's bump base, mm (roads that have one).
pub const EVENT_BUMP_BASE: &str = "event_bump_base_mm";
/// A Saltelli design's matrix ("A", "B", "AB_k2"; null for the other samplers).
pub const BLOCK: &str = "block";
/// An optimization's generation (from 1).
pub const GENERATION: &str = "generation";
/// An optimization's instance (an island, a restart's run).
pub const INSTANCE: &str = "instance";
/// An optimization's gamma of the design (over its effective criteria).
pub const GAMMA: &str = "gamma";

/// The column of element `i` (from 1) of the row's array field `field`.
pub fn numbered(field: &str, i: usize) -> String {
    format!("{field}_{i}")
}

/// The column of rod `i`'s stiffness (`i` from 1), kN/mm.
pub fn design_k(i: usize) -> String {
    numbered(DESIGN_K, i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names are those the rows and the key columns write, every one.
    #[test]
    fn the_names_are_the_columns_the_parts_hold() {
        let sweep: Vec<String> = crate::run::sweep::layout()
            .names()
            .map(str::to_string)
            .collect();
        let optimize: Vec<String> = crate::run::optimize::layout()
            .names()
            .map(str::to_string)
            .collect();
        let mut both = vec![INDEX.to_string(), STATUS.into(), EVENT.into()];
        both.extend((1..=5).map(design_k));
        for n in &both {
            assert!(sweep.contains(n) && optimize.contains(n), "{n}");
        }
        for n in [
            EVENT_NAME,
            EVENT_SPEED,
            EVENT_BUMP_HEIGHT,
            EVENT_BUMP_BASE,
            BLOCK,
        ] {
            assert!(sweep.iter().any(|s| s == n), "{n}");
        }
        for n in [GENERATION, INSTANCE, GAMMA, EVENT_NAME] {
            assert!(optimize.iter().any(|s| s == n), "{n}");
        }
        assert!(!sweep.contains(&design_k(6)));
        assert_eq!(design_k(1), "design_kN_per_mm_1");
    }
}
