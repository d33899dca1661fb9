//! Image parts: dropping PNG files on the canvas makes parts of their pixel size, the document
//! keeps their paths relative and their hashes, export samples their pixels, and a missing or
//! hostile image opens as a placeholder with a message, never a panic.

use std::path::{Path, PathBuf};

use bevy::prelude::*;
use bevy::window::FileDragAndDrop;
use inbetween::document_session::{document_file, open_document, save_document};
use inbetween::export::frames::DocumentFrames;
use inbetween::images::ImageLibrary;
use inbetween_export::{RenderOptions, render_frame};
use inbetween_scene::PartImages;
use inbetween_shapes::{Fill, PartTexture, Shape, ShapeId};

use crate::harness::*;

/// Writes a `width` x `height` PNG whose texel (x, y) is `colour(x, y)`.
fn write_png(path: &Path, width: u32, height: u32, colour: impl Fn(u32, u32) -> [u8; 4]) {
    let image = image::RgbaImage::from_fn(width, height, |x, y| image::Rgba(colour(x, y)));
    image.save(path).expect("a PNG written");
}

/// Four texels: red, green on top; blue, white below.
fn quadrants(x: u32, y: u32) -> [u8; 4] {
    match (x < 2, y < 1) {
        (true, true) => [255, 0, 0, 255],
        (false, true) => [0, 255, 0, 255],
        (true, false) => [0, 0, 255, 255],
        (false, false) => [255, 255, 255, 255],
    }
}

fn drop_files(editor: &mut Editor, paths: &[PathBuf]) {
    let window = editor.window();
    for path in paths {
        editor.send(FileDragAndDrop::DroppedFile {
            window,
            path_buf: path.clone(),
        });
    }
    editor.frames(2);
}

fn parts(editor: &mut Editor) -> Vec<(ShapeId, PartImages, Shape)> {
    let world = editor.app.world_mut();
    let mut q = world.query::<(&ShapeId, &PartImages, &Shape)>();
    let mut out: Vec<_> = q
        .iter(world)
        .filter(|(_, images, _)| !images.0.is_empty())
        .map(|(id, images, shape)| (*id, images.clone(), shape.clone()))
        .collect();
    out.sort_by_key(|(id, ..)| id.0);
    out
}

#[test]
fn dropped_images_become_parts_that_save_relative_and_export_their_pixels() {
    let dir = fresh_dir("images");
    std::fs::create_dir_all(dir.join("art")).expect("art folder");
    let head = dir.join("art/head.png");
    let hand = dir.join("art/hand.png");
    write_png(&head, 4, 2, quadrants);
    write_png(&hand, 3, 5, |_, _| [10, 200, 30, 255]);
    let mut editor = Editor::new();
    drop_files(&mut editor, &[head.clone(), hand.clone()]);

    let parts_now = parts(&mut editor);
    assert_eq!(
        parts_now.len(),
        2,
        "one part per dropped image ({:?})",
        editor.file_error()
    );
    let (head_id, head_images, head_shape) = &parts_now[0];
    assert_eq!(head_images.0[0].name, "head");
    assert_eq!(Path::new(&head_images.0[0].path), head.as_path());
    assert_eq!(head_images.0[0].hash.len(), 64, "a BLAKE3 hash is kept");
    // The image's pixel size, pivot at its centre.
    assert_eq!(head_shape.local_bounds().size(), Vec2::new(4.0, 2.0));
    assert_eq!(head_shape.local_bounds().center(), Vec2::ZERO);
    assert_eq!(parts_now[1].2.local_bounds().size(), Vec2::new(3.0, 5.0));
    let world = editor.app.world();
    let entity = editor.entity(*head_id);
    assert_eq!(
        world
            .get::<Fill>(entity)
            .map(|f| f.0.to_srgba().to_f32_array()),
        Some([1.0; 4]),
        "untinted"
    );
    assert!(
        world.get::<PartTexture>(entity).is_some(),
        "the canvas draws the image"
    );
    assert_eq!(
        editor.selection(),
        vec![parts_now[0].0, parts_now[1].0],
        "the new parts are selected"
    );

    // Saved: the paths relative to the document, the hashes kept; reopened: the same parts.
    let doc = dir.join("anim/walk.inb.ron");
    std::fs::create_dir_all(doc.parent().expect("a folder")).expect("anim folder");
    save_document(editor.app.world_mut(), &doc).expect("saved");
    let text = std::fs::read_to_string(&doc).expect("the file");
    assert!(text.contains("path: \"../art/head.png\""), "{text}");
    assert!(text.contains(&head_images.0[0].hash));
    let mut reopened = Editor::new();
    open_document(reopened.app.world_mut(), &doc).expect("opens");
    reopened.frames(2);
    let again = parts(&mut reopened);
    assert_eq!(again.len(), 2);
    assert_eq!(Path::new(&again[0].1.0[0].path), head.as_path());
    assert!(reopened.file_error().is_none(), "no problem reported");

    // Export samples the image: a 4 x 2 render of a 4 x 2 page over the head part alone.
    let mut file = document_file(reopened.app.world_mut());
    file.shapes.retain(|s| s.id == again[0].0.0);
    file.page_size = [4.0, 2.0];
    let images = reopened.app.world().resource::<ImageLibrary>().pixels();
    let mut frames = DocumentFrames::new(&file, Color::WHITE, false)
        .expect("frames")
        .with_images(images);
    let frame = render_frame(&frames.scene_at(0.0), &RenderOptions::new(4, 2)).expect("renders");
    for y in 0..2 {
        for x in 0..4 {
            assert_eq!(
                frame.pixel(x, y),
                Some(quadrants(x, y)),
                "exported pixel ({x}, {y}) is the image's"
            );
        }
    }

    // One undo takes the whole import away.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert!(parts(&mut editor).is_empty());
}

