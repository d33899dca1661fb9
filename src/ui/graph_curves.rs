//! The graph's curves as retained meshes: each curve's line and key dots are tessellated once and
//! kept while what they were drawn from stays the same (the shape's tracks, the view, the value
//! map, the pixel scale, and for the dots which keys are picked). Runs of curves that have not
//! changed for a while are kept joined, one mesh per run; an idle frame hands egui one mesh, and a
//! drag rebuilds only the dragged shape's curves, drawn as meshes of their own in their places.
//!
//! Immediate drawing re-tessellated every line and rebuilt every dot quad each frame, which for
//! thousands of keys in view was most of the panel's cost.

use std::collections::HashMap;
use std::sync::Arc;

use bevy_egui::egui;
use inbetween_shapes::ShapeId;

use super::graph::GraphShape;
use super::graph_channels::{self as channels, Component};
use super::graph_view::{GraphView, Normalise, sample_columns};
use crate::animation::TrackSet;

/// Pixels between curve samples.
pub const CURVE_STEP_PX: f32 = 2.0;
/// Half the side of a key dot's square.
pub const KEY_RADIUS: f32 = 3.5;

/// What a curve's line was drawn for.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LineInputs {
    view: GraphView,
    map: Normalise,
    pixels_per_point: f32,
}

/// One curve as drawn: its line, its keys in view and their dots.
#[derive(Debug)]
pub struct DrawnCurve {
    inputs: LineInputs,
    /// The tessellated line (1.5 px, anti-aliased as egui strokes it).
    line: egui::Mesh,
    /// The keys within the view's frames (one frame either side), with their screen positions.
    pub keys: Vec<(u32, egui::Pos2)>,
    /// The frames of the picked keys, which the dot mesh leaves out (they are drawn on top).
    picked: Vec<u32>,
    /// One quad per unpicked key, at most one per pixel column and row.
    dots: egui::Mesh,
    /// The line and the dots as one mesh.
    mesh: Arc<egui::Mesh>,
    /// The cache's frame count when this curve was last rebuilt.
    rebuilt_at: u64,
}

impl DrawnCurve {
    /// The screen positions of the picked keys in view.
    pub fn picked_positions(&self) -> impl Iterator<Item = egui::Pos2> + '_ {
        self.keys
            .iter()
            .filter(|(f, _)| self.picked.binary_search(f).is_ok())
            .map(|(_, p)| *p)
    }
}

/// The curves drawn last frame: per shape, the tracks they were drawn from; per component,
/// the curve as drawn.
#[derive(Debug, Default)]
pub struct CurveCache {
    tracks: HashMap<ShapeId, Arc<TrackSet>>,
    curves: HashMap<(ShapeId, Component), DrawnCurve>,
    /// Curves whose line was sampled anew this frame.
    pub resampled: usize,
    /// Frames drawn (counts `keep_unchanged` calls).
    frame: u64,
    /// The runs of unchanged curves joined last frame, by the curves they hold, in order.
    runs: HashMap<Vec<(ShapeId, Component)>, Arc<egui::Mesh>>,
}

/// Frames a curve stays apart from the joined meshes after a rebuild: a drag rebuilds the same
/// curves frame after frame, and a joined mesh is rebuilt only when a curve joins or leaves it.
const LIVE_FRAMES: u64 = 30;

impl CurveCache {
    /// Forgets what changed: shapes no longer shown or whose tracks differ from `shapes`.
    pub fn keep_unchanged(&mut self, shapes: &[GraphShape]) {
        self.resampled = 0;
        self.frame += 1;
        for s in shapes {
            // The same shared tracks are unchanged without comparing them.
            let same = self
                .tracks
                .get(&s.id)
                .is_some_and(|t| Arc::ptr_eq(t, &s.tracks) || t == &s.tracks);
            if !same {
                self.curves.retain(|k, _| k.0 != s.id);
                self.tracks.insert(s.id, s.tracks.clone());
            }
        }
        self.tracks
            .retain(|id, _| shapes.iter().any(|s| s.id == *id));
        self.curves
            .retain(|k, _| shapes.iter().any(|s| s.id == k.0));
    }

