//! Export from the command line and from File > Export: frames where the keyframes put the
//! shapes, GIF/APNG/sheet decoded back, repeatable bytes, the CPU picture against Bevy's, every
//! bad input refused with a message and no file left, and the dialog's background export.

use std::path::{Path, PathBuf};
use std::process::Command;

use bevy::prelude::*;
use inbetween::document::{DocumentSettings, ShapeData};
use inbetween::document_session::read_document;
use inbetween::export::frames::DocumentFrames;
use inbetween::export::task::{ExportOutcome, ExportSteps, ExportTask};
use inbetween::ui::Panels;
use inbetween::ui::export::{BackgroundChoice, ExportChoices};
use inbetween_scene::ShapeRecord;
use inbetween_shapes::ShapeId;

use crate::harness::{Editor, fresh_dir};

const EXAMPLES: [&str; 4] = ["bouncing_ball", "walk_cycle", "two_link_arm", "cutout/pip"];

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/examples")
        .join(format!("{name}.inb.ron"))
}

/// Runs `inbetween ARGS`; returns the exit code and stderr.
fn inbetween(args: &[&str], path_env: Option<&str>) -> (Option<i32>, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_inbetween"));
    cmd.args(args);
    if let Some(p) = path_env {
        cmd.env("PATH", p);
    }
    let out = cmd.output().expect("run inbetween");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

fn read_png(path: &Path) -> image::RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.sort();
    files
}

#[test]
fn a_png_sequence_has_every_frame_with_shapes_where_the_keyframes_put_them() {
    let dir = fresh_dir("export-png");
    let out = dir.join("ball");
    let (code, err) = inbetween(
        &[
            "export",
            s(&example("bouncing_ball")),
            "-o",
            s(&out),
            "--quiet",
        ],
        None,
    );
    assert_eq!(code, Some(0), "{err}");
    let file = read_document(&example("bouncing_ball")).expect("example");
    let frames = files_in(&out);
    assert_eq!(frames.len() as u32, file.frames, "{frames:?}");
    assert!(frames[0].ends_with("ball_0000.png"), "{frames:?}");
    // The page is 800x600 at scale 1: world (x, y) is pixel (400 + x, 300 - y).
    let mut source = DocumentFrames::new(&file, Color::WHITE, false).expect("frames");
    for f in [0u32, file.frames / 2, file.frames - 1] {
        let image = read_png(&frames[f as usize]);
        assert_eq!(image.dimensions(), (800, 600));
        for shape in source.sample(f64::from(f)) {
            // The centre of the shape's outline, unless another shape covers it.
            let centre = shape.outline.iter().copied().sum::<Vec2>() / shape.outline.len() as f32;
            if shape.fill[3] < 1.0 || shape.name != "ball" {
                continue;
            }
            let px = image
                .get_pixel((400.0 + centre.x) as u32, (300.0 - centre.y) as u32)
                .0;
            let want = shape.fill.map(|c| (c * 255.0).round() as u8);
            for i in 0..3 {
                assert!(
                    px[i].abs_diff(want[i]) <= 2,
                    "frame {f}: {} at {centre} is {px:?}, want {want:?}",
                    shape.name
                );
            }
        }
    }
}

/// A document's page colour is the CLI export's background: the page shows it where no shape is.
#[test]
fn cli_export_draws_the_documents_page_colour() {
    let dir = fresh_dir("export-page-colour");
    let mut file = read_document(&example("bouncing_ball")).expect("example");
    file.page_color = [0.2, 0.6, 0.4, 1.0];
    let doc = dir.join("green.inb.ron");
    std::fs::write(&doc, inbetween_scene::to_ron_string(&file)).expect("write");
    let out = dir.join("frames");
    let (code, err) = inbetween(
        &[
            "export",
            s(&doc),
            "-o",
            s(&out),
            "--frames",
            "0..1",
            "--quiet",
        ],
        None,
    );
    assert_eq!(code, Some(0), "{err}");
    let frames = files_in(&out);
    assert_eq!(frames.len(), 1, "{frames:?}");
    // The top-left corner of the page is empty in the bouncing ball.
    let px = read_png(&frames[0]).get_pixel(2, 2).0;
    let want = [51u8, 153, 102, 255];
    for i in 0..4 {
        assert!(px[i].abs_diff(want[i]) <= 1, "corner {px:?}, want {want:?}");
    }
}

