//! What a user reads when a file cannot be read: `ron`'s errors put in the document's words
//! (an unknown field with the nearest known name, a whole-number field with the value as
//! written and its range), and the nesting cap, checked here rather than by `ron` so that it
//! counts brackets as the docs say and never gives a library's advice.

use std::collections::HashMap;

use ron::error::{Error, SpannedError};

use crate::validate::{Number, Problem};
use crate::whole;

/// Shows the finite floats the problems echo as the file writes them (`1e10` rather than
/// `10000000000`, `4294967295` rather than `4294967300`): the first literal in `text` that reads
/// as the same `f32`, one written as a float preferred. One pass over the text, stopping when all
/// are found; a value not found (a migrated file's) keeps its shortest round-trip form.
pub(crate) fn echo_as_written(text: &str, problems: &mut [Problem]) {
    let mut wanted: HashMap<u32, Option<(&str, bool)>> = HashMap::new();
    for p in problems.iter_mut() {
        for n in p.kind.floats_mut() {
            if let Some(v) = n.float() {
                wanted.insert(v.to_bits(), None);
            }
        }
    }
    if wanted.is_empty() {
        return;
    }
    let mut left = wanted.len();
    for literal in number_literals(text) {
        let Ok(v) = literal.trim_start_matches('+').parse::<f32>() else {
            continue;
        };
        let float_like = literal.contains(['.', 'e', 'E']);
        if let Some(slot) = wanted.get_mut(&v.to_bits()) {
            match slot {
                None => {
                    *slot = Some((literal, float_like));
                    if float_like {
                        left -= 1;
                    }
                }
                Some((_, false)) if float_like => {
                    *slot = Some((literal, true));
                    left -= 1;
                }
                Some(_) => {}
            }
            if left == 0 {
                break;
            }
        }
    }
    for p in problems.iter_mut() {
        for n in p.kind.floats_mut() {
            if let Some(v) = n.float()
                && let Some(Some((literal, _))) = wanted.get(&v.to_bits())
            {
                *n = Number::Written(v, (*literal).to_string());
            }
        }
    }
}

/// The number literals of `text` (outside strings and comments), at most 64 bytes each.
fn number_literals(text: &str) -> impl Iterator<Item = &str> {
    let b = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
        while i < b.len() {
            match b[i] {
                b'"' => i = skip_string(b, i + 1).unwrap_or(b.len()),
                b'/' if b.get(i + 1) == Some(&b'/') => {
                    i = memchr::memchr(b'\n', &b[i..]).map_or(b.len(), |n| i + n);
                }
                b'/' if b.get(i + 1) == Some(&b'*') => {
                    i = skip_block_comment(b, i).unwrap_or(b.len());
                }
                c if c.is_ascii_digit()
                    || (matches!(c, b'-' | b'+')
                        && b.get(i + 1).is_some_and(u8::is_ascii_digit)) =>
                {
                    let start = i;
                    i += 1;
                    while i < b.len()
                        && (b[i].is_ascii_digit()
                            || matches!(b[i], b'.' | b'e' | b'E')
                            || (matches!(b[i], b'-' | b'+') && matches!(b[i - 1], b'e' | b'E')))
                    {
                        i += 1;
                    }
                    if i - start <= 64 {
                        return text.get(start..i);
                    }
                }
                c if ident(c) => {
                    while i < b.len() && ident(b[i]) {
                        i += 1;
                    }
                }
                _ => i += 1,
            }
        }
        None
    })
}

/// The message for a `ron` error in `text`.
pub(crate) fn ron_message(error: &SpannedError, text: &str) -> String {
    match &error.code {
        Error::NoSuchStructField {
            expected,
            found,
            outer,
        } => unknown("field", found, outer.as_deref(), expected, struct_place),
        Error::NoSuchEnumVariant {
            expected,
            found,
            outer,
        } => unknown("variant", found, outer.as_deref(), expected, enum_place),
        Error::MissingStructField { field, outer } => {
            format!(
                "missing field `{field}` in {}",
                struct_place(outer.as_deref())
            )
        }
        Error::DuplicateStructField { field, outer } => {
            format!(
                "field `{field}` is given twice in {}",
                struct_place(outer.as_deref())
            )
        }
        Error::Message(message) if message.starts_with(whole::MARK) => {
            let mut parts = message[whole::MARK.len_utf8()..].splitn(3, whole::MARK);
            let field = parts.next().unwrap_or("a whole number");
            let range = parts.next().unwrap_or("");
            let as_read = parts.next().unwrap_or("");
            let written =
                number_at(text, error.span.start.line, error.span.start.col).unwrap_or(as_read);
            format!("{field} = {written}: {}", whole::rule(range))
        }
        Error::ExceededRecursionLimit => "nesting too deep".to_string(),
        other => other.to_string(),
    }
}

