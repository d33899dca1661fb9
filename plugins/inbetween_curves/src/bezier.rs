//! Bezier curves of degree 1, 2, 3 ([`LineBez`], [`QuadBez`], [`CubicBez`]) and of any degree ([`de_casteljau`]).
//!
//! A degree-n Bezier is `B(t) = sum_i C(n, i) (1-t)^(n-i) t^i P_i` (the Bernstein form), equivalently the repeated
//! linear interpolation of De Casteljau's algorithm (Demidov, *A Primer on Bezier Curves*, sections "The
//! mathematics of Bezier curves" and "de Casteljau's algorithm"). The derivative of a degree-n curve is the
//! degree-(n-1) curve on the points `n (P_{i+1} - P_i)`; splitting at `t` takes the two edges of De Casteljau's
//! triangle.
//!
//! **Parameters.** Every `eval`/`deriv` here clamps `t` to `[0, 1]` (NaN counts as 0), so the curve never
//! extrapolates. Control points are plain data and are not validated: with finite control points every result is
//! finite; with non-finite ones results are non-finite too (use [`crate::path::Path2`]'s constructors, which check).

use bevy_math::{Rect, Vec2, Vec4, Vec4Swizzles};

use crate::util::clamp01;

/// A curve parameterised over `t` in `[0, 1]`: the capability shared by the Bezier types and paths' segments.
pub trait ParamCurve {
    /// Position at `t` (clamped to `[0, 1]`, NaN counts as 0).
    fn eval(&self, t: f32) -> Vec2;
    /// First derivative `dB/dt` at `t` (clamped likewise).
    fn deriv_at(&self, t: f32) -> Vec2;
    /// Position at `t = 0`.
    fn start(&self) -> Vec2 {
        self.eval(0.0)
    }
    /// Position at `t = 1`.
    fn end(&self) -> Vec2 {
        self.eval(1.0)
    }
}

/// A straight segment `B(t) = (1-t) P0 + t P1`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct LineBez {
    /// Start.
    pub p0: Vec2,
    /// End.
    pub p1: Vec2,
}

/// A quadratic Bezier `B(t) = (1-t)^2 P0 + 2(1-t)t P1 + t^2 P2`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct QuadBez {
    /// Start.
    pub p0: Vec2,
    /// Control point.
    pub p1: Vec2,
    /// End.
    pub p2: Vec2,
}

/// A cubic Bezier `B(t) = (1-t)^3 P0 + 3(1-t)^2 t P1 + 3(1-t) t^2 P2 + t^3 P3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CubicBez {
    /// Start.
    pub p0: Vec2,
    /// First handle.
    pub p1: Vec2,
    /// Second handle.
    pub p2: Vec2,
    /// End.
    pub p3: Vec2,
}

/// A cubic in power form `a + b t + c t^2 + d t^3`: the fastest way to sample one segment many times (the same
/// form as bevy_math's `CubicSegment`). Build it with [`CubicBez::to_poly`].
///
/// Aligned to 16 bytes so that [`CubicPoly::eval`] can read `[a, b]` and `[c, d]` as two aligned four-lane vectors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(16))]
pub struct CubicPoly {
    /// Coefficients `[a, b, c, d]` of `a + b t + c t^2 + d t^3`.
    pub coeff: [Vec2; 4],
}

impl CubicPoly {
    /// Position at `t` (clamped to `[0, 1]`, NaN counts as 0).
    ///
    /// Evaluated as `p(t) = (a + c t^2) + (b + d t^2) t`, the even/odd split of Estrin's scheme (Knuth, *TAOCP*
    /// vol. 2, 4.6.4), on four lanes: `t` is broadcast and clamped in all lanes, `[a + c t^2, b + d t^2]` is one
    /// four-lane multiply-add of `[c, d]` and `[a, b]` (read straight from memory, the struct being 16-byte
    /// aligned), and the odd half times `t` is added to the even half. It is chosen over Horner's form with a scalar
    /// clamp, which is slower than bevy_math's unclamped `CubicSegment::position` (BENCHMARKS.md, "inbetween_curves").
    ///
    /// The lane-wise clamp relies on SSE's `maxps` returning its second operand (0) when the first is NaN, as
    /// glam's `Vec4::max` does on x86 (and its scalar and `core::simd` back ends do too); elsewhere (NEON's
    /// `vmaxq_f32` propagates NaN) `t` is clamped as a scalar first. The result is the same either way.
    #[inline(always)]
    pub fn eval(&self, t: f32) -> Vec2 {
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        let tv = Vec4::splat(t).max(Vec4::ZERO).min(Vec4::ONE);
        #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
        let tv = Vec4::splat(clamp01(t));
        let [a, b, c, d] = self.coeff;
        let even_odd = Vec4::new(a.x, a.y, b.x, b.y) + Vec4::new(c.x, c.y, d.x, d.y) * (tv * tv);
        even_odd.xy() + (even_odd * tv).zw()
    }