    /// Component `c` of shape `s` as drawn in `view` under `map`, with the keys at `picked`
    /// (sorted frames) left out of the dots; rebuilt only where its inputs changed.
    pub fn curve(
        &mut self,
        s: &GraphShape,
        c: Component,
        view: &GraphView,
        map: Normalise,
        tessellator: &Tessellation,
        picked: &[u32],
    ) -> &DrawnCurve {
        let inputs = LineInputs {
            view: *view,
            map,
            pixels_per_point: tessellator.pixels_per_point,
        };
        let colour = colour(c);
        let entry = match self.curves.entry((s.id, c)) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => e.insert(DrawnCurve {
                // Never equal to a real view: the line is built below.
                inputs: LineInputs {
                    pixels_per_point: f32::NAN,
                    ..inputs
                },
                line: egui::Mesh::default(),
                keys: Vec::new(),
                picked: Vec::new(),
                dots: egui::Mesh::default(),
                mesh: Arc::default(),
                rebuilt_at: 0,
            }),
        };
        let line_fresh = entry.inputs == inputs;
        if !line_fresh {
            self.resampled += 1;
            entry.inputs = inputs;
            entry.line = tessellator.line(&polylines(&s.tracks, c, view, map), colour);
            entry.keys = keys_in_view(&s.tracks, c, view, map);
        }
        if !line_fresh || entry.picked != picked {
            entry.picked = picked.to_vec();
            entry.dots = dots(&entry.keys, picked, colour);
            entry.mesh = Arc::new(join([&entry.line, &entry.dots]));
            entry.rebuilt_at = self.frame;
        }
        entry
    }

    /// The meshes to draw the curves `order` names, in that order (so curves stack the same
    /// whichever was edited): each run of curves not rebuilt for a while joined into one mesh
    /// (kept while the run stays the same), each other curve on its own.
    pub fn meshes(&mut self, order: &[(ShapeId, Component)]) -> Vec<Arc<egui::Mesh>> {
        let mut kept = std::mem::take(&mut self.runs);
        let mut out = Vec::new();
        let mut run: Vec<(ShapeId, Component)> = Vec::new();
        for k in order {
            let Some(c) = self.curves.get(k) else {
                continue;
            };
            if self.frame.saturating_sub(c.rebuilt_at) < LIVE_FRAMES {
                let mesh = c.mesh.clone();
                self.end_run(&mut run, &mut kept, &mut out);
                out.push(mesh);
            } else {
                run.push(*k);
            }
        }
        self.end_run(&mut run, &mut kept, &mut out);
        out
    }

    /// Draws `run` (from `kept` when it was joined last frame), and keeps it for the next.
    fn end_run(
        &mut self,
        run: &mut Vec<(ShapeId, Component)>,
        kept: &mut HashMap<Vec<(ShapeId, Component)>, Arc<egui::Mesh>>,
        out: &mut Vec<Arc<egui::Mesh>>,
    ) {
        if run.is_empty() {
            return;
        }
        let run = std::mem::take(run);
        let mesh = kept.remove(&run).unwrap_or_else(|| {
            Arc::new(join(
                run.iter()
                    .filter_map(|k| self.curves.get(k))
                    .map(|c| &*c.mesh),
            ))
        });
        out.push(mesh.clone());
        self.runs.insert(run, mesh);
    }
}

/// `parts` as one mesh, in order, allocated once.
fn join<'a>(parts: impl IntoIterator<Item = &'a egui::Mesh> + Clone) -> egui::Mesh {
    let mut mesh = egui::Mesh::default();
    mesh.reserve_vertices(parts.clone().into_iter().map(|m| m.vertices.len()).sum());
    mesh.indices
        .reserve(parts.clone().into_iter().map(|m| m.indices.len()).sum());
    for part in parts {
        mesh.append_ref(part);
    }
    mesh
}

