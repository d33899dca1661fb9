//! Motion paths on the canvas: for each selected shape with a translation track, the path its
//! pivot takes in world space, a dot per frame (their spacing shows the speed), its keys marked
//! larger, Bezier and Hermite handles, and the frame number of the dot under the pointer.
//!
//! A child's path is in world space: at frame `f` its pivot is `W_parent(f) * t(f)`, with `t(f)`
//! its translation track sampled at `f` and `W_parent(f) = L_root(f) * ... * L_parent(f)` the
//! ancestors' local transforms at `f` from the keyframe sampler's own function
//! ([`inbetween_keyframes::transform_at`]: each channel from its track, the current `Transform`
//! for one it does not animate), composed as Bevy's propagation composes them.
//!
//! A shape an IK chain moves (a link of a chain or a shape hanging from one) is placed where IK
//! puts it: its dots come from the sampler export, bake and onion skins use
//! ([`crate::export::frames::DocumentFrames`]: keyframes, then IK, then propagation, as a game
//! runs them), for every frame of the document, and a selected chain link shows its path even
//! without a translation track. Those paths are sampled again when the history changes, not on
//! every preview of a drag (sampling the whole document is too slow for that).
//!
//! Each path is cached per shape with a stamp of what it depends on (the change ticks of the
//! tracks of the shape and its ancestors, and the ancestors' unanimated channels), and rebuilt
//! only when the stamp changes, so drawing many paths costs one line strip and a dot per frame.

use std::collections::HashMap;

use bevy::math::{Affine2, Affine3A};
use bevy::prelude::*;
use bevy_egui::{EguiContexts, egui};
use inbetween_keyframes::{PathKind, RotationTrack, ScaleTrack, TranslationTrack};
use inbetween_shapes::ShapeId;

use crate::document::ShapeIndex;
use crate::document::{MAX_DEPTH, angle_of};
use crate::input::PointerState;
use crate::motion::{handle_display, uses_handles};
use crate::selection::Selection;
use crate::view::CanvasView;
use crate::view::HANDLE_RADIUS_PX;
use crate::view::HANDLE_RING;

/// Most frames one path samples (a longer key span is drawn up to here).
pub const MAX_PATH_FRAMES: u32 = 20_000;

/// Colour of paths and their dots.
pub const PATH_COLOUR: Color = Color::srgb(1.0, 0.55, 0.12);
/// Colour of key markers: a light yellow that shows on the white page and on the dark canvas.
pub const KEY_COLOUR: Color = Color::srgb(1.0, 0.82, 0.2);
/// Side of a key marker, in pixels.
pub const KEY_MARKER_PX: f32 = 8.0;
/// Colour of handles.
pub const HANDLE_COLOUR: Color = Color::srgb(0.15, 0.55, 1.0);
/// Samples per segment of the drawn geometric path (speed-timed tracks, see [`MotionPath::outline`]).
const OUTLINE_SAMPLES: usize = 12;

/// The dots' gizmo group: each dot is one short thick line.
#[derive(Default, Reflect, GizmoConfigGroup)]
pub struct MotionDotGizmos;

/// The key markers' gizmo group: each marker is one line as thick as it is long, a square (two
/// vertices, where two outlined rectangles took twelve: thousands are drawn every frame).
#[derive(Default, Reflect, GizmoConfigGroup)]
pub struct MotionKeyGizmos;

/// The motion paths shown, and whether they are.
#[derive(Resource, Debug)]
pub struct MotionPaths {
    /// View > Motion paths.
    pub enabled: bool,
    /// One path per selected shape with a translation track.
    pub paths: HashMap<ShapeId, MotionPath>,
    /// The dot under the pointer: its screen position and frame.
    pub hover: Option<(Vec2, u32)>,
    /// How many paths were rebuilt last frame (the cache's effect, for tests and benches).
    pub rebuilt: usize,
}

impl Default for MotionPaths {
    fn default() -> Self {
        Self {
            enabled: true,
            paths: HashMap::new(),
            hover: None,
            rebuilt: 0,
        }
    }
}

/// One shape's path in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionPath {
    stamp: Vec<u64>,
    /// The path kind of the track.
    pub kind: PathKind,
    /// The frame of `points[0]`.
    pub first_frame: u32,
    /// The pivot in world space at `first_frame + i`.
    pub points: Vec<Vec2>,
    /// The whole path through the keys in world space, for tracks timed by constant speed or a
    /// speed graph, where the frames need not cover it (a graph may stop short); empty otherwise.
    /// Each segment is placed by the parent's transform at its first key's frame.
    pub outline: Vec<Vec2>,
    /// The keys.
    pub keys: Vec<KeyMarker>,
}

