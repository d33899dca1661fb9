//! Paths through keys: [`Path2`] (a chain of cubic segments built from keys with a [`PathKind`]) and the editable
//! [`BezierPath`] with a [`Continuity`] mode at each knot.
//!
//! Every path kind is stored as cubic Bezier segments (a line is a degree-elevated cubic, a Hermite segment
//! `P0, M0, P1, M1` is the Bezier `P0, P0 + M0/3, P1 - M1/3, P1`, splines as in [`crate::spline`]), so evaluation,
//! arc length and nearest-point code is shared. Segment `i` runs from key `i` to key `i + 1`; it passes through
//! both.

use bevy_math::{Rect, Vec2};
use serde::{Deserialize, Serialize};

use crate::bezier::{CubicBez, LineBez, Nearest, ParamCurve};
use crate::error::CurveError;
use crate::spline::{CatmullRomParam, cardinal_segments, cardinal_tangents, catmull_rom_segments};
use crate::util::finite2;

/// How a translation path goes from key to key.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PathKind {
    /// Straight lines between keys.
    #[default]
    Linear,
    /// Cubic Bezier segments using each key's handles (`handle_out` of key i, `handle_in` of key i+1).
    Bezier,
    /// Hermite segments: key i leaves with tangent `handle_out` and key i+1 is reached with tangent `-handle_in`.
    Hermite,
    /// Cardinal spline with the given tension (0 = Catmull-Rom, 1 = zero tangents).
    Cardinal {
        /// Tension `c` in `M_i = (1 - c)(P_{i+1} - P_{i-1}) / 2`.
        tension: f32,
    },
    /// Catmull-Rom spline with the given knot spacing.
    CatmullRom(CatmullRomParam),
}

/// A key of a translation path: its position and two handles, as *offsets* from the position.
/// Only [`PathKind::Bezier`] and [`PathKind::Hermite`] read the handles. How an editor ties them
/// when one moves ([`Continuity`]) is authoring data kept beside the keys, not in them.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PathKey {
    /// Where the path passes.
    pub position: Vec2,
    /// Incoming handle offset (Bezier: control point `position + handle_in`).
    pub handle_in: Vec2,
    /// Outgoing handle offset (Bezier: control point `position + handle_out`).
    pub handle_out: Vec2,
}

impl PathKey {
    /// A key with zero handles.
    pub const fn at(position: Vec2) -> Self {
        Self {
            position,
            handle_in: Vec2::ZERO,
            handle_out: Vec2::ZERO,
        }
    }
}

/// A chain of cubic segments; always at least one (a single key gives one zero-length segment).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Path2 {
    segments: Vec<CubicBez>,
}

fn check_points(points: impl Iterator<Item = Vec2>) -> Result<usize, CurveError> {
    let mut n = 0;
    for (i, p) in points.enumerate() {
        if !finite2(p) {
            return Err(CurveError::NonFinite { index: i });
        }
        n += 1;
    }
    if n == 0 {
        Err(CurveError::NoKeys)
    } else {
        Ok(n)
    }
}

impl Path2 {
    /// Builds a path of `kind` through `keys`. Errors: no keys, or a non-finite position or handle.
    pub fn from_keys(kind: PathKind, keys: &[PathKey]) -> Result<Self, CurveError> {
        check_points(keys.iter().map(|k| k.position))?;
        for (i, k) in keys.iter().enumerate() {
            if !finite2(k.handle_in) || !finite2(k.handle_out) {
                return Err(CurveError::NonFinite { index: i });
            }
        }
        let points: Vec<Vec2> = keys.iter().map(|k| k.position).collect();
        let segments = match kind {
            PathKind::Bezier | PathKind::Hermite if keys.len() == 1 => {
                let p = points[0];
                vec![CubicBez::new(p, p, p, p)]
            }
            PathKind::Bezier => keys
                .windows(2)
                .map(|w| {
                    CubicBez::new(
                        w[0].position,
                        w[0].position + w[0].handle_out,
                        w[1].position + w[1].handle_in,
                        w[1].position,
                    )
                })
                .collect(),
            PathKind::Hermite => keys
                .windows(2)
                .map(|w| {
                    crate::hermite::Hermite::new(
                        w[0].position,
                        w[0].handle_out,
                        w[1].position,
                        -w[1].handle_in,
                    )
                    .to_bezier()
                })
                .collect(),
            _ => return Self::from_points(kind, &points),
        };
        Self::from_segments(segments)
    }

