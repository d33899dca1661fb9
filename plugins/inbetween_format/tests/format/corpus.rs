//! A generated corpus of hostile documents (#12), made in code from one valid document that uses
//! every feature ([`common::sample`]): each breaks one rule, or is valid but extreme. For every
//! one, `parse` (built with overflow checks in debug) must not panic; a refusal must name its
//! place (a line and column, or the shape, track, key or chain); an accepted document must save
//! to the same bytes as a save of what was read, and the fast reader must agree with `ron`.

use inbetween_format::*;

use crate::common;

/// The base document's text.
fn base() -> String {
    to_ron_string(&common::sample())
}

/// How `parse` answered one document.
enum Outcome {
    Accepted(Box<SceneFile>),
    Refused(SceneError),
}

/// Parses `text` and checks what holds for every document, accepted or not.
fn check(what: &str, text: &str) -> Outcome {
    let result = std::panic::catch_unwind(|| parse(text))
        .unwrap_or_else(|_| panic!("{what}: parse panicked\n{text}"));
    // The fast reader reads exactly what `ron` reads, wherever it reads anything.
    let depth = Limits::DEFAULT.max_ron_depth;
    let fast = std::panic::catch_unwind(|| ron_reader::document(text, depth).ok())
        .unwrap_or_else(|_| panic!("{what}: the fast reader panicked"));
    if let Some(fast) = &fast {
        let slow = ron::Options::default()
            .with_recursion_limit(depth)
            .from_str::<SceneFile>(text)
            .map(|d| format!("{d:?}"))
            .ok();
        assert_eq!(
            Some(format!("{fast:?}")),
            slow,
            "{what}: fast reader differs"
        );
    }
    match result {
        Ok(doc) => {
            let saved = to_ron_string(&doc);
            let again = parse(&saved).unwrap_or_else(|e| panic!("{what}: saved form refused: {e}"));
            assert_eq!(again, doc, "{what}: save then load changed the document");
            assert_eq!(
                to_ron_string(&again),
                saved,
                "{what}: a second save differs"
            );
            assert_eq!(
                saved,
                to_ron_string_with_ron(&doc),
                "{what}: not ron's bytes"
            );
            Outcome::Accepted(Box::new(doc))
        }
        Err(e) => {
            names_its_place(what, &e);
            Outcome::Refused(e)
        }
    }
}

/// Every message of a refusal says where: a line and column, or a place in the document.
fn names_its_place(what: &str, e: &SceneError) {
    let text = e.to_string();
    for bad in ["recursion", "serde_stacker", "Expected comma"] {
        assert!(!text.contains(bad), "{what}: library advice: {text}");
    }
    match e {
        SceneError::Syntax { line, column, .. } => {
            assert!(*line >= 1 && *column >= 1, "{what}: {text}");
        }
        SceneError::Invalid(problems) => {
            assert!(!problems.is_empty(), "{what}");
            for p in problems {
                let m = p.to_string();
                assert!(
                    ["document", "shape ", "track ", "IK chain "]
                        .iter()
                        .any(|place| m.starts_with(place)),
                    "{what}: {m}"
                );
            }
        }
        SceneError::TooNew { .. } => {}
        other => panic!("{what}: unexpected kind of error: {other:?}"),
    }
}

fn refused(what: &str, text: &str) -> SceneError {
    match check(what, text) {
        Outcome::Refused(e) => e,
        Outcome::Accepted(_) => panic!("{what}: accepted\n{text}"),
    }
}

fn accepted(what: &str, text: &str) -> SceneFile {
    match check(what, text) {
        Outcome::Accepted(doc) => *doc,
        Outcome::Refused(e) => panic!("{what}: refused: {e}\n{text}"),
    }
}

/// Byte ranges of the number literals in `text`, outside strings.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
            }
            c if c.is_ascii_digit()
                || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) =>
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
                out.push((start, i));
            }
            c if ident(c) => {
                while i < b.len() && ident(b[i]) {
                    i += 1;
                }
            }
            _ => i += 1,
        }
    }
    out
}