#[test]
fn a_missing_or_hostile_image_opens_as_a_placeholder_with_a_message_and_saves_unchanged() {
    let dir = fresh_dir("bad-images");
    std::fs::write(dir.join("corrupt.png"), b"\x89PNG\r\n\x1a\nnot really").expect("written");
    // A PNG header claiming 20000 x 20000: refused before anything is decoded.
    let mut bomb = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bomb, 1, 1);
        encoder.set_color(png::ColorType::Rgba);
        let mut writer = encoder.write_header().expect("header");
        writer.write_image_data(&[0; 4]).expect("data");
    }
    // Patch the IHDR's width and height (bytes 16..24) and its CRC (bytes 29..33).
    bomb[16..20].copy_from_slice(&20_000u32.to_be_bytes());
    bomb[20..24].copy_from_slice(&20_000u32.to_be_bytes());
    let crc = crc32(&bomb[12..29]);
    bomb[29..33].copy_from_slice(&crc.to_be_bytes());
    std::fs::write(dir.join("bomb.png"), &bomb).expect("written");
    let quad = |id: u64, path: &str| {
        format!(
            "(id: {id}, name: \"p{id}\", parent: None, joint: None, transform: (translation: (0.0, 0.0), z: 1.0, rotation: 0.0, scale: (1.0, 1.0)), geometry: Quad(vertices: ((-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0))), fill: (1.0, 1.0, 1.0, 1.0), images: [(name: \"x\", path: \"{path}\")])"
        )
    };
    let text = format!(
        "(format: 2, page_size: (100.0, 100.0), fps: 24, frames: 24, shapes: [{}, {}, {}])",
        quad(1, "gone.png"),
        quad(2, "corrupt.png"),
        quad(3, "bomb.png")
    );
    let doc = dir.join("parts.inb.ron");
    std::fs::write(&doc, &text).expect("written");
    let mut editor = Editor::new();
    open_document(editor.app.world_mut(), &doc).expect("a document with bad images still opens");
    editor.frames(2);
    let error = editor.file_error().expect("a message");
    for name in ["gone.png", "corrupt.png", "bomb.png", "16384"] {
        assert!(error.contains(name), "the message names {name}: {error}");
    }
    // Every part shows the placeholder, on the canvas and in export.
    let found = parts(&mut editor);
    assert_eq!(found.len(), 3);
    for (id, ..) in &found {
        assert!(
            editor
                .app
                .world()
                .get::<PartTexture>(editor.entity(*id))
                .is_some()
        );
    }
    let pixels = editor.app.world().resource::<ImageLibrary>().pixels();
    let placeholder = inbetween::images::placeholder();
    assert_eq!(pixels.len(), 3);
    assert!(pixels.values().all(|p| **p == placeholder));
    // Saving keeps the references as they were.
    let copy = dir.join("copy.inb.ron");
    save_document(editor.app.world_mut(), &copy).expect("saved");
    let saved = std::fs::read_to_string(&copy).expect("read");
    for name in ["\"gone.png\"", "\"corrupt.png\"", "\"bomb.png\""] {
        assert!(saved.contains(name), "{saved}");
    }
}

