//! The sinks through the driver: decoded back, byte-for-byte repeatable, atomic on failure.

mod common;

use std::io::Cursor;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use bevy_math::Vec2;
use common::*;
use inbetween_export::*;

const FPS: u32 = 12;
const FRAMES: u32 = 5;

fn options() -> RenderOptions {
    RenderOptions::new(100, 100)
}

fn no_cancel() -> AtomicBool {
    AtomicBool::new(false)
}

fn run(sink: impl FrameSink) -> Result<(), ExportError> {
    export(&options(), FPS, FRAMES, moving, sink, &no_cancel(), |_| {})
}

fn frames() -> Vec<RgbaFrame> {
    (0..FRAMES)
        .map(|i| render_frame(&moving(i), &options()).expect("renders"))
        .collect()
}

fn decode_png(bytes: &[u8]) -> RgbaFrame {
    let mut reader = png::Decoder::new(Cursor::new(bytes))
        .read_info()
        .expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    buf.truncate(info.buffer_size());
    RgbaFrame::from_raw(info.width, info.height, buf).expect("RGBA8")
}

#[test]
fn png_sequence_is_the_rendered_frames() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("seq");
    run(PngSequenceSink::new(&out, "walk")).expect("exports");
    let names = entries(&out);
    assert_eq!(
        names,
        (0..FRAMES)
            .map(|i| format!("walk_{i:04}.png"))
            .collect::<Vec<_>>()
    );
    for (i, frame) in frames().iter().enumerate() {
        let bytes = std::fs::read(out.join(&names[i])).expect("readable");
        assert_eq!(&decode_png(&bytes), frame, "frame {i}");
    }
}

#[test]
fn a_shorter_sequence_removes_only_its_own_stale_frames() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("seq");
    // An earlier export of 8 frames, and files that only look like frames.
    let eight = |i: u32| moving(i % FRAMES);
    export(
        &options(),
        FPS,
        8,
        eight,
        PngSequenceSink::new(&out, "walk"),
        &no_cancel(),
        |_| {},
    )
    .expect("exports");
    let others = [
        "walk_00007.png",
        "walk_12.png",
        "walk_000a.png",
        "walk_0006.png.bak",
        "run_0006.png",
        "walkers_0006.png",
        "notes.txt",
    ];
    for name in others {
        std::fs::write(out.join(name), b"keep").expect("writable");
    }
    std::fs::create_dir(out.join("walk_0009.png")).expect("a folder named like a frame");

    // A cancelled shorter export removes nothing.
    let cancel = AtomicBool::new(false);
    let err = export(
        &options(),
        FPS,
        3,
        moving,
        PngSequenceSink::new(&out, "walk"),
        &cancel,
        |p| {
            if p.done == 1 {
                cancel.store(true, Ordering::Relaxed);
            }
        },
    )
    .unwrap_err();
    assert!(matches!(err, ExportError::Cancelled), "{err}");
    assert_eq!(entries(&out).len(), 8 + others.len() + 1);

    run(PngSequenceSink::new(&out, "walk")).expect("exports");
    let mut want: Vec<String> = (0..FRAMES).map(|i| format!("walk_{i:04}.png")).collect();
    want.extend(others.iter().map(|s| s.to_string()));
    want.push("walk_0009.png".into());
    want.sort();
    assert_eq!(
        entries(&out),
        want,
        "frames 5 to 7 of the earlier export are gone"
    );
    for name in others {
        assert_eq!(
            std::fs::read(out.join(name)).expect("kept"),
            b"keep",
            "{name}"
        );
    }
    for (i, frame) in frames().iter().enumerate() {
        let bytes = std::fs::read(out.join(format!("walk_{i:04}.png"))).expect("readable");
        assert_eq!(&decode_png(&bytes), frame, "frame {i} is the new one");
    }
}

#[test]
fn single_png_is_atomic_and_replaces() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("one.png");
    std::fs::write(&path, b"old").expect("writable");
    let frame = render_frame(&moving(0), &options()).expect("renders");
    write_png(&path, &frame).expect("writes");
    assert_eq!(decode_png(&std::fs::read(&path).expect("readable")), frame);
    assert_eq!(
        entries(dir.path()),
        vec!["one.png"],
        "no temporary file left"
    );
}