#[test]
fn gif_apng_and_sheet_decode_to_the_frames_and_repeat_byte_for_byte() {
    let dir = fresh_dir("export-formats");
    let doc = example("walk_cycle");
    let file = read_document(&doc).expect("example");
    let n = file.frames as usize;
    let run = |out: &Path, extra: &[&str]| {
        let mut args = vec!["export", s(&doc), "-o", s(out), "--quiet", "--scale", "0.5"];
        args.extend_from_slice(extra);
        let (code, err) = inbetween(&args, None);
        assert_eq!(code, Some(0), "{err}");
        std::fs::read(out).unwrap_or_default()
    };

    // GIF: frame count, delays (centiseconds summing to the length), loop count.
    let gif_path = dir.join("walk.gif");
    let gif_bytes = run(&gif_path, &["--loop", "3"]);
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&gif_path).expect("gif"))
        .expect("a GIF");
    let mut delays = Vec::new();
    while let Some(frame) = decoder.read_next_frame().expect("a frame") {
        delays.push(u32::from(frame.delay));
    }
    assert_eq!(delays.len(), n);
    let total: u32 = delays.iter().sum();
    let want = (100 * file.frames).div_ceil(file.fps);
    assert!(
        total.abs_diff(want) <= 1,
        "delays {delays:?} sum to {total}, want {want}"
    );
    // Plays 3 times: the first and 2 repeats (the GIF's loop count counts repeats).
    assert_eq!(decoder.repeat(), gif::Repeat::Finite(2));
    assert_eq!(
        run(&gif_path, &["--loop", "3"]),
        gif_bytes,
        "the same GIF twice"
    );
    // A new file's mode (0666 less the umask), not a temporary file's 0600.
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::PermissionsExt;
        let umask = std::fs::read_to_string("/proc/self/status")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find_map(|l| l.strip_prefix("Umask:"))
                    .and_then(|v| u32::from_str_radix(v.trim(), 8).ok())
            })
            .expect("the umask");
        let mode = std::fs::metadata(&gif_path)
            .expect("gif")
            .permissions()
            .mode()
            & 0o777;
        assert_eq!(mode, 0o666 & !umask, "mode {mode:o}");
    }

    // APNG: frame count.
    let apng_path = dir.join("walk.apng");
    let apng_bytes = run(&apng_path, &[]);
    let reader = png::Decoder::new(std::io::Cursor::new(&apng_bytes))
        .read_info()
        .expect("a PNG");
    let control = reader.info().animation_control().expect("animated");
    assert_eq!(control.num_frames as usize, n);
    assert_eq!(control.num_plays, 0, "loops forever by default");
    assert_eq!(run(&apng_path, &[]), apng_bytes, "the same APNG twice");

    // Sheet: the JSON's rectangles cut the sheet into the PNG sequence's frames.
    let sheet = dir.join("walk_sheet");
    run(&sheet, &["--format", "sheet"]);
    let sheet_png = dir.join("walk_sheet.png");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("walk_sheet.json")).expect("json"))
            .expect("sheet JSON");
    let image = read_png(&sheet_png);
    let seq = dir.join("walk_frames");
    run(&seq, &[]);
    let seq_frames = files_in(&seq);
    let rects = json["frames"].as_array().expect("frames array");
    assert_eq!(rects.len(), n);
    assert_eq!(seq_frames.len(), n);
    for (rect, png_file) in rects.iter().zip(&seq_frames) {
        let r = &rect["frame"];
        let (x, y, w, h) = (
            r["x"].as_u64().expect("x") as u32,
            r["y"].as_u64().expect("y") as u32,
            r["w"].as_u64().expect("w") as u32,
            r["h"].as_u64().expect("h") as u32,
        );
        let cut = image::imageops::crop_imm(&image, x, y, w, h).to_image();
        assert!(cut == read_png(png_file), "{}", png_file.display());
    }
    let tags = json["meta"]["frameTags"].as_array().expect("frameTags");
    assert_eq!(tags[0]["to"].as_u64(), Some(n as u64 - 1));
    let seq_again = dir.join("walk_frames_again");
    run(&seq_again, &[]);
    for (a, b) in seq_frames.iter().zip(files_in(&seq_again)) {
        assert_eq!(
            std::fs::read(a).ok(),
            std::fs::read(&b).ok(),
            "{}",
            a.display()
        );
    }
}

