//! The open document: its settings, the shape entities, and the plain-data snapshots that commands
//! and files move them with.

pub mod files;
pub mod spawn;

use std::collections::HashMap;

use bevy::prelude::*;
use inbetween_scene::ShapeRecord;
use inbetween_shapes::{Fill, Shape, ShapeId};

/// Largest coordinate a stored position may have; anything larger is clamped. Far inside f32's
/// range, so sub-pixel precision survives (f32 has ~1e-2 resolution at 1e5).
pub const MAX_COORDINATE: f32 = 1.0e5;

/// The 2D angle of a transform's rotation about z.
pub fn angle_of(t: &Transform) -> f32 {
    let (z, _, _) = t.rotation.to_euler(bevy::math::EulerRot::ZYX);
    z
}

/// The 2D affine map of a transform (translation, rotation about z, scale).
pub fn affine_of(t: &Transform) -> bevy::math::Affine2 {
    bevy::math::Affine2::from_scale_angle_translation(
        t.scale.truncate(),
        angle_of(t),
        t.translation.truncate(),
    )
}

/// Longest parent walk before a hierarchy is treated as broken (guards against cycles).
pub const MAX_DEPTH: usize = 4096;

/// The open document's onion-skin settings (the file's record; the onion module draws them).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Deref, DerefMut)]
pub struct OnionSkins(pub inbetween_scene::schema::OnionRecord);

/// The document's clips as the file holds them: every clip's record, which one the timeline
/// shows (its tracks are on the shapes, its length in [`DocumentSettings`], so its record here
/// goes stale while it is edited; [`spawn::clip_state`] reads it fresh), the event defaults and
/// the mixes. Kept as records so a save writes back what it opened.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct DocumentClips {
    /// Every clip, the first one first.
    pub clips: Vec<inbetween_scene::schema::ClipRecord>,
    /// The clip the timeline shows.
    pub current: usize,
    /// Default payloads per event name.
    pub events: Vec<inbetween_scene::schema::EventRecord>,
    /// Cross-fade lengths.
    pub mix: inbetween_scene::schema::MixTable,
}

impl Default for DocumentClips {
    fn default() -> Self {
        DocumentClips::of(&inbetween_scene::SceneFile::default())
    }
}

impl DocumentClips {
    /// The clips of `file`, showing the first.
    pub fn of(file: &inbetween_scene::SceneFile) -> Self {
        let first = inbetween_scene::schema::ClipRecord {
            name: file.clip.name.clone(),
            frames: file.frames,
            looping: file.clip.looping,
            tracks: file.tracks.clone(),
            events: file.clip.events.clone(),
        };
        DocumentClips {
            clips: std::iter::once(first)
                .chain(file.clips.iter().cloned())
                .collect(),
            current: 0,
            events: file.events.clone(),
            mix: file.mix.clone(),
        }
    }

    /// Shows clip `index` (clamped to the list).
    pub fn show(&mut self, index: usize) {
        self.current = index.min(self.clips.len().saturating_sub(1));
    }

    /// The names, in order.
    pub fn names(&self) -> Vec<String> {
        self.clips.iter().map(|c| c.name.clone()).collect()
    }

    /// Puts these clips into `file`, whose `frames` and `tracks` are the shown clip's (as
    /// collected from the world): the first clip's go back to the top level, the rest to
    /// `clips`.
    pub fn put_into(&self, file: &mut inbetween_scene::SceneFile) {
        let mut all = self.clips.clone();
        if let Some(shown) = all.get_mut(self.current) {
            shown.frames = file.frames;
            shown.tracks = std::mem::take(&mut file.tracks);
        }
        let mut all = all.into_iter();
        if let Some(first) = all.next() {
            file.frames = first.frames;
            file.tracks = first.tracks;
            file.clip = inbetween_scene::schema::ClipHead {
                name: first.name,
                looping: first.looping,
                events: first.events,
            };
        }
        file.clips = all.collect();
        file.events = self.events.clone();
        file.mix = self.mix.clone();
    }
}

/// The default page colour, as sRGB: `Color::WHITE` is linear and comes back from `to_srgba` as
/// 0.99999994, which a save would write as a colour of its own.
pub const PAGE_WHITE: Color = Color::srgb(1.0, 1.0, 1.0);