/// A key on a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyMarker {
    /// Index of the key in its track.
    pub index: usize,
    /// Its frame.
    pub frame: u32,
    /// Its position in the parent's space (the track's value).
    pub local: Vec2,
    /// Its position in world space.
    pub world: Vec2,
    /// The drawn in and out handle points in world space (Bezier and Hermite paths).
    pub handles: Option<[Vec2; 2]>,
    /// The parent's world affine at the key's frame (parent space to world).
    pub to_world: Affine2,
}

/// What a path depends on, per shape of the chain.
type ChainItem<'a> = (
    Entity,
    &'a Transform,
    Option<Ref<'a, TranslationTrack>>,
    Option<Ref<'a, RotationTrack>>,
    Option<Ref<'a, ScaleTrack>>,
);

/// The shapes and tracks a path is built from.
pub type ChainQuery<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static Transform,
        Option<&'static ChildOf>,
        Option<Ref<'static, TranslationTrack>>,
        Option<Ref<'static, RotationTrack>>,
        Option<Ref<'static, ScaleTrack>>,
    ),
>;

/// The shape and its ancestors, the shape first.
fn chain<'a>(query: &'a ChainQuery, entity: Entity) -> Vec<ChainItem<'a>> {
    let mut out = Vec::new();
    let mut current = Some(entity);
    while let Some(e) = current {
        if out.len() > MAX_DEPTH {
            break;
        }
        let Ok((e, t, parent, tr, rot, sc)) = query.get(e) else {
            break;
        };
        if out.iter().any(|(o, ..): &ChainItem| *o == e) {
            break;
        }
        out.push((e, t, tr, rot, sc));
        current = parent.map(ChildOf::parent);
    }
    out
}

fn tick<T: Component>(r: &Option<Ref<T>>) -> Option<u64> {
    r.as_ref().map(|r| u64::from(r.last_changed().get()))
}

fn stamp_of(chain: &[ChainItem]) -> Vec<u64> {
    let mut s = Vec::with_capacity(chain.len() * 8);
    for (i, (e, t, tr, rot, sc)) in chain.iter().enumerate() {
        s.push(e.to_bits());
        s.push(tick(tr).unwrap_or(u64::MAX));
        if i == 0 {
            continue;
        }
        // An ancestor's channels without a track place the child through their current value.
        if tr.is_none() {
            s.extend(
                t.translation
                    .truncate()
                    .to_array()
                    .map(|v| u64::from(v.to_bits())),
            );
        }
        match tick(rot) {
            Some(k) => s.push(k),
            None => s.push(u64::from(angle_of(t).to_bits())),
        }
        match tick(sc) {
            Some(k) => s.push(k),
            None => s.extend(
                t.scale
                    .truncate()
                    .to_array()
                    .map(|v| u64::from(v.to_bits())),
            ),
        }
    }
    s
}

/// An ancestor's local affine at frame `f`: the keyframe sampler's transform at that frame
/// ([`inbetween_keyframes::transform_at`]), as Bevy composes it.
fn local_at(item: &ChainItem, f: f32) -> Affine3A {
    let (_, t, tr, rot, sc) = item;
    inbetween_keyframes::transform_at(t, f, tr.as_deref(), rot.as_deref(), sc.as_deref())
        .compute_affine()
}

/// The parent's world affine at frame `f` (`IDENTITY` for a top-level shape): the ancestors'
/// local affines composed root first, as Bevy's transform propagation does, in the plane.
fn parent_at(chain: &[ChainItem], f: f32) -> Affine2 {
    let world = chain[1..]
        .iter()
        .rev()
        .fold(Affine3A::IDENTITY, |w, item| w * local_at(item, f));
    Affine2::from_mat2_translation(
        Mat2::from_cols(
            world.matrix3.x_axis.truncate(),
            world.matrix3.y_axis.truncate(),
        ),
        world.translation.truncate(),
    )
}

fn union(a: (u32, u32), b: Option<(u32, u32)>) -> (u32, u32) {
    b.map_or(a, |b| (a.0.min(b.0), a.1.max(b.1)))
}

