//! Where in a document's text a problem is: the line and column of a track, or of one of its
//! keys, found by reading the text's brackets (strings and comments skipped), so a message can
//! point at the number that is wrong.

use crate::messages::{line_column, skip_string};

/// Where in `text` the thing a problem names is, as `(line, column)`: a track's key, or the
/// track, found by reading the document's brackets (strings and comments skipped). `None` for
/// other places, or when the text is laid out so that it cannot be found.
pub(crate) fn locate(text: &str, place: &crate::validate::Place) -> Option<(usize, usize)> {
    let crate::validate::Place::Track { index, key, .. } = *place else {
        return None;
    };
    let b = text.as_bytes();
    let root = b.iter().position(|&c| c == b'(')?;
    let tracks = field_value(b, root, "tracks")?;
    let track = *list_items(b, tracks).get(index)?;
    let offset = match key {
        Some(k) => {
            let open = b[track..].iter().position(|&c| c == b'(')? + track;
            let keys = field_value(b, open, "keys")?;
            *list_items(b, keys).get(k)?
        }
        None => track,
    };
    Some(line_column(text, offset))
}

/// The byte after a string, comment or plain byte at `i`, and whether `i` was significant.
fn step(b: &[u8], i: usize) -> (usize, bool) {
    match b[i] {
        b'"' => (skip_string(b, i + 1).unwrap_or(b.len()), false),
        b'/' if b.get(i + 1) == Some(&b'/') => (
            memchr::memchr(b'\n', &b[i..]).map_or(b.len(), |n| i + n),
            false,
        ),
        b'/' if b.get(i + 1) == Some(&b'*') => (
            memchr::memmem::find(&b[i + 2..], b"*/").map_or(b.len(), |n| i + 2 + n + 2),
            false,
        ),
        c if c.is_ascii_whitespace() => (i + 1, false),
        _ => (i + 1, true),
    }
}

/// The offset of the value of field `name` directly inside the bracket at `open`.
fn field_value(b: &[u8], open: usize, name: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut i = open + 1;
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    while i < b.len() {
        let (next, significant) = step(b, i);
        if significant {
            match b[i] {
                b'(' | b'[' | b'{' => depth += 1,
                b')' | b']' | b'}' if depth == 0 => return None,
                b')' | b']' | b'}' => depth -= 1,
                c if depth == 0 && ident(c) && (i == 0 || !ident(b[i - 1])) => {
                    let end = i + b[i..].iter().take_while(|c| ident(**c)).count();
                    if &b[i..end] == name.as_bytes() {
                        let mut j = end;
                        while j < b.len() && b[j].is_ascii_whitespace() {
                            j += 1;
                        }
                        if b.get(j) == Some(&b':') {
                            j += 1;
                            while j < b.len() && b[j].is_ascii_whitespace() {
                                j += 1;
                            }
                            return Some(j);
                        }
                    }
                    i = end;
                    continue;
                }
                _ => {}
            }
        }
        i = next;
    }
    None
}

/// The offsets where each item of the list opening at `open` starts.
fn list_items(b: &[u8], open: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut depth = 0usize;
    let mut expecting = true;
    let mut i = open + 1;
    while i < b.len() {
        let (next, significant) = step(b, i);
        if significant {
            match b[i] {
                b']' | b')' if depth == 0 => break,
                b',' if depth == 0 => expecting = true,
                c => {
                    if depth == 0 && expecting {
                        out.push(i);
                        expecting = false;
                    }
                    match c {
                        b'(' | b'[' | b'{' => depth += 1,
                        b')' | b']' | b'}' => depth = depth.saturating_sub(1),
                        _ => {}
                    }
                }
            }
        }
        i = next;
    }
    out
}