/// "unknown field `trakcs` in the document; did you mean `tracks`?"
fn unknown(
    what: &str,
    found: &str,
    outer: Option<&str>,
    expected: &[&str],
    place: fn(Option<&str>) -> String,
) -> String {
    let mut message = format!("unknown {what} `{found}` in {}", place(outer));
    match nearest(found, expected) {
        Some(name) => message.push_str(&format!("; did you mean `{name}`?")),
        None if expected.is_empty() => {}
        None => {
            let names: Vec<String> = expected.iter().map(|n| format!("`{n}`")).collect();
            let kind = if what == "field" {
                "fields"
            } else {
                "variants"
            };
            message.push_str(&format!("; the {kind} are {}", names.join(", ")));
        }
    }
    message
}

/// Where a struct's fields are, in the document's words.
fn struct_place(outer: Option<&str>) -> String {
    match outer {
        Some("SceneFile") => "the document".into(),
        Some("ShapeRecord") => "a shape".into(),
        Some("TransformRecord") => "a shape's transform".into(),
        Some("IkRecord") => "an IK chain".into(),
        Some("OnionRecord") => "the onion-skin settings".into(),
        Some("SpeedKey") => "a speed key".into(),
        Some("CubicBezierTiming") => "a CubicBezier timing".into(),
        Some(v @ ("Quad" | "Ellipse")) => format!("{v} geometry"),
        Some(v @ ("Revolute" | "Prismatic")) => format!("a {v} joint"),
        Some("ImageRecord") => "an image part's image".into(),
        Some(v) if inbetween_curves::channel::find(v).is_some() => format!("a {v} track"),
        Some("Cardinal") => "a Cardinal path".into(),
        Some(other) => format!("`{other}`"),
        None => "a record".into(),
    }
}

/// What an enum chooses, in the document's words.
fn enum_place(outer: Option<&str>) -> String {
    match outer {
        Some("TrackRecord") => "a track (the kinds are channels)".into(),
        Some("Geometry") => "a shape's geometry".into(),
        Some("JointRecord") => "a joint".into(),
        Some("PathKind") => "a path".into(),
        Some("TimingMode") => "a track's timing mode".into(),
        Some("Timing") => "a key's timing".into(),
        Some("EaseFunction") => "an ease".into(),
        Some("JumpAt") => "a Steps ease".into(),
        Some("SolverRecord") => "an IK solver".into(),
        Some("CatmullRomParam") => "a Catmull-Rom spacing".into(),
        Some(other) => format!("`{other}`"),
        None => "an enum".into(),
    }
}

/// The known name nearest `found`, if it is near enough to be a slip: at most a third of its
/// letters edited (a swap of two neighbours counts as one edit), ignoring case.
pub(crate) fn nearest<'a>(found: &str, known: &[&'a str]) -> Option<&'a str> {
    let found_lower = found.to_lowercase();
    known
        .iter()
        .map(|&name| (edit_distance(&found_lower, &name.to_lowercase()), name))
        .filter(|&(d, name)| d <= (found.chars().count().max(name.len()) / 3).max(1))
        .min_by_key(|&(d, _)| d)
        .map(|(_, name)| name)
}

/// Optimal string alignment distance: insertions, deletions, substitutions and swaps of
/// neighbours, each one edit (Damerau 1964; the restricted form, each substring edited once).
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // Names are short; a hostile field name is capped by the row length anyway.
    let mut rows = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in rows.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in rows[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (rows[i - 1][j] + 1)
                .min(rows[i][j - 1] + 1)
                .min(rows[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(rows[i - 2][j - 2] + 1);
            }
            rows[i][j] = d;
        }
    }
    rows[a.len()][b.len()]
}

/// Byte offset of a 1-based line and column (columns count characters, as `ron`'s do).
pub(crate) fn offset_of(text: &str, line: usize, column: usize) -> Option<usize> {
    let mut start = 0;
    for _ in 1..line {
        start += text.get(start..)?.find('\n')? + 1;
    }
    let rest = text.get(start..)?;
    match rest.char_indices().nth(column.saturating_sub(1)) {
        Some((i, _)) => Some(start + i),
        None => Some(text.len()),
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset).unwrap_or(text);
    let line = 1 + before.bytes().filter(|&b| b == b'\n').count();
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, 1 + before[line_start..].chars().count())
}

/// The number literal around a position, as the file writes it (`ron` points into it, or just
/// past a sign).
fn number_at(text: &str, line: usize, column: usize) -> Option<&str> {
    let at = offset_of(text, line, column)?;
    let bytes = text.as_bytes();
    let part = |b: u8| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'+' | b'-');
    let mut start = at;
    while start > 0 && part(bytes[start - 1]) {
        start -= 1;
    }
    let mut end = at;
    while end < bytes.len() && part(bytes[end]) {
        end += 1;
    }
    let literal = text.get(start..end)?;
    let looks_numeric = literal
        .trim_start_matches(['+', '-'])
        .starts_with(|c: char| c.is_ascii_digit() || c == '.')
        || matches!(literal.trim_start_matches(['+', '-']), "inf" | "NaN");
    // A huge literal is shown by its ends.
    (looks_numeric && literal.len() <= 64).then_some(literal)
}

