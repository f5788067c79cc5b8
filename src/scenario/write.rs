//! Writing a scenario file: every field of the table, in user units, with its doc.

use super::Scenario;
use super::fields::{Draft, Field, Section, inline_table, sections};
use super::relations::{RELATIONS, Relation};

/// Column at which a field's doc starts, as in `sweeps/paper.toml`.
const DOC_COLUMN: usize = 34;

/// The scenario file of `s`: every field, in user units and the layout of the format, such
/// that `parse(&to_toml(s), ..) == s` for every `s` that a scenario file can express (not
/// `Params::limits`, which the format does not carry).
pub(super) fn to_toml(s: &Scenario) -> String {
    let d = Draft::of(s);
    let mut out =
        String::from("# silentblock scenario (user units: mm, kg, N/mm, kN/mm, km/h, deg, s)\n");
    for section in sections() {
        out.push_str(&format!("\n[{}]\n# {}\n", section.name, section.doc));
        let fields = section.fields;
        let mut i = 0;
        while i < fields.len() {
            let f = &fields[i];
            if f.key.contains('.') {
                let head = f.head();
                let group: Vec<&Field> = fields[i..]
                    .iter()
                    .take_while(|g| g.head() == head)
                    .collect();
                let docs: Vec<String> = group
                    .iter()
                    .map(|g| format!("{} ({})", &g.key[head.len() + 1..], g.doc()))
                    .collect();
                out.push_str(&format!("# {head}: {}\n", docs.join(", ")));
                out.push_str(&format!("{head} = {}\n", inline_table(&d, head, &group)));
                i += group.len();
                continue;
            }
            if f.omitted(&d) {
                i += 1;
                continue;
            }
            let kv = format!("{} = {}", f.key, f.text(&d));
            if let Some(from) = left_to_follow(&d, section, f) {
                // No user value converts to exactly this default; leaving the key out gives it.
                out.push_str(&format!(
                    "# {kv} (follows {from}; left out to read back exactly)\n"
                ));
            } else {
                out.push_str(&format!("{kv:<w$} # {}\n", f.doc(), w = DOC_COLUMN - 1));
            }
            i += 1;
        }
    }
    out
}

/// The key `f` follows, when `f` holds the value that follows from it but cannot write it
/// exactly: then the file leaves `f` out.
fn left_to_follow(d: &Draft, section: &Section, f: &Field) -> Option<&'static str> {
    RELATIONS.iter().find_map(|r| match r {
        Relation::Follows { key, from, apply } if *key == (section.name, f.key) => {
            let mut followed = d.clone();
            apply(&mut followed);
            (followed == *d && !f.is_exact(d)).then_some(from.1)
        }
        _ => None,
    })
}