/// The CPU picture against Bevy's render of the same frame (lavapipe in CI): mean difference at
/// most 1/255 per channel, and within 4/255 everywhere more than 1.5 px from an edge.
#[test]
fn the_cpu_picture_matches_the_canvas() {
    let size = UVec2::new(320, 240);
    for name in EXAMPLES {
        let path = example(name);
        let file = read_document(&path).expect("example");
        let settings = DocumentSettings {
            page_size: Vec2::from_array(file.page_size),
            page_color: Color::WHITE,
            ..default()
        };
        // The cut-out character's image parts: the same pixels for the canvas and the CPU.
        let (images, problems) =
            inbetween::images::read_file_images(&file, &inbetween::images::document_folder(&path));
        assert!(problems.is_empty(), "{problems:?}");
        let mut source = DocumentFrames::new(&file, Color::WHITE, false)
            .expect("frames")
            .with_images(images.clone());
        source.fit_view(size.x, size.y);
        let scale = (settings.page_size / size.as_vec2()).max_element();
        for f in [0, file.frames / 3, file.frames - 1] {
            let sampled = source.sample(f64::from(f));
            let bevy = inbetween::export::render_records(
                &settings,
                &world_records(&sampled),
                &images,
                size,
            )
            .expect("rendered");
            let scene = source.scene_at(f64::from(f));
            let cpu = inbetween_export::render_frame(
                &scene,
                &inbetween_export::RenderOptions::new(size.x, size.y),
            )
            .expect("cpu");
            let _ = bevy.save(std::env::temp_dir().join(format!("inbetween-{name}-{f}-bevy.png")));
            let _ = image::RgbaImage::from_raw(size.x, size.y, cpu.as_bytes().to_vec()).map(|i| {
                i.save(std::env::temp_dir().join(format!("inbetween-{name}-{f}-cpu.png")))
            });
            let mut sum = [0u64; 3];
            let mut worst = 0u8;
            for y in 0..size.y {
                for x in 0..size.x {
                    let a = bevy.get_pixel(x, y).0;
                    let b = cpu.pixel(x, y).expect("in the frame");
                    let world = Vec2::new(
                        (x as f32 + 0.5 - size.x as f32 / 2.0) * scale,
                        (size.y as f32 / 2.0 - y as f32 - 0.5) * scale,
                    );
                    let near_edge = near_an_edge(&sampled, world, 1.5 * scale);
                    for c in 0..3 {
                        let d = a[c].abs_diff(b[c]);
                        sum[c] += u64::from(d);
                        if !near_edge {
                            worst = worst.max(d);
                        }
                    }
                }
            }
            let pixels = u64::from(size.x * size.y);
            for (c, total) in sum.iter().enumerate() {
                let mean = *total as f64 / pixels as f64;
                assert!(
                    mean <= 1.0,
                    "{name} frame {f}: channel {c} differs by {mean:.3} on average"
                );
            }
            assert!(
                worst <= 4,
                "{name} frame {f}: {worst}/255 away from any edge"
            );
        }
    }
}

/// What one cut-out character costs Bevy's 2D pass (lavapipe in CI): Pip's frame drawn by the
/// canvas's own pipeline, its draw calls counted as the pass walks its batches. Each part is a
/// mesh of its own, so each is a draw call: one per part, not one per atlas page (issue 22's
/// target, which needs a character's parts in one mesh).
#[test]
fn a_batched_character_from_one_atlas_is_one_draw_call_and_the_same_picture() {
    // Pip as a game gets it: packed into one atlas page.
    let loose = example("cutout/pip");
    let file = read_document(&loose).expect("Pip");
    let (images, problems) =
        inbetween::images::read_file_images(&file, &inbetween::images::document_folder(&loose));
    assert!(problems.is_empty(), "{problems:?}");
    let dir = fresh_dir("batched");
    let package = inbetween::export::package::write_game_package(&file, &images, "pip", &dir)
        .expect("package");
    let file = read_document(&package.document).expect("packed Pip");
    let (images, problems) = inbetween::images::read_file_images(&file, &dir);
    assert!(problems.is_empty(), "{problems:?}");
    let settings = DocumentSettings {
        page_size: Vec2::from_array(file.page_size),
        page_color: Color::WHITE,
        ..default()
    };
    let mut frames = DocumentFrames::new(&file, Color::WHITE, false)
        .expect("frames")
        .with_images(images.clone());
    // Two frames of the walk: the arm passes behind the body between them (a draw-order key).
    for frame in [0.0, 8.0] {
        let records = world_records(&frames.sample(frame));
        assert!(
            records
                .iter()
                .all(|r| r.images.iter().all(|i| i.region.is_some()))
        );
        let render = |drawn| {
            inbetween::export::render_records_counting_draws(
                &settings,
                &records,
                &images,
                UVec2::new(320, 240),
                drawn,
            )
            .expect("rendered")
        };
        let (separate, separate_draws) = render(inbetween::export::Drawn::Separately);
        let (batched, batched_draws) = render(inbetween::export::Drawn::Batched);
        let parts = records.len();
        println!(
            "Pip at frame {frame}: {parts} parts, {separate_draws} draw calls a mesh a part, \
             {batched_draws} batched"
        );
        assert!(
            batched.pixels().any(|p| p.0 != [255; 4]),
            "the character is drawn"
        );
        assert_eq!(separate_draws, parts, "a mesh a part: one draw call a part");
        assert_eq!(
            batched_draws, 1,
            "batched from one atlas page: one draw call"
        );
        // The same picture: the batch lays the parts in the order the separate meshes sort in,
        // with the same texel filter and tint.
        let worst = separate
            .pixels()
            .zip(batched.pixels())
            .flat_map(|(a, b)| (0..4).map(move |c| a.0[c].abs_diff(b.0[c])))
            .max()
            .unwrap_or(0);
        let differing = separate
            .pixels()
            .zip(batched.pixels())
            .filter(|(a, b)| a != b)
            .count();
        println!("  worst channel difference {worst}, {differing} pixels differ");
        assert!(
            worst <= 2,
            "batched and separate differ by {worst} at frame {frame}"
        );
    }
}