#[test]
fn gif_decodes_to_frames_delays_and_loops() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("walk.gif");
    let sink = GifSink::new(
        &path,
        GifOptions {
            looping: Looping::Plays(3),
            ..GifOptions::default()
        },
    );
    run(sink).expect("exports");
    let bytes = std::fs::read(&path).expect("readable");
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = opts.read_info(Cursor::new(&bytes)).expect("a GIF");
    let rendered = frames();
    let mut delays = Vec::new();
    let mut count = 0;
    while let Some(frame) = decoder.read_next_frame().expect("decodes") {
        delays.push(frame.delay);
        // Flat areas keep their colour (within the palette's rounding) in every frame.
        let rgba = RgbaFrame::from_raw(100, 100, frame.buffer.to_vec()).expect("full frame");
        for (x, y) in [(2, 2), (50, 65), (5 + 4 * count, 45)] {
            let got = rgba.pixel(x, y).expect("inside");
            let want = rendered[count as usize].pixel(x, y).expect("inside");
            for (g, w) in got.iter().zip(&want).take(3) {
                assert!(
                    g.abs_diff(*w) <= 6,
                    "frame {count} ({x}, {y}): {got:?} vs {want:?}"
                );
            }
        }
        count += 1;
    }
    assert_eq!(count, FRAMES);
    // Frame i starts at round(100 i / 12): 0, 8, 17, 25, 33, 42.
    assert_eq!(delays, vec![8, 9, 8, 8, 9]);
    assert_eq!(
        decoder.repeat(),
        gif::Repeat::Finite(2),
        "three plays: two repeats"
    );

    run(GifSink::new(&path, GifOptions::default())).expect("exports again");
    let decoder = gif::DecodeOptions::new()
        .read_info(Cursor::new(std::fs::read(&path).expect("readable")))
        .expect("a GIF");
    assert_eq!(decoder.repeat(), gif::Repeat::Infinite);
}

#[test]
fn gif_palette_is_shared_so_flat_colours_keep_their_index() {
    let dir = tempfile::tempdir().expect("temp dir");
    for quantizer in [GifQuantizer::Oklab, GifQuantizer::NeuQuant] {
        let path = dir.path().join("flat.gif");
        run(GifSink::new(
            &path,
            GifOptions {
                quantizer,
                ..GifOptions::default()
            },
        ))
        .expect("exports");
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut decoder = opts
            .read_info(Cursor::new(std::fs::read(&path).expect("readable")))
            .expect("a GIF");
        let mut page_index = None;
        while let Some(frame) = decoder.read_next_frame().expect("decodes") {
            assert!(frame.palette.is_none(), "{quantizer:?}: no local palette");
            let i = frame.buffer[0];
            assert_eq!(
                *page_index.get_or_insert(i),
                i,
                "{quantizer:?}: the page keeps its index"
            );
        }
    }
}

#[test]
fn gif_with_transparent_background_has_a_transparent_index() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("clear.gif");
    let options = options().with_background(Background::Transparent);
    export(
        &options,
        FPS,
        2,
        moving,
        GifSink::new(&path, GifOptions::default()),
        &no_cancel(),
        |_| {},
    )
    .expect("exports");
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = opts
        .read_info(Cursor::new(std::fs::read(&path).expect("readable")))
        .expect("a GIF");
    let frame = decoder
        .read_next_frame()
        .expect("decodes")
        .expect("a frame");
    assert!(frame.transparent.is_some());
    assert_eq!(frame.dispose, gif::DisposalMethod::Background);
    assert_eq!(
        &frame.buffer[0..4],
        &[0, 0, 0, 0],
        "the empty corner is transparent"
    );
}

#[test]
fn apng_decodes_to_frames_and_delays() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("walk.apng");
    run(ApngSink::new(&path, Looping::Plays(2))).expect("exports");
    let bytes = std::fs::read(&path).expect("readable");
    let mut reader = png::Decoder::new(Cursor::new(&bytes))
        .read_info()
        .expect("a PNG");
    let control = reader.info().animation_control.expect("animated");
    assert_eq!((control.num_frames, control.num_plays), (FRAMES, 2));
    let rendered = frames();
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    for (i, want) in rendered.iter().enumerate() {
        reader.next_frame(&mut buf).expect("a frame");
        let fc = reader.info().frame_control.expect("frame control");
        assert_eq!((fc.delay_num, fc.delay_den), (1, FPS as u16), "frame {i}");
        assert_eq!(&buf[..], want.as_bytes(), "frame {i}");
    }
}

