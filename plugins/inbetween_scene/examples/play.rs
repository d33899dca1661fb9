//! Plays a bundled Inbetween animation in a window.
//!
//! `cargo run -p inbetween_scene --example play [ASSET]`, where ASSET is a path under the
//! repository's `assets/` folder (default `examples/bouncing_ball.inb.ron`). Edit and save the
//! file while it runs: the scene reloads (a broken save is logged and the last good version
//! stays).
//!
//! The asset folder is the repository's `assets/` (`../../assets` from this crate, which is
//! where Bevy looks when run through cargo: relative to `CARGO_MANIFEST_DIR`).
//!
//! Keyframe tracks are sampled here by a small stand-in system (linear and step keys only)
//! until `inbetween_keyframes` provides the playback clock and sampling.

use bevy::prelude::*;
use inbetween_scene::prelude::*;
use inbetween_scene::{Interpolation, Key, RotationAngle, SceneInfo, ShapeTracks, TrackRecord};
use inbetween_shapes::{Fill, Shape};

fn main() {
    let asset = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/bouncing_ball.inb.ron".to_owned());
    App::new()
        .add_plugins((
            DefaultPlugins.set(AssetPlugin {
                file_path: "../../assets".to_owned(),
                ..default()
            }),
            InbetweenPlugins,
        ))
        .add_systems(
            Startup,
            move |mut commands: Commands, assets: Res<AssetServer>| {
                commands.spawn(Camera2d);
                commands.spawn(InbetweenSceneRoot(assets.load(asset.clone())));
            },
        )
        .add_systems(Update, play_tracks)
        .run();
}

/// Frame `t` of a track: the value of the key before it, moved towards the next one.
fn sample<T: Copy>(keys: &[Key<T>], t: f32, lerp: impl Fn(T, T, f32) -> T) -> Option<T> {
    let first = keys.first()?;
    let i = keys.partition_point(|k| k.frame <= t);
    if i == 0 {
        return Some(first.value);
    }
    let a = &keys[i - 1];
    let Some(b) = keys.get(i) else {
        return Some(a.value);
    };
    let s = match a.out {
        Interpolation::Step => 0.0,
        _ => (t - a.frame) / (b.frame - a.frame),
    };
    Some(lerp(a.value, b.value, s))
}

fn lerp2(a: [f32; 2], b: [f32; 2], s: f32) -> [f32; 2] {
    Vec2::from(a).lerp(Vec2::from(b), s).to_array()
}

fn play_tracks(
    time: Res<Time>,
    roots: Query<&SceneInfo>,
    mut shapes: Query<(
        &ShapeTracks,
        &mut Transform,
        &mut RotationAngle,
        &mut Shape,
        &mut Fill,
    )>,
) {
    let Some(info) = roots.iter().next() else {
        return;
    };
    let t = (time.elapsed_secs() * info.fps) % info.frames.max(1) as f32;
    for (tracks, mut transform, mut angle, mut shape, mut fill) in &mut shapes {
        for track in &tracks.0 {
            match track {
                TrackRecord::Translation { keys, .. } => {
                    if let Some([x, y]) = sample(keys, t, lerp2) {
                        transform.translation.x = x;
                        transform.translation.y = y;
                    }
                }
                TrackRecord::Rotation { keys, .. } => {
                    if let Some(a) = sample(keys, t, |a, b, s| a + (b - a) * s) {
                        angle.0 = a;
                        transform.rotation = Quat::from_rotation_z(a);
                    }
                }
                TrackRecord::Scale { keys, .. } => {
                    if let Some([x, y]) = sample(keys, t, lerp2) {
                        transform.scale = Vec3::new(x, y, 1.0);
                    }
                }
                TrackRecord::Vertices { keys, .. } => {
                    if let Some(v) = sample(keys, t, |a, b, s| {
                        std::array::from_fn(|i| lerp2(a[i], b[i], s))
                    }) {
                        *shape = Shape::Quad {
                            vertices: v.map(Vec2::from),
                        };
                    }
                }
                TrackRecord::Fill { keys, .. } => {
                    if let Some(c) = sample(keys, t, |a, b, s| {
                        std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s)
                    }) {
                        fill.0 = Color::srgba(c[0], c[1], c[2], c[3]);
                    }
                }
            }
        }
    }
}
