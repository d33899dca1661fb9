//! A game character: the bundled cut-out Pip stands idle, walks while an arrow key is held
//! (cross-fading between the two by the document's mixes), waves with its front arm on Space
//! (a layer over whatever the body does), and prints its footsteps.
//!
//! `cargo run -p inbetween_scene --example character`
//!
//! Everything it knows of Pip is the document: its clips (`walk`, `idle`, `wave`), their mixes
//! and the `footstep` events on the walk's contact frames, all made in the editor.

use bevy::prelude::*;
use inbetween_scene::prelude::*;

/// Pixels a second Pip walks.
const SPEED: f32 = 90.0;

fn main() {
    App::new()
        .add_plugins((
            DefaultPlugins.set(AssetPlugin {
                // Run through cargo, assets are read from this crate's folder; the documents
                // live in the repository's.
                file_path: "../../assets".to_owned(),
                ..default()
            }),
            InbetweenPlugins,
        ))
        .add_systems(Startup, setup)
        .add_systems(Update, (walk, wave))
        .add_observer(footstep)
        .run();
}

/// Marks the character the keys drive.
#[derive(Component)]
struct Pip;

fn setup(mut commands: Commands, assets: Res<AssetServer>) {
    commands.spawn(Camera2d);
    commands.spawn((
        Pip,
        InbetweenSceneRoot(assets.load("examples/cutout/pip.inb.ron")),
        ClipPlayer::playing("idle"),
    ));
}

/// Holding Left or Right walks that way; letting go stands idle. `play` cross-fades by the
/// document's mix for the pair.
fn walk(
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time>,
    mut pips: Query<(&mut ClipPlayer, &mut Transform), With<Pip>>,
) {
    let direction = match (
        keys.pressed(KeyCode::ArrowLeft),
        keys.pressed(KeyCode::ArrowRight),
    ) {
        (true, false) => -1.0,
        (false, true) => 1.0,
        _ => 0.0,
    };
    for (mut player, mut transform) in &mut pips {
        let walking = player.current(0) == Some("walk");
        if direction != 0.0 && !walking {
            player.play("walk");
        } else if direction == 0.0 && walking {
            player.play("idle");
        }
        if direction != 0.0 {
            transform.scale.x = direction;
            transform.translation.x += direction * SPEED * time.delta_secs();
        }
    }
}

/// Space waves the front arm: a layer that only moves the arm, over the walk or the idle.
fn wave(keys: Res<ButtonInput<KeyCode>>, mut pips: Query<&mut ClipPlayer, With<Pip>>) {
    for mut player in &mut pips {
        if keys.just_pressed(KeyCode::Space) {
            player
                .layer(1)
                .play("wave")
                .set_mask(["front upper arm", "front forearm"]);
        }
        if keys.just_released(KeyCode::Space) {
            player.layer(1).stop(0.25);
        }
    }
}

/// The walk's events, as a game would play a sound.
fn footstep(event: On<ClipEvent>) {
    if event.name == "footstep" {
        println!(
            "footstep ({} foot, volume {})",
            event.payload.string, event.payload.float
        );
    }
}