    /// Derivative at `t` (clamped): `b + 2ct + 3dt^2`.
    #[inline(always)]
    pub fn deriv_at(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        let [_, b, c, d] = self.coeff;
        b + (c * 2.0 + d * (3.0 * t)) * t
    }
}

/// Evaluates a Bezier of any degree at `t` (clamped to `[0, 1]`) by De Casteljau's algorithm.
///
/// Returns `None` for an empty slice. Degrees up to 15 use a stack buffer; higher degrees allocate once.
pub fn de_casteljau(points: &[Vec2], t: f32) -> Option<Vec2> {
    let t = clamp01(t);
    let n = points.len();
    if n == 0 {
        return None;
    }
    let mut stack = [Vec2::ZERO; 16];
    let mut heap;
    let buf: &mut [Vec2] = if n <= 16 {
        stack[..n].copy_from_slice(points);
        &mut stack[..n]
    } else {
        heap = points.to_vec();
        &mut heap
    };
    for level in (1..n).rev() {
        for i in 0..level {
            buf[i] = buf[i].lerp(buf[i + 1], t);
        }
    }
    Some(buf[0])
}

/// Splits a Bezier of any degree at `t` (clamped) into the control points of its two halves, by De Casteljau.
/// Returns two empty vectors for an empty slice.
pub fn split_points(points: &[Vec2], t: f32) -> (Vec<Vec2>, Vec<Vec2>) {
    let t = clamp01(t);
    let n = points.len();
    let mut buf = points.to_vec();
    let mut left = Vec::with_capacity(n);
    let mut right = Vec::with_capacity(n);
    for level in (0..n).rev() {
        left.push(buf[0]);
        right.push(buf[level]);
        for i in 0..level {
            buf[i] = buf[i].lerp(buf[i + 1], t);
        }
    }
    right.reverse();
    (left, right)
}

impl LineBez {
    /// A segment from `p0` to `p1`.
    pub const fn new(p0: Vec2, p1: Vec2) -> Self {
        Self { p0, p1 }
    }
    /// Splits at `t` (clamped).
    pub fn split(&self, t: f32) -> (Self, Self) {
        let m = self.eval(t);
        (Self::new(self.p0, m), Self::new(m, self.p1))
    }
    /// Exact length `|P1 - P0|`.
    pub fn arclen(&self) -> f32 {
        (self.p1 - self.p0).length()
    }
    /// Axis-aligned bounds.
    pub fn bounds(&self) -> Rect {
        Rect::from_corners(self.p0, self.p1)
    }
    /// Nearest point to `p`: projection clamped to the segment (`t = 0` for a zero-length segment).
    pub fn nearest(&self, p: Vec2) -> Nearest {
        let d = self.p1 - self.p0;
        let l2 = d.length_squared();
        let t = if l2 > 0.0 {
            clamp01((p - self.p0).dot(d) / l2)
        } else {
            0.0
        };
        Nearest {
            t,
            distance_sq: self.eval(t).distance_squared(p),
        }
    }
    /// Degree-elevated to a cubic (the same curve).
    pub fn to_cubic(&self) -> CubicBez {
        CubicBez::new(
            self.p0,
            self.p0.lerp(self.p1, 1.0 / 3.0),
            self.p0.lerp(self.p1, 2.0 / 3.0),
            self.p1,
        )
    }
}

impl ParamCurve for LineBez {
    #[inline]
    fn eval(&self, t: f32) -> Vec2 {
        self.p0.lerp(self.p1, clamp01(t))
    }
    #[inline]
    fn deriv_at(&self, _t: f32) -> Vec2 {
        self.p1 - self.p0
    }
}