/// The sampled shapes for Bevy: each at its world transform (exactly, no nudge), with no parents
/// and its own id. Shapes at the same world z (two_link_arm's hand and target) draw by id on the
/// canvas and in export alike, so the comparison covers ties.
fn world_records(sampled: &[inbetween::export::frames::SampledShape]) -> Vec<ShapeRecord> {
    sampled
        .iter()
        .map(|s| {
            let mut record = ShapeData {
                id: ShapeId(s.id),
                name: s.name.clone(),
                transform: s.world,
                shape: s.shape.clone(),
                fill: Color::srgba(s.fill[0], s.fill[1], s.fill[2], s.fill[3]),
            }
            .to_record();
            // The image it shows now, as its only one.
            record.images = s
                .image
                .iter()
                .map(|path| inbetween_scene::schema::ImageRecord {
                    name: "shown".into(),
                    path: path.clone(),
                    hash: String::new(),
                    region: s.image_region,
                })
                .collect();
            record
        })
        .collect()
}

fn near_an_edge(
    sampled: &[inbetween::export::frames::SampledShape],
    p: Vec2,
    distance: f32,
) -> bool {
    sampled.iter().any(|s| {
        // Outside the outline's bounds, inflated by the distance, no edge is that near.
        let (lo, hi) = s.outline.iter().fold(
            (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        if p.cmplt(lo - distance).any() || p.cmpgt(hi + distance).any() {
            return false;
        }
        let n = s.outline.len();
        (0..n).any(|i| {
            let (a, b) = (s.outline[i], s.outline[(i + 1) % n]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared().max(f32::MIN_POSITIVE))
                .clamp(0.0, 1.0);
            (a + (b - a) * t).distance(p) <= distance
        })
    })
}

#[test]
fn bad_exports_are_refused_by_name_and_leave_no_file() {
    let dir = fresh_dir("export-bad");
    let doc = example("bouncing_ball");
    let broken = dir.join("broken.inb.ron");
    std::fs::write(&broken, "(format: 1, fps: 24,").expect("write");
    let gif = dir.join("x.gif");
    let cases: Vec<(Vec<String>, &str, Option<&str>)> = vec![
        (
            vec!["-o".into(), "/no/such/folder/x.gif".into()],
            "/no/such/folder",
            None,
        ),
        (
            vec![
                "-o".into(),
                s(&gif).into(),
                "--frames".into(),
                "10..5".into(),
            ],
            "empty",
            None,
        ),
        (
            vec![
                "-o".into(),
                s(&gif).into(),
                "--frames".into(),
                "10..=5".into(),
            ],
            "before the first",
            None,
        ),
        (
            vec![
                "-o".into(),
                s(&gif).into(),
                "--frames".into(),
                "0..=500".into(),
            ],
            "0..=23",
            None,
        ),
        (
            vec!["-o".into(), s(&gif).into(), "--size".into(), "0x100".into()],
            "0x100",
            None,
        ),
        (
            vec![
                "-o".into(),
                s(&gif).into(),
                "--size".into(),
                "8193x100".into(),
            ],
            "8193x100",
            None,
        ),
        (
            vec!["-o".into(), s(&dir.join("x.tiff")).into()],
            "unknown output format `tiff`",
            None,
        ),
        (
            vec!["-o".into(), s(&gif).into(), "--format".into(), "bmp".into()],
            "unknown output format `bmp`",
            None,
        ),
        (
            vec!["-o".into(), s(&dir.join("x.mp4")).into()],
            "ffmpeg",
            Some(""),
        ),
    ];
    for (extra, message, path_env) in cases {
        let mut args = vec!["export", s(&doc)];
        args.extend(extra.iter().map(String::as_str));
        args.push("--quiet");
        let (code, err) = inbetween(&args, path_env);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err}");
    }
    let (code, err) = inbetween(&["export", s(&broken), "-o", s(&gif), "--quiet"], None);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("broken.inb.ron"), "{err}");
    assert_eq!(
        files_in(&dir),
        vec![broken],
        "no output, no temporary file left"
    );
}