/// Document-wide settings.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct DocumentSettings {
    /// The page (the exported frame), in world units, centred on the origin.
    pub page_size: Vec2,
    /// Background colour of the page, sRGB as the file stores it (see [`PAGE_WHITE`]).
    pub page_color: Color,
    /// Frames per second of playback, 1 to 240 (the format's and the clock's rule).
    pub fps: u32,
    /// Length of the animation in frames (a count: playback covers `0..=frames-1`).
    pub frames: u32,
}

impl Default for DocumentSettings {
    fn default() -> Self {
        Self {
            page_size: Vec2::new(1280.0, 720.0),
            page_color: PAGE_WHITE,
            fps: 24,
            frames: 48,
        }
    }
}

/// What the inspector and the drawing tools edit of one shape: its id, name, local transform,
/// geometry and fill as components hold them. Commands and undo snapshots store the file
/// format's [`ShapeRecord`] instead ([`ShapeData::to_record`]), so a shape has one stored form.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeData {
    /// Stable identifier.
    pub id: ShapeId,
    /// Display name.
    pub name: String,
    /// Placement (translation z is the stacking order).
    pub transform: Transform,
    /// Geometry in local space.
    pub shape: Shape,
    /// Fill colour.
    pub fill: Color,
}

impl ShapeData {
    /// What the editor shows of a shape, from its components: the authored pose (not what an
    /// IK chain solved it to this frame). The one place a `ShapeData` is built from the world.
    pub fn of(
        id: ShapeId,
        name: Option<&Name>,
        transform: &Transform,
        rest: Option<&inbetween_ik::IkRestPose>,
        shape: &Shape,
        fill: Option<&Fill>,
    ) -> Self {
        Self {
            id,
            name: name.map(|n| n.to_string()).unwrap_or_default(),
            transform: inbetween_ik::authored_transform(transform, rest),
            shape: shape.clone(),
            fill: fill.map_or(Color::WHITE, |f| f.0),
        }
    }

    /// The record of a new top-level shape with this data.
    pub fn to_record(&self) -> ShapeRecord {
        ShapeRecord {
            id: self.id.0,
            name: self.name.clone(),
            parent: None,
            joint: None,
            transform: inbetween_scene::world::transform_record(&self.transform, None),
            geometry: inbetween_scene::world::geometry_of(&self.shape),
            fill: self.fill.to_srgba().to_f32_array(),
            images: Vec::new(),
        }
    }
}

/// Maps stable ids to live entities; kept up to date by [`spawn_shape`] and [`despawn_shape`].
#[derive(Resource, Default, Debug)]
pub struct ShapeIndex {
    entities: HashMap<ShapeId, Entity>,
    next_id: u64,
}

impl ShapeIndex {
    /// The live entity of a shape, if it exists.
    pub fn get(&self, id: ShapeId) -> Option<Entity> {
        self.entities.get(&id).copied()
    }

    /// A fresh id: one above the largest seen this session, or, once a document has used the
    /// largest id there is, the smallest id no live shape has (never an overflow).
    pub fn allocate(&mut self) -> ShapeId {
        if let Some(next) = self.next_id.checked_add(1) {
            self.next_id = next;
            return ShapeId(next);
        }
        // Fewer than u64::MAX shapes are live, so a free id exists among the first len + 1.
        let free = (1..=u64::MAX)
            .find(|id| !self.entities.contains_key(&ShapeId(*id)))
            .unwrap_or(u64::MAX);
        ShapeId(free)
    }

    /// Number of live shapes.
    pub fn len(&self) -> usize {
        self.entities.len()
    }

    /// True when the document has no shapes.
    pub fn is_empty(&self) -> bool {
        self.entities.is_empty()
    }

    /// Rebuilds the index from the live shapes (after a whole document was spawned).
    pub fn rebuild(&mut self, shapes: impl IntoIterator<Item = (Entity, ShapeId)>) {
        self.entities.clear();
        for (entity, id) in shapes {
            self.entities.insert(id, entity);
            self.next_id = self.next_id.max(id.0);
        }
    }
}