impl QuadBez {
    /// A quadratic from its three control points.
    pub const fn new(p0: Vec2, p1: Vec2, p2: Vec2) -> Self {
        Self { p0, p1, p2 }
    }
    /// Evaluation by De Casteljau (two levels of lerp); same curve as [`ParamCurve::eval`] (Bernstein form).
    pub fn eval_de_casteljau(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        let a = self.p0.lerp(self.p1, t);
        let b = self.p1.lerp(self.p2, t);
        a.lerp(b, t)
    }
    /// The derivative curve `2(P1 - P0), 2(P2 - P1)`.
    pub fn deriv(&self) -> LineBez {
        LineBez::new(2.0 * (self.p1 - self.p0), 2.0 * (self.p2 - self.p1))
    }
    /// Splits at `t` (clamped) by De Casteljau.
    pub fn split(&self, t: f32) -> (Self, Self) {
        let t = clamp01(t);
        let a = self.p0.lerp(self.p1, t);
        let b = self.p1.lerp(self.p2, t);
        let m = a.lerp(b, t);
        (Self::new(self.p0, a, m), Self::new(m, b, self.p2))
    }
    /// Exact axis-aligned bounds: the end points plus the interior extremum of each axis
    /// (`t = (P0 - P1) / (P0 - 2 P1 + P2)` per axis, where that lies in `(0, 1)`).
    pub fn bounds(&self) -> Rect {
        let mut r = Rect::from_corners(self.p0, self.p2);
        for axis in 0..2 {
            let den = self.p0[axis] - 2.0 * self.p1[axis] + self.p2[axis];
            if den != 0.0 {
                let t = (self.p0[axis] - self.p1[axis]) / den;
                if t > 0.0 && t < 1.0 {
                    r = r.union_point(self.eval(t));
                }
            }
        }
        r
    }
    /// Degree-elevated to a cubic: `P0, P0 + 2/3 (P1 - P0), P2 + 2/3 (P1 - P2), P2`.
    pub fn to_cubic(&self) -> CubicBez {
        CubicBez::new(
            self.p0,
            self.p0 + (2.0 / 3.0) * (self.p1 - self.p0),
            self.p2 + (2.0 / 3.0) * (self.p1 - self.p2),
            self.p2,
        )
    }
    /// Nearest point to `p` (see [`CubicBez::nearest`] for the method).
    pub fn nearest(&self, p: Vec2) -> Nearest {
        nearest_generic(self, p)
    }
}

impl ParamCurve for QuadBez {
    #[inline]
    fn eval(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        let mt = 1.0 - t;
        self.p0 * (mt * mt) + self.p1 * (2.0 * mt * t) + self.p2 * (t * t)
    }
    #[inline]
    fn deriv_at(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        2.0 * ((self.p1 - self.p0) * (1.0 - t) + (self.p2 - self.p1) * t)
    }
}

impl CubicBez {
    /// A cubic from its four control points.
    pub const fn new(p0: Vec2, p1: Vec2, p2: Vec2, p3: Vec2) -> Self {
        Self { p0, p1, p2, p3 }
    }

    /// The four control points as an array.
    pub const fn points(&self) -> [Vec2; 4] {
        [self.p0, self.p1, self.p2, self.p3]
    }

    /// `true` if all control points are finite.
    pub fn is_finite(&self) -> bool {
        self.points().iter().all(|p| p.is_finite())
    }

    /// Evaluation by De Casteljau (three levels of lerp; numerically the most stable form).
    pub fn eval_de_casteljau(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        let a = self.p0.lerp(self.p1, t);
        let b = self.p1.lerp(self.p2, t);
        let c = self.p2.lerp(self.p3, t);
        let ab = a.lerp(b, t);
        let bc = b.lerp(c, t);
        ab.lerp(bc, t)
    }

    /// The power-form coefficients, for the fastest repeated evaluation:
    /// `a = P0, b = 3(P1 - P0), c = 3(P2 - 2P1 + P0), d = P3 - 3P2 + 3P1 - P0`.
    pub fn to_poly(&self) -> CubicPoly {
        let [p0, p1, p2, p3] = self.points();
        CubicPoly {
            coeff: [
                p0,
                3.0 * (p1 - p0),
                3.0 * (p2 - 2.0 * p1 + p0),
                p3 - 3.0 * p2 + 3.0 * p1 - p0,
            ],
        }
    }

