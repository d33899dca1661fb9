//! File > Import PSD: a part per layer, cut from a Photoshop file with the `psd` crate.
//!
//! Each layer is cropped to the pixels it covers and written as a PNG into a folder named after
//! the file, beside it (`hero.psd` gives `hero/arm.png`, ...): the document refers to image files,
//! which a game loads as it loads any image. Each part sits where its layer sat on the PSD's
//! canvas (the canvas centred on the page, one page unit a pixel), named after the layer and
//! stacked in the layer order (the bottom layer at the back). A group becomes a parent part: a
//! transparent quad over its layers' bounds with its layers (and groups) as children, so the
//! group moves them together.
//!
//! Hidden layers are imported too (the art is there, and nothing is lost), as parts that start
//! hidden: an opacity key of 0 at frame 0, which the animator keys back to 1 where the part
//! should show. A hidden group hides its layers the same way.
//!
//! Only 8-bit RGB files are read (Photoshop's default); another depth or colour mode, a canvas
//! above [`MAX_IMAGE_SIDE`] or [`MAX_DECODED_BYTES`], or a damaged file is refused with a message
//! naming the file, never a panic.

use std::path::{Path, PathBuf};

use bevy::prelude::*;
use inbetween_curves::ChannelSpec;
use inbetween_keyframes::{OpacitySpec, Pose};
use inbetween_scene::schema::{Geometry, ImageRecord, ShapeRecord, TransformRecord};
use inbetween_shapes::ShapeId;

use crate::animation::TrackSet;
use crate::document::ShapeIndex;
use crate::history::{self, Change, EditorCommand};
use crate::images::{ImageLibrary, MAX_DECODED_BYTES, MAX_IMAGE_SIDE, ReadImage};
use crate::selection::Selection;

/// One layer, cropped: where it lies on the canvas (pixels, y down) and its pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct CutLayer {
    /// The layer's name.
    pub name: String,
    /// Shown in Photoshop.
    pub visible: bool,
    /// The group it is in, if any.
    pub group: Option<u32>,
    /// Left and top of its bounds on the canvas.
    pub at: (u32, u32),
    /// Width and height of its bounds.
    pub size: (u32, u32),
    /// RGBA8 pixels of its bounds, rows top to bottom.
    pub rgba: Vec<u8>,
}

/// One group: its name, visibility and parent group.
#[derive(Clone, Debug, PartialEq)]
pub struct CutGroup {
    /// The PSD's id of the group.
    pub id: u32,
    /// Its name.
    pub name: String,
    /// Shown in Photoshop.
    pub visible: bool,
    /// The group it is in, if any.
    pub parent: Option<u32>,
}

/// A PSD cut into layers: the canvas size, the layers bottom to top (empty ones left out), the
/// groups.
#[derive(Clone, Debug, PartialEq)]
pub struct CutPsd {
    /// Canvas width and height.
    pub canvas: (u32, u32),
    /// The layers, bottom first.
    pub layers: Vec<CutLayer>,
    /// The groups.
    pub groups: Vec<CutGroup>,
}

/// Reads and cuts a PSD file; an error says which file and why.
pub fn read_psd(path: &Path) -> Result<CutPsd, String> {
    let bytes = std::fs::read(path).map_err(|e| {
        format!(
            "cannot read {}: {e}; check the path and import it again",
            path.display()
        )
    })?;
    cut_psd(&bytes).map_err(|why| format!("{}: {why}", path.display()))
}

/// Cuts a PSD from its bytes.
pub fn cut_psd(bytes: &[u8]) -> Result<CutPsd, String> {
    // The crate asserts on some damaged files instead of returning an error: a panic inside it
    // is a damaged file here.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| cut(bytes))).unwrap_or_else(|_| {
        Err(
            "the file is damaged or uses PSD features this importer cannot read; \
             save a copy from Photoshop (8-bit RGB) and import that"
                .into(),
        )
    })
}

