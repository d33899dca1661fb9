//! Hostile and broken files: each is a typed error, found quickly, never a panic.

use std::time::Duration;

use inbetween_format::*;

use crate::common;

fn header() -> &'static str {
    "format: 1, page_size: (100.0, 100.0), fps: 24, frames: 10"
}

fn shape(id: u64, parent: Option<u64>) -> ShapeRecord {
    ShapeRecord {
        id,
        parent,
        ..ShapeRecord::default()
    }
}

fn doc(shapes: Vec<ShapeRecord>) -> SceneFile {
    SceneFile {
        shapes,
        ..SceneFile::default()
    }
}

/// Parses the text, asserting it fails. How long that takes is measured by the format's
/// `hostile` benchmark (`cargo bench -p inbetween_format --bench load_save -- hostile`), not here.
fn fails(text: &str) -> SceneError {
    match parse(text) {
        Ok(_) => panic!("accepted a bad file"),
        Err(e) => e,
    }
}

fn kinds(e: &SceneError) -> Vec<ProblemKind> {
    e.problems().iter().map(|p| p.kind.clone()).collect()
}

#[test]
fn a_parent_chain_10000_deep_is_refused() {
    let shapes = (0..10_000u64).map(|i| shape(i, i.checked_sub(1))).collect();
    let d = doc(shapes);
    // Validation itself is linear: memoised depths, one report per chain.
    assert!(d.validate().is_err());
    let text = to_ron_string(&d);
    let e = fails(&text);
    let problems = e.problems();
    assert_eq!(problems.len(), 1, "one report per chain: {problems:?}");
    assert_eq!(problems[0].place, Place::Shape(257));
    assert_eq!(problems[0].kind, ProblemKind::TooDeep { limit: 256 });
    assert!(
        e.to_string()
            .contains("shape 257: nested more than 256 levels deep")
    );
}

#[test]
fn brackets_nested_10000_deep_are_a_syntax_error() {
    for open in ["[", "(", "Some(", "{"] {
        let text = format!("({}, shapes: {}", header(), open.repeat(10_000));
        match fails(&text) {
            SceneError::Syntax {
                line,
                column,
                message,
            } => {
                assert_eq!(line, 1);
                assert!(column > 1, "{message}");
            }
            other => panic!("{open}: {other:?}"),
        }
    }
    // And at the very start, before any field.
    let text = "[".repeat(10_000);
    assert!(matches!(fails(&text), SceneError::Syntax { .. }));
}

#[test]
fn deep_nesting_is_refused_in_our_words_at_the_bracket_past_the_cap() {
    // Wherever the brackets are (an unknown field's value, a known field, the very start), the
    // message is ours, at the 33rd bracket, and never `ron`'s advice about its recursion limit.
    let cap = Limits::DEFAULT.max_ron_depth;
    assert_eq!(cap, 32, "the docs say 32");
    for open in ["[", "(", "Some(", "{"] {
        let prefix = format!("({}, extra: ", header());
        let text = format!("{prefix}{}", open.repeat(10_000));
        match fails(&text) {
            SceneError::Syntax {
                line,
                column,
                message,
            } => {
                assert_eq!(message, "nesting deeper than 32 brackets");
                assert_eq!(line, 1);
                // The document's bracket is the first; the 32nd of the run is the 33rd.
                let expected = prefix.chars().count() + 32 * open.len();
                assert_eq!(column, expected, "{open}");
            }
            other => panic!("{other:?}"),
        }
    }
    // At the cap, the nesting is not what is wrong: the field is.
    let text = format!("({}, extra: {}", header(), "[".repeat(cap - 1));
    let message = fails(&text).to_string();
    assert!(message.contains("unknown field `extra`"), "{message}");
    assert!(!message.contains("recursion"), "{message}");
    // Brackets in strings and comments do not count.
    let mut d = doc(vec![shape(1, None)]);
    d.shapes[0].name = "(".repeat(100);
    let text =
        to_ron_string(&d).replace("shapes: [", &format!("shapes: [ /* {} */", "[".repeat(100)));
    assert!(parse(&text).is_ok());
}