/// Spawns a shape from its record (under its parent, with its joint, when the record names a
/// live parent) and records it in the [`ShapeIndex`].
pub fn spawn_shape(world: &mut World, record: &ShapeRecord) -> Entity {
    let parent = record
        .parent
        .and_then(|p| world.resource::<ShapeIndex>().get(ShapeId(p)));
    let mut e = world.spawn(inbetween_scene::shape_components(record));
    if let Some(joint) = &record.joint {
        e.insert(inbetween_scene::world::joint_of(joint));
    }
    if let Some(parent) = parent {
        e.insert(ChildOf(parent));
    }
    let entity = e.id();
    let mut index = world.resource_mut::<ShapeIndex>();
    index.entities.insert(ShapeId(record.id), entity);
    index.next_id = index.next_id.max(record.id);
    entity
}

/// Reads a live shape back into its record (the authored pose, not an IK-solved one).
pub fn collect_shape(world: &World, id: ShapeId) -> Option<ShapeRecord> {
    let entity = world.resource::<ShapeIndex>().get(id)?;
    let e = world.get_entity(entity).ok()?;
    inbetween_scene::shape_record_of(&e, |p| world.get::<ShapeId>(p).map(|id| id.0))
}

/// What the inspector shows of a live shape.
pub fn shape_view(world: &World, id: ShapeId) -> Option<ShapeData> {
    let entity = world.resource::<ShapeIndex>().get(id)?;
    let e = world.get_entity(entity).ok()?;
    Some(ShapeData::of(
        id,
        e.get::<Name>(),
        e.get::<Transform>()?,
        e.get::<inbetween_ik::IkRestPose>(),
        e.get::<Shape>()?,
        e.get::<Fill>(),
    ))
}

/// Despawns a shape and forgets its id. Returns its record, or `None` if it did not exist.
pub fn despawn_shape(world: &mut World, id: ShapeId) -> Option<ShapeRecord> {
    let record = collect_shape(world, id)?;
    if let Some(entity) = world.resource_mut::<ShapeIndex>().entities.remove(&id) {
        world.despawn(entity);
    }
    Some(record)
}

/// True when a transform is safe to store: finite, non-degenerate scale, coordinates in range.
pub fn transform_is_valid(t: &Transform) -> bool {
    t.is_finite()
        && t.translation.abs().max_element() <= MAX_COORDINATE * 10.0
        && t.scale.x != 0.0
        && t.scale.y != 0.0
}

/// Clamps a number typed or computed for a stored coordinate: non-finite input keeps `fallback`.
pub fn sanitize(value: f32, fallback: f32, limit: f32) -> f32 {
    if value.is_finite() {
        value.clamp(-limit, limit)
    } else {
        fallback
    }
}

/// A few shapes to look at: a sky-blue rectangle, a rotated quad with a moved vertex, an orange
/// ellipse, with the quad selected. Used by `inbetween --demo` until documents can be opened.
pub fn spawn_demo_shapes(world: &mut World) {
    let mut index = world.resource_mut::<ShapeIndex>();
    let ids = [index.allocate(), index.allocate(), index.allocate()];
    let shapes = [
        ShapeData {
            id: ids[0],
            name: "Ground".into(),
            transform: Transform::from_xyz(0.0, -260.0, 1.0),
            shape: Shape::rectangle(Vec2::new(1100.0, 120.0)),
            fill: Color::srgb(0.35, 0.62, 0.33),
        },
        ShapeData {
            id: ids[1],
            name: "Body".into(),
            transform: Transform::from_xyz(-180.0, -40.0, 2.0)
                .with_rotation(Quat::from_rotation_z(0.2)),
            shape: Shape::Quad {
                vertices: [
                    Vec2::new(-90.0, -130.0),
                    Vec2::new(90.0, -130.0),
                    Vec2::new(60.0, 140.0),
                    Vec2::new(-60.0, 120.0),
                ],
            },
            fill: Color::srgb(0.25, 0.55, 0.9),
        },
        ShapeData {
            id: ids[2],
            name: "Ball".into(),
            transform: Transform::from_xyz(250.0, 60.0, 3.0),
            shape: Shape::ellipse(Vec2::new(200.0, 160.0)),
            fill: Color::srgb(0.95, 0.55, 0.2),
        },
    ];
    for s in &shapes {
        spawn_shape(world, &s.to_record());
    }
    // Selected, so the handles show.
    if let Some(mut selection) = world.get_resource_mut::<crate::selection::Selection>() {
        selection.0 = vec![ids[1]];
    }
}
