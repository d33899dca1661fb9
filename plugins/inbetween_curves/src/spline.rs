//! Interpolating splines through key points: cardinal splines with tension and Catmull-Rom (uniform, centripetal,
//! chordal).
//!
//! **Cardinal** (Catmull & Rom 1974; Nait-Charif's notes): each interior key gets the tangent
//! `M_i = (1 - c) (P_{i+1} - P_{i-1}) / 2` with tension `c`; `c = 0` is the uniform Catmull-Rom spline of the seed,
//! `c = 1` gives zero tangents (straight-looking corners), `c < 0` loosens. Segments are then Hermite.
//!
//! **Non-uniform Catmull-Rom** (Barry & Goldman 1988; Yuksel, Schaefer & Keyser, *Parameterization and applications
//! of Catmull-Rom curves*, 2011): knot spacing `d_i = |P_{i+1} - P_i|^alpha`, `alpha = 0.5` (centripetal) provably has
//! no cusps or self-intersections within a segment, `alpha = 1` is chordal. The segment `P1..P2` has tangents (scaled
//! to the unit interval) `M1 = d1 [ (P1 - P0)/d0 - (P2 - P0)/(d0 + d1) + (P2 - P1)/d1 ]` and
//! `M2 = d1 [ (P2 - P1)/d1 - (P3 - P1)/(d1 + d2) + (P3 - P2)/d2 ]`.
//!
//! **End conditions.** The first and last keys get a phantom neighbour reflected through them,
//! `P_{-1} = 2 P_0 - P_1`, `P_n = 2 P_{n-1} - P_{n-2}`, so the curve leaves the first key heading for the
//! second (for the uniform case `M_0 = (1 - c)(P_1 - P_0)`). Coincident keys give zero spacing; a spacing below
//! `1e-6` of the largest one is replaced by its neighbour's (or 1), so repeated keys give a straight hold, not a NaN.

use bevy_math::Vec2;
use serde::{Deserialize, Serialize};

use crate::bezier::CubicBez;
use crate::hermite::Hermite;

/// Knot spacing of a Catmull-Rom spline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum CatmullRomParam {
    /// `alpha = 0`: uniform knots, the classic (seed) Catmull-Rom. May cusp or loop when keys bunch up.
    #[default]
    Uniform,
    /// `alpha = 0.5`: no cusps or self-intersections within a segment.
    Centripetal,
    /// `alpha = 1`: knots spaced by chord length.
    Chordal,
}

impl CatmullRomParam {
    /// The exponent `alpha` of the knot spacing `|P_{i+1} - P_i|^alpha`.
    pub fn alpha(self) -> f32 {
        match self {
            CatmullRomParam::Uniform => 0.0,
            CatmullRomParam::Centripetal => 0.5,
            CatmullRomParam::Chordal => 1.0,
        }
    }
}

/// Key `i` with the reflected phantom keys at both ends. `points` must be non-empty.
fn key(points: &[Vec2], i: isize) -> Vec2 {
    let n = points.len() as isize;
    if n == 1 {
        return points[0];
    }
    if i < 0 {
        2.0 * points[0] - points[1]
    } else if i >= n {
        2.0 * points[(n - 1) as usize] - points[(n - 2) as usize]
    } else {
        points[i as usize]
    }
}

/// Cardinal-spline tangents `M_i = (1 - c)(P_{i+1} - P_{i-1}) / 2` with reflected end keys.
/// Non-finite tension counts as 0. Empty input gives an empty vector.
pub fn cardinal_tangents(points: &[Vec2], tension: f32) -> Vec<Vec2> {
    let c = if tension.is_finite() { tension } else { 0.0 };
    (0..points.len() as isize)
        .map(|i| (1.0 - c) * 0.5 * (key(points, i + 1) - key(points, i - 1)))
        .collect()
}

/// The `points.len() - 1` cubic segments of the cardinal spline through `points` with tension `c`.
/// One point gives a single degenerate segment at that point; no points give none.
pub fn cardinal_segments(points: &[Vec2], tension: f32) -> Vec<CubicBez> {
    let m = cardinal_tangents(points, tension);
    match points.len() {
        0 => Vec::new(),
        1 => vec![CubicBez::new(points[0], points[0], points[0], points[0])],
        n => (0..n - 1)
            .map(|i| Hermite::new(points[i], m[i], points[i + 1], m[i + 1]).to_bezier())
            .collect(),
    }
}

/// The cubic segments of the Catmull-Rom spline through `points` with the given knot spacing (see module docs).
/// One point gives a single degenerate segment; no points give none.
pub fn catmull_rom_segments(points: &[Vec2], param: CatmullRomParam) -> Vec<CubicBez> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    if n == 1 {
        return vec![CubicBez::new(points[0], points[0], points[0], points[0])];
    }
    if param == CatmullRomParam::Uniform {
        return cardinal_segments(points, 0.0);
    }
    let alpha = param.alpha();
    let spacing = |a: Vec2, b: Vec2| (a - b).length().powf(alpha);
    let max_d = points
        .windows(2)
        .map(|w| spacing(w[0], w[1]))
        .fold(0.0f32, f32::max);
    let eps = if max_d > 0.0 && max_d.is_finite() {
        max_d * 1e-6
    } else {
        1.0
    };
    (0..n - 1)
        .map(|i| {
            let i = i as isize;
            let (p0, p1, p2, p3) = (
                key(points, i - 1),
                key(points, i),
                key(points, i + 1),
                key(points, i + 2),
            );
            let mut d1 = spacing(p1, p2);
            if !(d1 >= eps) {
                d1 = 1.0;
            }
            let mut d0 = spacing(p0, p1);
            if !(d0 >= eps) {
                d0 = d1;
            }
            let mut d2 = spacing(p2, p3);
            if !(d2 >= eps) {
                d2 = d1;
            }
            let m1 = d1 * ((p1 - p0) / d0 - (p2 - p0) / (d0 + d1) + (p2 - p1) / d1);
            let m2 = d1 * ((p2 - p1) / d1 - (p3 - p1) / (d1 + d2) + (p3 - p2) / d2);
            Hermite::new(p1, m1, p2, m2).to_bezier()
        })
        .collect()
}