    /// Builds a path of `kind` through `points`. Bezier and Hermite kinds, which need handles, get the
    /// Catmull-Rom tangents (so a freshly keyed Bezier path starts smooth). Errors: no points or a non-finite one.
    pub fn from_points(kind: PathKind, points: &[Vec2]) -> Result<Self, CurveError> {
        let n = check_points(points.iter().copied())?;
        let segments = match kind {
            _ if n == 1 => vec![CubicBez::new(points[0], points[0], points[0], points[0])],
            PathKind::Linear => points
                .windows(2)
                .map(|w| LineBez::new(w[0], w[1]).to_cubic())
                .collect(),
            PathKind::Bezier | PathKind::Hermite => {
                let m = cardinal_tangents(points, 0.0);
                let keys: Vec<PathKey> = points
                    .iter()
                    .zip(&m)
                    .map(|(&p, &m)| PathKey {
                        position: p,
                        handle_in: -m / 3.0,
                        handle_out: m / 3.0,
                    })
                    .collect();
                return Self::from_keys(PathKind::Bezier, &keys);
            }
            PathKind::Cardinal { tension } => cardinal_segments(points, tension),
            PathKind::CatmullRom(param) => catmull_rom_segments(points, param),
        };
        Self::from_segments(segments)
    }

    /// A path from explicit segments. Errors: no segments, or a non-finite control point (index is the segment's).
    /// Segments need not join up (that is the caller's business).
    pub fn from_segments(segments: Vec<CubicBez>) -> Result<Self, CurveError> {
        if segments.is_empty() {
            return Err(CurveError::NoKeys);
        }
        if let Some(i) = segments.iter().position(|s| !s.is_finite()) {
            return Err(CurveError::NonFinite { index: i });
        }
        Ok(Self { segments })
    }

    /// The segments.
    pub fn segments(&self) -> &[CubicBez] {
        &self.segments
    }

    /// Number of segments (at least 1).
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// Segment `i`, with `i` clamped to the last segment.
    #[inline]
    pub fn segment(&self, i: usize) -> &CubicBez {
        &self.segments[i.min(self.segments.len() - 1)]
    }

    /// Position on segment `segment` (clamped to the last) at local `t` (clamped to `[0, 1]`).
    #[inline]
    pub fn eval(&self, segment: usize, t: f32) -> Vec2 {
        self.segment(segment).eval(t)
    }

    /// Derivative with respect to the local `t` on a segment (both clamped as in [`Path2::eval`]).
    pub fn deriv(&self, segment: usize, t: f32) -> Vec2 {
        self.segment(segment).deriv_at(t)
    }

    /// Position at global parameter `u` in `[0, segment_count]` (clamped; NaN counts as 0): segment `floor(u)`
    /// at local `t = fract(u)`, with `u = segment_count` the end.
    pub fn eval_global(&self, u: f32) -> Vec2 {
        let n = self.segments.len();
        let u = u.max(0.0).min(n as f32);
        let i = (u as usize).min(n - 1);
        self.eval(i, u - i as f32)
    }

    /// Total arc length to relative `accuracy` (see [`crate::arclen`]).
    pub fn arclen(&self, accuracy: f64) -> f64 {
        self.segments.iter().map(|s| s.arclen(accuracy)).sum()
    }

    /// Exact bounding box.
    pub fn bounds(&self) -> Rect {
        self.segments
            .iter()
            .map(CubicBez::bounds)
            .fold(self.segments[0].bounds(), |a, b| a.union(b))
    }

    /// Nearest point of the path to `p`: the segment index and its [`Nearest`].
    pub fn nearest(&self, p: Vec2) -> (usize, Nearest) {
        let mut best = (0, self.segments[0].nearest(p));
        for (i, s) in self.segments.iter().enumerate().skip(1) {
            let n = s.nearest(p);
            if n.distance_sq < best.1.distance_sq {
                best = (i, n);
            }
        }
        best
    }
}

/// Continuity of a [`BezierPath`] at a knot, kept when either handle moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Continuity {
    /// Handles move independently: the path may turn a corner.
    Corner,
    /// G1: the handles point in opposite directions; each keeps its own length.
    Aligned,
    /// C1: each handle is the other reflected through the knot (equal length, opposite direction).
    #[default]
    Mirrored,
}

/// A knot of a [`BezierPath`]: position, handle offsets and continuity mode.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BezierKnot {
    /// Knot position.
    pub position: Vec2,
    /// Incoming handle, offset from `position`.
    pub handle_in: Vec2,
    /// Outgoing handle, offset from `position`.
    pub handle_out: Vec2,
    /// How the handles are tied.
    pub continuity: Continuity,
}