/// Builds a shape's path from its chain (`None` without translation keys).
fn build(chain: &[ChainItem], stamp: Vec<u64>) -> Option<MotionPath> {
    let track = chain.first()?.2.as_ref()?;
    let own = track.keys().frame_span()?;
    // The parents' keys move a child too: the path covers their spans as well.
    let span = chain[1..].iter().fold(own, |s, (_, _, tr, rot, sc)| {
        let s = union(s, tr.as_ref().and_then(|t| t.keys().frame_span()));
        let s = union(s, rot.as_ref().and_then(|r| r.frame_span()));
        union(s, sc.as_ref().and_then(|r| r.frame_span()))
    });
    let (f0, f1) = (span.0, span.1.min(span.0.saturating_add(MAX_PATH_FRAMES)));
    let top_level = chain.len() == 1;
    let mut last = Vec2::ZERO;
    let points = (f0..=f1)
        .map(|f| {
            let local = track.sample(f as f32).unwrap_or_default();
            let p = if top_level {
                local
            } else {
                parent_at(chain, f as f32).transform_point2(local)
            };
            // A degenerate parent scale cannot make a NaN dot: it stays on the last one.
            if p.is_finite() {
                last = p;
            }
            last
        })
        .collect();
    let kind = track.path_kind();
    let keys: Vec<KeyMarker> = track
        .keys()
        .keys()
        .iter()
        .enumerate()
        .map(|(index, k)| {
            let to_world = if top_level {
                Affine2::IDENTITY
            } else {
                parent_at(chain, k.frame as f32)
            };
            let p = k.value.position;
            KeyMarker {
                index,
                frame: k.frame,
                local: p,
                world: to_world.transform_point2(p),
                handles: uses_handles(kind).then(|| {
                    [k.value.handle_in, k.value.handle_out]
                        .map(|h| to_world.transform_point2(p + handle_display(kind, h)))
                }),
                to_world,
            }
        })
        .collect();
    let outline = match track.timing_mode() {
        inbetween_keyframes::TranslationTiming::ByKeyTimes => Vec::new(),
        _ => outline_of(track, &keys),
    };
    Some(MotionPath {
        stamp,
        kind,
        first_frame: f0,
        points,
        outline,
        keys,
    })
}

fn outline_of(track: &TranslationTrack, markers: &[KeyMarker]) -> Vec<Vec2> {
    let values: Vec<inbetween_keyframes::PathKey> =
        track.keys().keys().iter().map(|k| k.value).collect();
    let Ok(path) = inbetween_curves::Path2::from_keys(track.path_kind(), &values) else {
        return Vec::new();
    };
    let mut out = Vec::with_capacity(path.segment_count() * OUTLINE_SAMPLES + 1);
    for (i, m) in markers.iter().enumerate().take(path.segment_count()) {
        for s in 0..OUTLINE_SAMPLES {
            let p = path.eval(i, s as f32 / OUTLINE_SAMPLES as f32);
            out.push(m.to_world.transform_point2(p));
        }
    }
    if let Some(last) = markers.last() {
        out.push(last.world);
    }
    out.retain(|p| p.is_finite());
    out
}

/// Keeps a path for each selected shape, rebuilding those whose stamp changed. Runs after
/// propagation, before the paths are drawn.
pub fn update_motion_paths(
    mut paths: ResMut<MotionPaths>,
    selection: Res<Selection>,
    index: Res<ShapeIndex>,
    query: ChainQuery,
    pointer: Res<PointerState>,
    view: Res<CanvasView>,
) {
    let paths = &mut *paths;
    paths.rebuilt = 0;
    if !paths.enabled {
        paths.paths.clear();
        paths.hover = None;
        return;
    }
    paths.paths.retain(|id, _| selection.contains(id));
    for id in selection.iter() {
        let Some(entity) = index.get(*id) else {
            paths.paths.remove(id);
            continue;
        };
        let chain = chain(&query, entity);
        if chain.first().and_then(|c| c.2.as_ref()).is_none() {
            paths.paths.remove(id);
            continue;
        }
        let stamp = stamp_of(&chain);
        if paths.paths.get(id).is_some_and(|p| p.stamp == stamp) {
            continue;
        }
        paths.rebuilt += 1;
        match build(&chain, stamp) {
            Some(p) => {
                paths.paths.insert(*id, p);
            }
            None => {
                paths.paths.remove(id);
            }
        }
    }
    // The dot under the pointer, within a dot's reach.
    paths.hover = pointer
        .screen
        .filter(|_| pointer.over_canvas)
        .and_then(|screen| {
            let world = view.screen_to_world(screen);
            let reach = HANDLE_RADIUS_PX * view.pixel();
            let mut best: Option<(f32, Vec2, u32)> = None;
            for path in paths.paths.values() {
                for (i, p) in path.points.iter().enumerate() {
                    let d = p.distance_squared(world);
                    if d <= reach * reach && best.is_none_or(|b| d < b.0) {
                        best = Some((d, *p, path.first_frame + i as u32));
                    }
                }
            }
            best.map(|(_, p, f)| (view.world_to_screen(p), f))
        });
}