    /// The derivative curve, the quadratic on `3(P1 - P0), 3(P2 - P1), 3(P3 - P2)`.
    pub fn deriv(&self) -> QuadBez {
        QuadBez::new(
            3.0 * (self.p1 - self.p0),
            3.0 * (self.p2 - self.p1),
            3.0 * (self.p3 - self.p2),
        )
    }

    /// Second derivative at `t` (clamped): `6[(1-t)(P2 - 2P1 + P0) + t(P3 - 2P2 + P1)]`.
    pub fn deriv2_at(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        6.0 * ((self.p2 - 2.0 * self.p1 + self.p0) * (1.0 - t)
            + (self.p3 - 2.0 * self.p2 + self.p1) * t)
    }

    /// Splits at `t` (clamped) into two cubics that together trace this one, by De Casteljau.
    pub fn split(&self, t: f32) -> (Self, Self) {
        let t = clamp01(t);
        let a = self.p0.lerp(self.p1, t);
        let b = self.p1.lerp(self.p2, t);
        let c = self.p2.lerp(self.p3, t);
        let ab = a.lerp(b, t);
        let bc = b.lerp(c, t);
        let m = ab.lerp(bc, t);
        (Self::new(self.p0, a, ab, m), Self::new(m, bc, c, self.p3))
    }

    /// The part of the curve between `t0` and `t1` (both clamped; `t0 > t1` gives the reversed piece).
    pub fn subsegment(&self, t0: f32, t1: f32) -> Self {
        let (t0, t1) = (clamp01(t0), clamp01(t1));
        // Blossoming: the control points of [t0, t1] are B(t0,t0,t0), B(t0,t0,t1), B(t0,t1,t1), B(t1,t1,t1).
        let blossom = |u: f32, v: f32, w: f32| {
            let a = self.p0.lerp(self.p1, u);
            let b = self.p1.lerp(self.p2, u);
            let c = self.p2.lerp(self.p3, u);
            let ab = a.lerp(b, v);
            let bc = b.lerp(c, v);
            ab.lerp(bc, w)
        };
        Self::new(
            self.eval(t0),
            blossom(t0, t0, t1),
            blossom(t0, t1, t1),
            self.eval(t1),
        )
    }

    /// Exact axis-aligned bounds: the end points plus each axis's interior extrema, the roots in `(0, 1)` of the
    /// quadratic derivative (solved with the numerically stable quadratic formula).
    pub fn bounds(&self) -> Rect {
        let mut r = Rect::from_corners(self.p0, self.p3);
        let dq = self.deriv();
        for axis in 0..2 {
            // B'(t) = a t^2 + b t + c in power form for this axis.
            let (q0, q1, q2) = (dq.p0[axis] as f64, dq.p1[axis] as f64, dq.p2[axis] as f64);
            let a = q0 - 2.0 * q1 + q2;
            let b = 2.0 * (q1 - q0);
            let c = q0;
            for t in solve_quadratic(a, b, c).into_iter().flatten() {
                if t > 0.0 && t < 1.0 {
                    r = r.union_point(self.eval(t as f32));
                }
            }
        }
        r
    }

    /// Nearest point of the curve to `p`.
    ///
    /// Minimises `|B(t) - p|^2`: the curve is sampled at 17 evenly spaced parameters, and around the best samples
    /// Newton's method on `(B(t) - p) . B'(t) = 0` refines `t` (a step that leaves the neighbouring samples'
    /// bracket is replaced by a golden-section step). The ends are always candidates. Accurate to about 1e-6 in
    /// `t` for curves without near-tangential ties; exactly 0 distance is found for points on the curve.
    pub fn nearest(&self, p: Vec2) -> Nearest {
        nearest_generic(self, p)
    }

    /// The same curve traversed from `P3` to `P0`.
    pub fn reversed(&self) -> Self {
        Self::new(self.p3, self.p2, self.p1, self.p0)
    }

    /// Arc length to relative `accuracy`; see [`crate::arclen::arclen`].
    pub fn arclen(&self, accuracy: f64) -> f64 {
        crate::arclen::arclen(self, accuracy)
    }

    /// Parameter at arc length `s` from the start; see [`crate::arclen::inv_arclen`].
    pub fn inv_arclen(&self, s: f64, accuracy: f64) -> f32 {
        crate::arclen::inv_arclen(self, s, accuracy)
    }
}

