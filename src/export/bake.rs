//! `inbetween bake`: every shape's world transform, outline and fill at every frame, as JSON or
//! CSV, for scripts and other engines. The layouts are documented in the README.

use std::io::Write;

use serde::Serialize;

use super::frames::{DocumentFrames, SampledShape};

/// The text formats of a bake.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BakeFormat {
    /// One JSON object: `{ "fps", "clip", "clips": [{ "name", "frames", "loop" }], "frames":
    /// [{ "frame", "time", "events": [{ "name", "int", "float", "string" }], "shapes": [...] }] }`.
    Json,
    /// One row per shape per frame, with a header row.
    Csv,
}

#[derive(Serialize)]
struct BakedShape<'a> {
    id: u64,
    name: &'a str,
    x: f32,
    y: f32,
    z: f32,
    rotation: f32,
    scale: [f32; 2],
    vertices: Vec<[f32; 2]>,
    fill: [f32; 4],
    /// The image an image part shows (its path in the document); absent on a flat shape.
    #[serde(skip_serializing_if = "Option::is_none")]
    image: Option<&'a str>,
}

impl<'a> From<&'a SampledShape> for BakedShape<'a> {
    fn from(s: &'a SampledShape) -> Self {
        Self {
            id: s.id,
            name: &s.name,
            x: s.translation.x,
            y: s.translation.y,
            z: s.translation.z,
            rotation: s.rotation,
            scale: s.scale.to_array(),
            vertices: s.outline.iter().map(|p| p.to_array()).collect(),
            fill: s.fill,
            image: s.image.as_deref(),
        }
    }
}

#[derive(Serialize)]
struct BakedFrame<'a> {
    frame: u32,
    time: f64,
    /// The events playback fires on reaching this frame (the clip's keys on it).
    events: Vec<BakedEvent>,
    shapes: Vec<BakedShape<'a>>,
}

#[derive(Serialize)]
struct BakedEvent {
    name: String,
    int: i32,
    float: f32,
    string: String,
}

#[derive(Serialize)]
struct BakedClip<'a> {
    name: &'a str,
    frames: u32,
    #[serde(rename = "loop")]
    looping: bool,
}

/// Writes frames `first..=last` of `frames` (at the document's fps), which play clip `clip` of
/// `doc`, to `out` in `format`. The JSON names the clip and lists every clip of the document.
pub fn bake(
    frames: &mut DocumentFrames,
    doc: &inbetween_scene::SceneFile,
    clip: &str,
    (first, last): (u32, u32),
    format: BakeFormat,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let fps = doc.fps;
    let time = |f: u32| f64::from(f) / f64::from(fps.max(1));
    let views = doc.clip_views();
    let keys = views
        .iter()
        .find(|c| c.name == clip)
        .map_or(&[][..], |c| c.events);
    match format {
        BakeFormat::Json => {
            let clips: Vec<BakedClip> = views
                .iter()
                .map(|c| BakedClip {
                    name: c.name,
                    frames: c.frames,
                    looping: c.looping,
                })
                .collect();
            // Streamed a frame at a time: the whole bake of a long document need not fit in memory.
            write!(
                out,
                "{{\"fps\":{fps},\"clip\":{},\"clips\":{},\"frames\":[",
                serde_json::to_string(clip)?,
                serde_json::to_string(&clips)?
            )?;
            for f in first..=last {
                let shapes = frames.sample(f64::from(f));
                let events = keys
                    .iter()
                    .filter(|k| k.frame == f)
                    .map(|k| {
                        let p = doc.payload(k);
                        BakedEvent {
                            name: k.name.clone(),
                            int: p.int,
                            float: p.float,
                            string: p.string,
                        }
                    })
                    .collect();
                let frame = BakedFrame {
                    frame: f,
                    time: time(f),
                    events,
                    shapes: shapes.iter().map(BakedShape::from).collect(),
                };
                if f > first {
                    out.write_all(b",")?;
                }
                out.write_all(b"\n")?;
                serde_json::to_writer(&mut *out, &frame)?;
            }
            out.write_all(b"\n]}\n")?;
        }
        BakeFormat::Csv => {
            let mut csv = csv::Writer::from_writer(out);
            csv.write_record([
                "frame", "time", "id", "name", "x", "y", "z", "rotation", "scale_x", "scale_y",
                "fill_r", "fill_g", "fill_b", "fill_a", "vertices", "image",
            ])?;
            for f in first..=last {
                for s in frames.sample(f64::from(f)) {
                    let vertices: Vec<String> = s
                        .outline
                        .iter()
                        .map(|p| format!("{} {}", p.x, p.y))
                        .collect();
                    let mut row = vec![
                        f.to_string(),
                        time(f).to_string(),
                        s.id.to_string(),
                        s.name.clone(),
                    ];
                    row.extend(
                        [
                            s.translation.x,
                            s.translation.y,
                            s.translation.z,
                            s.rotation,
                            s.scale.x,
                            s.scale.y,
                        ]
                        .iter()
                        .chain(&s.fill)
                        .map(|v| v.to_string()),
                    );
                    row.push(vertices.join(" "));
                    row.push(s.image.clone().unwrap_or_default());
                    csv.write_record(&row)?;
                }
            }
            csv.flush()?;
        }
    }
    Ok(())
}