#[test]
fn sheet_rectangles_cut_out_the_frames() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png_path = dir.path().join("walk.png");
    let json_path = dir.path().join("walk.json");
    run(SpriteSheetSink::new(
        &png_path,
        &json_path,
        SheetOptions::default(),
    ))
    .expect("exports");
    let sheet = decode_png(&std::fs::read(&png_path).expect("readable"));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json_path).expect("readable")).expect("JSON");
    assert_eq!(
        (sheet.width(), sheet.height()),
        (300, 200),
        "3 columns, 2 rows"
    );
    let listed = json["frames"].as_array().expect("frames");
    assert_eq!(listed.len(), FRAMES as usize);
    let mut total = 0;
    for (i, (entry, want)) in listed.iter().zip(frames()).enumerate() {
        let r = &entry["frame"];
        let n = |v: &serde_json::Value| v.as_u64().expect("a number") as u32;
        let cut = sheet
            .crop(n(&r["x"]), n(&r["y"]), n(&r["w"]), n(&r["h"]))
            .expect("inside the sheet");
        assert_eq!(cut, want, "frame {i}");
        assert_eq!(entry["filename"], format!("walk_{i:04}.png"));
        assert_eq!(entry["rotated"], false);
        assert_eq!(entry["sourceSize"]["w"], 100);
        total += entry["duration"].as_u64().expect("ms");
    }
    assert_eq!(total, 417, "5 frames at 12 fps: 416.7 ms");
    let meta = &json["meta"];
    assert_eq!(meta["image"], "walk.png");
    assert_eq!(meta["format"], "RGBA8888");
    assert_eq!(meta["size"]["w"], 300);
    assert_eq!(meta["frameTags"][0]["name"], "walk");
    assert_eq!(meta["frameTags"][0]["to"], FRAMES - 1);
    assert_eq!(meta["frameTags"][0]["direction"], "forward");
}

#[test]
fn every_format_is_byte_for_byte_repeatable() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let read = |p: &Path| std::fs::read(p).expect("readable");
    let mut first = Vec::new();
    for round in 0..2 {
        run(GifSink::new(d.join("a.gif"), GifOptions::default())).expect("gif");
        run(ApngSink::new(d.join("a.apng"), Looping::Forever)).expect("apng");
        run(SpriteSheetSink::new(
            d.join("s.png"),
            d.join("s.json"),
            SheetOptions::default(),
        ))
        .expect("sheet");
        run(PngSequenceSink::new(d.join("seq"), "f")).expect("sequence");
        let all = [
            read(&d.join("a.gif")),
            read(&d.join("a.apng")),
            read(&d.join("s.png")),
            read(&d.join("s.json")),
            read(&d.join("seq/f_0003.png")),
        ];
        if round == 0 {
            first = all.to_vec();
        } else {
            assert_eq!(first, all.to_vec());
        }
    }
}

#[test]
fn bad_sizes_leave_no_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (w, h) in [(0, 100), (8193, 100)] {
        let opts = RenderOptions::new(w, h);
        let err = export(
            &opts,
            FPS,
            2,
            moving,
            GifSink::new(dir.path().join("x.gif"), GifOptions::default()),
            &no_cancel(),
            |_| {},
        )
        .unwrap_err();
        assert!(matches!(err, ExportError::BadSize { .. }), "{err}");
    }
    let err = export(
        &options(),
        0,
        2,
        moving,
        ApngSink::new(dir.path().join("x.apng"), Looping::Forever),
        &no_cancel(),
        |_| {},
    )
    .unwrap_err();
    assert!(matches!(err, ExportError::BadFps(0)), "{err}");
    let err = export(
        &options(),
        FPS,
        0,
        moving,
        ApngSink::new(dir.path().join("x.apng"), Looping::Forever),
        &no_cancel(),
        |_| {},
    )
    .unwrap_err();
    assert!(matches!(err, ExportError::NoFrames), "{err}");
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