/// Byte offsets and names of the fields (`name:`) in `text`, outside strings.
fn fields(text: &str) -> Vec<(usize, &str)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
        } else if b[i].is_ascii_alphabetic() || b[i] == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            if b.get(i) == Some(&b':') {
                out.push((start, &text[start..i]));
            }
        } else {
            i += 1;
        }
    }
    out
}

/// 1-based line and column (in characters) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = 1 + before.matches('\n').count();
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, 1 + before[start..].chars().count())
}

/// Which field a byte offset is the value of (the nearest `name:` before it).
fn field_before(text: &str, offset: usize) -> &str {
    fields(&text[..offset]).last().map_or("", |&(_, name)| name)
}

#[test]
fn every_number_as_nan_infinite_or_huge_is_refused_by_place() {
    let text = base();
    let spots = numbers(&text);
    assert!(spots.len() > 60, "{}", spots.len());
    for &(start, end) in &spots {
        let field = field_before(&text, start);
        for value in [
            "NaN",
            "inf",
            "-inf",
            "1e30",
            "-1e30",
            "1e10",
            "4294967295.5",
        ] {
            let edited = format!("{}{value}{}", &text[..start], &text[end..]);
            let what = format!("{field} = {value} at byte {start}");
            let e = refused(&what, &edited);
            // A finite value is echoed as written (whole-number fields) or as read in f32.
            let message = e.to_string();
            if value == "1e10" || value == "1e30" {
                assert!(message.contains(value), "{what}: {message}");
            }
        }
    }
}

