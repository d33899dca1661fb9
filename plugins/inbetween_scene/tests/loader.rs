//! The asset loader in an App: good files spawn, bad files send `AssetLoadFailedEvent` and the
//! app keeps running, hot reload re-spawns and a broken save keeps the last good version.

#[path = "../../inbetween_format/tests/format/common.rs"]
mod common;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bevy::asset::{AssetLoadFailedEvent, AssetMetaCheck, AssetPlugin, LoadState};
use bevy::prelude::*;
use inbetween_scene::*;
use inbetween_shapes::ShapeId;

#[derive(Resource, Default)]
struct Failures(Vec<String>);

fn record_failures(
    mut events: MessageReader<AssetLoadFailedEvent<InbetweenScene>>,
    mut out: ResMut<Failures>,
) {
    for e in events.read() {
        out.0.push(format!("{}: {}", e.path, e.error));
    }
}

struct TempAssets(PathBuf);

impl TempAssets {
    fn new(name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("inbetween-scene-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        TempAssets(dir)
    }
    fn write(&self, file: &str, text: &str) {
        std::fs::write(self.0.join(file), text).expect("write asset");
    }
}

impl Drop for TempAssets {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

fn app(dir: &TempAssets) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin {
            file_path: dir.0.display().to_string(),
            meta_check: AssetMetaCheck::Never,
            watch_for_changes_override: Some(false),
            ..default()
        },
        InbetweenScenePlugin,
    ))
    .init_resource::<Failures>()
    .add_systems(Update, record_failures);
    app
}