#[test]
fn missing_or_unwritable_folders_are_named_errors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let missing = dir.path().join("no/such/folder");
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"x").expect("writable");
    let sinks: Vec<(Box<dyn FrameSink>, std::path::PathBuf)> = vec![
        (
            Box::new(GifSink::new(missing.join("a.gif"), GifOptions::default())),
            missing.join("a.gif"),
        ),
        (
            Box::new(ApngSink::new(file.join("a.apng"), Looping::Forever)),
            file.join("a.apng"),
        ),
        (
            Box::new(PngSequenceSink::new(&missing, "f")),
            missing.clone(),
        ),
        (
            Box::new(SpriteSheetSink::new(
                missing.join("s.png"),
                missing.join("s.json"),
                SheetOptions::default(),
            )),
            missing.join("s.png"),
        ),
    ];
    for (sink, path) in sinks {
        let err = run(sink).unwrap_err();
        match &err {
            ExportError::Io { path: p, .. } => assert_eq!(p, &path),
            other => panic!("{other}"),
        }
        assert!(
            err.to_string().contains(&path.display().to_string()),
            "{err}"
        );
    }
    assert_eq!(entries(dir.path()), vec!["a-file"]);
}

#[test]
fn cancel_leaves_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cancel = AtomicBool::new(false);
    let mut seen = Vec::new();
    let sinks: Vec<Box<dyn FrameSink>> = vec![
        Box::new(PngSequenceSink::new(dir.path().join("seq"), "f")),
        Box::new(GifSink::new(
            dir.path().join("a.gif"),
            GifOptions::default(),
        )),
        Box::new(ApngSink::new(dir.path().join("a.apng"), Looping::Forever)),
        Box::new(SpriteSheetSink::new(
            dir.path().join("s.png"),
            dir.path().join("s.json"),
            SheetOptions::default(),
        )),
    ];
    for sink in sinks {
        cancel.store(false, Ordering::Relaxed);
        seen.clear();
        let err = export(&options(), FPS, FRAMES, moving, sink, &cancel, |p| {
            seen.push(p);
            if p.done == 3 {
                cancel.store(true, Ordering::Relaxed);
            }
        })
        .unwrap_err();
        assert!(matches!(err, ExportError::Cancelled), "{err}");
        assert_eq!(seen.len(), 3);
        assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
    }
    // The GIF's two passes are counted in the total.
    let mut last = None;
    export(
        &options(),
        FPS,
        FRAMES,
        moving,
        GifSink::new(dir.path().join("a.gif"), GifOptions::default()),
        &no_cancel(),
        |p| last = Some(p),
    )
    .expect("exports");
    assert_eq!(
        last,
        Some(Progress {
            done: 2 * FRAMES,
            total: 2 * FRAMES,
            passes: 2,
        })
    );
}

#[test]
fn sinks_refuse_misuse() {
    let dir = tempfile::tempdir().expect("temp dir");
    let frame = RgbaFrame::new(100, 100);
    let mut sink = ApngSink::new(dir.path().join("a.apng"), Looping::Forever);
    assert!(matches!(
        sink.push_frame(&frame),
        Err(ExportError::Sequence(_))
    ));
    let info = SequenceInfo {
        width: 100,
        height: 100,
        fps: FPS,
        frame_count: 1,
    };
    sink.begin(&info).expect("begins");
    assert!(matches!(
        sink.push_frame(&RgbaFrame::new(10, 10)),
        Err(ExportError::FrameSize { .. })
    ));
    assert!(
        matches!(sink.finish(), Err(ExportError::Sequence(_))),
        "no frame yet"
    );
    sink.push_frame(&frame).expect("one frame");
    assert!(
        matches!(sink.push_frame(&frame), Err(ExportError::Sequence(_))),
        "one too many"
    );
    drop(sink);
    assert!(entries(dir.path()).is_empty());
}

