//! The `inbetween` command line: open the editor (optionally on a file), take a screenshot of it,
//! check document files, export frames or bake them to numbers.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use bevy::prelude::*;
use bevy::window::WindowResolution;
use clap::{Args, Parser, Subcommand};
use inbetween::EditorPlugin;
use inbetween::actions::EditorAction;
use inbetween::capture::{CapturePlugin, CaptureRequest, CaptureTarget};
use inbetween::document_session::Autosave;

/// Inbetween: a 2D keyframe animation editor.
#[derive(Parser, Debug)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    open: OpenArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate document files: print every problem, exit non-zero if any file has one.
    Check {
        /// The `*.inb.ron` files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Export frames: a PNG per frame, GIF, APNG, a sprite sheet with JSON, or video (ffmpeg).
    Export(inbetween::export::cli::ExportArgs),
    /// Every shape's world transform, outline and fill per frame, as JSON or CSV.
    Bake(inbetween::export::cli::BakeArgs),
}

#[derive(Args, Debug)]
struct OpenArgs {
    /// The document to open (`*.inb.ron`; one: `inbetween check` takes many).
    #[arg(value_name = "FILE")]
    file: Vec<PathBuf>,
    /// Render until the window is fully drawn, save it to this PNG and exit.
    #[arg(long, value_name = "OUT.png")]
    screenshot: Option<PathBuf>,
    /// Window size in logical pixels, as WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800", value_parser = parse_size)]
    size: (u32, u32),
    /// Start with a few example shapes on the page.
    #[arg(long, conflicts_with = "file")]
    demo: bool,
    /// Seconds between autosaves of unsaved work (0 turns autosave off).
    #[arg(long, default_value_t = 30)]
    autosave_seconds: u64,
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

fn check(files: &[PathBuf]) -> ExitCode {
    let mut bad = 0;
    for file in files {
        // Each line already starts with the path (`path:line:column: ...` or `path: ...`).
        let problems = inbetween_scene::check_file(file);
        if problems.is_empty() {
            println!("{}: ok", file.display());
        } else {
            bad += 1;
            for p in problems {
                println!("{p}");
            }
        }
    }
    if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match &cli.command {
        Some(Command::Check { files }) => return check(files),
        Some(Command::Export(args)) => return inbetween::export::cli::run_export(args),
        Some(Command::Bake(args)) => return inbetween::export::cli::run_bake(args),
        None => {}
    }
    let args = cli.open;
    if args.file.len() > 1 {
        eprintln!(
            "inbetween opens one document at a time ({} were given); to validate several, run \
             `inbetween check FILE...`",
            args.file.len()
        );
        return ExitCode::from(2);
    }
    let mut app = App::new();
    app.add_plugins(
        DefaultPlugins
            .set(inbetween::no_asset_watching())
            .set(WindowPlugin {
                primary_window: Some(Window {
                    title: "Inbetween".into(),
                    resolution: WindowResolution::new(args.size.0, args.size.1),
                    ..default()
                }),
                // The editor asks about unsaved changes before it closes.
                close_when_requested: false,
                ..default()
            }),
    )
    .insert_resource(if args.autosave_seconds == 0 {
        Autosave::in_folder(None, Duration::MAX)
    } else {
        Autosave::default().every(Duration::from_secs(args.autosave_seconds))
    })
    .insert_resource(inbetween::redraw::update_mode())
    .add_plugins((EditorPlugin, CapturePlugin))
    // The tool box's colour is remembered between runs.
    .insert_resource(inbetween::tools::prefs::ToolPrefsFile::in_config_folder());
    if args.demo {
        app.add_systems(Startup, inbetween::document::spawn_demo_shapes);
    }
    if let Some(file) = args.file.into_iter().next() {
        app.world_mut().write_message(EditorAction::OpenPath(file));
    }
    if let Some(path) = args.screenshot {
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