/// Video through a stand-in `ffmpeg` put first on PATH: it records its arguments and counts the
/// bytes piped to it. Every frame arrives as raw RGBA of the export's size, the arguments name
/// the size, rate and a temporary output beside the destination, and a failing ffmpeg leaves
/// no file and says why.
#[cfg(unix)]
#[test]
fn video_export_pipes_every_frame_to_the_ffmpeg_on_path() {
    use std::os::unix::fs::PermissionsExt;
    let dir = fresh_dir("export-video");
    let bin = dir.join("bin");
    let out = dir.join("out");
    std::fs::create_dir_all(&bin).expect("bin folder");
    std::fs::create_dir_all(&out).expect("out folder");
    let args_log = dir.join("args.txt");
    let bytes_log = dir.join("bytes.txt");
    let fake = |exit: u8| {
        let script = format!(
            "#!/bin/sh\nprintf '%s\\n' \"$@\" > '{args}'\nwc -c | tr -d ' ' > '{bytes}'\n\
             for a; do last=\"$a\"; done\n\
             if [ {exit} -ne 0 ]; then echo 'fake ffmpeg: Unknown encoder libx264' >&2; exit {exit}; fi\n\
             printf 'a video' > \"$last\"\n",
            args = args_log.display(),
            bytes = bytes_log.display(),
        );
        let path = bin.join("ffmpeg");
        std::fs::write(&path, script).expect("script");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    };
    let path_env = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let doc = example("walk_cycle");
    let file = read_document(&doc).expect("example");
    let (w, h) = (
        (file.page_size[0] * 0.25).round() as u64,
        (file.page_size[1] * 0.25).round() as u64,
    );
    let video = out.join("walk.mp4");
    let export = |fps: &str| {
        inbetween(
            &[
                "export",
                s(&doc),
                "-o",
                s(&video),
                "--scale",
                "0.25",
                "--fps",
                fps,
                "--quiet",
            ],
            Some(&path_env),
        )
    };

    fake(0);
    let (code, err) = export("12");
    assert_eq!(code, Some(0), "{err}");
    // 12 fps over the document's frames at its own rate: (frames - 1) * 12 / fps + 1 frames.
    let frames = u64::from(file.frames - 1) * 12 / u64::from(file.fps) + 1;
    let piped: u64 = std::fs::read_to_string(&bytes_log)
        .expect("the fake ffmpeg ran")
        .trim()
        .parse()
        .expect("a byte count");
    assert_eq!(piped, frames * w * h * 4, "{frames} frames of {w}x{h} RGBA");
    let args: Vec<String> = std::fs::read_to_string(&args_log)
        .expect("arguments")
        .lines()
        .map(str::to_owned)
        .collect();
    let after = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map(String::as_str)
    };
    assert_eq!(after("-s"), Some(format!("{w}x{h}").as_str()), "{args:?}");
    assert_eq!(after("-framerate"), Some("12"), "{args:?}");
    assert_eq!(after("-pix_fmt"), Some("rgba"), "{args:?}");
    assert_eq!(after("-i"), Some("pipe:0"), "{args:?}");
    assert_eq!(after("-c:v"), Some("libx264"), "{args:?}");
    let target = PathBuf::from(args.last().expect("an output argument"));
    assert_eq!(
        target.parent(),
        Some(out.as_path()),
        "written beside the destination"
    );
    assert_ne!(target, video, "into a temporary file first");
    assert_eq!(std::fs::read(&video).expect("the video"), b"a video");
    assert_eq!(
        files_in(&out),
        vec![video.clone()],
        "no temporary file left"
    );

    // A failing ffmpeg: exit 1, its message, and the earlier video untouched.
    fake(1);
    let (code, err) = export("24");
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("ffmpeg") && err.contains("Unknown encoder"),
        "{err}"
    );
    assert_eq!(std::fs::read(&video).expect("kept"), b"a video");
    assert_eq!(files_in(&out), vec![video.clone()], "no partial file");
    std::fs::remove_file(&video).expect("remove");
    let (code, err) = export("24");
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(files_in(&out), Vec::<PathBuf>::new(), "no output file");
}

#[test]
fn bake_writes_every_shape_at_every_frame() {
    let dir = fresh_dir("bake");
    let doc = example("two_link_arm");
    let file = read_document(&doc).expect("example");
    let json_path = dir.join("arm.json");
    let (code, err) = inbetween(
        &["bake", s(&doc), "--format", "json", "-o", s(&json_path)],
        None,
    );
    assert_eq!(code, Some(0), "{err}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json_path).expect("json")).expect("JSON");
    let frames = json["frames"].as_array().expect("frames");
    assert_eq!(frames.len() as u32, file.frames);
    let mut source = DocumentFrames::new(&file, Color::WHITE, false).expect("frames");
    let f = file.frames / 2;
    let want = source.sample(f64::from(f));
    let got = frames[f as usize]["shapes"].as_array().expect("shapes");
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g["id"].as_u64(), Some(w.id));
        let x = g["x"].as_f64().expect("x") as f32;
        assert!(
            (x - w.translation.x).abs() < 1e-3,
            "{x} vs {}",
            w.translation.x
        );
    }
    let csv_path = dir.join("arm.csv");
    let (code, err) = inbetween(
        &[
            "bake",
            s(&doc),
            "--format",
            "csv",
            "--frames",
            "0..2",
            "-o",
            s(&csv_path),
        ],
        None,
    );
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&csv_path).expect("csv");
    assert_eq!(text.lines().count(), 1 + 2 * file.shapes.len(), "{text}");
    assert!(
        text.starts_with("frame,time,id,name,x,y,z,rotation"),
        "{text}"
    );

    // The cut-out character: which image each part shows, at the frames its swaps are keyed.
    let pip = example("cutout/pip");
    let json_path = dir.join("pip.json");
    let (code, err) = inbetween(
        &["bake", s(&pip), "--format", "json", "-o", s(&json_path)],
        None,
    );
    assert_eq!(code, Some(0), "{err}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json_path).expect("json")).expect("JSON");
    let shown = |frame: usize, name: &str| {
        json["frames"][frame]["shapes"]
            .as_array()
            .expect("shapes")
            .iter()
            .find(|s| s["name"] == name)
            .map(|s| s["image"].clone())
    };
    assert_eq!(shown(0, "eye"), Some("art/eye_open.png".into()));
    assert_eq!(
        shown(19, "eye"),
        Some("art/eye_closed.png".into()),
        "the blink"
    );
    assert_eq!(shown(8, "mouth"), Some("art/mouth_open.png".into()));
    assert_eq!(
        shown(0, "ground"),
        Some(serde_json::Value::Null),
        "a flat shape shows no image"
    );
}

