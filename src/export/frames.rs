//! A document's frames as the plugins a game uses compute them: keyframe sampling, then IK, then
//! transform propagation, in an app with no window, renderer or clock of its own. Each frame is
//! sampled at exactly `frame / fps` by seeking the keyframe clock, never by reading time.

use bevy::prelude::*;
use inbetween_export::{DrawShape, FrameScene, ShapeTexture, ViewRect};
use inbetween_keyframes::{KeyframeClock, KeyframePlugin, KeyframeSettings};
use inbetween_scene::{PartImages, SceneFile};
use inbetween_shapes::{Fill, Opacity, Shape, ShapeId, ShownImage};

pub use crate::images::Images;

/// A document loaded for export: seek a frame, get the page and shapes as plain values.
pub struct DocumentFrames {
    app: App,
    view: ViewRect,
    page_colour: [f32; 4],
    /// Shape entities in document order.
    order: Vec<Entity>,
    /// The pixels of the images image parts show, by their path in the document.
    images: Images,
}

impl DocumentFrames {
    /// Spawns `file` in a fresh app with the keyframe and IK plugins; `page_colour` is the page's
    /// sRGB colour (the document settings hold it, not the file).
    /// With `subframe`, frames between whole frames are sampled in between (an output rate other
    /// than the document's); without, a fractional frame shows the whole frame below it.
    pub fn new(file: &SceneFile, page_colour: Color, subframe: bool) -> Result<Self, String> {
        let mut app = App::new();
        app.add_plugins((
            TaskPoolPlugin::default(),
            bevy::time::TimePlugin,
            bevy::transform::TransformPlugin,
            KeyframePlugin,
            inbetween_ik::IkPlugin,
        ))
        .insert_resource(KeyframeSettings {
            auto_advance: false,
            subframe,
            ..default()
        });
        app.finish();
        app.cleanup();
        inbetween_scene::spawn_scene(app.world_mut(), file, None)
            .map_err(|e| format!("the document could not be spawned: {e}"))?;
        {
            let mut clock = app.world_mut().resource_mut::<KeyframeClock>();
            clock
                .set_document_timing(file.fps, file.frames)
                .map_err(|e| format!("the document's timing cannot be played: {e}"))?;
            clock.pause();
        }
        let order = {
            let world = app.world_mut();
            let mut ids = world.query::<(Entity, &ShapeId)>();
            let by_id: std::collections::HashMap<u64, Entity> =
                ids.iter(world).map(|(e, id)| (id.0, e)).collect();
            file.shapes
                .iter()
                .filter_map(|s| by_id.get(&s.id).copied())
                .collect()
        };
        let size = Vec2::from_array(file.page_size);
        Ok(Self {
            app,
            view: ViewRect::from_center_size(Vec2::ZERO, size),
            page_colour: page_colour.to_srgba().to_f32_array(),
            order,
            images: Images::new(),
        })
    }

    /// The same frames with the pixels of the document's images, by their path in the document
    /// (the editor's image cache, or the files next to the document for the CLI). An image part
    /// whose image is not given draws flat in its fill.
    pub fn with_images(mut self, images: Images) -> Self {
        self.images = images;
        self
    }

    /// Widens the view around the page to the aspect of a `width` x `height` image, so the page
    /// fits inside it, centred, undistorted.
    pub fn fit_view(&mut self, width: u32, height: u32) {
        let page = self.view.size();
        let aspect = width as f32 / height.max(1) as f32;
        let size = if page.x / page.y.max(f32::MIN_POSITIVE) < aspect {
            Vec2::new(page.y * aspect, page.y)
        } else {
            Vec2::new(page.x, page.x / aspect)
        };
        if size.is_finite() && size.x > 0.0 && size.y > 0.0 {
            self.view = ViewRect::from_center_size(Vec2::ZERO, size);
        }
    }

