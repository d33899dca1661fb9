//! The `inbetween` command line: open the editor, or take a screenshot of it.

use std::path::PathBuf;
use std::process::ExitCode;

use bevy::prelude::*;
use bevy::window::WindowResolution;
use clap::Parser;
use inbetween::EditorPlugin;
use inbetween::capture::{CapturePlugin, CaptureRequest, CaptureTarget};

/// Inbetween: a 2D keyframe animation editor.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    /// Open the editor, render until the window is fully drawn, save it to this PNG and exit.
    #[arg(long, value_name = "OUT.png")]
    screenshot: Option<PathBuf>,
    /// Window size in logical pixels, as WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800", value_parser = parse_size)]
    size: (u32, u32),
    /// Start with a few example shapes on the page (until documents can be opened).
    #[arg(long)]
    demo: bool,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once('x')
        .ok_or("expected WIDTHxHEIGHT, e.g. 1280x800")?;
    let w: u32 = w.trim().parse().map_err(|e| format!("width: {e}"))?;
    let h: u32 = h.trim().parse().map_err(|e| format!("height: {e}"))?;
    if !(200..=8192).contains(&w) || !(200..=8192).contains(&h) {
        return Err("width and height must be between 200 and 8192".into());
    }
    Ok((w, h))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: "Inbetween".into(),
            resolution: WindowResolution::new(cli.size.0, cli.size.1),
            ..default()
        }),
        ..default()
    }))
    .add_plugins((EditorPlugin, CapturePlugin));
    if cli.demo {
        app.add_systems(Startup, inbetween::document::spawn_demo_shapes);
    }
    if let Some(path) = cli.screenshot {
        app.insert_resource(CaptureRequest::new(
            CaptureTarget::PrimaryWindow,
            Some(path),
            true,
        ));
    }
    match app.run() {
        AppExit::Success => ExitCode::SUCCESS,
        AppExit::Error(_) => ExitCode::FAILURE,
    }
}
