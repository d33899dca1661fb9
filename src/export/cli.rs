//! `inbetween export` and `inbetween bake`: the command lines, parsed into an [`ExportRequest`]
//! or a bake, run with a progress bar on stderr.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use bevy::prelude::*;
use clap::Args;
use inbetween_export::{Background, Looping};
use inbetween_scene::SceneFile;

use super::bake::{BakeFormat, bake};
use super::frames::DocumentFrames;
use super::job::{ExportFormat, ExportRequest, JobError, OutputSize};
use crate::document_session::read_document;

/// `inbetween export FILE -o OUT`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// The document (`*.inb.ron`).
    pub file: PathBuf,
    /// The output: a folder (a PNG per frame), `.gif`, `.apng`, `.mp4`, `.webm`, or the sheet's
    /// name with `--format sheet`.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// png (a folder of PNGs), gif, apng, sheet, mp4 or webm; default: from OUT. `game`: the
    /// document and one atlas of its images in the folder OUT, for a game.
    #[arg(long)]
    pub format: Option<String>,
    /// Document frames A..B (B excluded) or A..=B; default: the whole document.
    #[arg(long, value_name = "A..B")]
    pub frames: Option<String>,
    /// Output frames per second; default: the document's.
    #[arg(long)]
    pub fps: Option<u32>,
    /// Frame size in pixels, WxH (the page fitted inside).
    #[arg(long, value_name = "WxH", conflicts_with = "scale")]
    pub size: Option<String>,
    /// Frame size as a multiple of the page's size in world units (default 1).
    #[arg(long)]
    pub scale: Option<f32>,
    /// transparent, or a colour #RRGGBB; default: the page colour.
    #[arg(long)]
    pub background: Option<String>,
    /// How many times a GIF or APNG plays (0: forever, the default).
    #[arg(long = "loop", value_name = "N", default_value_t = 0)]
    pub looping: u16,
    /// Threads that rasterise frames (default: every core but one, left to the encoder); the
    /// output is the same bytes.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// The clip to export; default: every clip of the document, one output each (`OUT-CLIP.gif`,
    /// or a folder `OUT/CLIP` of PNGs), and a sprite sheet holds them all, a frame tag each.
    #[arg(long, value_name = "NAME")]
    pub clip: Option<String>,
}

/// `inbetween bake FILE --format json|csv`.
#[derive(Args, Debug)]
pub struct BakeArgs {
    /// The document (`*.inb.ron`).
    pub file: PathBuf,
    /// json or csv.
    #[arg(long, default_value = "json")]
    pub format: String,
    /// Document frames A..B (B excluded) or A..=B; default: the whole document.
    #[arg(long, value_name = "A..B")]
    pub frames: Option<String>,
    /// Write here instead of standard output.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// The clip to bake (default: the first); the JSON lists every clip either way.
    #[arg(long, value_name = "NAME")]
    pub clip: Option<String>,
}

/// The document with clip `name` first, or a message naming the clips there are.
pub fn with_clip(file: SceneFile, name: Option<&str>) -> Result<SceneFile, String> {
    let Some(name) = name else {
        return Ok(file);
    };
    file.showing(name).ok_or_else(|| {
        let names: Vec<String> = file
            .clip_views()
            .iter()
            .map(|c| format!("{:?}", c.name))
            .collect();
        format!(
            "--clip {name:?}: the document's clips are {}",
            names.join(", ")
        )
    })
}

/// Parses `A..B` (B excluded) or `A..=B` into first and last frames.
pub fn parse_frames(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--frames {text}: expected A..B or A..=B with whole frame numbers");
    let (a, b, inclusive) = if let Some((a, b)) = text.split_once("..=") {
        (a, b, true)
    } else if let Some((a, b)) = text.split_once("..") {
        (a, b, false)
    } else {
        return Err(bad());
    };
    let a: u32 = a.trim().parse().map_err(|_| bad())?;
    let b: u32 = b.trim().parse().map_err(|_| bad())?;
    if inclusive {
        Ok((a, b))
    } else if b <= a {
        Err(format!("--frames {text}: the range is empty"))
    } else {
        Ok((a, b - 1))
    }
}