/// Draws the cached paths: a line through the frames, a dot per frame, the keys larger, and the
/// handles of Bezier and Hermite paths.
pub fn draw_motion_paths(
    mut gizmos: Gizmos,
    mut dots: Gizmos<MotionDotGizmos>,
    mut markers: Gizmos<MotionKeyGizmos>,
    paths: Res<MotionPaths>,
    view: Res<CanvasView>,
) {
    if !paths.enabled {
        return;
    }
    let px = view.pixel();
    let dot = Vec2::new(1.0 * px, 0.0);
    let half_marker = Vec2::new(0.5 * KEY_MARKER_PX * px, 0.0);
    // Linear once here: gizmos convert every sRGB colour they are given (three `powf` each), and
    // there are thousands of dots and markers.
    let linear = |c: Color| Color::from(c.to_linear());
    let dot_colour = linear(Color::srgb(0.85, 0.35, 0.0));
    let line = linear(PATH_COLOUR.with_alpha(0.8));
    let outline = linear(PATH_COLOUR.with_alpha(0.3));
    let key_colour = linear(KEY_COLOUR);
    let (ring, handle_line, handle_colour) = (
        linear(HANDLE_RING),
        linear(HANDLE_COLOUR.with_alpha(0.8)),
        linear(HANDLE_COLOUR),
    );
    for path in paths.paths.values() {
        if !path.outline.is_empty() {
            gizmos.linestrip_2d(path.outline.iter().copied(), outline);
        }
        gizmos.linestrip_2d(path.points.iter().copied(), line);
        for p in &path.points {
            dots.line_2d(*p - dot, *p + dot, dot_colour);
        }
        for k in &path.keys {
            markers.line_2d(k.world - half_marker, k.world + half_marker, key_colour);
            if let Some(handles) = k.handles {
                for h in handles {
                    gizmos.line_2d(k.world, h, handle_line);
                    gizmos.circle_2d(h, HANDLE_RADIUS_PX * 0.55 * px, ring);
                    gizmos.circle_2d(h, HANDLE_RADIUS_PX * 0.35 * px, handle_colour);
                }
            }
        }
    }
}

/// The frame number of the dot under the pointer, beside it.
pub fn draw_hover_label(mut contexts: EguiContexts, paths: Res<MotionPaths>) -> Result {
    let Some((screen, frame)) = paths.hover else {
        return Ok(());
    };
    let ctx = contexts.ctx_mut()?;
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Tooltip,
        egui::Id::new("motion_path_hover"),
    ));
    let at = egui::pos2(screen.x + 8.0, screen.y - 8.0);
    let galley = painter.layout_no_wrap(
        frame.to_string(),
        egui::FontId::proportional(12.0),
        egui::Color32::WHITE,
    );
    let rect = egui::Rect::from_min_size(at, galley.size()).expand(3.0);
    painter.rect_filled(rect, 3.0, egui::Color32::from_black_alpha(190));
    painter.galley(at, galley, egui::Color32::WHITE);
    Ok(())
}

/// The IK-driven paths last sampled, and what they were sampled from.
#[derive(Resource, Default)]
pub struct IkPathCache {
    /// The history state and the selection they were found for; `None` after another document
    /// replaced it.
    key: Option<((Option<u64>, usize), Vec<ShapeId>)>,
    /// Each IK-driven selected shape's world pivot at every frame from 0.
    points: Vec<(ShapeId, Vec<Vec2>)>,
    /// How many times the document was sampled (for tests: not every frame).
    pub samplings: u64,
}