    /// Every shape at `frame` in document order, in world space. Shapes whose geometry or
    /// transform is not finite are left out.
    pub fn sample(&mut self, frame: f64) -> Vec<SampledShape> {
        {
            let mut clock = self.app.world_mut().resource_mut::<KeyframeClock>();
            if clock.seek_frame_f64(frame).is_err() {
                clock.seek_frame(frame.max(0.0) as u32);
            }
            clock.request_resample();
        }
        self.app.update();
        let world = self.app.world_mut();
        let mut query = world.query::<(
            &ShapeId,
            &Name,
            &Shape,
            &Fill,
            Option<&Opacity>,
            &GlobalTransform,
            Option<&PartImages>,
            Option<&ShownImage>,
        )>();
        let mut shapes = Vec::with_capacity(self.order.len());
        for entity in &self.order {
            let Ok((id, name, shape, fill, opacity, global, images, shown)) =
                query.get(world, *entity)
            else {
                continue;
            };
            let (scale, rotation, translation) = global.to_scale_rotation_translation();
            let outline: Vec<Vec2> = shape
                .outline()
                .into_iter()
                .map(|p| global.transform_point(p.extend(0.0)).truncate())
                .collect();
            if !translation.is_finite() || outline.iter().any(|p| !p.is_finite()) {
                continue;
            }
            shapes.push(SampledShape {
                id: id.0,
                name: name.to_string(),
                shape: shape.clone(),
                world: global.compute_transform(),
                translation,
                rotation: (rotation * Vec3::X).truncate().to_angle(),
                scale: scale.truncate(),
                outline,
                // As the canvas draws it: the fill's alpha times the opacity.
                fill: Opacity::apply(opacity, fill.0).to_srgba().to_f32_array(),
                image: images.and_then(|i| i.shown(shown)).map(|i| i.path.clone()),
                image_region: images.and_then(|i| i.shown(shown)).and_then(|i| i.region),
            });
        }
        shapes
    }

    /// The page and the shapes at `frame`, back to front: by world z, then by id (a saved
    /// document's order), the order `inbetween_shapes` gives the canvas.
    pub fn scene_at(&mut self, frame: f64) -> FrameScene {
        let mut shapes = self.sample(frame);
        shapes.sort_by(|a, b| {
            a.translation
                .z
                .total_cmp(&b.translation.z)
                .then(a.id.cmp(&b.id))
        });
        FrameScene {
            view: self.view,
            page_color: self.page_colour,
            shapes: shapes
                .into_iter()
                .map(|s| {
                    let texture =
                        s.image
                            .as_ref()
                            .and_then(|path| self.images.get(path))
                            .map(|image| ShapeTexture {
                                image: image.clone(),
                                uvs: s.shape.uvs(&s.shape.outline()),
                                triangles: s.shape.outline_triangles(),
                                region: s.image_region,
                            });
                    DrawShape {
                        outline: s.outline,
                        fill: s.fill,
                        texture,
                    }
                })
                .collect(),
        }
    }
}

/// One shape at one frame, in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledShape {
    /// The shape's id in the document.
    pub id: u64,
    /// Its name.
    pub name: String,
    /// Its geometry in local space.
    pub shape: Shape,
    /// Its world transform (exact unless a parent's non-uniform scale shears it).
    pub world: Transform,
    /// World position (z is the stacking).
    pub translation: Vec3,
    /// World rotation in radians, counter-clockwise.
    pub rotation: f32,
    /// World scale.
    pub scale: Vec2,
    /// The outline in world space: a quad's four vertices, an ellipse flattened to 64.
    pub outline: Vec<Vec2>,
    /// The fill, sRGBA.
    pub fill: [f32; 4],
    /// The path of the image an image part shows, as the document lists it; `None` on a flat
    /// shape.
    pub image: Option<String>,
    /// The part of that file the image is (an atlas's region), if not the whole.
    pub image_region: Option<[u32; 4]>,
}