fn cut(bytes: &[u8]) -> Result<CutPsd, String> {
    let psd = psd::Psd::from_bytes(bytes).map_err(|e| {
        format!("not a PSD file this importer can read ({e}); save it again as PSD (8-bit RGB)")
    })?;
    if !matches!(psd.depth(), psd::PsdDepth::Eight)
        || !matches!(psd.color_mode(), psd::ColorMode::Rgb)
    {
        return Err(format!(
            "the file is {:?}-bit {:?}; only 8-bit RGB is read: convert it in Photoshop \
             (Image > Mode) and import it again",
            psd.depth() as u8,
            psd.color_mode()
        ));
    }
    let (w, h) = (psd.width(), psd.height());
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(format!(
            "its canvas is {w} x {h} pixels; at most 16384 on a side is read"
        ));
    }
    let canvas_bytes = u64::from(w) * u64::from(h) * 4;
    if canvas_bytes > MAX_DECODED_BYTES {
        return Err(format!(
            "its canvas is {w} x {h} pixels, {} MB decoded; at most 256 MB is read",
            canvas_bytes >> 20
        ));
    }
    let mut layers = Vec::new();
    // psd 0.3.5 lists the layers top first (it reverses the file's bottom-first records).
    for layer in psd.layers().iter().rev() {
        let rgba = layer.rgba();
        if rgba.len() as u64 != canvas_bytes {
            return Err(format!("layer {:?} has damaged pixels", layer.name()));
        }
        let Some((x0, y0, x1, y1)) = alpha_bounds(&rgba, w, h) else {
            continue;
        };
        let (cw, ch) = (x1 - x0, y1 - y0);
        let mut cropped = Vec::with_capacity((cw * ch * 4) as usize);
        for y in y0..y1 {
            let row = ((y * w + x0) * 4) as usize;
            cropped.extend_from_slice(&rgba[row..row + (cw * 4) as usize]);
        }
        layers.push(CutLayer {
            name: layer.name().to_string(),
            // psd 0.3.5 reads the flag Photoshop sets on hidden layers as "visible"
            // (chinedufn/psd#55, fixed after that release; the version is pinned for this).
            visible: !layer.visible(),
            group: layer.parent_id(),
            at: (x0, y0),
            size: (cw, ch),
            rgba: cropped,
        });
    }
    let groups = psd
        .group_ids_in_order()
        .iter()
        .filter_map(|id| psd.groups().get(id))
        .map(|g| CutGroup {
            id: g.id(),
            name: g.name().to_string(),
            visible: !g.visible(),
            parent: g.parent_id(),
        })
        .collect();
    Ok(CutPsd {
        canvas: (w, h),
        layers,
        groups,
    })
}

/// The smallest rectangle `(x0, y0, x1, y1)` (end exclusive) holding every pixel with alpha;
/// `None` for an empty layer.
fn alpha_bounds(rgba: &[u8], w: u32, h: u32) -> Option<(u32, u32, u32, u32)> {
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for y in 0..h {
        for x in 0..w {
            if rgba[((y * w + x) * 4 + 3) as usize] != 0 {
                x0 = x0.min(x);
                y0 = y0.min(y);
                x1 = x1.max(x + 1);
                y1 = y1.max(y + 1);
            }
        }
    }
    (x0 < x1).then_some((x0, y0, x1, y1))
}

/// A file name for a layer: its name with what file systems refuse replaced, unique in `taken`.
fn file_name(name: &str, taken: &mut Vec<String>) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | ' ' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let stem = match clean.trim().trim_matches('.') {
        "" => "layer".to_string(),
        s => s.to_string(),
    };
    let mut candidate = format!("{stem}.png");
    let mut n = 2;
    while taken.contains(&candidate) {
        candidate = format!("{stem} {n}.png");
        n += 1;
    }
    taken.push(candidate.clone());
    candidate
}