/// The selected shapes an IK chain moves: links from each chain's effector up to its root, and
/// the shapes hanging from them.
fn ik_driven(world: &mut World, selected: &[ShapeId]) -> Vec<ShapeId> {
    let chains = crate::chains::chain_records(world);
    if chains.is_empty() {
        return Vec::new();
    }
    let index = world.resource::<ShapeIndex>();
    let parent = |e: Entity| world.get::<ChildOf>(e).map(|c| c.parent());
    let mut links = std::collections::HashSet::new();
    for c in &chains {
        let (Some(mut e), Some(root)) =
            (index.get(ShapeId(c.effector)), index.get(ShapeId(c.root)))
        else {
            continue;
        };
        for _ in 0..MAX_DEPTH {
            links.insert(e);
            if e == root {
                break;
            }
            match parent(e) {
                Some(p) => e = p,
                None => break,
            }
        }
    }
    let mut out: Vec<ShapeId> = selected
        .iter()
        .copied()
        .filter(|id| {
            let Some(mut e) = index.get(*id) else {
                return false;
            };
            for _ in 0..MAX_DEPTH {
                if links.contains(&e) {
                    return true;
                }
                match parent(e) {
                    Some(p) => e = p,
                    None => return false,
                }
            }
            false
        })
        .collect();
    out.sort();
    out
}

/// Places the paths of IK-driven shapes where IK puts them (see the module docs). Which shapes
/// IK drives, and their dots, are found again only when the history or the selection changed.
pub fn sample_ik_driven_paths(world: &mut World) {
    let selected = &world.resource::<Selection>().0;
    if selected.is_empty() || !world.resource::<MotionPaths>().enabled {
        return;
    }
    let key = (
        world.resource::<crate::history::History>().state(),
        selected.clone(),
    );
    if world.resource::<IkPathCache>().key.as_ref() != Some(&key) {
        let points = sample_driven(world, &key.1);
        let mut cache = world.resource_mut::<IkPathCache>();
        cache.samplings += u64::from(!points.is_empty());
        cache.key = Some(key);
        cache.points = points;
    }
    let sampled = world.resource::<IkPathCache>().points.clone();
    let mut paths = world.resource_mut::<MotionPaths>();
    for (id, points) in sampled {
        let path = paths.paths.entry(id).or_insert_with(|| MotionPath {
            stamp: Vec::new(),
            kind: PathKind::Linear,
            first_frame: 0,
            points: Vec::new(),
            outline: Vec::new(),
            keys: Vec::new(),
        });
        // The keys sit on the sampled dots of their frames (where the shape is at that frame).
        for k in &mut path.keys {
            if let Some(p) = points.get(k.frame as usize) {
                k.world = *p;
            }
        }
        path.first_frame = 0;
        path.points = points;
    }
}

/// The world pivots at every frame of the selected shapes IK drives, from the one sampler.
fn sample_driven(world: &mut World, selected: &[ShapeId]) -> Vec<(ShapeId, Vec<Vec2>)> {
    let driven = ik_driven(world, selected);
    if driven.is_empty() {
        return Vec::new();
    }
    let file = crate::document::spawn::shown_file(world);
    let mut sampler = match crate::export::frames::DocumentFrames::new(&file, Color::WHITE, false) {
        Ok(s) => s,
        Err(e) => {
            warn!("motion paths: {e}");
            return Vec::new();
        }
    };
    let mut points: Vec<(ShapeId, Vec<Vec2>)> = driven.iter().map(|id| (*id, Vec::new())).collect();
    for f in 0..file.frames.min(MAX_PATH_FRAMES) {
        for s in sampler.sample(f64::from(f)) {
            if let Some((_, p)) = points.iter_mut().find(|(id, _)| id.0 == s.id) {
                p.push(s.translation.truncate());
            }
        }
    }
    points
}

/// Motion paths: the cache, its drawing and the hover label.
pub struct MotionPathPlugin;

impl Plugin for MotionPathPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<MotionPaths>()
            .init_resource::<IkPathCache>()
            .add_observer(
                |_: On<crate::document_session::DocumentReplaced>,
                 mut cache: ResMut<IkPathCache>| {
                    cache.key = None;
                },
            )
            .init_gizmo_group::<MotionDotGizmos>()
            .init_gizmo_group::<MotionKeyGizmos>()
            .add_systems(Startup, configure_dots)
            .add_systems(
                PostUpdate,
                (
                    update_motion_paths,
                    sample_ik_driven_paths,
                    draw_motion_paths,
                )
                    .chain()
                    .in_set(crate::EditorSystems::Gizmos),
            )
            .add_systems(
                bevy_egui::EguiPrimaryContextPass,
                draw_hover_label.after(crate::EditorSystems::Panels),
            );
    }
}

fn configure_dots(mut store: ResMut<GizmoConfigStore>) {
    let (config, _) = store.config_mut::<MotionDotGizmos>();
    config.line.width = 4.0;
    let (config, _) = store.config_mut::<MotionKeyGizmos>();
    config.line.width = KEY_MARKER_PX;
}
