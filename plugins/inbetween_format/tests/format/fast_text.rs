//! The fast reader and writer against `ron` itself: the same bytes out, the same documents in,
//! and `ron` deciding whatever the fast reader does not take.

use inbetween_format::*;
use proptest::prelude::*;

use crate::common;

/// What `ron` alone reads from `text` (with the default nesting cap).
fn ron_reads(text: &str) -> Result<SceneFile, String> {
    ron_reads_at(text).map_err(|(_, e)| e)
}

/// [`ron_reads`], with the line and column of an error.
fn ron_reads_at(text: &str) -> Result<SceneFile, ((usize, usize), String)> {
    ron::Options::default()
        .with_recursion_limit(Limits::DEFAULT.max_ron_depth)
        .from_str::<SceneFile>(text)
        .map(common::as_current)
        .map_err(|e| ((e.span.start.line, e.span.start.col), e.to_string()))
}

/// What the fast reader reads, through both of its entry points (which must agree).
fn fast_reads(text: &str) -> Option<SceneFile> {
    let depth = Limits::DEFAULT.max_ron_depth;
    let whole = ron_reader::document(text, depth)
        .ok()
        .map(common::as_current);
    let generic = ron_reader::from_str::<SceneFile>(text, depth).ok();
    assert_eq!(
        whole.as_ref().map(to_ron_string),
        generic.as_ref().map(to_ron_string)
    );
    whole
}

/// A document with `n` shapes, each with a track, and names that need escaping.
fn many(n: u64) -> SceneFile {
    let mut doc = common::sample();
    let template = doc.shapes[0].clone();
    let track = doc.tracks[0].clone();
    doc.shapes.clear();
    doc.tracks.clear();
    doc.ik.clear();
    for id in 0..n {
        let mut shape = template.clone();
        shape.id = id;
        shape.parent = None;
        shape.joint = None;
        shape.name = format!("part {id}: Bob's \"arm\" \u{301}\t{}", id as f32 * 0.37);
        shape.transform.rotation = id as f32 * 1.234_567e-3;
        doc.shapes.push(shape);
        let mut t = track.clone();
        t.set_shape(id);
        doc.tracks.push(t);
    }
    doc
}

#[test]
fn the_fast_writer_writes_rons_bytes() {
    for doc in [common::sample(), many(3), many(1000)] {
        assert_eq!(to_ron_string(&doc), to_ron_string_with_ron(&doc));
    }
}

#[test]
fn the_fast_reader_reads_what_ron_reads() {
    let doc = many(1000);
    let text = to_ron_string(&doc);
    let fast = fast_reads(&text).expect("the fast reader takes what the writer writes");
    assert_eq!(fast, doc);
    assert_eq!(Ok(fast), ron_reads(&text));
}

/// Over a MiB: read on two threads, however the second thread's guess falls.
#[test]
fn long_lists_are_read_on_two_threads_and_wrong_guesses_cost_nothing() {
    let doc = many(4000);
    let text = to_ron_string(&doc);
    assert!(text.len() > 2 << 20, "{}", text.len());
    assert_eq!(fast_reads(&text).as_ref(), Some(&doc));

    // Shapes only, with a long name in the middle whose lines look like list items, so the guess
    // lands inside a string.
    let mut doc = many(3000);
    doc.tracks.clear();
    doc.shapes[1500].name = "ab\n    (c".repeat(400_000);
    let text = to_ron_string(&doc).replace("ab\\n    (c", "ab\n    (c");
    let expected = ron_reads(&text).expect("ron reads a name with raw newlines");
    assert_eq!(expected.shapes[1500].name, doc.shapes[1500].name);
    assert_eq!(fast_reads(&text).as_ref(), Some(&expected));

    // Hand-formatted with tabs: no guess matches, one thread reads it all.
    let tabs = to_ron_string(&many(3000)).replace("    ", "\t");
    assert_eq!(fast_reads(&tabs), ron_reads(&tabs).ok());
}

#[test]
fn bundled_examples_are_read_the_same_fast() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("assets/examples") {
        let path = entry.expect("entry").path();
        // The cut-out character's folder: its channels are the keyframe crate's (tested there).
        if path.is_dir() {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable");
        let fast = fast_reads(&text).unwrap_or_else(|| panic!("{} read fast", path.display()));
        assert_eq!(Ok(fast), ron_reads(&text), "{}", path.display());
        n += 1;
    }
    assert!(n >= 3);
}