/// egui's tessellator as this frame's context sets it up (pixel scale, feathering), for lines
/// tessellated ahead of the frame's own pass.
pub struct Tessellation {
    pixels_per_point: f32,
    options: egui::epaint::TessellationOptions,
}

impl Tessellation {
    /// The settings of `ctx`.
    pub fn of(ctx: &egui::Context) -> Self {
        Self {
            pixels_per_point: ctx.pixels_per_point(),
            options: ctx.tessellation_options(|o| *o),
        }
    }

    fn line(&self, lines: &[Vec<egui::Pos2>], colour: egui::Color32) -> egui::Mesh {
        // Lines need neither the font texture's size nor the prepared discs (circles only).
        let mut t =
            egui::epaint::Tessellator::new(self.pixels_per_point, self.options, [1, 1], Vec::new());
        let mut mesh = egui::Mesh::default();
        for line in lines {
            t.tessellate_shape(
                egui::Shape::line(line.clone(), egui::Stroke::new(1.5, colour)),
                &mut mesh,
            );
        }
        mesh
    }
}

/// The colour of a component's curve.
pub fn colour(c: Component) -> egui::Color32 {
    let [r, g, b] = channels::colour(c);
    egui::Color32::from_rgb(r, g, b)
}

/// The keys of `c` within the view's frames (one frame either side), on screen.
fn keys_in_view(
    tracks: &TrackSet,
    c: Component,
    view: &GraphView,
    map: Normalise,
) -> Vec<(u32, egui::Pos2)> {
    let mut keys = Vec::new();
    channels::keys_of(tracks, c, &mut keys);
    let (f_lo, f_hi) = (view.first_frame, view.first_frame + view.frame_span);
    let lo = keys.partition_point(|k| f64::from(k.0) < f_lo - 1.0);
    let hi = keys.partition_point(|k| f64::from(k.0) <= f_hi + 1.0);
    keys[lo..hi]
        .iter()
        .map(|&(frame, value)| {
            let pos = egui::pos2(
                view.x_of(f64::from(frame)),
                view.y_of(map.show(f64::from(value))),
            );
            (frame, pos)
        })
        .collect()
}

/// A quad per key not in `picked`, skipping one within a pixel of the last drawn: thousands of
/// keys cost four vertices each, not a tessellated circle each.
fn dots(keys: &[(u32, egui::Pos2)], picked: &[u32], colour: egui::Color32) -> egui::Mesh {
    let mut mesh = egui::Mesh::default();
    mesh.reserve_vertices(keys.len() * 4);
    mesh.reserve_triangles(keys.len() * 2);
    let mut last = egui::pos2(f32::NEG_INFINITY, f32::NEG_INFINITY);
    for &(frame, pos) in keys {
        if picked.binary_search(&frame).is_ok() {
            continue;
        }
        if (pos.x - last.x).abs() >= 1.0 || (pos.y - last.y).abs() >= 1.0 {
            last = pos;
            let r = egui::Rect::from_center_size(pos, egui::Vec2::splat(2.0 * KEY_RADIUS));
            mesh.add_colored_rect(r, colour);
        }
    }
    mesh
}

/// A curve sampled at every other pixel column of the plot, as runs of points (a gap where it
/// has no value), with points on a straight run dropped.
fn polylines(
    tracks: &TrackSet,
    c: Component,
    view: &GraphView,
    map: Normalise,
) -> Vec<Vec<egui::Pos2>> {
    let cols = sample_columns(view, view.rect[0], view.rect[2], CURVE_STEP_PX, |f| {
        channels::sample(tracks, c, f as f32).map(|v| map.show(f64::from(v)))
    });
    let mut out = Vec::new();
    let mut run: Vec<egui::Pos2> = Vec::new();
    for col in cols.into_iter().chain(std::iter::once(None)) {
        match col {
            Some((x, y)) => {
                // A point on the line through its neighbours adds nothing: drop it, so flat and
                // straight stretches cost two points, not one per column.
                let p = egui::pos2(x, y);
                if let [.., a, b] = run.as_slice()
                    && on_line(*a, *b, p)
                {
                    run.pop();
                }
                run.push(p);
            }
            None if run.len() >= 2 => out.push(std::mem::take(&mut run)),
            None => run.clear(),
        }
    }
    out
}