/// CRC-32 (ISO 3309, the PNG chunk checksum), bit by bit.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A layered PSD as Photoshop writes one (8-bit RGB, raw channels), built here byte by byte:
/// `layers` bottom to top, each `(name, left, top, width, height, rgba, hidden)`, and a group
/// around the ones whose name starts with `"arm/"` (written as Photoshop does: a bounding
/// divider below its layers, the folder record above).
fn psd_file(
    width: u32,
    height: u32,
    layers: &[(&str, u32, u32, u32, u32, [u8; 4], bool)],
) -> Vec<u8> {
    struct Record {
        name: String,
        rect: [u32; 4],
        colour: [u8; 4],
        hidden: bool,
        divider: Option<i32>,
    }
    let mut records = Vec::new();
    let mut in_group = false;
    for &(name, left, top, w, h, colour, hidden) in layers {
        let grouped = name.starts_with("arm/");
        if grouped && !in_group {
            records.push(Record {
                name: "</Layer group>".into(),
                rect: [0; 4],
                colour: [0; 4],
                hidden: false,
                divider: Some(3),
            });
        }
        if !grouped && in_group {
            records.push(Record {
                name: "arm".into(),
                rect: [0; 4],
                colour: [0; 4],
                hidden: false,
                divider: Some(1),
            });
        }
        in_group = grouped;
        records.push(Record {
            name: name.trim_start_matches("arm/").into(),
            rect: [top, left, top + h, left + w],
            colour,
            hidden,
            divider: None,
        });
    }
    if in_group {
        records.push(Record {
            name: "arm".into(),
            rect: [0; 4],
            colour: [0; 4],
            hidden: false,
            divider: Some(1),
        });
    }
    let be32 = |v: u32| v.to_be_bytes();
    let mut info = Vec::new();
    info.extend((records.len() as i16).to_be_bytes());
    let mut channels = Vec::new();
    for r in &records {
        let [top, left, bottom, right] = r.rect;
        let pixels = ((bottom - top) * (right - left)) as usize;
        for v in r.rect {
            info.extend(be32(v));
        }
        info.extend(4u16.to_be_bytes());
        for (id, c) in [(0i16, 0usize), (1, 1), (2, 2), (-1, 3)] {
            info.extend(id.to_be_bytes());
            info.extend(be32(2 + pixels as u32));
            channels.extend(0u16.to_be_bytes());
            channels.extend(std::iter::repeat_n(r.colour[c], pixels));
        }
        info.extend(b"8BIMnorm");
        info.extend([255, 0, if r.hidden { 0x0a } else { 0x08 }, 0]);
        let mut extra = Vec::new();
        extra.extend(be32(0));
        extra.extend(be32(0));
        let mut name = vec![r.name.len() as u8];
        name.extend(r.name.as_bytes());
        while name.len() % 4 != 0 {
            name.push(0);
        }
        extra.extend(name);
        if let Some(kind) = r.divider {
            extra.extend(b"8BIMlsct");
            extra.extend(be32(4));
            extra.extend(kind.to_be_bytes());
        }
        info.extend(be32(extra.len() as u32));
        info.extend(extra);
    }
    info.extend(channels);
    if info.len() % 2 == 1 {
        info.push(0);
    }
    let mut section = Vec::new();
    section.extend(be32(info.len() as u32));
    section.extend(info);
    section.extend(be32(0));
    let mut out = b"8BPS".to_vec();
    out.extend(1u16.to_be_bytes());
    out.extend([0; 6]);
    out.extend(3u16.to_be_bytes());
    out.extend(be32(height));
    out.extend(be32(width));
    out.extend(8u16.to_be_bytes());
    out.extend(3u16.to_be_bytes());
    out.extend(be32(0));
    out.extend(be32(0));
    out.extend(be32(section.len() as u32));
    out.extend(section);
    out.extend(0u16.to_be_bytes());
    out.extend(std::iter::repeat_n(255u8, (width * height * 3) as usize));
    out
}