/// Hand-written RON: some in the fast reader's subset, some not. Either way `parse` must give
/// what `ron` gives.
#[test]
fn hand_written_variants_mean_what_ron_says() {
    let base = to_ron_string(&common::sample());
    let variants: Vec<(String, bool)> = vec![
        (base.replacen('(', "SceneFile(", 1), true),
        (base.replace(",\n", " , // note\n"), true),
        (
            base.replace("page_size: (", "page_size: /* w, h */ ("),
            true,
        ),
        (base.replace("fps: 24", "fps: 0x18"), false),
        (base.replace("fps: 24", "fps: 2_4"), false),
        (base.replacen("0.1", "1e-1", 1), true),
        (base.replacen("0.1", ".1", 1), false),
        (base.replacen("0.1", "0.1f32", 1), false),
        (base.replacen("0.1", "inf", 1), false),
        (base.replacen("\"upper arm\"", "r#\"upper arm\"#", 1), false),
        (
            base.replacen("\"upper arm\"", "\"upper\\u{20}arm\"", 1),
            true,
        ),
        (
            base.replacen("\"upper arm\"", "\"upper\\x20arm\"", 1),
            false,
        ),
        (
            base.replace("format: 2,", "format: 2, extra: [1, 2],"),
            false,
        ),
        (base.replacen("(\n  format", "Scene(\n  format", 1), false),
        (base.replacen("parent: None", "parent: Some( 1 )", 1), true),
        (base.replacen("parent: None", "parent: Some (1)", 1), false),
        (base.replacen("Revolute(", "Revolute (", 1), false),
        (base.replace("fps: 24", "fps: 24.0"), false),
        (base.replace("fps: 24", "fps: -24"), false),
        (base.replace("fps: 24", "fps: 99999999999"), false),
        (base.replace("frames: ", "frames:"), true),
        (base.replacen("\n", "\r\n", 3), true),
        // Tracks and keys, which the fast reader reads by hand.
        (
            base.replacen("(0, (0.0, 0.0))", "(0, (0.0, 0.0),)", 1),
            true,
        ),
        (
            base.replacen("(0, (0.0, 0.0))", "(0, (0.0, 0.0, ))", 1),
            true,
        ),
        (
            base.replacen("(0, (0.0, 0.0))", "( 0 , ( 0.0 , 0.0 ) , Linear )", 1),
            true,
        ),
        (
            base.replacen("(0, (0.0, 0.0))", "(0, (0.0, 0.0), Linear, 5)", 1),
            false,
        ),
        (
            base.replacen("(0, (0.0, 0.0))", "(0, (0.0, 0.0, 1.0))", 1),
            false,
        ),
        (base.replacen("(0, (0.0, 0.0))", "(0, (0.0))", 1), false),
        (base.replacen("(0, (0.0, 0.0))", "(0)", 1), false),
        (
            base.replacen("Ease(CubicInOut)", "Ease (CubicInOut)", 1),
            false,
        ),
        (base.replacen("Ease(CubicInOut)", "Step", 1), true),
        (base.replacen("Ease(CubicInOut)", "Step()", 1), false),
        (base.replacen("Ease(CubicInOut)", "Stepped", 1), false),
        (base.replacen("Translation(", "Translation (", 1), false),
        (base.replacen("Translation(", "Shift(", 1), false),
        (
            base.replacen("      path: ", "      colour: 1,\n      path: ", 1),
            false,
        ),
        (
            base.replacen("      path: ", "      shape: 1,\n      path: ", 1),
            false,
        ),
        (
            base.replacen(
                "Rotation(\n      shape: ",
                "Rotation(\n      path: Linear,\n      shape: ",
                1,
            ),
            false,
        ),
    ];
    for (text, in_subset) in variants {
        let fast = fast_reads(&text);
        assert_eq!(fast.is_some(), in_subset, "{text}");
        if let Some(fast) = fast {
            assert_eq!(Ok(fast), ron_reads(&text), "{text}");
        }
        let slow = ron_reads_at(&text);
        match (parse(&text), slow) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "{text}"),
            // Refused at the same place (in our words, not `ron`'s).
            (
                Err(SceneError::Syntax {
                    line,
                    column,
                    message,
                }),
                Err((at, e)),
            ) => assert_eq!((line, column), at, "{e} / {message}"),
            (Err(SceneError::Invalid(_)), Ok(_)) => {}
            (a, b) => panic!("parse {a:?} but ron {b:?}\n{text}"),
        }
    }
}

#[test]
fn random_documents_and_names_agree_with_ron() {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(|| {
            let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
                cases: 128,
                ..ProptestConfig::default()
            });
            let strategy = (common::scene_file(), any::<String>(), any::<f32>());
            let result = runner.run(&strategy, |(mut doc, name, x)| {
                if let Some(shape) = doc.shapes.first_mut() {
                    shape.name = name;
                    shape.transform.rotation = x;
                }
                let text = to_ron_string(&doc);
                prop_assert_eq!(&text, &to_ron_string_with_ron(&doc));
                // NaN is not equal to itself: compare what was read through its text.
                let fast = fast_reads(&text).map(|d| to_ron_string(&d));
                let slow = ron_reads(&text).ok().map(|d| to_ron_string(&d));
                if let Some(fast) = fast {
                    prop_assert_eq!(Some(fast), slow);
                }
                Ok(())
            });
            if let Err(e) = result {
                panic!("{e}");
            }
        })
        .expect("spawn")
        .join()
        .expect("the property holds");
}