/// File > Export… (Ctrl+E): the export runs on its own thread while the editor keeps drawing,
/// the progress advances, and Cancel leaves no file.
#[test]
fn the_export_dialog_exports_in_the_background_and_cancels_cleanly() {
    let dir = fresh_dir("export-dialog");
    let prefs = fresh_dir("export-dialog-prefs").join("export.ron");
    let mut editor = dialog_session(&prefs, &example("walk_cycle"));
    assert!(editor.app.world().resource::<ExportTask>().dialog_open);
    let steps = std::sync::Arc::new(ExportSteps::default());
    editor.app.world_mut().resource_mut::<ExportTask>().steps = Some(steps.clone());
    let out = dir.join("walk.apng");
    let choose = |editor: &mut Editor, scale: f32| {
        let mut panels = editor.app.world_mut().resource_mut::<Panels>();
        let c = &mut panels.export.choices;
        c.format = inbetween::export::job::ExportFormat::Apng;
        c.path = out.display().to_string();
        c.scale = scale;
    };
    let click = |editor: &mut Editor, rect: Option<bevy_egui::egui::Rect>| {
        let r = rect.expect("the button is drawn");
        editor.click(Vec2::new(r.center().x, r.center().y));
    };
    choose(&mut editor, 1.0);
    editor.frames(2);
    let export = editor
        .app
        .world()
        .resource::<Panels>()
        .export
        .buttons
        .export;
    click(&mut editor, export);
    editor.frames(1);
    assert!(
        editor
            .app
            .world()
            .resource::<ExportTask>()
            .progress()
            .is_some()
    );
    // The export renders a frame, then waits for a step: the dialog sees each frame land.
    let mut seen = Vec::new();
    while editor
        .app
        .world()
        .resource::<ExportTask>()
        .progress()
        .is_some()
    {
        steps.until_waiting();
        editor.frames(1);
        if let Some((done, _)) = editor.app.world().resource::<ExportTask>().progress() {
            seen.push(done);
        }
        steps.allow(1);
    }
    let task = editor.app.world().resource::<ExportTask>();
    assert_eq!(
        task.outcome,
        Some(ExportOutcome::Written(vec![out.clone()]))
    );
    assert!(
        seen.windows(2).any(|w| w[1] > w[0]),
        "progress advanced while frames were drawn: {seen:?}"
    );
    assert!(out.is_file());
    std::fs::remove_file(&out).expect("remove");

    // A large export, cancelled at once.
    choose(&mut editor, 8.0);
    editor.frames(2);
    let export = editor
        .app
        .world()
        .resource::<Panels>()
        .export
        .buttons
        .export;
    click(&mut editor, export);
    // No step is given: the export cannot end before Cancel.
    editor.frames(1);
    assert!(
        editor
            .app
            .world()
            .resource::<ExportTask>()
            .progress()
            .is_some()
    );
    let cancel = editor
        .app
        .world()
        .resource::<Panels>()
        .export
        .buttons
        .cancel;
    click(&mut editor, cancel);
    finish(&mut editor);
    let task = editor.app.world().resource::<ExportTask>();
    assert_eq!(task.outcome, Some(ExportOutcome::Cancelled));
    assert_eq!(files_in(&dir), Vec::<PathBuf>::new(), "nothing left behind");
}

/// Runs frames until the editor has collected the export's outcome (its thread has ended: it
/// was cancelled, or given every step).
fn finish(editor: &mut Editor) {
    while editor
        .app
        .world()
        .resource::<ExportTask>()
        .progress()
        .is_some()
    {
        std::thread::yield_now();
        editor.frames(1);
    }
}

