//! `inbetween export FILE --format game -o DIR`: the document for a game, its images packed into
//! one atlas, so a character draws from one texture and a game loads one file for it.
//!
//! Every distinct image the document's parts show is packed (Bevy's `TextureAtlasBuilder`, 2 px
//! apart) into `DIR/NAME.atlas.png`, and `DIR/NAME.inb.ron` is the document with each image
//! pointing into it: the atlas's path and the image's region. The canvas's shader and the CPU
//! export clamp their filtering to a region, so the packed document draws exactly as the loose
//! one (a test compares exported frames byte for byte).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use bevy::image::TextureAtlasBuilder;
use bevy::math::UVec2;
use inbetween_scene::SceneFile;

use crate::images::{Images, bevy_image};

/// What a package holds: the document's and the atlas's paths.
#[derive(Clone, Debug, PartialEq)]
pub struct Package {
    /// `DIR/NAME.inb.ron`.
    pub document: PathBuf,
    /// `DIR/NAME.atlas.png`.
    pub atlas: PathBuf,
    /// The atlas's size in pixels.
    pub size: UVec2,
}

/// Writes `file` (named `name`) and its images (`images`, by the paths its parts name) as a game
/// package in `dir`. An error names what could not be packed or written.
pub fn write_game_package(
    file: &SceneFile,
    images: &Images,
    name: &str,
    dir: &Path,
) -> Result<Package, String> {
    let mut paths: Vec<&str> = Vec::new();
    for image in file.shapes.iter().flat_map(|s| &s.images) {
        if !paths.contains(&image.path.as_str()) {
            paths.push(&image.path);
        }
    }
    if paths.is_empty() {
        return Err("the document has no image parts: there is nothing to pack".into());
    }
    let textures: Vec<bevy::image::Image> = paths
        .iter()
        .map(|p| {
            images
                .get(*p)
                .map(|pixels| bevy_image(pixels))
                .ok_or_else(|| format!("the image {p} could not be read"))
        })
        .collect::<Result<_, _>>()?;
    let mut builder = TextureAtlasBuilder::default();
    builder
        .padding(UVec2::splat(2))
        .max_size(UVec2::splat(crate::images::MAX_IMAGE_SIDE));
    for texture in &textures {
        builder.add_texture(None, texture);
    }
    let (layout, _, atlas) = builder
        .build()
        .map_err(|e| format!("the images do not fit one 16384 x 16384 atlas: {e}"))?;
    // Insertion order is the layout's order.
    let regions: HashMap<&str, [u32; 4]> = paths
        .iter()
        .zip(&layout.textures)
        .map(|(p, r)| (*p, [r.min.x, r.min.y, r.width(), r.height()]))
        .collect();
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot make {}: {e}", dir.display()))?;
    let atlas_name = format!("{name}.atlas.png");
    let atlas_path = dir.join(&atlas_name);
    let size = UVec2::new(atlas.width(), atlas.height());
    let bytes = atlas
        .data
        .as_ref()
        .ok_or_else(|| "the atlas has no pixels".to_string())?;
    let mut png = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut png),
        bytes,
        size.x,
        size.y,
        image::ExtendedColorType::Rgba8,
    )
    .map_err(|e| format!("cannot encode the atlas: {e}"))?;
    crate::document::files::write_atomic(&atlas_path, &png)
        .map_err(|e| format!("cannot write {}: {e}", atlas_path.display()))?;
    let mut packed = file.clone();
    let hash = blake3::hash(&png).to_hex().to_string();
    for image in packed.shapes.iter_mut().flat_map(|s| s.images.iter_mut()) {
        image.region = regions.get(image.path.as_str()).copied();
        image.path = atlas_name.clone();
        image.hash = hash.clone();
    }
    packed
        .validate()
        .map_err(|p| format!("the packed document is not valid: {p:?}"))?;
    let document = dir.join(format!("{name}.inb.ron"));
    crate::document::files::write_atomic(
        &document,
        inbetween_scene::to_ron_string(&packed).as_bytes(),
    )
    .map_err(|e| format!("cannot write {}: {e}", document.display()))?;
    Ok(Package {
        document,
        atlas: atlas_path,
        size,
    })
}