fn parse_background(text: &str) -> Result<Background, String> {
    if text.eq_ignore_ascii_case("transparent") {
        return Ok(Background::Transparent);
    }
    if text.eq_ignore_ascii_case("page") {
        return Ok(Background::Page);
    }
    let hex = text.strip_prefix('#').unwrap_or(text);
    let bad = || format!("--background {text}: expected transparent, page or #RRGGBB");
    if hex.len() != 6 || !hex.is_ascii() {
        return Err(bad());
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
    let (r, g, b) = (byte(0)?, byte(2)?, byte(4)?);
    Ok(Background::Color([
        f32::from(r) / 255.0,
        f32::from(g) / 255.0,
        f32::from(b) / 255.0,
        1.0,
    ]))
}

fn parse_pixels(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--size {text}: expected WIDTHxHEIGHT, e.g. 512x512");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

impl ExportArgs {
    /// The request these arguments make.
    pub fn request(&self) -> Result<ExportRequest, String> {
        let format = match &self.format {
            Some(name) => ExportFormat::from_name(name)
                .ok_or_else(|| JobError::UnknownFormat(name.clone()).to_string())?,
            None if self.output.is_dir() => ExportFormat::PngSequence,
            None => ExportFormat::from_path(&self.output).map_err(|e| e.to_string())?,
        };
        let size = match (&self.size, self.scale) {
            (Some(s), _) => {
                let (w, h) = parse_pixels(s)?;
                OutputSize::Pixels(w, h)
            }
            (None, Some(s)) if s.is_finite() && s > 0.0 => OutputSize::Scale(s),
            (None, Some(s)) => return Err(format!("--scale {s}: must be a number above 0")),
            (None, None) => OutputSize::Scale(1.0),
        };
        Ok(ExportRequest {
            output: self.output.clone(),
            format,
            frames: self.frames.as_deref().map(parse_frames).transpose()?,
            fps: self.fps,
            size,
            background: self
                .background
                .as_deref()
                .map(parse_background)
                .transpose()?
                .unwrap_or_default(),
            looping: match self.looping {
                0 => Looping::Forever,
                n => Looping::Plays(n),
            },
            threads: match self.threads {
                Some(0) => return Err("--threads 0: give at least 1".into()),
                t => t,
            },
        })
    }
}

/// `--format game`: the document and one atlas of its images in the folder `-o` names.
fn run_game_package(args: &ExportArgs) -> ExitCode {
    let file = match read_document(&args.file) {
        Ok(f) => f,
        Err(e) => return fail(e),
    };
    let (images, problems) =
        crate::images::read_file_images(&file, &crate::images::document_folder(&args.file));
    if !problems.is_empty() {
        return fail(problems.join("\n"));
    }
    let name = args
        .file
        .file_name()
        .and_then(|n| n.to_str())
        .map(|n| n.strip_suffix(".inb.ron").unwrap_or(n).to_string())
        .unwrap_or_else(|| "document".into());
    match super::package::write_game_package(&file, &images, &name, &args.output) {
        Ok(package) => {
            if !args.quiet {
                println!(
                    "{} and {} ({} x {})",
                    package.document.display(),
                    package.atlas.display(),
                    package.size.x,
                    package.size.y
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(e),
    }
}

fn fail(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("inbetween: {message}");
    ExitCode::FAILURE
}

/// Runs `inbetween export`.
pub fn run_export(args: &ExportArgs) -> ExitCode {
    if args.format.as_deref() == Some("game") {
        return run_game_package(args);
    }
    let request = match args.request() {
        Ok(r) => r,
        Err(e) => return fail(e),
    };
    let read = read_document(&args.file).map_err(|e| e.to_string());
    let file = match read.and_then(|f| with_clip(f, args.clip.as_deref())) {
        Ok(f) => f,
        Err(e) => return fail(e),
    };
    let plan = match request.plan(&file) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(u64::from(plan.count))
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames  {per_sec}  {eta} left",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let page = Color::Srgba(Srgba::from_f32_array(file.page_color));
    let (images, problems) =
        crate::images::read_file_images(&file, &crate::images::document_folder(&args.file));
    for problem in problems {
        eprintln!("warning: {problem} (drawn as a checkerboard)");
    }
    let cancel = AtomicBool::new(false);
    let progress = |p: inbetween_export::Progress| {
        bar.set_length(u64::from(p.total));
        bar.set_position(u64::from(p.done));
    };
    // One clip asked for or held: one output. Several: a sheet of all, or an output each.
    let names: Vec<String> = file
        .clip_views()
        .iter()
        .map(|c| c.name.to_owned())
        .collect();
    let runs: Vec<(ExportRequest, SceneFile)> = if args.clip.is_some() || names.len() == 1 {
        vec![(request, file)]
    } else if request.format == ExportFormat::Sheet {
        let result = request.run_sheet_of_clips(&file, page, &images, &cancel, progress);
        bar.finish_and_clear();
        return report(args, &request, result.map_err(|e| e.to_string()));
    } else {
        names
            .iter()
            .filter_map(|n| Some((request.for_clip(n), file.showing(n)?)))
            .collect()
    };
    let mut code = ExitCode::SUCCESS;
    for (request, view) in &runs {
        let result = request.run(view, page, &images, &cancel, progress);
        code = report(args, request, result.map_err(|e| e.to_string()));
        if code != ExitCode::SUCCESS {
            break;
        }
    }
    bar.finish_and_clear();
    code
}

/// Prints what an export wrote (unless quiet), or fails with its error.
fn report(
    args: &ExportArgs,
    request: &ExportRequest,
    result: Result<super::job::ExportPlan, String>,
) -> ExitCode {
    match result {
        Ok(plan) => {
            if !args.quiet {
                let outputs: Vec<String> = request
                    .outputs()
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect();
                eprintln!(
                    "{} frames, {}x{} at {} fps -> {}",
                    plan.count,
                    plan.width,
                    plan.height,
                    plan.fps,
                    outputs.join(" + ")
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(e),
    }
}

/// Runs `inbetween bake`.
pub fn run_bake(args: &BakeArgs) -> ExitCode {
    let format = match args.format.to_ascii_lowercase().as_str() {
        "json" => BakeFormat::Json,
        "csv" => BakeFormat::Csv,
        other => return fail(format!("--format {other}: expected json or csv")),
    };
    let doc = match read_document(&args.file) {
        Ok(f) => f,
        Err(e) => return fail(e),
    };
    let clip = args.clip.clone().unwrap_or_else(|| doc.clip.name.clone());
    let file = match with_clip(doc.clone(), Some(&clip)) {
        Ok(f) => f,
        Err(e) => return fail(e),
    };
    let frames = file.frames.max(1);
    let (first, last) = match args.frames.as_deref().map(parse_frames).transpose() {
        Ok(r) => r.unwrap_or((0, frames - 1)),
        Err(e) => return fail(e),
    };
    if last < first || last >= frames {
        return fail(format!(
            "frames {first}..={last}: the document's frames are 0..={}",
            frames - 1
        ));
    }
    let mut source = match DocumentFrames::new(&file, Color::WHITE, false) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let written = match &args.output {
        None => {
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            bake(&mut source, &doc, &clip, (first, last), format, &mut out)
                .and_then(|()| std::io::Write::flush(&mut out))
                .map_err(|e| format!("cannot write the bake: {e}"))
        }
        Some(path) => write_atomically(path, |out| {
            bake(&mut source, &doc, &clip, (first, last), format, out)
        }),
    };
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(e),
    }
}

/// Writes `path` through a temporary file in its folder, renamed over it only when complete.
fn write_atomically(
    path: &std::path::Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), String> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let named = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
    let mut builder = tempfile::Builder::new();
    // The mode of a new file (0666 less the umask), not tempfile's 0600: the rename keeps it.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut temp = builder.tempfile_in(&folder).map_err(named)?;
    {
        let mut out = std::io::BufWriter::new(temp.as_file_mut());
        write(&mut out).map_err(named)?;
        std::io::Write::flush(&mut out).map_err(named)?;
    }
    temp.persist(path).map_err(|e| named(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges_exclusive_and_inclusive() {
        assert_eq!(parse_frames("0..24"), Ok((0, 23)));
        assert_eq!(parse_frames("5..=5"), Ok((5, 5)));
        assert!(parse_frames("5..5").is_err());
        assert!(parse_frames("9..2").is_err());
        assert!(parse_frames("a..b").is_err());
        assert!(parse_frames("12").is_err());
    }

    #[test]
    fn backgrounds() {
        assert_eq!(parse_background("transparent"), Ok(Background::Transparent));
        assert_eq!(
            parse_background("#ff0000"),
            Ok(Background::Color([1.0, 0.0, 0.0, 1.0]))
        );
        assert!(parse_background("#ff00").is_err());
        assert!(parse_background("#gg0000").is_err());
        assert!(parse_background("#ééé").is_err());
    }
}
