//! Save-then-load and load-then-save round trips, and the shape of the written text.

use inbetween_format::*;

use crate::common;
use proptest::prelude::*;

#[test]
fn sample_is_valid_and_round_trips_to_the_same_bytes() {
    let doc = common::sample();
    doc.validate().expect("sample is valid");
    let text = to_ron_string(&doc);
    let back = parse(&text).expect("own output parses");
    assert_eq!(back, doc);
    assert_eq!(
        to_ron_string(&back),
        text,
        "load then save gives the same bytes"
    );
}

#[test]
fn text_is_readable_and_diff_friendly() {
    let text = to_ron_string(&common::sample());
    // Floats in shortest round-trip form.
    assert!(text.contains("translation: (0.1, -20.5),"), "{text}");
    assert!(text.contains("tolerance: 0.001"), "{text}");
    // One key per line, linear keys without an interpolation.
    assert!(text.contains("\n        (0, (0.0, 0.0)),\n"), "{text}");
    assert!(
        text.contains("(12, (100.0, 50.0), Ease(CubicInOut))"),
        "{text}"
    );
    // Fields in declaration order, one per line.
    let order = [
        "format:",
        "page_size:",
        "fps:",
        "frames:",
        "shapes:",
        "tracks:",
        "ik:",
    ];
    let at: Vec<usize> = order.iter().map(|f| text.find(f).expect(f)).collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{text}");
    assert!(text.starts_with("(\n  format: 2,\n"), "{text}");
    assert!(text.ends_with(")\n"));
}

#[test]
fn bundled_examples_round_trip_to_the_same_bytes() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/examples");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).expect("assets/examples exists") {
        let path = entry.expect("dir entry").path();
        if !path.to_string_lossy().ends_with(".inb.ron") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable");
        let doc = parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            to_ron_string(&doc),
            text,
            "{} is not in saved form",
            path.display()
        );
        assert!(check_file(&path).is_empty());
        checked += 1;
    }
    assert!(
        checked > 0,
        "no bundled examples found in {}",
        dir.display()
    );
}

#[test]
fn migrates_format_0() {
    let v0 = r#"(
        format: 0, width: 320.0, height: 200.0, fps: 12.0, frames: 10,
        shapes: [(id: 5, name: "old", parent: None, position: (1.0, 2.0), depth: 3.0,
                  angle_degrees: 90.0, scale: (1.0, 1.0),
                  geometry: Ellipse(center: (0.0, 0.0), radii: (1.0, 2.0)), color: (1.0, 0.0, 0.0, 1.0))],
    )"#;
    let doc = parse(v0).expect("format 0 migrates");
    assert_eq!(doc.format, FORMAT);
    assert_eq!(doc.page_size, [320.0, 200.0]);
    let s = &doc.shapes[0];
    assert_eq!(s.transform.translation, [1.0, 2.0]);
    assert_eq!(s.transform.z, 3.0);
    assert_eq!(s.transform.rotation, 90f32.to_radians());
    assert_eq!(s.fill, [1.0, 0.0, 0.0, 1.0]);
    // Saving writes the current format.
    assert!(to_ron_string(&doc).contains("format: 2,"));
}

#[test]
fn missing_optional_sections_default() {
    let text = r#"(format: 1, page_size: (10.0, 10.0), fps: 24, frames: 1, shapes: [])"#;
    let doc = parse(text).expect("tracks and ik may be left out");
    assert!(doc.tracks.is_empty() && doc.ik.is_empty());
}

#[test]
fn comments_and_whitespace_are_accepted() {
    let text = "// made by hand\n(format: 1, /* page */ page_size: (10.0, 10.0), fps: 24, frames: 1, shapes: [],)\n";
    assert!(parse(text).is_ok());
}

#[test]
fn load_of_save_is_identity() {
    common::check(256, |doc| {
        prop_assert_eq!(doc.validate(), Ok(()));
        let text = to_ron_string(&doc);
        let back = parse(&text);
        prop_assert!(back.is_ok(), "{:?}\n{}", back.err(), text);
        let back = back.unwrap();
        prop_assert_eq!(&back, &doc);
        prop_assert_eq!(to_ron_string(&back), text);
        Ok(())
    });
}

/// Format 2's graph handles and `Bezier` timing: written only where set, read back the same by
/// both readers, byte for byte.
#[test]
fn graph_handles_round_trip_in_both_readers() {
    let mut doc = common::sample();
    doc.tracks.push(TrackRecord::keyed(
        Channel::Fill,
        2,
        KeyList::Colour(vec![
            Key::new(0, [0.1, 0.2, 0.3, 1.0], Timing::Bezier).with_handles(vec![HandleRecord(
                3,
                Side::Right,
                HandleSpec::Free(2.5, -0.125),
            )]),
            Key::linear(10, [0.5, 0.5, 0.5, 1.0]).with_handles(vec![HandleRecord(
                0,
                Side::Left,
                HandleSpec::Auto,
            )]),
        ]),
    ));
    let doc = doc.canonical();
    let text = to_ron_string(&doc);
    assert!(
        text.contains("(0, (0.1, 0.2, 0.3, 1.0), Bezier, [(3, Right, Free(2.5, -0.125))]),"),
        "{text}"
    );
    assert!(text.contains("(10, (0.5, 0.5, 0.5, 1.0), Linear, [(0, Left, Auto)]),"));
    assert_eq!(text, to_ron_string_with_ron(&doc));
    let fast =
        common::as_current(ron_reader::document(&text, 32).expect("the fast reader reads handles"));
    let slow: SceneFile = common::as_current(ron::from_str(&text).expect("ron reads handles"));
    assert_eq!(fast, doc);
    assert_eq!(slow, doc);
    assert_eq!(parse(&text).expect("valid"), doc);
}