/// Whether `b` lies within a quarter of a pixel of the line from `a` to `c` (x increasing, at most
/// 6 pixels apart, so points dropped one after another cannot drift far from a slow bend).
fn on_line(a: egui::Pos2, b: egui::Pos2, c: egui::Pos2) -> bool {
    let dx = c.x - a.x;
    if dx <= 0.0 || dx > 6.0 {
        return false;
    }
    let y = a.y + (c.y - a.y) * (b.x - a.x) / dx;
    (y - b.y).abs() < 0.25
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::animation::Channel;
    use inbetween_keyframes::{Key, RotationTrack, Timing, Track};

    fn shape(id: u64, values: &[f32]) -> GraphShape {
        let track = Track::from_keys(
            values
                .iter()
                .enumerate()
                .map(|(i, v)| Key::new(i as u32 * 10, *v, Timing::Linear)),
        )
        .expect("keys");
        GraphShape {
            id: ShapeId(id),
            name: format!("shape {id}"),
            tracks: Arc::new(TrackSet::default().with(RotationTrack(track))),
        }
    }

    fn vertices(meshes: &[Arc<egui::Mesh>]) -> Vec<egui::Pos2> {
        meshes
            .iter()
            .flat_map(|m| m.vertices.iter().map(|v| v.pos))
            .collect()
    }

    #[test]
    fn curves_keep_their_places_whichever_was_rebuilt() {
        let rot = Component {
            channel: Channel::Rotation,
            index: 0,
        };
        let mut shapes = vec![
            shape(1, &[0.0, 0.5, -0.5]),
            shape(2, &[0.2, -0.2, 0.9]),
            shape(3, &[-0.8, 0.1, 0.3]),
        ];
        let view = GraphView::default();
        let tess = Tessellation {
            pixels_per_point: 1.0,
            options: egui::epaint::TessellationOptions::default(),
        };
        let order: Vec<_> = shapes.iter().map(|s| (s.id, rot)).collect();
        let mut cache = CurveCache::default();
        let draw = |cache: &mut CurveCache, shapes: &[GraphShape]| {
            cache.keep_unchanged(shapes);
            for s in shapes {
                cache.curve(s, rot, &view, Normalise::IDENTITY, &tess, &[]);
            }
            cache.meshes(&order)
        };
        for _ in 0..=LIVE_FRAMES {
            draw(&mut cache, &shapes);
        }
        let settled = draw(&mut cache, &shapes);
        assert_eq!(settled.len(), 1, "unchanged curves are one mesh");
        assert_eq!(cache.resampled, 0, "and are not sampled again");
        // Edit the middle shape: its curve is rebuilt and drawn on its own, between the others.
        shapes[1] = shape(2, &[0.9, 0.9, -0.9]);
        let edited = draw(&mut cache, &shapes);
        assert_eq!(cache.resampled, 1);
        assert_eq!(edited.len(), 3, "run, edited curve, run");
        let mut fresh = CurveCache::default();
        let expected = draw(&mut fresh, &shapes);
        assert_eq!(
            vertices(&edited),
            vertices(&expected),
            "the same stacking as a cache that rebuilt everything"
        );
        // Once it settles, one mesh again, in the same order.
        for _ in 0..=LIVE_FRAMES {
            draw(&mut cache, &shapes);
        }
        let again = draw(&mut cache, &shapes);
        assert_eq!(again.len(), 1);
        assert_eq!(vertices(&again), vertices(&expected));
    }
}