#[test]
fn whole_number_fields_take_whole_numbers_and_say_so() {
    let text = base();
    let cases = [
        (
            "fps: 24",
            "fps: 23.976",
            "fps = 23.976: must be a whole number from 1 to 240",
        ),
        (
            "fps: 24",
            "fps: -24",
            "fps = -24: must be a whole number from 1 to 240",
        ),
        (
            "fps: 24",
            "fps: 24.0",
            "fps = 24.0: must be a whole number from 1 to 240",
        ),
        (
            "frames: 48",
            "frames: 1e10",
            "frames = 1e10: must be a whole number from 1 to 10000000",
        ),
        (
            "frames: 48",
            "frames: 4294967296",
            "frames = 4294967296: must be a whole number from 1 to 10000000",
        ),
        (
            "id: 1,",
            "id: 18446744073709551616,",
            "id = 18446744073709551616: must be a whole number from 0 to 18446744073709551615",
        ),
        (
            "parent: Some(1)",
            "parent: Some(-1)",
            "parent = -1: must be a whole number from 0 to 18446744073709551615",
        ),
        (
            "max_iterations: 50",
            "max_iterations: 0.5",
            "max_iterations = 0.5: must be a whole number from 1 to 10000",
        ),
        (
            "(12, (100.0, 50.0)",
            "(12.5, (100.0, 50.0)",
            "key frame = 12.5: must be a whole number from 0 to 10000000",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(text.contains(from), "{from}");
        let edited = text.replacen(from, to, 1);
        let e = refused(to, &edited);
        match &e {
            SceneError::Syntax {
                line,
                column,
                message,
            } => {
                assert_eq!(message, expected);
                let at = edited.find(to).expect("edited") + to.find([':', '(']).unwrap_or(0);
                let (want_line, _) = line_column(&edited, at);
                assert_eq!(*line, want_line, "{to}: {e}");
                assert!(*column > 1, "{to}: {e}");
            }
            other => panic!("{to}: {other:?}"),
        }
    }
}

#[test]
fn integers_at_their_cap_pass_and_one_past_it_or_at_their_type_max_are_refused() {
    let text = base();
    // (field as written, cap, one past, the type's max and one past the type)
    let caps = [
        ("fps: 24", "fps: ", 240u64, u32::MAX as u64),
        ("frames: 48", "frames: ", 10_000_000, u32::MAX as u64),
        (
            "max_iterations: 50",
            "max_iterations: ",
            10_000,
            u32::MAX as u64,
        ),
    ];
    for (from, name, cap, max) in caps {
        accepted(from, &text.replacen(from, &format!("{name}{cap}"), 1));
        for value in [cap + 1, max, max + 1, u64::MAX] {
            let what = format!("{name}{value}");
            let e = refused(&what, &text.replacen(from, &what, 1));
            assert!(e.to_string().contains(&value.to_string()), "{what}: {e}");
        }
    }
    // The last key of a track at the frame cap, and one past it.
    let last = "(48, 6.2831855)";
    assert!(text.contains(last), "{text}");
    accepted(
        "key at the cap",
        &text.replacen(last, "(10000000, 6.2831855)", 1),
    );
    let e = refused(
        "key past the cap",
        &text.replacen(last, "(10000001, 6.2831855)", 1),
    );
    assert_eq!(
        e.messages(),
        [
            "track 1 (Rotation of shape 1) key 2: key frame = 10000001: must be a whole number from 0 to 10000000"
        ]
    );
    for value in ["4294967295", "4294967296", "18446744073709551615"] {
        let what = format!("key frame {value}");
        let e = refused(
            &what,
            &text.replacen(last, &format!("({value}, 6.2831855)"), 1),
        );
        assert!(e.to_string().contains(value), "{what}: {e}");
    }
    // Ids: any u64 is an id; one past is not.
    let max_id = text
        .replace("id: 7,", "id: 18446744073709551615,")
        .replace("target: 7,", "target: 18446744073709551615,");
    let max_id = max_id.replace("shape: 7,", "shape: 18446744073709551615,");
    accepted("id u64::MAX", &max_id);
    // Steps counts: 10,000 at most.
    let ease = "Ease(CubicInOut)";
    accepted(
        "Steps at the cap",
        &text.replacen(ease, "Ease(Steps(10000, End))", 1),
    );
    for count in ["10001", "18446744073709551615"] {
        let e = refused(
            count,
            &text.replacen(ease, &format!("Ease(Steps({count}, End))"), 1),
        );
        assert!(e.to_string().contains(count), "{e}");
    }
    // A format number past this build's is refused as newer, at u32::MAX too.
    let e = refused(
        "format max",
        &text.replacen("format: 2", "format: 4294967295", 1),
    );
    assert!(matches!(e, SceneError::TooNew { .. }), "{e}");
}

/// Swaps two neighbouring letters of a name (a slip of the fingers).
fn misspell(name: &str) -> String {
    let mut chars: Vec<char> = name.chars().collect();
    if chars.len() >= 3 {
        chars.swap(1, 2);
    } else {
        chars.push('x');
    }
    chars.into_iter().collect()
}

#[test]
fn unknown_and_misspelt_fields_are_refused_with_their_place_and_the_nearest_name() {
    let text = base();
    let all = fields(&text);
    assert!(all.len() > 40, "{}", all.len());
    let mut names: Vec<&str> = all.iter().map(|&(_, n)| n).collect();
    names.sort_unstable();
    names.dedup();
    // Every known field of the sample: format, page_size, ..., keys, tolerance, x1, speed, ...
    assert!(names.len() >= 25, "{names:?}");
    for &(at, name) in &all {
        let slip = misspell(name);
        if slip == name {
            continue;
        }
        let edited = format!("{}{slip}{}", &text[..at], &text[at + name.len()..]);
        let what = format!("{name} -> {slip}");
        match refused(&what, &edited) {
            SceneError::Syntax {
                line,
                column,
                message,
            } => {
                assert_eq!(
                    (line, column),
                    line_column(&edited, at),
                    "{what}: {message}"
                );
                assert!(
                    message.starts_with(&format!("unknown field `{slip}` in ")),
                    "{what}: {message}"
                );
                assert!(
                    message.ends_with(&format!("did you mean `{name}`?")),
                    "{what}: {message}"
                );
            }
            other => panic!("{what}: {other:?}"),
        }
        // An extra field next to it, with no near name: the fields are listed.
        let edited = format!("{}colour_space: 1, {}", &text[..at], &text[at..]);
        let e = refused(&format!("colour_space before {name}"), &edited);
        let message = e.to_string();
        assert!(
            message.contains("unknown field `colour_space`"),
            "{message}"
        );
        assert!(message.contains(&format!("`{name}`")), "{name}: {message}");
    }
    // The example, in full.
    let edited = text.replace("tracks:", "trakcs:");
    let (line, column) = line_column(&edited, edited.find("trakcs").expect("edited"));
    assert_eq!(
        refused("trakcs", &edited).to_string(),
        format!(
            "line {line}, column {column}: unknown field `trakcs` in the document; did you mean `tracks`?"
        )
    );
    // A misspelt variant, too.
    let e = refused("Rotaton", &text.replacen("Rotation(", "Rotaton(", 1));
    assert!(e.to_string().contains("did you mean `Rotation`?"), "{e}");
}

#[test]
fn missing_fields_are_named_or_default() {
    let text = base();
    // Lists that may be empty, and options that may be `None`.
    let optional = [
        "tracks",
        "ik",
        "onion",
        "handles",
        "continuity",
        "parent",
        "joint",
        "limits",
    ];
    for &(at, name) in &fields(&text) {
        // The field and its value, up to the end of its line (the multi-line ones are lists or
        // records: cut them whole by bracket matching).
        let rest = &text[at..];
        let mut depth = 0i32;
        let mut end = rest.len();
        for (i, c) in rest.char_indices() {
            match c {
                '(' | '[' => depth += 1,
                ')' | ']' if depth == 0 => {
                    end = i;
                    break;
                }
                ')' | ']' => depth -= 1,
                ',' if depth == 0 => {
                    end = i + 1;
                    break;
                }
                _ => {}
            }
        }
        let edited = format!("{}{}", &text[..at], &text[at + end..]);
        let what = format!("without {name}");
        match check(&what, &edited) {
            Outcome::Accepted(_) => assert!(optional.contains(&name), "{what} was accepted"),
            // An optional field read as empty or `None` can break a rule (a parent a chain needs).
            Outcome::Refused(SceneError::Invalid(_)) if optional.contains(&name) => {}
            Outcome::Refused(e) => {
                let message = e.to_string();
                assert!(
                    message.contains(&format!("missing field `{name}`")),
                    "{what}: {message}"
                );
            }
        }
    }
}

#[test]
fn references_cycles_and_rules_name_the_shape_track_key_or_chain() {
    let text = base();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "self-parent",
            text.replacen("parent: Some(1)", "parent: Some(2)", 1),
            "shape 2: its parent chain is a cycle: 2 -> 2",
        ),
        (
            "cycle",
            text.replacen("parent: None", "parent: Some(3)", 1),
            "shape 1: its parent chain is a cycle: 1 -> 3 -> 2 -> 1",
        ),
        (
            "dangling parent",
            text.replacen("parent: Some(1)", "parent: Some(99)", 1),
            "shape 2: parent 99 does not exist",
        ),
        (
            "dangling track",
            text.replacen("shape: 2,", "shape: 99,", 1),
            "track 2 (Scale of shape 99): shape 99 does not exist",
        ),
        (
            "dangling root",
            text.replacen("root: 1,", "root: 99,", 1),
            "IK chain 0: root 99 does not exist",
        ),
        (
            "root is effector",
            text.replacen("root: 1,", "root: 3,", 1),
            "IK chain 0: root and effector are both shape 3; the effector must be a descendant of the root",
        ),
        (
            "no iterations",
            text.replacen("max_iterations: 50", "max_iterations: 0", 1),
            "IK chain 0: max_iterations = 0: must be a whole number from 1 to 10000",
        ),
        (
            "revolute limits past pi",
            text.replacen(
                "limits: Some((-1.5, 1.5))",
                "limits: Some((-100.0, 100.0))",
                1,
            ),
            "shape 2: revolute limits = -100.0: must be within [-pi, pi] radians (-3.1415927 to 3.1415927)",
        ),
        (
            "revolute limits reversed",
            text.replacen("limits: Some((-1.5, 1.5))", "limits: Some((1.5, -1.5))", 1),
            "shape 2: revolute limits = 1.5: the minimum is above the maximum (-1.5)",
        ),
        (
            "tiny axis",
            text.replacen("axis: (1.0, 0.0)", "axis: (1e-45, 0.0)", 1),
            "shape 3: prismatic axis = (1e-45, 0.0): gives no direction (its length is 0 in f32); use a non-zero axis such as (1.0, 0.0)",
        ),
        (
            "zero scale",
            text.replacen("scale: (0.5, 2.0)", "scale: (0.0, 2.0)", 1),
            "shape 2: scale = 0.0: must not be zero (a zero scale makes the transform singular)",
        ),
        (
            "fill key",
            text.replacen("(0, (1.0, 1.0, 1.0, 0.5))", "(0, (NaN, 1.0, 1.0, 2.0))", 1),
            "track 4 (Fill of shape 3) key 0: fill has r = NaN, a = 2.0: each component must be in 0..=1",
        ),
        (
            "shape fill",
            text.replacen(
                "fill: (0.9, 0.3, 0.2, 1.0)",
                "fill: (0.9, -0.3, inf, 1.0)",
                1,
            ),
            "shape 1: fill has g = -0.3, b = inf: each component must be in 0..=1",
        ),
        (
            "speed key",
            text.replacen("speed: 2.0", "speed: -2.0", 1),
            "track 5 (Translation of shape 7) speed key 1: the speed is negative",
        ),
        (
            "a float echoed as written, not rounded through f32",
            text.replacen("z: 1.0", "z: 4294967295", 1),
            "shape 1: z = 4294967295: beyond the largest magnitude allowed (1e9)",
        ),
        (
            "a float echoed in its exponent",
            text.replacen("tolerance: 0.001", "tolerance: 1e10", 1),
            "IK chain 0: tolerance = 1e10: beyond the largest magnitude allowed (1e9)",
        ),
        (
            "handle",
            text.replacen("((0.0, 0.0), (10.0, 0.0))", "((0.0, 0.0), (NaN, 0.0))", 1),
            "track 0 (Translation of shape 1) handle 1 (out) of key 0: handle is not finite (NaN)",
        ),
    ];
    for (what, edited, expected) in cases {
        assert_ne!(edited, text, "{what}: not edited");
        let e = refused(what, &edited);
        assert!(
            e.messages().iter().any(|m| m == expected),
            "{what}: {:?}",
            e.messages()
        );
    }
    // The editor's joint field goes to 180 degrees: that is within the file's limits.
    let edge = 180f32.to_radians();
    let d = SceneFile {
        shapes: {
            let mut s = common::sample().shapes;
            s[1].joint = Some(JointRecord::Revolute {
                limits: Some([-edge, edge]),
            });
            s
        },
        ..common::sample()
    };
    accepted("180 degrees", &to_ron_string(&d));
}