#[test]
fn non_finite_and_huge_numbers_are_refused() {
    let mut d = doc(vec![shape(1, None), shape(2, None), shape(3, None)]);
    d.shapes[0].transform.rotation = f32::NAN;
    d.shapes[1].transform.translation = [f32::INFINITY, 0.0];
    d.shapes[2].transform.scale = [1.0e30, 1.0];
    d.tracks.push(TrackRecord::keyed(
        Channel::Rotation,
        1,
        KeyList::Scalar(vec![Key::linear(0, 0.0), Key::linear(1, f32::NEG_INFINITY)]),
    ));
    let text = to_ron_string(&d);
    assert!(text.contains("NaN") && text.contains("inf"), "{text}");
    let e = fails(&text);
    let p = e.problems();
    assert!(p.iter().any(|p| p.place == Place::Shape(1)
        && matches!(
            p.kind,
            ProblemKind::NotFinite {
                field: "rotation",
                ..
            }
        )));
    assert!(p.iter().any(|p| p.place == Place::Shape(2)
        && matches!(
            p.kind,
            ProblemKind::NotFinite {
                field: "translation",
                ..
            }
        )));
    assert!(p.iter().any(|p| p.place == Place::Shape(3)
        && matches!(p.kind, ProblemKind::OutOfRange { field: "scale", .. })));
    assert!(p.iter().any(|p| matches!(
        p.place,
        Place::Track {
            shape: 1,
            channel: Channel::Rotation,
            key: Some(1),
            ..
        }
    ) && matches!(p.kind, ProblemKind::NotFinite { field: "value", .. })));
    // Overflowing literals.
    let text = to_ron_string(&doc(vec![shape(1, None)])).replace("z: 0.0", "z: 1e999");
    assert!(matches!(
        kinds(&fails(&text))[..],
        [ProblemKind::NotFinite { field: "z", .. }]
    ));
    let text = to_ron_string(&doc(vec![shape(1, None)]))
        .replace("id: 1,", "id: 123456789012345678901234567890,");
    assert!(matches!(fails(&text), SceneError::Syntax { line: 8, .. }));
    let text = to_ron_string(&doc(vec![])).replace(
        "page_size: (1280.0,",
        &format!("page_size: (1{}.0,", "0".repeat(100_000)),
    );
    assert!(matches!(
        kinds(&fails(&text))[..],
        [ProblemKind::NotFinite {
            field: "page_size",
            ..
        }]
    ));
    let text = to_ron_string(&doc(vec![])).replace("fps: 24", "fps: 99999999999999999999");
    assert!(matches!(fails(&text), SceneError::Syntax { .. }));
    let text = to_ron_string(&doc(vec![])).replace("fps: 24", "fps: 1000");
    assert!(matches!(
        kinds(&fails(&text))[..],
        [ProblemKind::OutOfRange { field: "fps", .. }]
    ));
}

#[test]
fn dangling_parents_cycles_and_duplicate_ids_are_all_listed() {
    let d = doc(vec![
        shape(1, Some(99)),
        shape(2, Some(3)),
        shape(3, Some(4)),
        shape(4, Some(2)),
        shape(5, Some(5)),
        shape(6, Some(2)),
        shape(8, None),
        shape(8, None),
        shape(8, None),
    ]);
    let e = fails(&to_ron_string(&d));
    let p = e.problems();
    let has =
        |place: Place, kind: ProblemKind| p.iter().any(|q| q.place == place && q.kind == kind);
    assert!(
        has(Place::Shape(1), ProblemKind::MissingParent { parent: 99 }),
        "{p:?}"
    );
    assert!(
        has(
            Place::Shape(2),
            ProblemKind::Cycle {
                members: vec![2, 3, 4]
            }
        ),
        "{p:?}"
    );
    assert!(
        has(Place::Shape(5), ProblemKind::Cycle { members: vec![5] }),
        "{p:?}"
    );
    assert!(
        has(Place::Shape(8), ProblemKind::DuplicateId { count: 3 }),
        "{p:?}"
    );
    assert_eq!(
        p.len(),
        4,
        "shape 6 hangs off the cycle but is not reported again: {p:?}"
    );
    let lines = e.messages();
    assert!(
        lines.contains(&"shape 2: its parent chain is a cycle: 2 -> 3 -> 4 -> 2".to_string()),
        "{lines:?}"
    );
}

