//! Image parts in the editor: image files read once and shared by every part that shows them
//! (the canvas's texture and export's pixels), the document's paths kept relative to its folder,
//! and File > Import Images, which makes a part of each image.
//!
//! While a document is open its parts hold absolute paths; reading a document makes its paths
//! absolute against its folder ([`paths_absolute`]) and writing one makes them relative to the
//! folder it is written to ([`paths_relative`]), so Save As into another folder keeps every
//! image and copies none.

use std::collections::HashMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use inbetween_export::Texture;
use inbetween_scene::schema::{Geometry, ImageRecord, ShapeRecord, TransformRecord};
use inbetween_scene::{PartImages, SceneFile};
use inbetween_shapes::{PartTexture, PartTextures, ShapeId};

use crate::document::ShapeIndex;
use crate::history::{self, EditorCommand};
use crate::selection::Selection;

/// The widest or tallest image a part may show, in pixels (GPUs' common texture limit).
pub const MAX_IMAGE_SIDE: u32 = 16_384;
/// The most memory one decoded image may take (RGBA8): a guard against decompression bombs.
pub const MAX_DECODED_BYTES: u64 = 256 * 1024 * 1024;

/// Why an image could not be read. Every message names the file and what to do.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The file could not be read (missing, unreadable, a folder).
    #[error("cannot read the image {}: {source}; put it back or import another", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The image is larger than [`MAX_IMAGE_SIDE`] on a side, or decodes to more than
    /// [`MAX_DECODED_BYTES`].
    #[error(
        "the image {} is {width} x {height} pixels; images may be at most 16384 on a side and 256 MB decoded: scale it down and import it again",
        path.display()
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// The file is not an image the editor reads, or is damaged.
    #[error("{} is not a PNG image Inbetween can read ({message}); save it again as PNG and import it", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// The decoder's message.
        message: String,
    },
}

/// An image read from a file: its pixels and the BLAKE3 hash of the file's bytes (hex).
#[derive(Clone, Debug)]
pub struct ReadImage {
    /// The pixels (sRGB8, straight alpha).
    pub pixels: Arc<Texture>,
    /// The hash the document keeps, to notice a changed file.
    pub hash: String,
}