impl ParamCurve for CubicBez {
    /// Bernstein form, the fixed-degree fast path.
    #[inline(always)]
    fn eval(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        let mt = 1.0 - t;
        let mt2 = mt * mt;
        let t2 = t * t;
        self.p0 * (mt2 * mt)
            + (self.p1 * (3.0 * mt2) + self.p2 * (3.0 * mt * t)) * t
            + self.p3 * (t2 * t)
    }
    #[inline(always)]
    fn deriv_at(&self, t: f32) -> Vec2 {
        let t = clamp01(t);
        let mt = 1.0 - t;
        3.0 * ((self.p1 - self.p0) * (mt * mt)
            + (self.p2 - self.p1) * (2.0 * mt * t)
            + (self.p3 - self.p2) * (t * t))
    }
}

/// Result of a nearest-point query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// Parameter of the nearest point, in `[0, 1]`.
    pub t: f32,
    /// Squared distance from the query point to the curve.
    pub distance_sq: f32,
}

/// Real roots of `a x^2 + b x + c` (degenerating to the linear case when `a` is negligible).
fn solve_quadratic(a: f64, b: f64, c: f64) -> [Option<f64>; 2] {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 || !scale.is_finite() {
        return [None, None];
    }
    if a.abs() <= 1e-12 * scale {
        return if b != 0.0 {
            [Some(-c / b), None]
        } else {
            [None, None]
        };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return [None, None];
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let r1 = q / a;
    let r2 = if q != 0.0 { c / q } else { r1 };
    [Some(r1), Some(r2)]
}

fn nearest_generic<C: ParamCurve>(c: &C, p: Vec2) -> Nearest {
    const N: usize = 16;
    let dist = |t: f32| c.eval(t).distance_squared(p);
    let mut best = Nearest {
        t: 0.0,
        distance_sq: dist(0.0),
    };
    let samples: [f32; N + 1] = core::array::from_fn(|i| dist(i as f32 / N as f32));
    for (i, &d) in samples.iter().enumerate() {
        if d < best.distance_sq {
            best = Nearest {
                t: i as f32 / N as f32,
                distance_sq: d,
            };
        }
    }
    // Refine around every local minimum of the samples.
    for i in 0..=N {
        let left = if i > 0 { samples[i - 1] } else { f32::INFINITY };
        let right = if i < N { samples[i + 1] } else { f32::INFINITY };
        if samples[i] <= left && samples[i] <= right {
            let lo = (i.saturating_sub(1)) as f32 / N as f32;
            let hi = ((i + 1).min(N)) as f32 / N as f32;
            let cand = refine_nearest(c, p, lo, hi, i as f32 / N as f32);
            if cand.distance_sq < best.distance_sq {
                best = cand;
            }
        }
    }
    best
}

/// Newton on `g(t) = (B(t) - p) . B'(t)` with a golden-section fallback inside `[lo, hi]`.
fn refine_nearest<C: ParamCurve>(c: &C, p: Vec2, mut lo: f32, mut hi: f32, mut t: f32) -> Nearest {
    let dist = |t: f32| c.eval(t).distance_squared(p);
    for _ in 0..24 {
        let h = 1e-3f32;
        let g = |t: f32| (c.eval(t) - p).dot(c.deriv_at(t));
        let gt = g(t);
        // g'(t) by a central difference of g (keeps the trait to first derivatives).
        let dg =
            (g((t + h).min(1.0)) - g((t - h).max(0.0))) / ((t + h).min(1.0) - (t - h).max(0.0));
        let next = t - gt / dg;
        if dg > 0.0 && next.is_finite() && next > lo && next < hi {
            if (next - t).abs() < 1e-7 {
                t = next;
                break;
            }
            t = next;
        } else {
            // Golden-section step towards the smaller end.
            let a = lo + 0.381_966 * (hi - lo);
            let b = hi - 0.381_966 * (hi - lo);
            if dist(a) < dist(b) {
                hi = b;
            } else {
                lo = a;
            }
            t = 0.5 * (lo + hi);
            if hi - lo < 1e-7 {
                break;
            }
        }
    }
    let t = clamp01(t);
    Nearest {
        t,
        distance_sq: dist(t),
    }
}