/// The byte offset of the first bracket nested deeper than `max` (`(`, `[` and `{` count, outside
/// strings, characters and comments), if any.
pub(crate) fn too_deep(text: &str, max: usize) -> Option<usize> {
    let b = text.as_bytes();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut depth = 0usize;
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > max {
                    return Some(i);
                }
                i += 1;
            }
            b')' | b']' | b'}' => {
                depth = depth.saturating_sub(1);
                i += 1;
            }
            b'"' => i = skip_string(b, i + 1)?,
            b'\'' => i = skip_char(b, i + 1),
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = memchr::memchr(b'\n', &b[i..]).map_or(b.len(), |n| i + n);
            }
            b'/' if b.get(i + 1) == Some(&b'*') => i = skip_block_comment(b, i)?,
            c if ident(c) => {
                // A whole identifier, so that an `r` inside one does not start a raw string.
                let start = i;
                while i < b.len() && ident(b[i]) {
                    i += 1;
                }
                // A raw string: `r"..."`, `r#"..."#`, `br##"..."##`.
                if matches!(&b[start..i], b"r" | b"br") {
                    let hashes = b[i..].iter().take_while(|&&c| c == b'#').count();
                    if b.get(i + hashes) == Some(&b'"') {
                        i = skip_raw_string(b, i + hashes + 1, hashes)?;
                    }
                }
            }
            _ => i += 1,
        }
    }
    None
}

/// Past the closing quote of a string whose contents start at `i`; `None` if it never closes.
pub(crate) fn skip_string(b: &[u8], mut i: usize) -> Option<usize> {
    while i < b.len() {
        match b[i] {
            b'"' => return Some(i + 1),
            b'\\' => i += 2,
            _ => i += 1,
        }
    }
    None
}

/// Past a character literal whose contents start at `i` (or just past the quote, if it is not one).
fn skip_char(b: &[u8], i: usize) -> usize {
    let mut j = i;
    if b.get(j) == Some(&b'\\') {
        j += 1;
        while j < b.len() && b[j] != b'\'' && j - i < 12 {
            j += 1;
        }
    } else if j < b.len() {
        // One UTF-8 character.
        j += 1;
        while j < b.len() && (b[j] & 0xC0) == 0x80 {
            j += 1;
        }
    }
    if b.get(j) == Some(&b'\'') { j + 1 } else { i }
}

/// Past a raw string's closing quote and `hashes` hashes, its contents starting at `i`.
fn skip_raw_string(b: &[u8], mut i: usize, hashes: usize) -> Option<usize> {
    while i < b.len() {
        if b[i] == b'"'
            && b[i + 1..]
                .iter()
                .take(hashes)
                .filter(|&&c| c == b'#')
                .count()
                == hashes
        {
            return Some(i + 1 + hashes);
        }
        i += 1;
    }
    None
}

/// Past a `/* ... */` comment starting at `i`, nested as RON's are.
fn skip_block_comment(b: &[u8], mut i: usize) -> Option<usize> {
    let mut level = 0usize;
    while i + 1 < b.len() {
        match (b[i], b[i + 1]) {
            (b'/', b'*') => {
                level += 1;
                i += 2;
            }
            (b'*', b'/') => {
                level -= 1;
                i += 2;
                if level == 0 {
                    return Some(i);
                }
            }
            _ => i += 1,
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slips_find_their_name() {
        let fields = [
            "format",
            "page_size",
            "fps",
            "frames",
            "shapes",
            "tracks",
            "ik",
        ];
        assert_eq!(nearest("trakcs", &fields), Some("tracks"));
        assert_eq!(nearest("Tracks", &fields), Some("tracks"));
        assert_eq!(nearest("frame", &fields), Some("frames"));
        assert_eq!(nearest("page-size", &fields), Some("page_size"));
        assert_eq!(nearest("colour_space", &fields), None);
        assert_eq!(edit_distance("ab", "ba"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn nesting_counts_brackets_outside_strings_and_comments() {
        assert_eq!(too_deep("((()))", 3), None);
        assert_eq!(too_deep("(([[x]]))", 3), Some(3));
        let quoted = r##"("((((", '(', r#"(((("#, /* (( /* (( */ (( */ // ((((
            )"##;
        assert_eq!(too_deep(quoted, 1), None);
        assert_eq!(too_deep("(br\"((\", rgb((1)))", 2), Some(13));
        assert_eq!(too_deep("(r#\"(\"((\"#, r#x(1))", 2), None);
        assert_eq!(too_deep("\"((((", 1), None);
    }

    #[test]
    fn positions_round_trip() {
        let text = "ab\ncdé\nf";
        for offset in [0, 1, 3, 5, 8, 9] {
            let (line, column) = line_column(text, offset);
            assert_eq!(offset_of(text, line, column), Some(offset), "{offset}");
        }
    }
}