#[test]
fn a_psd_becomes_a_part_per_layer_in_place_stacked_and_grouped() {
    let dir = fresh_dir("psd");
    let psd = dir.join("hero.psd");
    std::fs::write(
        &psd,
        psd_file(
            10,
            8,
            &[
                ("body", 1, 1, 4, 4, [255, 0, 0, 255], false),
                ("arm/ghost", 6, 5, 2, 2, [0, 0, 255, 255], true),
                ("arm/hand", 5, 2, 2, 2, [0, 255, 0, 255], false),
            ],
        ),
    )
    .expect("written");
    let mut editor = Editor::new();
    // A shape already there: the layers come in above it.
    let below = editor.draw_rectangle(Vec2::new(-40.0, -40.0), Vec2::new(40.0, 40.0));
    let window = editor.window();
    editor.send(FileDragAndDrop::DroppedFile {
        window,
        path_buf: psd.clone(),
    });
    editor.frames(2);
    let error = editor.file_error();
    assert!(error.is_none(), "{error:?}");
    let shapes = editor.shapes();
    let by_name = |name: &str| {
        shapes
            .iter()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("a part named {name}"))
            .clone()
    };
    let (body, hand, ghost, arm) = (
        by_name("body"),
        by_name("hand"),
        by_name("ghost"),
        by_name("arm"),
    );
    // In place: the 10 x 8 canvas centred on the page, a pixel a unit, y up.
    editor.frames(1);
    let centre = |s: &inbetween::document::ShapeData| editor.global(s.id).translation();
    assert_eq!(centre(&body).truncate(), Vec2::new(-2.0, 1.0));
    assert_eq!(centre(&hand).truncate(), Vec2::new(1.0, 1.0));
    assert_eq!(body.shape.local_bounds().size(), Vec2::new(4.0, 4.0));
    // The group is the layers' parent; the layers stack as in the file.
    assert_eq!(editor.parent_of(hand.id), Some(arm.id));
    assert_eq!(editor.parent_of(ghost.id), Some(arm.id));
    assert_eq!(editor.parent_of(body.id), None);
    let z = |s: &inbetween::document::ShapeData| centre(s).z;
    assert!(
        z(&body) < z(&ghost) && z(&ghost) < z(&hand),
        "stacked bottom to top"
    );
    assert!(
        z(&body) > editor.global(below.id).translation().z,
        "above the shapes already there"
    );
    // The hidden layer is a part that starts hidden: opacity 0.
    let opacity = |id| {
        editor
            .app
            .world()
            .get::<inbetween_shapes::Opacity>(editor.entity(id))
            .map_or(1.0, |o| o.0)
    };
    assert_eq!(opacity(ghost.id), 0.0);
    assert_eq!(opacity(hand.id), 1.0);
    // Each layer cropped to its pixels, beside the PSD.
    let hand_png = image::open(dir.join("hero/hand.png"))
        .expect("the layer's PNG")
        .into_rgba8();
    assert_eq!(hand_png.dimensions(), (2, 2));
    assert_eq!(hand_png.get_pixel(0, 0).0, [0, 255, 0, 255]);
    // A damaged PSD is a message naming it.
    let bad = dir.join("bad.psd");
    std::fs::write(&bad, b"8BPS\x00\x01garbage").expect("written");
    editor
        .app
        .world_mut()
        .write_message(inbetween::actions::EditorAction::ImportPsdFrom(bad));
    editor.frames(1);
    let error = editor.file_error().expect("a message");
    assert!(error.contains("bad.psd"), "{error}");
}

#[test]
fn an_image_changed_on_disk_is_read_again_and_named() {
    let dir = fresh_dir("changed");
    let head = dir.join("head.png");
    write_png(&head, 2, 2, |_, _| [255, 0, 0, 255]);
    let mut editor = Editor::new();
    drop_files(&mut editor, std::slice::from_ref(&head));
    let doc = dir.join("doc.inb.ron");
    save_document(editor.app.world_mut(), &doc).expect("saved");
    let old_hash = parts(&mut editor)[0].1.0[0].hash.clone();
    // Painted over in another program while the editor is in the background (another size, so
    // the change shows in the file's size whatever the clock's resolution).
    write_png(&head, 3, 2, |_, _| [0, 0, 255, 255]);
    let window = editor.window();
    editor.send(bevy::window::WindowFocused {
        window,
        focused: true,
    });
    editor.frames(2);
    let flow = |editor: &Editor| editor.file_error().unwrap_or_default();
    assert!(
        flow(&editor).contains("changed on disk"),
        "{}",
        flow(&editor)
    );
    let pixels = editor.app.world().resource::<ImageLibrary>().pixels();
    let now = &pixels[&head.to_string_lossy().into_owned()];
    assert_eq!((now.width(), now.as_bytes()[2]), (3, 255), "the new pixels");
    // A save records the file's hash as it is now.
    save_document(editor.app.world_mut(), &doc).expect("saved");
    let text = std::fs::read_to_string(&doc).expect("read");
    assert!(!text.contains(&old_hash), "{text}");
    // Changed again while the document is closed: opening it says so.
    write_png(&head, 4, 2, |_, _| [0, 255, 0, 255]);
    let mut reopened = Editor::new();
    open_document(reopened.app.world_mut(), &doc).expect("opens");
    reopened.frames(2);
    assert!(
        flow(&reopened).contains("has changed since the document was saved"),
        "{}",
        flow(&reopened)
    );
}