#[test]
fn check_prints_the_path_once_and_the_place() {
    let dir = std::env::temp_dir().join(format!("inbetween-corpus-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("fps.inb.ron");
    let text = base().replacen("fps: 24", "fps: 23.976", 1);
    std::fs::write(&path, &text).expect("write");
    let (line, column) = line_column(&text, text.find("23.976").expect("edited"));
    assert_eq!(
        check_file(&path),
        [format!(
            "{}:{line}:{column}: fps = 23.976: must be a whole number from 1 to 240",
            path.display()
        )]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let text = base();
    let with_bom = format!("\u{feff}{text}");
    let doc = accepted("BOM", &with_bom);
    assert_eq!(doc, common::sample());
    assert!(
        !to_ron_string(&doc).starts_with('\u{feff}'),
        "saves write no BOM"
    );
    // Positions count from after it.
    let e = refused("BOM and a slip", &with_bom.replacen("fps:", "fsp:", 1));
    let (line, column) = line_column(&text, text.find("fps:").expect("fps"));
    assert!(
        e.to_string().starts_with(&format!(
            "line {line}, column {column}: unknown field `fsp`"
        )),
        "{e}"
    );
    // UTF-16 is named as such.
    let mut utf16 = vec![0xFF, 0xFE];
    utf16.extend(text.encode_utf16().flat_map(u16::to_le_bytes));
    let e = parse_bytes(&utf16, &Limits::DEFAULT).expect_err("UTF-16");
    assert!(e.to_string().contains("UTF-16"), "{e}");
}

#[test]
fn nesting_at_the_cap_is_read_and_past_it_is_refused_in_our_words() {
    let cap = Limits::DEFAULT.max_ron_depth;
    let text = base();
    // In a known field (a name: a type error at the first bracket, but the nesting is what is
    // named past the cap) and in an unknown field.
    for (from, to) in [
        ("name: \"forearm\"", "name: "),
        ("fps: 24,", "fps: 24, extra: "),
    ] {
        // The document, the shape list and the shape are three deep; the document is one.
        let outer = if from.starts_with("name") { 3 } else { 1 };
        for n in [cap - outer, cap - outer + 1, cap - outer + 2] {
            // Closed, so that only the run itself is deep.
            let run = format!("{}{}", "[".repeat(n), "]".repeat(n));
            let edited = text.replacen(from, &format!("{to}{run}"), 1);
            let at = edited.find(&format!("{to}[")).expect("edited") + to.len();
            let depth_before =
                edited[..at].matches(['(', '[']).count() - edited[..at].matches([')', ']']).count();
            assert_eq!(depth_before, outer);
            let e = refused(&format!("{to} {n}"), &edited);
            let message = e.to_string();
            if depth_before + n > cap {
                let offset = at + (cap - depth_before);
                let (line, column) = line_column(&edited, offset);
                assert_eq!(
                    message,
                    format!("line {line}, column {column}: nesting deeper than {cap} brackets")
                );
            } else {
                assert!(!message.contains("nesting"), "{message}");
            }
        }
    }
}

#[test]
fn onion_skin_settings_are_checked_by_range_and_left_out_when_default() {
    let text = base();
    let record = "onion: (\n    enabled: true,\n    before: 3,\n    after: 2,\n    step: 2,";
    assert!(text.contains(record), "{text}");
    // At the caps: accepted; past them: refused with the document as the place and the range.
    for (from, to) in [
        ("before: 3,", "before: 10,"),
        ("after: 2,", "after: 0,"),
        ("step: 2,", "step: 10,"),
    ] {
        let doc = accepted(to, &text.replacen(from, to, 1));
        assert_ne!(doc.onion, common::sample().onion, "{to}");
    }
    let cases = [
        (
            "before: 3,",
            "before: 11,",
            "document: onion before = 11: must be a whole number from 0 to 10",
        ),
        (
            "after: 2,",
            "after: 4000000000,",
            "document: onion after = 4000000000: must be a whole number from 0 to 10",
        ),
        (
            "step: 2,",
            "step: 0,",
            "document: onion step = 0: must be a whole number from 1 to 10",
        ),
        (
            "before_tint: (0.8,",
            "before_tint: (1.5,",
            "document: onion before_tint has r = 1.5: each component must be in 0..=1",
        ),
        (
            "after_tint: (0.1, 0.7, 0.25, 0.4)",
            "after_tint: (0.1, 0.7, 0.25, -0.1)",
            "document: onion after_tint has a = -0.1: each component must be in 0..=1",
        ),
    ];
    for (from, to, message) in cases {
        assert!(text.contains(from), "{from}");
        let e = refused(to, &text.replacen(from, to, 1));
        assert_eq!(e.messages(), [message], "{to}");
    }
    // A step of 1.5 is not a whole number: refused where it is written.
    let e = refused("step 1.5", &text.replacen("step: 2,", "step: 1.5,", 1));
    assert!(
        e.to_string()
            .contains("step = 1.5: must be a whole number from 1 to 10"),
        "{e}"
    );
    // The default settings are not written: a document that never touched them keeps its bytes.
    let mut plain = common::sample();
    plain.onion = OnionRecord::default();
    let saved = to_ron_string(&plain);
    assert!(!saved.contains("onion"), "{saved}");
    assert_eq!(saved, to_ron_string_with_ron(&plain));
    assert_eq!(accepted("no onion", &saved), plain);
}