/// A new editor session whose export choices live in `prefs`, with `document` open and File >
/// Export opened by its shortcut.
fn dialog_session(prefs: &Path, document: &Path) -> Editor {
    let mut editor = Editor::new();
    editor
        .app
        .world_mut()
        .resource_mut::<ExportTask>()
        .prefs_file = Some(prefs.to_path_buf());
    inbetween::document_session::open_document(editor.app.world_mut(), document).expect("opens");
    editor.frames(2);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyE);
    editor.frames(2);
    editor
}

fn dialog_choices(editor: &Editor) -> ExportChoices {
    editor
        .app
        .world()
        .resource::<Panels>()
        .export
        .choices
        .clone()
}

/// The dialog's choices outlive the session: what was exported with is what the next session's
/// dialog shows (the path only for the document it was chosen for), and a corrupt file gives
/// the defaults.
#[test]
fn the_export_dialog_remembers_its_choices_across_sessions() {
    let dir = fresh_dir("export-remember");
    let prefs = dir.join("config").join("export.ron");
    let walk = example("walk_cycle");
    let out = dir.join("walk_frames");
    let mut editor = dialog_session(&prefs, &walk);
    let defaults = dialog_choices(&editor);
    assert_eq!(
        defaults.format,
        ExportChoices::default().format,
        "no file yet"
    );
    let chosen = ExportChoices {
        format: inbetween::export::job::ExportFormat::PngSequence,
        whole: false,
        first: 2,
        last: 5,
        by_pixels: true,
        width: 64,
        height: 48,
        scale: 0.5,
        background: BackgroundChoice::Colour,
        colour: [0.25, 0.5, 0.75],
        path: out.display().to_string(),
        loops: 3,
    };
    editor
        .app
        .world_mut()
        .resource_mut::<Panels>()
        .export
        .choices = chosen.clone();
    editor.frames(2);
    let export = editor
        .app
        .world()
        .resource::<Panels>()
        .export
        .buttons
        .export;
    let r = export.expect("the Export button is drawn");
    editor.click(Vec2::new(r.center().x, r.center().y));
    for _ in 0..2000 {
        editor.frames(1);
        if editor
            .app
            .world()
            .resource::<ExportTask>()
            .progress()
            .is_none()
        {
            break;
        }
    }
    assert_eq!(
        editor.app.world().resource::<ExportTask>().outcome,
        Some(ExportOutcome::Written(vec![out.clone()]))
    );
    assert_eq!(files_in(&out).len(), 4, "frames 2 to 5");
    // What the dialog exported with: egui's colour button rounds the colour a little.
    let exported = dialog_choices(&editor);
    for (a, b) in exported.colour.iter().zip(chosen.colour) {
        assert!((a - b).abs() < 1e-4, "{:?}", exported.colour);
    }
    let chosen = ExportChoices {
        colour: exported.colour,
        ..chosen
    };
    assert_eq!(exported, chosen);
    drop(editor);

    // The next session, the same document: every choice is back.
    let editor = dialog_session(&prefs, &walk);
    assert_eq!(dialog_choices(&editor), chosen);
    drop(editor);

    // Another document: the choices, with a path beside that document.
    let ball = example("bouncing_ball");
    let editor = dialog_session(&prefs, &ball);
    let got = dialog_choices(&editor);
    assert_eq!(
        got.path,
        ExportChoices::default_path(chosen.format, Some(&ball))
    );
    assert_eq!(
        ExportChoices {
            path: chosen.path.clone(),
            ..got
        },
        chosen
    );
    drop(editor);

    // A corrupt file: the defaults, no panic.
    std::fs::write(&prefs, "(format: \"png\", scale: ").expect("write");
    let editor = dialog_session(&prefs, &walk);
    let got = dialog_choices(&editor);
    assert_eq!(
        got,
        ExportChoices {
            path: got.path.clone(),
            // All frames: the last is the document's.
            last: got.last,
            ..ExportChoices::default()
        }
    );
    assert!(got.whole);
    assert_eq!(
        got.path,
        ExportChoices::default_path(ExportChoices::default().format, Some(&walk))
    );
}