/// A format-1 file reads as format 2 with the same keys and no handles; one that uses format 2's
/// additions is refused with its place, as format 1 never had them.
#[test]
fn format_1_upgrades_and_refuses_format_2_features() {
    // Onion-skin settings and path continuity are format 2's too: the format-1 text has neither.
    let mut sample = common::sample();
    sample.onion = Default::default();
    for track in &mut sample.tracks {
        if let inbetween_format::TrackRecord::Translation { continuity, .. } = track {
            continuity.clear();
        }
    }
    let v2 = to_ron_string(&sample);
    let plain = v2
        .replace("format: 2,", "format: 1,")
        .replace(
            ", Bezier, [(0, Left, Vector), (0, Right, Free(4.5, -0.25))]",
            "",
        )
        .replace(", Step, [(1, Left, Aligned(-2.0, 0.5))]", ", Step");
    assert!(
        !plain.contains(", Bezier") && !plain.contains("Aligned"),
        "{plain}"
    );
    let doc = parse(&plain).expect("format 1 migrates");
    assert_eq!(doc.format, FORMAT);
    let slow = ron::from_str::<inbetween_format::migrate::v1::SceneFile>(&plain)
        .expect("the frozen format-1 types read it")
        .upgrade();
    assert_eq!(doc, slow);
    for (what, text) in [
        (
            "Bezier",
            plain.replacen("(24, 1.5)", "(24, 1.5, Bezier)", 1),
        ),
        (
            "handles",
            plain.replacen("(24, 1.5)", "(24, 1.5, Linear, [(0, Left, Vector)])", 1),
        ),
    ] {
        assert!(text != plain, "{what}");
        match parse(&text) {
            Err(SceneError::Syntax { line, .. }) => assert!(line > 1, "{what}"),
            other => panic!("{what}: {other:?}"),
        }
    }
}

/// The page colour: written after `page_size` only when it is not white (so documents that never
/// set it keep their bytes), read back the same by both readers, and refused when not a colour.
#[test]
fn page_colour_round_trips_and_white_is_not_written() {
    let white = common::sample();
    let text = to_ron_string(&white);
    assert!(!text.contains("page_color"), "{text}");
    assert_eq!(parse(&text).expect("valid").page_color, PAGE_WHITE);

    let mut grey = common::sample();
    grey.page_color = [0.25, 0.5, 0.75, 1.0];
    let text = to_ron_string(&grey);
    assert!(
        text.contains("  page_size: (640.0, 480.0),\n  page_color: (0.25, 0.5, 0.75, 1.0),\n"),
        "{text}"
    );
    assert_eq!(text, to_ron_string_with_ron(&grey));
    let fast = common::as_current(
        ron_reader::document(&text, 32).expect("the fast reader reads page_color"),
    );
    let slow: SceneFile = common::as_current(ron::from_str(&text).expect("ron reads page_color"));
    assert_eq!(fast, grey);
    assert_eq!(slow, grey);
    assert_eq!(to_ron_string(&parse(&text).expect("valid")), text);

    for (bad, kind) in [
        ("NaN", "not finite"),
        ("1.5", "out of range"),
        ("-0.5", "out of range"),
    ] {
        let text = text.replace("page_color: (0.25,", &format!("page_color: ({bad},"));
        let e = parse(&text).expect_err(bad);
        let problems = e.problems();
        assert!(
            problems.iter().any(|p| p.place == Place::Document
                && matches!(
                    p.kind,
                    ProblemKind::NotFinite {
                        field: "page_color",
                        ..
                    } | ProblemKind::Colour {
                        field: "page_color",
                        ..
                    }
                )),
            "{bad} ({kind}): {e}"
        );
    }
}

/// Image parts arrived with format 3: a document with them is written as format 3 (so a build
/// from before refuses it as newer, by name), one without keeps format 2 and its bytes; both read
/// back as the current format.
#[test]
fn documents_are_written_as_the_lowest_format_that_holds_them() {
    let flat = common::sample();
    let flat_text = to_ron_string(&flat);
    assert!(flat_text.starts_with("(\n  format: 2,\n"), "{flat_text}");
    let mut parts = flat.clone();
    parts.shapes[0].images.push(ImageRecord {
        name: "head".into(),
        path: "art/head.png".into(),
        hash: String::new(),
        region: Some([0, 0, 4, 4]),
    });
    let text = to_ron_string(&parts);
    assert!(text.starts_with("(\n  format: 3,\n"), "{text}");
    assert_eq!(text, to_ron_string_with_ron(&parts));
    assert_eq!(parse(&flat_text).expect("reads").format, FORMAT);
    assert_eq!(parse(&text).expect("reads"), parts);
    // What a format-2 build says of it: newer, named (its reader refuses format 3 the way this
    // one refuses 5).
    let e = parse(&text.replace("format: 3,", "format: 5,")).expect_err("newer");
    assert!(e.to_string().contains("format 5"), "{e}");
    // Clips make it format 4, and the same reader takes it back.
    let mut clips = parts.clone();
    clips.clips.push(ClipRecord {
        name: "wave".into(),
        frames: 12,
        looping: false,
        tracks: clips.tracks.clone(),
        events: vec![EventKey::new(3, "step")],
    });
    let text = to_ron_string(&clips);
    assert!(text.starts_with("(\n  format: 4,\n"), "{text}");
    assert_eq!(text, to_ron_string_with_ron(&clips));
    assert_eq!(parse(&text).expect("reads"), clips);
}