#[test]
fn a_long_cycle_is_found_fast() {
    let n = 20_000u64;
    let shapes = (0..n).map(|i| shape(i, Some((i + 1) % n))).collect();
    let d = doc(shapes);
    assert!(d.validate().is_err());
    let e = fails(&to_ron_string(&d));
    assert_eq!(e.problems().len(), 1);
}

const MB100: usize = 100_000_000;

#[test]
fn a_100_mb_name_is_a_typed_error() {
    let text = to_ron_string(&doc(vec![shape(1, None)]))
        .replace("name: \"\"", &format!("name: \"{}\"", "x".repeat(MB100)));
    assert!(text.len() > MB100);
    let e = fails(&text);
    assert!(
        matches!(
            kinds(&e)[..],
            [ProblemKind::TooLong {
                what: "name",
                len: MB100,
                ..
            }]
        ),
        "{e}"
    );
}

#[test]
fn a_100_mb_number_is_a_typed_error() {
    let text = to_ron_string(&doc(vec![shape(1, None)]))
        .replace("z: 0.0", &format!("z: {}", "9".repeat(MB100)));
    let e = fails(&text);
    assert!(
        matches!(kinds(&e)[..], [ProblemKind::NotFinite { field: "z", .. }]),
        "{e}"
    );
}

#[test]
fn a_100_mb_bracket_file_is_a_syntax_error() {
    let text = "[".repeat(MB100);
    assert!(matches!(fails(&text), SceneError::Syntax { .. }));
}