#[cfg(unix)]
mod video {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    fn script(dir: &Path, body: &str) -> std::ffi::OsString {
        let path = dir.join("ffmpeg");
        std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).expect("writable");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
        dir.as_os_str().to_owned()
    }

    fn options_in(search: std::ffi::OsString) -> VideoOptions {
        VideoOptions {
            search_path: Some(search),
            ..VideoOptions::new(VideoContainer::Mp4)
        }
    }

    #[test]
    fn missing_ffmpeg_is_named() {
        let bin = tempfile::tempdir().expect("temp dir");
        let out = tempfile::tempdir().expect("temp dir");
        let sink = VideoSink::new(
            out.path().join("a.mp4"),
            options_in(bin.path().as_os_str().to_owned()),
        );
        let err = run(sink).unwrap_err();
        assert!(
            matches!(&err, ExportError::ProgramNotFound { program } if program == "ffmpeg"),
            "{err}"
        );
        assert!(err.to_string().contains("ffmpeg"), "{err}");
        assert!(entries(out.path()).is_empty());
    }

    #[test]
    fn frames_reach_the_program_and_the_file_appears_when_it_succeeds() {
        let bin = tempfile::tempdir().expect("temp dir");
        let out = tempfile::tempdir().expect("temp dir");
        // A stand-in for ffmpeg: copies its input to its last argument.
        let search = script(bin.path(), r#"for a; do last="$a"; done; cat > "$last""#);
        run(VideoSink::new(out.path().join("a.mp4"), options_in(search))).expect("exports");
        let bytes = std::fs::read(out.path().join("a.mp4")).expect("written");
        let want: Vec<u8> = frames()
            .iter()
            .flat_map(|f| f.as_bytes().to_vec())
            .collect();
        assert_eq!(bytes, want, "raw RGBA frames in order");
        assert_eq!(entries(out.path()), vec!["a.mp4"]);
    }

    #[test]
    fn a_failing_program_leaves_nothing() {
        let bin = tempfile::tempdir().expect("temp dir");
        let out = tempfile::tempdir().expect("temp dir");
        let search = script(
            bin.path(),
            "cat > /dev/null; echo 'Unknown encoder libx264' >&2; exit 3",
        );
        let err = run(VideoSink::new(out.path().join("a.mp4"), options_in(search))).unwrap_err();
        assert!(matches!(&err, ExportError::Program { .. }), "{err}");
        assert!(err.to_string().contains("Unknown encoder"), "{err}");
        assert!(entries(out.path()).is_empty(), "{:?}", entries(out.path()));
        let stops_early = script(bin.path(), "exit 1");
        let err = run(VideoSink::new(
            out.path().join("a.mp4"),
            options_in(stops_early),
        ))
        .unwrap_err();
        assert!(matches!(&err, ExportError::Program { .. }), "{err}");
        assert!(entries(out.path()).is_empty());
    }

    #[test]
    fn containers_from_extensions() {
        assert_eq!(
            VideoContainer::from_path(Path::new("a.MP4")),
            Some(VideoContainer::Mp4)
        );
        assert_eq!(
            VideoContainer::from_path(Path::new("a.webm")),
            Some(VideoContainer::WebM)
        );
        assert_eq!(VideoContainer::from_path(Path::new("a.gif")), None);
    }
}

/// Frames rasterised on several threads come out in order and are the same bytes as on one,
/// for a sink of one pass (APNG) and of two (GIF); progress counts each pass's frames.
#[test]
fn exports_on_several_threads_are_the_bytes_of_one() {
    let dir = tempfile::tempdir().expect("temp dir");
    // More frames than one batch, and textured parts, so the threads have work to share.
    let frames = 13;
    let texture = std::sync::Arc::new(
        Texture::from_srgba8(
            2,
            2,
            [[255, 0, 0, 255], [0, 255, 0, 128], [0, 0, 255, 255], [0; 4]].concat(),
        )
        .expect("texture"),
    );
    let scene = |i: u32| {
        let mut s = moving(i);
        let mut part = rect(
            Vec2::new(-30.0, -30.0),
            Vec2::new(30.0 - i as f32, 30.0),
            WHITE,
        );
        part.texture = Some(ShapeTexture {
            image: texture.clone(),
            uvs: vec![
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            region: None,
        });
        s.shapes.push(part);
        s
    };
    for (name, make) in [
        (
            "a.apng",
            (|p: &Path| Box::new(ApngSink::new(p, Looping::Forever)) as Box<dyn FrameSink>)
                as fn(&Path) -> Box<dyn FrameSink>,
        ),
        ("a.gif", |p: &Path| {
            Box::new(GifSink::new(p, GifOptions::default())) as Box<dyn FrameSink>
        }),
    ] {
        let mut bytes = Vec::new();
        for threads in [1, 2, 3] {
            let path = dir.path().join(format!("{threads}-{name}"));
            let mut last = None;
            export_threaded(
                &options(),
                FPS,
                frames,
                scene,
                make(&path),
                &no_cancel(),
                |p| last = Some(p),
                threads,
            )
            .expect("exports");
            let last = last.expect("progress");
            assert_eq!(last.frames(), frames);
            assert_eq!(
                last.in_pass(),
                (last.passes, frames),
                "{name}: the last pass ends on its last frame"
            );
            bytes.push(std::fs::read(&path).expect("written"));
        }
        assert!(
            bytes.windows(2).all(|w| w[0] == w[1]),
            "{name}: the same bytes on 1, 2 and 3 threads"
        );
    }
}