/// `inbetween export FILE --format game -o DIR`: the document and one atlas; the packed document
/// draws exactly as the loose one (every image clamped to its region), byte for byte.
#[test]
fn a_game_package_packs_the_images_into_one_atlas_and_draws_the_same() {
    let dir = fresh_dir("package");
    let pip = example("cutout/pip");
    let out = dir.join("game");
    let (code, err) = inbetween(
        &["export", s(&pip), "--format", "game", "-o", s(&out), "-q"],
        None,
    );
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        files_in(&out),
        vec![out.join("pip.atlas.png"), out.join("pip.inb.ron")],
        "one document, one atlas"
    );
    let packed = read_document(&out.join("pip.inb.ron")).expect("the package's document");
    let images: Vec<_> = packed.shapes.iter().flat_map(|s| &s.images).collect();
    assert!(images.len() >= 10);
    assert!(
        images
            .iter()
            .all(|i| i.path == "pip.atlas.png" && i.region.is_some()),
        "every image points into the atlas"
    );
    let original = read_document(&pip).expect("example");
    let frame_bytes = |file: &inbetween_scene::SceneFile, folder: &Path| {
        let (images, problems) = inbetween::images::read_file_images(file, folder);
        assert!(problems.is_empty(), "{problems:?}");
        let mut frames = DocumentFrames::new(file, Color::WHITE, false)
            .expect("frames")
            .with_images(images);
        frames.fit_view(280, 210);
        [0.0, 8.0, 19.0]
            .map(|f| {
                inbetween_export::render_frame(
                    &frames.scene_at(f),
                    &inbetween_export::RenderOptions::new(280, 210),
                )
                .expect("renders")
                .as_bytes()
                .to_vec()
            })
            .to_vec()
    };
    let loose = frame_bytes(&original, pip.parent().expect("a folder"));
    assert_eq!(
        frame_bytes(&packed, &out),
        loose,
        "the same pixels from the atlas"
    );
    // A document with no image parts has nothing to pack.
    let (code, err) = inbetween(
        &[
            "export",
            s(&example("walk_cycle")),
            "--format",
            "game",
            "-o",
            s(&dir.join("none")),
            "-q",
        ],
        None,
    );
    assert_eq!(code, Some(1));
    assert!(err.contains("no image parts"), "{err}");
}

#[test]
fn every_clip_exports_on_its_own_a_sheet_tags_each_and_bake_lists_clips_and_events() {
    let dir = fresh_dir("clips-export");
    let pip = example("cutout/pip");
    let small = ["--size", "140x105", "-q"];
    // A PNG sequence a clip: a folder each, with the clip's frames.
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).expect("a folder");
    let mut args = vec!["export", s(&pip), "-o", s(&frames)];
    args.extend(small);
    let (code, err) = inbetween(&args, None);
    assert_eq!(code, Some(0), "{err}");
    for (clip, count) in [("walk", 24), ("idle", 48), ("wave", 24)] {
        assert_eq!(files_in(&frames.join(clip)).len(), count, "{clip}");
    }
    // One clip asked for: one file, named as given.
    let wave = dir.join("wave.gif");
    let mut args = vec!["export", s(&pip), "--clip", "wave", "-o", s(&wave)];
    args.extend(small);
    assert_eq!(inbetween(&args, None).0, Some(0));
    assert!(wave.is_file());
    let (code, err) = inbetween(&["export", s(&pip), "--clip", "run", "-o", s(&wave)], None);
    assert_eq!(code, Some(1));
    assert!(err.contains("\"walk\", \"idle\", \"wave\""), "{err}");
    // A sheet holds every clip, a frame tag each.
    let sheet = dir.join("pip");
    let mut args = vec!["export", s(&pip), "--format", "sheet", "-o", s(&sheet)];
    args.extend(small);
    assert_eq!(inbetween(&args, None).0, Some(0));
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("pip.json")).expect("the sheet's JSON"),
    )
    .expect("JSON");
    let tags: Vec<(String, u64, u64)> = json["meta"]["frameTags"]
        .as_array()
        .expect("tags")
        .iter()
        .map(|t| {
            let n = |k: &str| t[k].as_u64().unwrap_or(u64::MAX);
            (
                t["name"].as_str().unwrap_or("").to_owned(),
                n("from"),
                n("to"),
            )
        })
        .collect();
    assert_eq!(
        tags,
        [
            ("walk".to_owned(), 0, 23),
            ("idle".to_owned(), 24, 71),
            ("wave".to_owned(), 72, 95)
        ]
    );
    assert_eq!(json["frames"].as_array().map(Vec::len), Some(96));
    // Bake: the clips, and the events each frame fires with their payloads.
    let baked = dir.join("wave.json");
    let (code, err) = inbetween(&["bake", s(&pip), "--clip", "wave", "-o", s(&baked)], None);
    assert_eq!(code, Some(0), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&baked).expect("baked")).expect("JSON");
    assert_eq!(json["clip"], "wave");
    assert_eq!(json["clips"][1]["name"], "idle");
    assert_eq!(json["clips"][1]["frames"], 48);
    let fired: Vec<u64> = json["frames"]
        .as_array()
        .expect("frames")
        .iter()
        .filter(|f| f["events"].as_array().is_some_and(|e| !e.is_empty()))
        .filter_map(|f| f["frame"].as_u64())
        .collect();
    assert_eq!(fired, [6, 18]);
    let baked = dir.join("walk.json");
    assert_eq!(
        inbetween(&["bake", s(&pip), "-o", s(&baked)], None).0,
        Some(0)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&baked).expect("baked")).expect("JSON");
    let step = &json["frames"][12]["events"][0];
    assert_eq!(
        (step["name"].as_str(), step["string"].as_str()),
        (Some("footstep"), Some("back"))
    );
    assert_eq!(step["float"], 1.0, "the name's default payload");
}