/// Imports the PSD at `path` as parts (see the module), as one undoable step, and selects the
/// top-level parts. Returns how many parts were made.
pub fn import_psd(world: &mut World, path: &Path) -> Result<usize, String> {
    let cut = read_psd(path)?;
    if cut.layers.is_empty() {
        return Err(format!("{} has no layer with pixels", path.display()));
    }
    let folder = layer_folder(path);
    std::fs::create_dir_all(&folder).map_err(|e| {
        format!(
            "cannot make the folder {} for the layers: {e}",
            folder.display()
        )
    })?;
    let (cw, ch) = (cut.canvas.0 as f32, cut.canvas.1 as f32);
    // Canvas pixels (y down) to page units (y up, the canvas centred).
    let to_page = |x: f32, y: f32| Vec2::new(x - cw * 0.5, ch * 0.5 - y);
    let mut taken = Vec::new();
    // Above every shape already there, as imported images are.
    let top = {
        let mut q = world.query_filtered::<&GlobalTransform, With<ShapeId>>();
        q.iter(world)
            .map(|g| g.translation().z)
            .filter(|z| z.is_finite())
            .fold(0.0f32, f32::max)
    };
    // Layers: world centre, world depth (their index, bottom first), image file.
    struct Placed {
        id: u64,
        centre: Vec2,
        z: f32,
        group: Option<u32>,
        hidden: bool,
    }
    let mut records: Vec<(ShapeRecord, Option<u32>, Vec2, f32)> = Vec::new();
    let mut placed = Vec::new();
    for (i, layer) in cut.layers.iter().enumerate() {
        let file = folder.join(file_name(&layer.name, &mut taken));
        // Encoded once: the bytes written are the bytes hashed, the pixels the ones cut.
        let mut png = Vec::new();
        image::ImageEncoder::write_image(
            image::codecs::png::PngEncoder::new(&mut png),
            &layer.rgba,
            layer.size.0,
            layer.size.1,
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| format!("cannot encode the layer {:?}: {e}", layer.name))?;
        crate::document::files::write_atomic(&file, &png)
            .map_err(|e| format!("cannot write {}: {e}", file.display()))?;
        let pixels =
            inbetween_export::Texture::from_srgba8(layer.size.0, layer.size.1, layer.rgba.clone())
                .map_err(|e| e.to_string())?;
        let read = ReadImage {
            pixels: std::sync::Arc::new(pixels),
            hash: blake3::hash(&png).to_hex().to_string(),
        };
        world.resource_mut::<ImageLibrary>().insert(&file, &read);
        let (w, h) = (layer.size.0 as f32, layer.size.1 as f32);
        let centre = to_page(layer.at.0 as f32 + w * 0.5, layer.at.1 as f32 + h * 0.5);
        let id = world.resource_mut::<ShapeIndex>().allocate().0;
        let record = ShapeRecord {
            id,
            name: layer.name.clone(),
            geometry: Geometry::Quad {
                vertices: [
                    [-w * 0.5, -h * 0.5],
                    [w * 0.5, -h * 0.5],
                    [w * 0.5, h * 0.5],
                    [-w * 0.5, h * 0.5],
                ],
            },
            fill: [1.0; 4],
            images: vec![ImageRecord {
                name: layer.name.clone(),
                path: file.to_string_lossy().into_owned(),
                hash: read.hash,
                region: None,
            }],
            ..ShapeRecord::default()
        };
        let z = top + (i + 1) as f32;
        placed.push(Placed {
            id,
            centre,
            z,
            group: layer.group,
            hidden: !layer.visible,
        });
        records.push((record, layer.group, centre, z));
    }
    // Groups: a transparent quad over their layers' bounds, just below their lowest layer.
    let mut group_ids = std::collections::HashMap::new();
    let mut group_parts = Vec::new();
    let in_group = |group: u32, mut of: Option<u32>| {
        while let Some(g) = of {
            if g == group {
                return true;
            }
            of = cut.groups.iter().find(|c| c.id == g).and_then(|c| c.parent);
        }
        false
    };
    for g in &cut.groups {
        let members: Vec<&Placed> = placed.iter().filter(|p| in_group(g.id, p.group)).collect();
        if members.is_empty() {
            continue;
        }
        let mut lo = Vec2::splat(f32::INFINITY);
        let mut hi = Vec2::splat(f32::NEG_INFINITY);
        for (record, ..) in records
            .iter()
            .filter(|(r, ..)| members.iter().any(|m| m.id == r.id))
        {
            let centre = members
                .iter()
                .find(|m| m.id == record.id)
                .map_or(Vec2::ZERO, |m| m.centre);
            if let Geometry::Quad { vertices } = record.geometry {
                for v in vertices {
                    lo = lo.min(centre + Vec2::from_array(v));
                    hi = hi.max(centre + Vec2::from_array(v));
                }
            }
        }
        let centre = (lo + hi) * 0.5;
        let half = (hi - lo) * 0.5;
        let z = members.iter().map(|m| m.z).fold(f32::INFINITY, f32::min) - 0.5;
        let id = world.resource_mut::<ShapeIndex>().allocate().0;
        group_ids.insert(g.id, id);
        group_parts.push((
            ShapeRecord {
                id,
                name: g.name.clone(),
                geometry: Geometry::Quad {
                    vertices: [
                        [-half.x, -half.y],
                        [half.x, -half.y],
                        [half.x, half.y],
                        [-half.x, half.y],
                    ],
                },
                fill: [1.0, 1.0, 1.0, 0.0],
                ..ShapeRecord::default()
            },
            g.parent,
            centre,
            z,
        ));
    }
    // Parents before children: groups (in the file's order, outer ones first) then layers; each
    // local transform is its world one less its parent's (no rotation or scale on import).
    let mut all: Vec<(ShapeRecord, Option<u32>, Vec2, f32)> = group_parts;
    all.extend(records);
    let world_of: std::collections::HashMap<u64, (Vec2, f32)> =
        all.iter().map(|(r, _, c, z)| (r.id, (*c, *z))).collect();
    let mut parts = Vec::new();
    let mut roots = Vec::new();
    for (mut record, group, centre, z) in all {
        let parent = group.and_then(|g| group_ids.get(&g).copied());
        let (origin, base) = parent
            .and_then(|p| world_of.get(&p).copied())
            .unwrap_or((Vec2::ZERO, 0.0));
        record.parent = parent;
        record.joint =
            parent.map(|_| inbetween_scene::schema::JointRecord::Revolute { limits: None });
        record.transform = TransformRecord {
            translation: (centre - origin).to_array(),
            z: z - base,
            ..TransformRecord::default()
        };
        if parent.is_none() {
            roots.push(ShapeId(record.id));
        }
        parts.push(record);
    }
    // Parents before children, whatever order the file lists its groups in.
    let parents = parts_parents(&parts);
    parts.sort_by_key(|r| depth_of(r, &parents));
    let hidden: Vec<u64> = placed
        .iter()
        .filter(|p| {
            p.hidden
                || cut
                    .groups
                    .iter()
                    .any(|g| !g.visible && in_group(g.id, p.group))
        })
        .map(|p| p.id)
        .collect();
    let count = parts.len();
    let mut commands: Vec<EditorCommand> =
        parts.into_iter().map(EditorCommand::CreateShape).collect();
    if !hidden.is_empty() {
        let channel = OpacitySpec::CHANNEL;
        let mut pose = Pose::new();
        pose.set_numbers(channel, vec![0.0]);
        let changes = hidden
            .iter()
            .map(|id| {
                let mut after = TrackSet::default();
                after.record(0, &pose, &[channel]);
                Change {
                    id: ShapeId(*id),
                    before: TrackSet::default(),
                    after,
                }
            })
            .collect();
        commands.push(EditorCommand::SetTracks(changes));
    }
    history::execute(
        world,
        EditorCommand::Group {
            label: "Import PSD".into(),
            commands,
        },
    )
    .map_err(|e| format!("the layers could not be added: {e}"))?;
    world.resource_mut::<Selection>().0 = roots;
    Ok(count)
}

