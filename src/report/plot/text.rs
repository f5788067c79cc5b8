//! Text laid out in a figure: broken at spaces into lines that fit a width, or cut short
//! with an ellipsis. A width is measured by the caller (`width`: pixels of a text in its
//! font, as plotters estimates it).

use super::DrawErr;

/// Pixels of a text in the caller's font.
pub(super) type Width<'a> = dyn Fn(&str) -> Result<u32, DrawErr> + 'a;

/// `text` broken at spaces into lines no wider than `room`, each word on the line after
/// where it does not fit; a word alone wider than `room` stands on its own line.
pub(super) fn fill(text: &str, room: u32, width: &Width) -> Result<Vec<String>, DrawErr> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        if let Some(last) = lines.last_mut() {
            let joined = format!("{last} {word}");
            if width(&joined)? <= room {
                *last = joined;
                continue;
            }
        }
        lines.push(word.to_string());
    }
    Ok(lines)
}

/// `text` broken at spaces into lines no wider than `room` (at least one line, empty for an
/// empty text), or `None` where a word alone is wider.
pub(super) fn wrap(text: &str, room: u32, width: &Width) -> Result<Option<Vec<String>>, DrawErr> {
    let mut lines = fill(text, room, width)?;
    // A line wider than the room is a word alone.
    for line in &lines {
        if width(line)? > room {
            return Ok(None);
        }
    }
    if lines.is_empty() {
        lines.push(String::new());
    }
    Ok(Some(lines))
}

/// `text` as it is where it is no wider than `room`, else cut short with an ellipsis to fit.
pub(super) fn ellipsis(text: &str, room: u32, width: &Width) -> Result<String, DrawErr> {
    if width(text)? <= room {
        return Ok(text.to_string());
    }
    let mut cut = text.to_string();
    while !cut.is_empty() && width(&format!("{cut}…"))? > room {
        cut.pop();
    }
    Ok(format!("{}…", cut.trim_end()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ten pixels a character.
    fn chars(t: &str) -> Result<u32, DrawErr> {
        Ok(10 * t.chars().count() as u32)
    }

    #[test]
    fn fill_breaks_at_spaces_and_keeps_a_long_word_alone() {
        assert_eq!(
            fill("a bb ccc dddd", 60, &chars).ok().unwrap(),
            ["a bb", "ccc", "dddd"]
        );
        assert_eq!(
            fill("a verylongword b", 60, &chars).ok().unwrap(),
            ["a", "verylongword", "b"]
        );
        assert!(fill("  ", 60, &chars).ok().unwrap().is_empty());
    }

    #[test]
    fn wrap_refuses_a_word_wider_than_the_room() {
        assert_eq!(
            wrap("a bb ccc", 60, &chars).ok().unwrap(),
            Some(vec!["a bb".into(), "ccc".into()])
        );
        assert_eq!(wrap("a verylongword", 60, &chars).ok().unwrap(), None);
        assert_eq!(
            wrap("", 60, &chars).ok().unwrap(),
            Some(vec![String::new()])
        );
    }

    #[test]
    fn ellipsis_cuts_to_fit_with_the_mark() {
        assert_eq!(ellipsis("short", 60, &chars).ok().unwrap(), "short");
        let cut = ellipsis("a long caption", 60, &chars).ok().unwrap();
        assert_eq!(cut, "a lon…");
        assert!(chars(&cut).ok().unwrap() <= 60);
    }
}