#[test]
fn a_file_over_the_size_cap_is_refused_before_parsing() {
    let limit = Limits::DEFAULT.max_bytes;
    let text = format!("({}, shapes: [{}])", header(), " ".repeat(limit));
    let e = fails(&text);
    assert!(
        matches!(e, SceneError::TooLarge { limit: l, .. } if l == limit as u64),
        "{e}"
    );
    // From disk, too: reading stops one byte past the limit.
    let dir = std::env::temp_dir().join(format!("inbetween-scene-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("big.inb.ron");
    std::fs::write(&path, &text).expect("write");
    let lines = check_file(&path);
    assert_eq!(lines.len(), 1);
    assert!(lines[0].contains("more than the limit"), "{lines:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn caps_on_counts_and_names() {
    let limits = Limits {
        max_shapes: 3,
        ..Limits::DEFAULT
    };
    let d = doc((0..4).map(|i| shape(i, None)).collect());
    let e = parse_with(&to_ron_string(&d), &limits).expect_err("too many shapes");
    assert_eq!(
        kinds(&e),
        vec![ProblemKind::TooMany {
            what: "shapes",
            count: 4,
            limit: 3
        }]
    );

    let mut d = doc(vec![shape(1, None)]);
    d.shapes[0].name = "x".repeat(5000);
    let e = parse(&to_ron_string(&d)).expect_err("long name");
    assert!(matches!(
        kinds(&e)[..],
        [ProblemKind::TooLong {
            what: "name",
            len: 5000,
            ..
        }]
    ));

    let mut d = doc(vec![shape(1, None)]);
    d.tracks.push(TrackRecord::keyed(
        Channel::Rotation,
        1,
        KeyList::Scalar((0..10).map(|i| Key::linear(i, 0.0)).collect()),
    ));
    let limits = Limits {
        max_keys_per_track: 5,
        ..Limits::DEFAULT
    };
    let e = parse_with(&to_ron_string(&d), &limits).expect_err("too many keys");
    assert!(matches!(
        kinds(&e)[..],
        [ProblemKind::TooMany {
            what: "keys",
            count: 10,
            limit: 5
        }]
    ));
}

#[test]
fn unsorted_and_duplicate_keys_name_the_shape_and_key() {
    let mut d = doc(vec![shape(4, None)]);
    d.tracks.push(TrackRecord::keyed(
        Channel::Scale,
        4,
        KeyList::Pair(vec![
            Key::linear(0, [1.0, 1.0]),
            Key::linear(5, [1.0, 1.0]),
            Key::linear(5, [2.0, 1.0]),
            Key::linear(3, [1.0, 1.0]),
        ]),
    ));
    let e = parse(&to_ron_string(&d)).expect_err("unsorted");
    let lines = e.messages();
    assert_eq!(
        lines,
        vec![
            "track 0 (Scale of shape 4) key 2: frame 5 is not after the previous key's frame 5"
                .to_string(),
            "track 0 (Scale of shape 4) key 3: frame 3 is not after the previous key's frame 5"
                .to_string(),
        ]
    );
}

#[test]
fn tracks_and_chains_must_refer_to_real_shapes() {
    let mut d = common::sample();
    d.tracks.push(TrackRecord::keyed(
        Channel::Rotation,
        42,
        KeyList::Scalar(vec![]),
    ));
    d.tracks.push(TrackRecord::keyed(
        Channel::Fill,
        3,
        KeyList::Colour(vec![]),
    ));
    d.ik.push(IkRecord {
        root: 3,
        effector: 1,
        ..d.ik[0]
    });
    d.ik.push(IkRecord {
        target: 2,
        ..d.ik[0]
    });
    d.ik.push(IkRecord {
        target: 1000,
        tolerance: -1.0,
        ..d.ik[0]
    });
    let e = parse(&to_ron_string(&d)).expect_err("bad references");
    let k = kinds(&e);
    assert!(k.contains(&ProblemKind::MissingShape {
        role: "shape",
        id: 42
    }));
    assert!(k.contains(&ProblemKind::DuplicateTrack));
    assert!(k.contains(&ProblemKind::NotDescendant {
        root: 3,
        effector: 1
    }));
    assert!(k.contains(&ProblemKind::TargetInChain { target: 2 }));
    assert!(k.contains(&ProblemKind::MissingShape {
        role: "target",
        id: 1000
    }));
    assert!(k.iter().any(|k| matches!(
        k,
        ProblemKind::OutOfRange {
            field: "tolerance",
            ..
        }
    )));
}

#[test]
fn a_newer_format_is_refused_naming_both_versions() {
    let text = to_ron_string(&common::sample()).replace("format: 2,", "format: 7,");
    let e = parse(&text).expect_err("newer");
    assert!(matches!(
        e,
        SceneError::TooNew {
            found: 7,
            supported: FORMAT
        }
    ));
    let message = e.to_string();
    assert!(
        message.contains("format 7") && message.contains("format 4"),
        "{message}"
    );
    // Even when the newer format has fields and variants this build does not know.
    let text = text
        .replace("path: Bezier", "path: Nurbs(degree: 3)")
        .replace("fps:", "colour_space: Oklab,\n  fps:");
    assert!(matches!(
        parse(&text),
        Err(SceneError::TooNew { found: 7, .. })
    ));
}

#[test]
fn syntax_errors_name_line_and_column() {
    let text = to_ron_string(&common::sample()).replace("name: \"forearm\"", "name: forearm");
    match parse(&text) {
        Err(SceneError::Syntax { line, column, .. }) => {
            let bad_line = text
                .lines()
                .position(|l| l.contains("name: forearm"))
                .expect("edited")
                + 1;
            assert_eq!(line, bad_line);
            assert!(column > 4);
        }
        other => panic!("{other:?}"),
    }
    let e = parse("(format: 1, page_size: (1.0, 1.0), fps: 24, frames: 1)").expect_err("no shapes");
    assert!(e.to_string().contains("shapes"), "{e}");
}

#[test]
fn bad_timings_and_speed_graphs_are_listed() {
    let mut d = doc(vec![shape(1, None)]);
    d.tracks.push(TrackRecord::Translation {
        shape: 1,
        path: PathKind::Cardinal { tension: f32::NAN },
        timing: TimingMode::SpeedGraph(vec![
            SpeedKey {
                time: 5.0,
                speed: 1.0,
            },
            SpeedKey {
                time: 1.0,
                speed: -1.0,
            },
        ]),
        keys: vec![Key::new(
            0,
            [0.0, 0.0],
            Timing::Ease(bevy_math::curve::EaseFunction::Elastic(f32::NAN)),
        )],
        handles: vec![[[0.0, 0.0], [1.0, 1.0]]; 2],
        continuity: vec![],
    });
    let e = parse(&to_ron_string(&d)).expect_err("bad track");
    let k = kinds(&e);
    assert!(
        k.iter().any(|k| matches!(
            k,
            ProblemKind::NotFinite {
                field: "tension",
                ..
            }
        )),
        "{k:?}"
    );
    assert!(
        k.iter().any(|k| matches!(
            k,
            ProblemKind::NotFinite {
                field: "timing",
                ..
            }
        )),
        "{k:?}"
    );
    assert!(
        k.contains(&ProblemKind::SpeedGraph {
            index: 1,
            rule: "the speed is negative"
        }),
        "{k:?}"
    );
    assert!(
        k.contains(&ProblemKind::SpeedGraph {
            index: 1,
            rule: "the time is before the previous key's"
        }),
        "{k:?}"
    );
    assert!(
        k.contains(&ProblemKind::HandleCount { count: 2, keys: 1 }),
        "{k:?}"
    );
}

#[test]
fn garbage_is_an_error() {
    for text in [
        "",
        "   ",
        "()",
        "(format: 1)",
        "format: 1",
        "\u{feff}(",
        "(format: -1)",
        "[1, 2, 3]",
        "\"\\u{d800}\"",
    ] {
        assert!(parse(text).is_err(), "{text:?}");
    }
    assert!(matches!(
        parse_bytes(&[b'(', 0xff, 0xfe], &Limits::DEFAULT),
        Err(SceneError::NotUtf8 { offset: 1, .. })
    ));
}

#[test]
fn check_file_lists_every_problem_with_the_path() {
    let dir = std::env::temp_dir().join(format!("inbetween-scene-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let good = dir.join("good.inb.ron");
    std::fs::write(&good, to_ron_string(&common::sample())).expect("write");
    assert!(check_file(&good).is_empty());
    let bad = dir.join("bad.inb.ron");
    std::fs::write(
        &bad,
        to_ron_string(&doc(vec![shape(1, Some(2)), shape(1, None)])),
    )
    .expect("write");
    let lines = check_file(&bad);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(
        lines
            .iter()
            .all(|l| l.starts_with(&bad.display().to_string()))
    );
    let syntax = dir.join("syntax.inb.ron");
    std::fs::write(&syntax, "(\n  format: 1,\n  oops\n").expect("write");
    let lines = check_file(&syntax);
    assert_eq!(lines.len(), 1);
    assert!(
        lines[0].starts_with(&format!("{}:3:", syntax.display())),
        "{lines:?}"
    );
    let missing = check_file(dir.join("missing.inb.ron"));
    assert_eq!(missing.len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

/// A document whose one track's one key has this timing.
fn with_timing(timing: &str) -> String {
    let d = SceneFile {
        tracks: vec![TrackRecord::keyed(
            Channel::Rotation,
            1,
            KeyList::Scalar(vec![Key::new(0, 0.0, Timing::SineBlend)]),
        )],
        ..doc(vec![shape(1, None)])
    };
    let text = to_ron_string(&d);
    assert!(text.contains("(0, 0.0, SineBlend)"), "{text}");
    text.replace("(0, 0.0, SineBlend)", &format!("(0, 0.0, {timing})"))
}

#[test]
fn huge_steps_counts_are_refused_naming_the_key_and_the_range() {
    // Counts that overflow inside bevy_math (a panic in debug builds), and others out of range.
    for count in [
        "0",
        "10001",
        "4294967295",
        "9223372036854775807",
        "9223372036854775808",
        "18446744073709551615",
    ] {
        for jump in ["Start", "End", "None", "Both"] {
            let text = with_timing(&format!("Ease(Steps({count}, {jump}))"));
            let e = match std::panic::catch_unwind(|| parse(&text)) {
                Ok(result) => result.expect_err("a Steps count out of range"),
                Err(_) => panic!("parsing Steps({count}, {jump}) panicked"),
            };
            let messages = e.messages();
            assert_eq!(messages.len(), 1, "{messages:?}");
            assert_eq!(
                messages[0],
                format!(
                    "track 0 (Rotation of shape 1) key 0: timing: Steps has {count} steps; \
                     a Steps ease has 1 to 10000 steps"
                )
            );
        }
    }
    for count in ["1", "10000"] {
        let text = with_timing(&format!("Ease(Steps({count}, Both))"));
        assert!(parse(&text).is_ok(), "Steps({count})");
    }
    // The f32 parameter of Elastic: NaN, infinite and 0 (a division by it) are refused.
    for omega in ["NaN", "inf", "-inf", "0.0"] {
        let text = with_timing(&format!("Ease(Elastic({omega}))"));
        let e = parse(&text).expect_err("a non-finite elastic");
        assert_eq!(
            e.messages(),
            ["track 0 (Rotation of shape 1) key 0: timing is not finite (NaN)"],
            "Elastic({omega})"
        );
    }
    assert!(parse(&with_timing("Ease(Elastic(3.5))")).is_ok());
}

#[test]
fn integers_out_of_range_are_echoed_as_written() {
    let text = to_ron_string(&doc(vec![])).replace("fps: 24", "fps: 4294967295");
    assert_eq!(
        parse(&text).expect_err("fps").messages(),
        ["document: fps = 4294967295: must be a whole number from 1 to 240"]
    );
    let mut d = doc(vec![
        shape(1, None),
        shape(2, Some(1)),
        shape(3, Some(2)),
        shape(4, None),
    ]);
    d.ik.push(IkRecord {
        root: 1,
        effector: 3,
        target: 4,
        solver: SolverRecord::Fabrik,
        tolerance: 0.5,
        // Not an f32: rounded through one it would read 16777216.
        max_iterations: 16_777_217,
        pinned_root: false,
    });
    let text = to_ron_string(&d);
    let messages = parse(&text).expect_err("max_iterations").messages();
    assert!(
        messages.contains(
            &"IK chain 0: max_iterations = 16777217: must be a whole number from 1 to 10000"
                .to_string()
        ),
        "{messages:?}"
    );
}

/// Runs `f` on another thread, failing the test if it never returns (a read that blocks on a
/// FIFO or a device would otherwise hang the suite). A guard against hanging, not a time limit:
/// the refusal is read from the metadata and returns at once.
fn within_seconds<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || send.send(f()));
    match receive.recv_timeout(Duration::from_secs(120)) {
        Ok(value) => value,
        Err(_) => panic!("{what} never returned (blocked reading it?)"),
    }
}

fn refused_as_not_a_file(path: std::path::PathBuf, kind: &str) {
    let shown = path.display().to_string();
    let result = within_seconds(&shown, {
        let path = path.clone();
        move || read_file(&path)
    });
    match result {
        Err(e @ SceneError::NotRegularFile { .. }) => {
            let message = e.to_string();
            assert!(message.contains(&shown), "{message}");
            assert!(message.contains("not a regular file"), "{message}");
            assert!(message.contains(kind), "{message}");
        }
        other => panic!("{shown}: {other:?}"),
    }
    let lines = within_seconds(&shown, move || check_file(&path));
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].starts_with(&format!("{shown}: not a regular file")),
        "{lines:?}"
    );
}

#[test]
fn only_regular_files_are_read() {
    let dir = std::env::temp_dir().join(format!("inbetween-scene-special-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    refused_as_not_a_file(dir.clone(), "a folder");
    #[cfg(unix)]
    {
        let fifo = dir.join("pipe.inb.ron");
        let status = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("run mkfifo");
        assert!(status.success(), "mkfifo failed");
        refused_as_not_a_file(fifo.clone(), "a named pipe");
        // Through a symlink, too (metadata follows it).
        let link = dir.join("link.inb.ron");
        std::os::unix::fs::symlink(&fifo, &link).expect("symlink");
        refused_as_not_a_file(link, "a named pipe");
        refused_as_not_a_file("/dev/zero".into(), "a character device");
    }
    // A regular file through a symlink still reads.
    let good = dir.join("good.inb.ron");
    std::fs::write(&good, to_ron_string(&common::sample())).expect("write");
    #[cfg(unix)]
    {
        let link = dir.join("good-link.inb.ron");
        std::os::unix::fs::symlink(&good, &link).expect("symlink");
        assert!(read_file(&link).is_ok());
    }
    assert!(read_file(&good).is_ok());
    std::fs::remove_dir_all(&dir).ok();
}

/// Graph handles that name no component, repeat a side, run time backwards or are not finite are
/// refused, each with its key and handle.
#[test]
fn bad_graph_handles_are_refused_with_their_place() {
    let text = to_ron_string(&common::sample());
    let good = "(24, 1.5, Bezier, [(0, Left, Vector), (0, Right, Free(4.5, -0.25))])";
    assert!(text.contains(good), "{text}");
    for (bad, expect) in [
        (
            "(24, 1.5, Bezier, [(5, Left, Vector)])",
            "track 1 (Rotation of shape 1) graph handle 0 of key 1: handle component = 5: a component from 0 to 0",
        ),
        (
            "(24, 1.5, Bezier, [(0, Left, Vector), (0, Left, Auto)])",
            "track 1 (Rotation of shape 1) graph handle 1 of key 1: a second handle for component 0, side Left",
        ),
        (
            "(24, 1.5, Bezier, [(0, Right, Free(-4.5, -0.25))])",
            "track 1 (Rotation of shape 1) graph handle 0 of key 1: handle frame offset = -4.5: a right handle's frame offset is at least 0",
        ),
        (
            "(24, 1.5, Bezier, [(0, Right, Free(4.5, NaN))])",
            "track 1 (Rotation of shape 1) graph handle 0 of key 1: handle offset is not finite (NaN)",
        ),
        (
            "(24, 1.5, Bezier, [(0, Left, Aligned(-1e30, 0.0))])",
            "track 1 (Rotation of shape 1) graph handle 0 of key 1: handle offset = -1e30: beyond the largest magnitude allowed (1e9)",
        ),
    ] {
        let e = parse(&text.replacen(good, bad, 1)).expect_err(bad);
        assert_eq!(e.messages(), [expect], "{bad}");
    }
    // A fractional component is refused as a whole-number field.
    let e = parse(&text.replacen(good, "(24, 1.5, Bezier, [(0.5, Left, Vector)])", 1))
        .expect_err("fraction");
    assert!(e.to_string().contains("handle component = 0.5"), "{e}");
}

/// Image records a file may not hold: each is refused with the image's path and why, and the
/// document's other problems are listed with them.
#[test]
fn bad_image_records_are_refused_by_path() {
    let image = |path: &str, hash: &str| ImageRecord {
        name: "mouth".into(),
        path: path.into(),
        hash: hash.into(),
        region: None,
    };
    let part = |id: u64, images: Vec<ImageRecord>| ShapeRecord {
        images,
        ..shape(id, None)
    };
    let long = "a/".repeat(3000) + "x.png";
    let cases: Vec<(ImageRecord, &str)> = vec![
        (image("", ""), "is empty"),
        (image("art\\mouth.png", ""), "/ between folders"),
        (image("mouth.png#open", ""), "label"),
        (image("art/\u{7}bell.png", ""), "control character"),
        (image("art/", ""), "names no file"),
        (image("../..", ""), "names no file"),
        (image(&long, ""), "too long"),
        (image("mouth.png", "abc"), "64 lower-case hex"),
        (image("mouth.png", &"G".repeat(64)), "64 lower-case hex"),
    ];
    for (i, (bad, why)) in cases.iter().enumerate() {
        let d = doc(vec![part(i as u64 + 1, vec![bad.clone()])]);
        let problems = d.validate().expect_err("refused");
        let text = problems
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("\n");
        assert!(
            problems
                .iter()
                .any(|p| matches!(&p.kind, ProblemKind::Image { why: w, .. } if w.contains(why))),
            "{:?}: {text}",
            bad.path
        );
    }
    // An image on an ellipse: image parts are quads.
    let mut round = part(1, vec![image("mouth.png", "")]);
    round.geometry = Geometry::Ellipse {
        center: [0.0, 0.0],
        radii: [5.0, 5.0],
    };
    let problems = doc(vec![round]).validate().expect_err("refused");
    assert!(
        problems
            .iter()
            .any(|p| p.to_string().contains("not a quad"))
    );
    // Paths that leave the folder are the reader's call (a game refuses them), not the file's.
    assert!(
        doc(vec![part(
            1,
            vec![image("../../etc/passwd", &"a".repeat(64))]
        )])
        .validate()
        .is_ok()
    );
    // Through the text reader: an unknown field in an image record is named.
    let text = format!(
        "({}, shapes: [(id: 1, name: \"m\", parent: None, joint: None, transform: (translation: (0.0, 0.0), z: 0.0, rotation: 0.0, scale: (1.0, 1.0)), geometry: Quad(vertices: ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))), fill: (1.0, 1.0, 1.0, 1.0), images: [(name: \"m\", path: \"m.png\", size: 3)])])",
        header()
    );
    let e = fails(&text);
    assert!(e.to_string().contains("size"), "{e}");
}