/// Updates until `done` or a timeout.
fn run_until(app: &mut App, what: &str, mut done: impl FnMut(&mut App) -> bool) {
    let start = Instant::now();
    while !done(app) {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "timed out waiting for {what}"
        );
        app.update();
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn shape_ids(app: &mut App) -> Vec<u64> {
    let mut q = app.world_mut().query::<&ShapeId>();
    let mut ids: Vec<u64> = q.iter(app.world()).map(|s| s.0).collect();
    ids.sort_unstable();
    ids
}

#[test]
fn a_bad_file_sends_the_failed_event_and_the_app_keeps_running() {
    let dir = TempAssets::new("bad");
    dir.write(
        "bad.inb.ron",
        "(format: 1, page_size: (1.0, 1.0), fps: 24, frames: 1, shapes: [(id: 1, parent: Some(1)",
    );
    dir.write(
        "cycle.inb.ron",
        &to_ron_string(&SceneFile {
            shapes: vec![ShapeRecord {
                id: 1,
                parent: Some(1),
                ..ShapeRecord::default()
            }],
            ..SceneFile::default()
        }),
    );
    let mut app = app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let bad: Handle<InbetweenScene> = server.load("bad.inb.ron");
    let cycle: Handle<InbetweenScene> = server.load("cycle.inb.ron");
    app.world_mut().spawn(InbetweenSceneRoot(bad.clone()));
    run_until(&mut app, "two failures", |app| {
        app.world().resource::<Failures>().0.len() >= 2
    });
    let failures = app.world().resource::<Failures>().0.join("\n");
    assert!(
        failures.contains("bad.inb.ron") && failures.contains("line 1"),
        "{failures}"
    );
    assert!(
        failures.contains("cycle.inb.ron") && failures.contains("cycle"),
        "{failures}"
    );
    assert!(matches!(server.load_state(&bad), LoadState::Failed(_)));
    assert!(matches!(server.load_state(&cycle), LoadState::Failed(_)));
    // Still running, and still loading other files.
    dir.write("good.inb.ron", &to_ron_string(&common::sample()));
    let good: Handle<InbetweenScene> = server.load("good.inb.ron");
    app.world_mut().spawn(InbetweenSceneRoot(good));
    run_until(&mut app, "the good scene", |app| {
        shape_ids(app) == vec![1, 2, 3, 7]
    });
}

#[test]
fn hot_reload_respawns_and_a_broken_save_keeps_the_last_good_version() {
    let dir = TempAssets::new("reload");
    let first = common::sample();
    dir.write("scene.inb.ron", &to_ron_string(&first));
    let mut app = app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let handle: Handle<InbetweenScene> = server.load("scene.inb.ron");
    let root = app
        .world_mut()
        .spawn(InbetweenSceneRoot(handle.clone()))
        .id();
    run_until(&mut app, "first spawn", |app| {
        shape_ids(app) == vec![1, 2, 3, 7]
    });
    assert_eq!(
        collect_scene(app.world_mut(), &CollectSettings::like(&first).below(root)),
        first
    );

    // A broken save: the failed event, the asset and the entities unchanged.
    dir.write(
        "scene.inb.ron",
        "(format: 1, page_size: (1.0, 1.0), fps: 0, frames: 1, shapes: [])",
    );
    server.reload("scene.inb.ron");
    run_until(&mut app, "the failed reload", |app| {
        !app.world().resource::<Failures>().0.is_empty()
    });
    for _ in 0..5 {
        app.update();
    }
    let failures = app.world().resource::<Failures>().0.join("\n");
    assert!(
        failures.contains("fps = 0: must be a whole number from 1 to 240"),
        "{failures}"
    );
    let assets = app.world().resource::<Assets<InbetweenScene>>();
    assert_eq!(
        assets.get(&handle).map(|s| &s.0),
        Some(&first),
        "the last good version stays"
    );
    assert_eq!(shape_ids(&mut app), vec![1, 2, 3, 7]);

    // A good save: re-spawned with the new content, old entities gone.
    let mut second = first.clone();
    second.shapes.retain(|s| s.id != 3 && s.id != 7);
    second.tracks.retain(|t| t.shape() < 3);
    second.ik.clear();
    second.shapes[0].name = "renamed".into();
    dir.write("scene.inb.ron", &to_ron_string(&second));
    server.reload("scene.inb.ron");
    run_until(&mut app, "the re-spawn", |app| shape_ids(app) == vec![1, 2]);
    assert_eq!(
        collect_scene(app.world_mut(), &CollectSettings::like(&second).below(root)),
        second
    );
    let mut chains = app.world_mut().query::<&inbetween_ik::IkChain>();
    assert_eq!(
        chains.iter(app.world()).count(),
        0,
        "the old chain was despawned"
    );
}

/// A 2 x 1 RGBA8 PNG, red then blue, put together chunk by chunk (a stored zlib block, so no
/// encoder is needed here).
fn two_texel_png() -> Vec<u8> {
    // One row: filter type 0, then the two texels.
    let raw = [0u8, 255, 0, 0, 255, 0, 0, 255, 255];
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let chunk = |out: &mut Vec<u8>, kind: &[u8], data: &[u8]| {
        out.extend((data.len() as u32).to_be_bytes());
        let start = out.len();
        out.extend(kind);
        out.extend(data);
        let crc = crc32(&out[start..]);
        out.extend(crc.to_be_bytes());
    };
    let mut ihdr = Vec::new();
    ihdr.extend(2u32.to_be_bytes());
    ihdr.extend(1u32.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    chunk(&mut out, b"IHDR", &ihdr);
    chunk(&mut out, b"IDAT", &stored_zlib(&raw));
    chunk(&mut out, b"IEND", &[]);
    out
}

/// `data` as a zlib stream of one stored (uncompressed) block (RFC 1950 and 1951).
fn stored_zlib(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0x78, 0x01, 0x01];
    let len = data.len() as u16;
    out.extend(len.to_le_bytes());
    out.extend((!len).to_le_bytes());
    out.extend(data);
    let (mut a, mut b) = (1u32, 0u32);
    for &d in data {
        a = (a + d as u32) % 65521;
        b = (b + a) % 65521;
    }
    out.extend(((b << 16) | a).to_be_bytes());
    out
}

/// CRC-32 as PNG chunks use it (ISO 3309), bit by bit.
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

#[test]
fn image_parts_load_their_images_as_dependencies_and_refuse_paths_outside_the_assets() {
    let dir = TempAssets::new("images");
    std::fs::create_dir_all(dir.0.join("hero/art")).expect("art folder");
    std::fs::write(dir.0.join("hero/art/head.png"), two_texel_png()).expect("png");
    let part = |id: u64, path: &str| ShapeRecord {
        id,
        geometry: Geometry::Quad {
            vertices: [[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]],
        },
        fill: [1.0; 4],
        images: vec![ImageRecord {
            name: "head".into(),
            path: path.into(),
            hash: String::new(),
            region: None,
        }],
        ..ShapeRecord::default()
    };
    let file = SceneFile {
        shapes: vec![part(1, "art/head.png"), part(2, "../../etc/passwd")],
        ..SceneFile::default()
    };
    dir.write("hero/hero.inb.ron", &to_ron_string(&file));
    let mut app = app(&dir);
    // What a game's renderer registers: the Image asset and its loader (PNG only here).
    app.add_plugins(bevy::image::ImagePlugin::default())
        .register_asset_loader(bevy::image::ImageLoader::new(
            bevy::image::CompressedImageFormats::empty(),
        ));
    let server = app.world().resource::<AssetServer>().clone();
    let scene: Handle<InbetweenScene> = server.load("hero/hero.inb.ron");
    app.world_mut().spawn(InbetweenSceneRoot(scene.clone()));
    run_until(&mut app, "the scene and its image", |app| {
        server.is_loaded_with_dependencies(&scene) && shape_ids(app) == vec![1, 2]
    });
    let mut q = app
        .world_mut()
        .query::<(&ShapeId, Option<&inbetween_shapes::PartTextures>)>();
    let textures: Vec<(u64, Option<Handle<Image>>)> = q
        .iter(app.world())
        .map(|(id, t)| {
            (
                id.0,
                t.and_then(|t| t.0.first().cloned().flatten().map(|t| t.image)),
            )
        })
        .collect();
    let head = textures
        .iter()
        .find(|(id, _)| *id == 1)
        .and_then(|(_, t)| t.clone())
        .expect("the part inside the assets shows its image");
    let image = app
        .world()
        .resource::<Assets<Image>>()
        .get(&head)
        .expect("loaded");
    assert_eq!(image.size(), UVec2::new(2, 1));
    assert!(
        textures.iter().any(|(id, t)| *id == 2 && t.is_none()),
        "the part whose path leaves the assets folder draws flat"
    );
}
