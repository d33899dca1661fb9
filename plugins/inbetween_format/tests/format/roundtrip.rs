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
    assert!(text.starts_with("(\n  format: 1,\n"), "{text}");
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
    assert!(to_ron_string(&doc).contains("format: 1,"));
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