/// Reads and decodes an image file, refusing one above the size limits before decoding it.
pub fn read_image(path: &Path) -> Result<ReadImage, ImageError> {
    let read = |source| ImageError::Read {
        path: path.to_path_buf(),
        source,
    };
    let corrupt = |e: &dyn std::fmt::Display| ImageError::Corrupt {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let meta = std::fs::metadata(path).map_err(read)?;
    if !meta.is_file() {
        return Err(read(std::io::Error::other("not a file")));
    }
    // A compressed file larger than the decoded limit is refused unread.
    if meta.len() > MAX_DECODED_BYTES {
        return Err(ImageError::Corrupt {
            path: path.to_path_buf(),
            message: format!("the file is {} MB", meta.len() >> 20),
        });
    }
    let bytes = std::fs::read(path).map_err(read)?;
    let hash = blake3::hash(&bytes).to_hex().to_string();
    let reader = || {
        image::ImageReader::new(Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| corrupt(&e))
    };
    let (width, height) = reader()?.into_dimensions().map_err(|e| corrupt(&e))?;
    let decoded = width as u64 * height as u64 * 4;
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE || decoded > MAX_DECODED_BYTES {
        return Err(ImageError::TooLarge {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(MAX_DECODED_BYTES * 2);
    let mut reader = reader()?;
    reader.limits(limits);
    let rgba = reader.decode().map_err(|e| corrupt(&e))?.into_rgba8();
    let (width, height) = rgba.dimensions();
    let pixels = Texture::from_srgba8(width, height, rgba.into_raw()).map_err(|e| corrupt(&e))?;
    Ok(ReadImage {
        pixels: Arc::new(pixels),
        hash,
    })
}

/// What a part whose image cannot be read shows: a magenta and grey checkerboard, 8 x 8 cells.
pub fn placeholder() -> Texture {
    const SIDE: u32 = 64;
    let bytes = (0..SIDE * SIDE)
        .flat_map(|i| {
            let (x, y) = (i % SIDE / 8, i / SIDE / 8);
            if (x + y) % 2 == 0 {
                [230, 60, 200, 255]
            } else {
                [70, 70, 70, 255]
            }
        })
        .collect();
    Texture::from_srgba8(SIDE, SIDE, bytes).unwrap_or_else(|_| unreachable!("64 x 64 x 4 bytes"))
}

/// The texture Bevy draws of `pixels`: sRGB, so the GPU filters and blends in linear light. Only
/// the render world keeps it; the editor keeps its own copy for export.
pub fn bevy_image(pixels: &Texture) -> Image {
    Image::new(
        Extent3d {
            width: pixels.width(),
            height: pixels.height(),
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        pixels.as_bytes().to_vec(),
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    )
}

/// One image file as the editor holds it.
#[derive(Clone, Debug)]
pub struct LibraryImage {
    /// The canvas's texture (`None` in an app without `Assets<Image>`).
    pub handle: Option<Handle<Image>>,
    /// The pixels, or the placeholder when the file could not be read.
    pub pixels: Arc<Texture>,
    /// The file's hash, empty when it could not be read.
    pub hash: String,
    /// Why the file could not be read.
    pub problem: Option<String>,
    /// The file's size and modification time when it was read, to notice a change.
    pub stamp: Option<(u64, std::time::SystemTime)>,
}

/// The size and modification time of the file at `path`.
fn stamp_of(path: &Path) -> Option<(u64, std::time::SystemTime)> {
    let meta = std::fs::metadata(path).ok()?;
    Some((meta.len(), meta.modified().ok()?))
}

/// Every image file the open documents show, read once, by absolute path.
#[derive(Resource, Default, Debug)]
pub struct ImageLibrary {
    images: HashMap<PathBuf, LibraryImage>,
    /// Problems not yet shown to the user.
    unreported: Vec<String>,
    /// Images whose changed hash was reported.
    warned: std::collections::HashSet<String>,
}

impl ImageLibrary {
    /// The image at `path`, read now if it was not before; a file that cannot be read gets the
    /// placeholder and a problem (reported once).
    pub fn load(&mut self, path: &Path, textures: Option<&mut Assets<Image>>) -> &LibraryImage {
        if !self.images.contains_key(path) {
            let entry = self.read(path);
            self.images.insert(path.to_path_buf(), entry);
        }
        let entry = self
            .images
            .get_mut(path)
            .unwrap_or_else(|| unreachable!("inserted above"));
        if entry.handle.is_none()
            && let Some(textures) = textures
        {
            entry.handle = Some(textures.add(bevy_image(&entry.pixels)));
        }
        entry
    }

    /// The entry of the file at `path` as it is now (the placeholder and a problem when it
    /// cannot be read).
    fn read(&mut self, path: &Path) -> LibraryImage {
        let stamp = stamp_of(path);
        match read_image(path) {
            Ok(read) => LibraryImage {
                handle: None,
                pixels: read.pixels,
                hash: read.hash,
                problem: None,
                stamp,
            },
            Err(e) => {
                self.unreported.push(e.to_string());
                LibraryImage {
                    handle: None,
                    pixels: Arc::new(placeholder()),
                    hash: String::new(),
                    problem: Some(e.to_string()),
                    stamp,
                }
            }
        }
    }

    /// Adds an image already read (an import), so it is not read twice.
    pub fn insert(&mut self, path: &Path, read: &ReadImage) {
        self.images.insert(
            path.to_path_buf(),
            LibraryImage {
                handle: None,
                pixels: read.pixels.clone(),
                hash: read.hash.clone(),
                problem: None,
                stamp: stamp_of(path),
            },
        );
    }

    /// The hash of the file at `path` as last read, if it was read.
    pub fn hash_of(&self, path: &str) -> Option<&str> {
        self.images
            .get(Path::new(path))
            .filter(|i| i.problem.is_none())
            .map(|i| i.hash.as_str())
    }

    /// Reads again every image whose file changed on disk since it was read (its size or time),
    /// replacing the canvas's texture in place, so every part showing it shows the new pixels.
    /// Returns the files that changed.
    pub fn refresh(&mut self, mut textures: Option<&mut Assets<Image>>) -> Vec<PathBuf> {
        let changed: Vec<PathBuf> = self
            .images
            .iter()
            .filter(|(path, image)| stamp_of(path) != image.stamp)
            .map(|(path, _)| path.clone())
            .collect();
        let mut out = Vec::new();
        for path in changed {
            let mut fresh = self.read(&path);
            let Some(old) = self.images.get(&path) else {
                continue;
            };
            if fresh.hash == old.hash && fresh.problem == old.problem {
                // Touched, not changed.
                fresh.handle = old.handle.clone();
                fresh.pixels = old.pixels.clone();
                self.images.insert(path, fresh);
                continue;
            }
            fresh.handle = old.handle.clone();
            if let (Some(handle), Some(textures)) = (&fresh.handle, textures.as_deref_mut()) {
                let _ = textures.insert(handle.id(), bevy_image(&fresh.pixels));
            }
            if fresh.problem.is_none() {
                self.unreported.push(format!(
                    "{} changed on disk; the parts that show it show it as it is now",
                    path.display()
                ));
            }
            self.images.insert(path.clone(), fresh);
            out.push(path);
        }
        out
    }

    /// The pixels of every image held, by path as the open document's parts name them: what
    /// export samples.
    pub fn pixels(&self) -> Images {
        self.images
            .iter()
            .map(|(path, image)| (path.to_string_lossy().into_owned(), image.pixels.clone()))
            .collect()
    }

    /// The problems found since the last call.
    pub fn take_problems(&mut self) -> Vec<String> {
        std::mem::take(&mut self.unreported)
    }

    /// Forgets every image (another document was opened): a file changed on disk is read again.
    pub fn clear(&mut self) {
        self.images.clear();
        self.warned.clear();
    }
}

/// The pixels of a document's images, by their path as its image parts name them.
pub type Images = HashMap<String, Arc<Texture>>;

/// The pixels of every image `file` names, its paths relative to `folder` (export from the
/// command line): a file that cannot be read gets the placeholder and a problem.
pub fn read_file_images(file: &SceneFile, folder: &Path) -> (Images, Vec<String>) {
    let mut images = Images::new();
    let mut problems = Vec::new();
    for image in file.shapes.iter().flat_map(|s| &s.images) {
        if images.contains_key(&image.path) {
            continue;
        }
        let pixels = match read_image(&folder.join(&image.path)) {
            Ok(read) => read.pixels,
            Err(e) => {
                problems.push(e.to_string());
                Arc::new(placeholder())
            }
        };
        images.insert(image.path.clone(), pixels);
    }
    (images, problems)
}

/// When the window gets the focus back (the user may have saved an image in a paint program),
/// reads again the images that changed on disk, and notes them for the file flow's message.
pub fn refresh_changed_images(
    mut focus: MessageReader<bevy::window::WindowFocused>,
    mut library: ResMut<ImageLibrary>,
    mut textures: Option<ResMut<Assets<Image>>>,
) {
    if focus.read().any(|f| f.focused) {
        library.refresh(textures.as_deref_mut());
    }
}

/// `file` with each image's hash as the file now has it (what a save records), where the
/// library read it.
pub fn current_hashes(file: &mut SceneFile, library: &ImageLibrary) {
    for image in file.shapes.iter_mut().flat_map(|s| s.images.iter_mut()) {
        if let Some(hash) = library.hash_of(&image.path) {
            image.hash = hash.to_string();
        }
    }
}

/// `path` relative to `folder`, with `/` between folders (it may climb out with `..`); `None`
/// when there is no relative path (another drive).
pub fn relative_path(path: &Path, folder: &Path) -> Option<String> {
    let relative = pathdiff::diff_paths(path, folder)?;
    let parts: Vec<String> = relative
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    (!parts.is_empty()).then(|| parts.join("/"))
}

/// The folder a document's image paths are relative to: its own, or the working directory for
/// a document given without one.
pub fn document_folder(document: &Path) -> PathBuf {
    let folder = document.parent().unwrap_or(Path::new(""));
    if folder.is_absolute() {
        folder.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|cwd| cwd.join(folder))
            .unwrap_or_else(|_| folder.to_path_buf())
    }
}

/// Makes every image path of `file` absolute against `folder` (after reading a document).
pub fn paths_absolute(file: &mut SceneFile, folder: &Path) {
    for image in file.shapes.iter_mut().flat_map(|s| s.images.iter_mut()) {
        let path = folder.join(&image.path);
        image.path = normalise(&path).to_string_lossy().into_owned();
    }
}

/// Makes every image path of `file` relative to `folder` (before writing it there). A path with
/// no relative form is left as it is, and validation refuses the file with its name.
pub fn paths_relative(file: &mut SceneFile, folder: &Path) {
    for image in file.shapes.iter_mut().flat_map(|s| s.images.iter_mut()) {
        let path = Path::new(&image.path);
        if path.is_absolute()
            && let Some(relative) = relative_path(path, folder)
        {
            image.path = relative;
        }
    }
}

/// `path` without `.` and with each `..` taken back out of the folder before it.
fn normalise(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if out.file_name().is_some() => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// The PNG files to import from what the user picked or dropped: files as they are, a folder's
/// `*.png` files (not its subfolders) in name order.
pub fn image_files(picked: &[PathBuf]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for path in picked {
        if path.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(path)
                .map(|entries| {
                    entries
                        .filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|p| {
                            p.is_file()
                                && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"))
                        })
                        .collect()
                })
                .unwrap_or_default();
            files.sort();
            out.extend(files);
        } else {
            out.push(path.clone());
        }
    }
    out
}

/// The record of a new image part showing `image` (read from `path`): a quad of the image's
/// pixel size (a page unit a pixel at scale 1), its pivot at its centre, untinted.
pub fn image_part(id: u64, path: &Path, image: &ReadImage, at: Vec2, z: f32) -> ShapeRecord {
    let (w, h) = (
        image.pixels.width() as f32 * 0.5,
        image.pixels.height() as f32 * 0.5,
    );
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "image".into());
    ShapeRecord {
        id,
        name: name.clone(),
        parent: None,
        joint: None,
        transform: TransformRecord {
            translation: [at.x, at.y],
            z,
            ..TransformRecord::default()
        },
        geometry: Geometry::Quad {
            vertices: [[-w, -h], [w, -h], [w, h], [-w, h]],
        },
        fill: [1.0; 4],
        images: vec![ImageRecord {
            name,
            path: path.to_string_lossy().into_owned(),
            hash: image.hash.clone(),
            region: None,
        }],
    }
}

/// Imports image files as parts, one a file, at the page's centre, above every shape, as one
/// undoable step, and selects them. Returns how many were imported and the problems of the
/// files that were not.
pub fn import_images(world: &mut World, picked: &[PathBuf]) -> (usize, Vec<String>) {
    let files = image_files(picked);
    let mut problems = Vec::new();
    let mut records = Vec::new();
    let mut top = {
        let mut q = world.query_filtered::<&Transform, With<ShapeId>>();
        q.iter(world)
            .map(|t| t.translation.z)
            .filter(|z| z.is_finite())
            .fold(1.0f32, f32::max)
    };
    for file in &files {
        let path = if file.is_absolute() {
            file.clone()
        } else {
            std::env::current_dir()
                .map(|d| d.join(file))
                .unwrap_or(file.clone())
        };
        match read_image(&path) {
            Ok(read) => {
                let id = world.resource_mut::<ShapeIndex>().allocate();
                top += 1.0;
                world.resource_mut::<ImageLibrary>().insert(&path, &read);
                records.push(image_part(id.0, &path, &read, Vec2::ZERO, top));
            }
            Err(e) => problems.push(e.to_string()),
        }
    }
    if picked.is_empty() || (files.is_empty() && problems.is_empty()) {
        problems.push("no PNG images were found in what was chosen".into());
    }
    let ids: Vec<ShapeId> = records.iter().map(|r| ShapeId(r.id)).collect();
    let count = records.len();
    if count > 0 {
        let commands = records
            .into_iter()
            .map(EditorCommand::CreateShape)
            .collect();
        let label = if count == 1 {
            "Import Image"
        } else {
            "Import Images"
        };
        match history::execute(
            world,
            EditorCommand::Group {
                label: label.into(),
                commands,
            },
        ) {
            Ok(()) => world.resource_mut::<Selection>().0 = ids,
            Err(e) => problems.push(format!("the images could not be added: {e}")),
        }
    }
    (count, problems)
}

/// Adds image files to image part `id` (after its images), as one undoable step; an error names
/// the files that could not be read (the others are added).
pub fn add_part_images(world: &mut World, id: ShapeId, picked: &[PathBuf]) -> Result<(), String> {
    let entity = world
        .resource::<ShapeIndex>()
        .get(id)
        .ok_or_else(|| format!("shape {} no longer exists", id.0))?;
    let before = world.get::<PartImages>(entity).cloned().unwrap_or_default();
    let mut after = before.clone();
    let mut problems = Vec::new();
    for file in image_files(picked) {
        match read_image(&file) {
            Ok(read) => {
                world.resource_mut::<ImageLibrary>().insert(&file, &read);
                after.0.push(inbetween_scene::PartImage {
                    name: file
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_else(|| "image".into()),
                    path: file.to_string_lossy().into_owned(),
                    hash: read.hash,
                    region: None,
                });
            }
            Err(e) => problems.push(e.to_string()),
        }
    }
    if after != before {
        history::execute(
            world,
            EditorCommand::SetImages(vec![crate::history::Change { id, before, after }]),
        )
        .map_err(|e| e.to_string())?;
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}

/// Gives each image part the textures of its images (read into the library the first time);
/// `inbetween_shapes` draws the one its [`inbetween_shapes::ShownImage`] picks, as in a game.
/// Problems wait in the library for the file flow's message.
pub fn attach_part_textures(
    mut commands: Commands,
    mut library: ResMut<ImageLibrary>,
    mut textures: Option<ResMut<Assets<Image>>>,
    parts: Query<(Entity, &PartImages), Changed<PartImages>>,
) {
    for (entity, images) in &parts {
        if images.0.is_empty() {
            commands.entity(entity).try_remove::<PartTextures>();
            continue;
        }
        let mut handles = Vec::with_capacity(images.0.len());
        for i in &images.0 {
            let now = library.load(Path::new(&i.path), textures.as_deref_mut());
            // A hash the document recorded that the file no longer has: it changed while closed.
            let changed = !i.hash.is_empty() && now.problem.is_none() && now.hash != i.hash;
            handles.push(
                now.handle
                    .clone()
                    .map(|image| PartTexture::in_region(image, i.region)),
            );
            if changed && library.warned.insert(i.path.clone()) {
                library.unreported.push(format!(
                    "{} has changed since the document was saved; the parts show it as it is now",
                    i.path
                ));
            }
        }
        commands.entity(entity).insert(PartTextures(handles));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_go_relative_and_back_through_other_folders() {
        let folder = Path::new("/work/anim");
        assert_eq!(
            relative_path(Path::new("/work/anim/art/head.png"), folder).as_deref(),
            Some("art/head.png")
        );
        assert_eq!(
            relative_path(Path::new("/work/art/head.png"), folder).as_deref(),
            Some("../art/head.png")
        );
        let mut file = SceneFile::default();
        file.shapes.push(ShapeRecord {
            images: vec![ImageRecord {
                name: "head".into(),
                path: "../art/head.png".into(),
                hash: String::new(),
                region: None,
            }],
            ..ShapeRecord::default()
        });
        paths_absolute(&mut file, folder);
        assert_eq!(file.shapes[0].images[0].path, "/work/art/head.png");
        paths_relative(&mut file, Path::new("/work/other/deeper"));
        assert_eq!(file.shapes[0].images[0].path, "../../art/head.png");
    }

    #[test]
    fn the_placeholder_is_a_checkerboard() {
        let p = placeholder();
        let px = |x: u32, y: u32| {
            let i = ((y * p.width() + x) * 4) as usize;
            p.as_bytes()[i..i + 4].to_vec()
        };
        assert_ne!(px(0, 0), px(8, 0));
        assert_eq!(px(0, 0), px(8, 8));
    }
}