/// An editable piecewise cubic Bezier path: knots with handles and a continuity mode each.
///
/// The editor moves handles through [`BezierPath::set_handle_out`] / [`BezierPath::set_handle_in`], which re-impose
/// the knot's continuity on the opposite handle: `Mirrored` sets it to the negation; `Aligned` points it opposite
/// with its old length (a zero-length moved handle leaves it alone); `Corner` leaves it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BezierPath {
    knots: Vec<BezierKnot>,
}

impl BezierPath {
    /// A path from knots. Errors: a non-finite value. Continuity is imposed from each knot's `handle_out`.
    pub fn new(knots: Vec<BezierKnot>) -> Result<Self, CurveError> {
        for (i, k) in knots.iter().enumerate() {
            if !finite2(k.position) || !finite2(k.handle_in) || !finite2(k.handle_out) {
                return Err(CurveError::NonFinite { index: i });
            }
        }
        let mut path = Self { knots };
        for i in 0..path.knots.len() {
            let out = path.knots[i].handle_out;
            path.set_handle_out(i, out)?;
        }
        Ok(path)
    }

    /// The knots.
    pub fn knots(&self) -> &[BezierKnot] {
        &self.knots
    }

    fn knot_mut(&mut self, i: usize) -> Result<&mut BezierKnot, CurveError> {
        let len = self.knots.len();
        self.knots
            .get_mut(i)
            .ok_or(CurveError::IndexOutOfRange { index: i, len })
    }

    /// Moves knot `i` (its handles move with it).
    pub fn set_position(&mut self, i: usize, position: Vec2) -> Result<(), CurveError> {
        if !finite2(position) {
            return Err(CurveError::NonFinite { index: i });
        }
        self.knot_mut(i)?.position = position;
        Ok(())
    }

    /// Sets knot `i`'s outgoing handle offset and re-imposes its continuity on the incoming one.
    pub fn set_handle_out(&mut self, i: usize, offset: Vec2) -> Result<(), CurveError> {
        if !finite2(offset) {
            return Err(CurveError::NonFinite { index: i });
        }
        let k = self.knot_mut(i)?;
        k.handle_out = offset;
        k.handle_in = constrain(k.continuity, offset, k.handle_in);
        Ok(())
    }

    /// Sets knot `i`'s incoming handle offset and re-imposes its continuity on the outgoing one.
    pub fn set_handle_in(&mut self, i: usize, offset: Vec2) -> Result<(), CurveError> {
        if !finite2(offset) {
            return Err(CurveError::NonFinite { index: i });
        }
        let k = self.knot_mut(i)?;
        k.handle_in = offset;
        k.handle_out = constrain(k.continuity, offset, k.handle_out);
        Ok(())
    }

    /// Changes knot `i`'s continuity, imposing it from the outgoing handle.
    pub fn set_continuity(&mut self, i: usize, continuity: Continuity) -> Result<(), CurveError> {
        let k = self.knot_mut(i)?;
        k.continuity = continuity;
        k.handle_in = constrain(continuity, k.handle_out, k.handle_in);
        Ok(())
    }

    /// Segment `i` (from knot `i` to `i + 1`), or `None` past the end.
    pub fn segment(&self, i: usize) -> Option<CubicBez> {
        let (a, b) = (self.knots.get(i)?, self.knots.get(i + 1)?);
        Some(CubicBez::new(
            a.position,
            a.position + a.handle_out,
            b.position + b.handle_in,
            b.position,
        ))
    }

    /// The evaluable path. Errors: no knots.
    pub fn to_path(&self) -> Result<Path2, CurveError> {
        let keys: Vec<PathKey> = self
            .knots
            .iter()
            .map(|k| PathKey {
                position: k.position,
                handle_in: k.handle_in,
                handle_out: k.handle_out,
            })
            .collect();
        Path2::from_keys(PathKind::Bezier, &keys)
    }
}

impl Continuity {
    /// The opposite handle implied by a handle moved to `moved` under this mode, the opposite
    /// handle having been `other` (see [`BezierPath`]).
    pub fn constrain(self, moved: Vec2, other: Vec2) -> Vec2 {
        constrain(self, moved, other)
    }
}

/// The opposite handle implied by `moved` under `mode` (previous opposite handle `other`).
fn constrain(mode: Continuity, moved: Vec2, other: Vec2) -> Vec2 {
    match mode {
        Continuity::Corner => other,
        Continuity::Mirrored => -moved,
        Continuity::Aligned => {
            let len = moved.length();
            if len > 0.0 && len.is_finite() {
                -moved / len * other.length()
            } else {
                other
            }
        }
    }
}