fn parts_parents(parts: &[ShapeRecord]) -> std::collections::HashMap<u64, Option<u64>> {
    parts.iter().map(|r| (r.id, r.parent)).collect()
}

/// How deep `record` hangs (0 for a top-level part).
fn depth_of(record: &ShapeRecord, parents: &std::collections::HashMap<u64, Option<u64>>) -> usize {
    let mut depth = 0;
    let mut at = record.parent;
    while let Some(p) = at {
        depth += 1;
        if depth > parents.len() {
            break;
        }
        at = parents.get(&p).copied().flatten();
    }
    depth
}

/// Where a PSD's layers are written: the folder named after it, beside it.
pub fn layer_folder(psd: &Path) -> PathBuf {
    let stem = psd
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "layers".into());
    psd.parent().unwrap_or(Path::new(".")).join(stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damaged_psds_are_errors_not_panics() {
        assert!(cut_psd(b"").is_err());
        assert!(cut_psd(b"8BPS").is_err());
        let mut header = b"8BPS\x00\x01\x00\x00\x00\x00\x00\x00\x00\x03".to_vec();
        header.extend([0, 0, 0, 4, 0, 0, 0, 4, 0, 8, 0, 3]);
        header.extend([0xff; 64]);
        assert!(cut_psd(&header).is_err());
    }

    #[test]
    fn layer_file_names_are_safe_and_unique() {
        let mut taken = Vec::new();
        assert_eq!(file_name("arm", &mut taken), "arm.png");
        assert_eq!(file_name("arm", &mut taken), "arm 2.png");
        assert_eq!(file_name("../../x", &mut taken), "_.._x.png");
        assert_eq!(file_name("", &mut taken), "layer.png");
    }
}
