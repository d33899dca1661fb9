//! Cubic Hermite segments: a curve given by its end points and end tangents.
//!
//! `H(t) = h00(t) P0 + h10(t) M0 + h01(t) P1 + h11(t) M1` with the Hermite basis
//! `h00 = 2t^3 - 3t^2 + 1`, `h10 = t^3 - 2t^2 + t`, `h01 = -2t^3 + 3t^2`, `h11 = t^3 - t^2`
//! (Nait-Charif, *Interpolation* lecture notes; Catmull & Rom 1974 build on the same form). `H(0) = P0`, `H(1) = P1`,
//! `H'(0) = M0`, `H'(1) = M1`. It is the cubic Bezier `P0, P0 + M0/3, P1 - M1/3, P1`, which is how paths store it.

use bevy_math::Vec2;

use crate::bezier::{CubicBez, ParamCurve};
use crate::util::clamp01;

/// A cubic Hermite segment from `p0` (leaving with tangent `m0`) to `p1` (arriving with tangent `m1`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Hermite {
    /// Start point.
    pub p0: Vec2,
    /// Tangent (velocity `dH/dt`) at the start.
    pub m0: Vec2,
    /// End point.
    pub p1: Vec2,
    /// Tangent at the end.
    pub m1: Vec2,
}

impl Hermite {
    /// A segment from its end points and tangents.
    pub const fn new(p0: Vec2, m0: Vec2, p1: Vec2, m1: Vec2) -> Self {
        Self { p0, m0, p1, m1 }
    }

    /// The same curve as a cubic Bezier: `P0, P0 + M0/3, P1 - M1/3, P1`.
    pub fn to_bezier(&self) -> CubicBez {
        CubicBez::new(
            self.p0,
            self.p0 + self.m0 / 3.0,
            self.p1 - self.m1 / 3.0,
            self.p1,
        )
    }

    /// The Hermite basis `[h00, h10, h01, h11]` at `t` (clamped to `[0, 1]`).
    pub fn basis(t: f32) -> [f32; 4] {
        let t = clamp01(t);
        let t2 = t * t;
        let t3 = t2 * t;
        [
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        ]
    }
}

impl ParamCurve for Hermite {
    fn eval(&self, t: f32) -> Vec2 {
        let [h00, h10, h01, h11] = Hermite::basis(t);
        self.p0 * h00 + self.m0 * h10 + self.p1 * h01 + self.m1 * h11
    }
    fn deriv_at(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        let t2 = t * t;
        self.p0 * (6.0 * t2 - 6.0 * t)
            + self.m0 * (3.0 * t2 - 4.0 * t + 1.0)
            + self.p1 * (-6.0 * t2 + 6.0 * t)
            + self.m1 * (3.0 * t2 - 2.0 * t)
    }
}
