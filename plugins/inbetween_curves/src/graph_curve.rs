//! Graph-editor curves: one value component in time, a cubic Bezier in (frame, value) per segment, with
//! handles owned by the keys (as Blender's F-curves, Spine's and After Effects' graph editors).
//!
//! **A segment** from key 0 at `(f0, v0)` to key 1 at `(f1, v1)` has the control points
//! `P0 = (f0, v0)`, `P1 = P0 + (r.dt, r.dv)` (key 0's right handle), `P2 = P3 + (l.dt, l.dv)` (key 1's
//! left handle), `P3 = (f1, v1)`. Time must stay a function of the curve parameter: a right handle's `dt`
//! is clamped to `>= 0`, a left one's to `<= 0` (NaN counts as 0), and when the two handles together reach
//! further than the segment (`r.dt - l.dt > f1 - f0`) both are scaled down by the same factor
//! `(f1 - f0) / (r.dt - l.dt)`, time and value alike, so the curve keeps its tangent directions (Blender's
//! `correct_bezpart`, `source/blender/blenkernel/intern/fcurve.cc`). Then `x1 = r.dt / h` and
//! `x2 = 1 + l.dt / h` lie in `[0, 1]` with `h = f1 - f0`, the normalised time polynomial
//! `x(s) = 3(1-s)^2 s x1 + 3(1-s) s^2 x2 + s^3` is monotone, and `x(s) = (f - f0) / h` is solved by Newton's
//! method inside a bisection bracket, the solver of [`crate::CubicBezierTiming`]. The value is the Bernstein
//! form `v(s) = (1-s)^3 v0 + 3(1-s)^2 s (v0 + r.dv) + 3(1-s) s^2 (v1 + l.dv) + s^3 v1`, in f64.
//!
//! **Handle kinds** ([`HandleKind`], Blender's names and meanings, `BKE_nurb_handle_calc` in
//! `source/blender/blenkernel/intern/curve.cc`). Automatic sides are derived from the neighbouring keys,
//! never stored ([`auto_sides`], [`vector_side`]); the others keep their `(dt, dv)`:
//! * `Auto`: slope `m = (v_next - v_prev) / (f_next - f_prev)`; zero at the first and last key (Blender
//!   flattens automatic end handles under constant extrapolation, `BKE_fcurve_handles_recalc_ex`).
//!   Left `dt = -(f - f_prev) / 3`, right `dt = (f_next - f) / 3`, `dv = m dt` on each side, so with
//!   automatic handles on both ends a segment's time is linear in `s` and the segment is the cubic Hermite
//!   with end slopes `m0`, `m1`.
//! * `AutoClamped` (the default): as `Auto`, but `m = 0` at a local extreme (`v >= ` both neighbours or
//!   `<=` both), and otherwise `|m|` is limited to `3 min(|d_prev|, |d_next|)` where `d` are the secant
//!   slopes of the two adjacent segments. Then on every segment `alpha = m0 / d` and `beta = m1 / d` lie in
//!   `[0, 3]`, inside the region where a cubic Hermite is monotone (Fritsch & Carlson 1980, "Monotone
//!   piecewise cubic interpolation", SIAM J. Numer. Anal. 17(2), 238-246, the square `0 <= alpha, beta <= 3`):
//!   monotone key values give a monotone curve, and no segment overshoots its keys.
//! * `Vector`: points at the neighbour on its side, one third of the way: `(dt, dv) = (f_n - f, v_n - v) / 3`.
//! * `Aligned`: stored, and turned collinear with (opposite to) the other side of its key, keeping its own
//!   length, whenever that key's handles are edited.
//! * `Free`: stored as is.
//!
//! A side with no neighbour (the first key's left, the last key's right) never shapes a segment; it gets the
//! mirror image of the other side's length, flat, so that an editor has something to draw.

use serde::{Deserialize, Serialize};

use crate::timing::{bez1, solve_monotone_cubic};

/// How a handle side is set (Blender's handle types).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum HandleKind {
    /// Smooth, with zero slope at local extremes and no overshoot between monotone keys (derived).
    #[default]
    AutoClamped,
    /// Smooth: the slope of the line through the two neighbours (derived).
    Auto,
    /// Points at the neighbouring key, a third of the way (derived).
    Vector,
    /// Stored; stays collinear with the key's other side.
    Aligned,
    /// Stored; independent of the other side.
    Free,
}

impl HandleKind {
    /// Every kind, in the order a menu lists them.
    pub const ALL: [HandleKind; 5] = [
        HandleKind::AutoClamped,
        HandleKind::Auto,
        HandleKind::Vector,
        HandleKind::Aligned,
        HandleKind::Free,
    ];

    /// True for the kinds whose `(dt, dv)` are derived from the neighbours (`Auto`, `AutoClamped`, `Vector`).
    pub const fn is_automatic(self) -> bool {
        matches!(
            self,
            HandleKind::Auto | HandleKind::AutoClamped | HandleKind::Vector
        )
    }

    /// A short name for menus.
    pub const fn label(self) -> &'static str {
        match self {
            HandleKind::AutoClamped => "Auto clamped",
            HandleKind::Auto => "Auto",
            HandleKind::Vector => "Vector",
            HandleKind::Aligned => "Aligned",
            HandleKind::Free => "Free",
        }
    }
}

/// The side of a key a handle is on: `Left` shapes the segment arriving at the key, `Right` the one leaving.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    /// Towards the previous key (`dt <= 0`).
    Left,
    /// Towards the next key (`dt >= 0`).
    Right,
}

impl Side {
    /// The other side.
    pub const fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// `dt` clamped to this side (left `<= 0`, right `>= 0`); NaN becomes 0.
    #[inline]
    pub fn clamp_dt(self, dt: f32) -> f32 {
        match self {
            Side::Left if dt < 0.0 => dt,
            Side::Right if dt > 0.0 => dt,
            _ => 0.0,
        }
    }
}

/// One handle side of one value component of a key: its kind and its offset from the key in
/// (frames, value units).
///
/// Equality ignores the offsets of automatic kinds: they are derived from the neighbours, so two keys that
/// differ only in stale derived numbers are the same key.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct Handle {
    /// How the offset is set.
    pub kind: HandleKind,
    /// Offset in frames (`<= 0` on the left side, `>= 0` on the right).
    pub dt: f32,
    /// Offset in value units.
    pub dv: f32,
}

impl PartialEq for Handle {
    fn eq(&self, other: &Self) -> bool {
        self.kind == other.kind
            && (self.kind.is_automatic() || (self.dt == other.dt && self.dv == other.dv))
    }
}

impl Handle {
    /// A handle of `kind` at offset `(dt, dv)`.
    pub const fn new(kind: HandleKind, dt: f32, dv: f32) -> Self {
        Self { kind, dt, dv }
    }

    /// Euclidean length of the offset in (frame, value) units.
    pub fn length(&self) -> f32 {
        (self.dt * self.dt + self.dv * self.dv).sqrt()
    }
}

/// Both sides of one value component of a key.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct KeySides {
    /// Towards the previous key.
    pub left: Handle,
    /// Towards the next key.
    pub right: Handle,
}

impl KeySides {
    /// The side `side`.
    pub fn get(&self, side: Side) -> &Handle {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }

    /// The side `side`, to change.
    pub fn get_mut(&mut self, side: Side) -> &mut Handle {
        match side {
            Side::Left => &mut self.left,
            Side::Right => &mut self.right,
        }
    }

    /// True when both sides are the default (`AutoClamped`): nothing to store.
    pub fn is_default(&self) -> bool {
        self.left.kind == HandleKind::AutoClamped && self.right.kind == HandleKind::AutoClamped
    }
}

/// The value at frame `f` of the segment from `(f0, v0)` with right handle `right` to `(f1, v1)` with left
/// handle `left` (see the module docs: handles clamped to their side, scaled down when they overlap in time,
/// then Newton in a bisection bracket). Exactly `v0` at `f <= f0` and `v1` at `f >= f1`; NaN `f` counts as
/// `f0`; a zero-length or reversed segment (`f1 <= f0`) gives `v0` before `f1` and `v1` from it. With finite
/// input the result is finite.
pub fn segment_value(
    (f0, v0): (f32, f32),
    right: (f32, f32),
    (f1, v1): (f32, f32),
    left: (f32, f32),
    f: f32,
) -> f32 {
    if !(f > f0) {
        return v0;
    }
    if f >= f1 {
        return v1;
    }
    let h = f1 as f64 - f0 as f64;
    if !(h > 0.0) {
        return v0;
    }
    let finite = |x: f32| if x.is_finite() { x as f64 } else { 0.0 };
    let (mut a_dt, mut a_dv) = (finite(Side::Right.clamp_dt(right.0)), finite(right.1));
    let (mut b_dt, mut b_dv) = (finite(Side::Left.clamp_dt(left.0)), finite(left.1));
    let reach = a_dt - b_dt;
    if reach > h {
        let k = h / reach;
        a_dt *= k;
        a_dv *= k;
        b_dt *= k;
        b_dv *= k;
    }
    let x1 = (a_dt / h).clamp(0.0, 1.0);
    let x2 = (1.0 + b_dt / h).clamp(0.0, 1.0);
    let x = ((f as f64 - f0 as f64) / h).clamp(0.0, 1.0);
    // Newton starts at s = x, which is the answer when both handles are automatic (x(s) = s).
    let s = solve_monotone_cubic(x1, x2, x);
    debug_assert!((bez1(x1, x2, s) - x).abs() < 1e-6);
    let (v0, v1) = (v0 as f64, v1 as f64);
    let (p1, p2) = (v0 + a_dv, v1 + b_dv);
    let ms = 1.0 - s;
    let v = ms * ms * ms * v0 + 3.0 * ms * ms * s * p1 + 3.0 * ms * s * s * p2 + s * s * s * v1;
    if v.is_finite() { v as f32 } else { v0 as f32 }
}

/// The slope at a key of the automatic kinds (see the module docs): `clamped` for `AutoClamped`. Zero at an
/// end (no `prev` or no `next`) and when a neighbour shares the key's frame.
pub fn auto_slope(
    prev: Option<(f32, f32)>,
    (f, v): (f32, f32),
    next: Option<(f32, f32)>,
    clamped: bool,
) -> f32 {
    let (Some((fp, vp)), Some((fn_, vn))) = (prev, next) else {
        return 0.0;
    };
    let (fp, vp, f, v, fn_, vn) = (
        fp as f64, vp as f64, f as f64, v as f64, fn_ as f64, vn as f64,
    );
    if !(f > fp && fn_ > f) {
        return 0.0;
    }
    let m = (vn - vp) / (fn_ - fp);
    if !clamped {
        return finite_or_zero(m);
    }
    if (v >= vp && v >= vn) || (v <= vp && v <= vn) {
        return 0.0;
    }
    // Strictly monotone through the key: both secants have m's sign and are non-zero.
    let d0 = (v - vp) / (f - fp);
    let d1 = (vn - v) / (fn_ - f);
    let limit = 3.0 * d0.abs().min(d1.abs());
    finite_or_zero(m.clamp(-limit, limit))
}

fn finite_or_zero(x: f64) -> f32 {
    let x = x as f32;
    if x.is_finite() { x } else { 0.0 }
}

/// The two sides an automatic kind gives a key (`clamped` for `AutoClamped`): slope [`auto_slope`], lengths a
/// third of each adjacent segment (a missing side mirrors the other; a lone key gets one frame).
pub fn auto_sides(
    prev: Option<(f32, f32)>,
    key: (f32, f32),
    next: Option<(f32, f32)>,
    clamped: bool,
) -> ((f32, f32), (f32, f32)) {
    let m = auto_slope(prev, key, next, clamped);
    let (l, r) = side_lengths(prev, key, next);
    ((-l, -l * m), (r, r * m))
}

/// The time lengths of a key's two sides for automatic kinds: a third of each adjacent segment; a missing side
/// mirrors the other, and a lone key gets one frame on each side.
fn side_lengths(
    prev: Option<(f32, f32)>,
    (f, _): (f32, f32),
    next: Option<(f32, f32)>,
) -> (f32, f32) {
    let third = |a: f32, b: f32| ((b - a) / 3.0).max(0.0);
    match (prev, next) {
        (Some(p), Some(n)) => (third(p.0, f), third(f, n.0)),
        (Some(p), None) => (third(p.0, f), third(p.0, f)),
        (None, Some(n)) => (third(f, n.0), third(f, n.0)),
        (None, None) => (1.0, 1.0),
    }
}

/// A `Vector` side: towards the neighbour on `side`, a third of the way; with no neighbour there, flat with the
/// mirrored length of the other side.
pub fn vector_side(
    prev: Option<(f32, f32)>,
    key: (f32, f32),
    next: Option<(f32, f32)>,
    side: Side,
) -> (f32, f32) {
    let (f, v) = key;
    let towards = match side {
        Side::Left => prev,
        Side::Right => next,
    };
    match towards {
        Some((fn_, vn)) => ((fn_ - f) / 3.0, (vn - v) / 3.0),
        None => {
            let (l, r) = side_lengths(prev, key, next);
            match side {
                Side::Left => (-l, 0.0),
                Side::Right => (r, 0.0),
            }
        }
    }
}

/// `own` turned to point opposite `other`, keeping its own length (an `Aligned` side following the other side
/// of its key). Unchanged when `other` has no direction (zero length) or anything is not finite.
pub fn aligned_to(other: (f32, f32), own: (f32, f32)) -> (f32, f32) {
    let len_other = (other.0 * other.0 + other.1 * other.1).sqrt();
    let len_own = (own.0 * own.0 + own.1 * own.1).sqrt();
    if !(len_other > 0.0) || !len_other.is_finite() || !len_own.is_finite() {
        return own;
    }
    let k = -len_own / len_other;
    (other.0 * k, other.1 * k)
}

/// Recomputes the derived sides of one component of a key from its neighbours (`None` at an end):
/// automatic kinds get their offsets ([`auto_sides`], [`vector_side`]); stored sides (`Aligned`,
/// `Free`) keep theirs, only clamped to their side. So a document's stored handles load and save
/// unchanged; an `Aligned` side is turned collinear when its key's handles are edited (see
/// `inbetween_keyframes::Track::move_handle`), not when a neighbour moves.
pub fn derive_sides(
    prev: Option<(f32, f32)>,
    key: (f32, f32),
    next: Option<(f32, f32)>,
    sides: &mut KeySides,
) {
    for side in [Side::Left, Side::Right] {
        let h = sides.get_mut(side);
        let (dt, dv) = match h.kind {
            HandleKind::Auto | HandleKind::AutoClamped => {
                let (l, r) = auto_sides(prev, key, next, h.kind == HandleKind::AutoClamped);
                match side {
                    Side::Left => l,
                    Side::Right => r,
                }
            }
            HandleKind::Vector => vector_side(prev, key, next, side),
            HandleKind::Aligned | HandleKind::Free => (h.dt, h.dv),
        };
        h.dt = side.clamp_dt(dt);
        h.dv = if dv.is_finite() { dv } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lerp_seg(f: f32) -> f32 {
        // Auto handles on a straight line: the line.
        segment_value(
            (0.0, 0.0),
            (10.0 / 3.0, 10.0 / 3.0),
            (10.0, 10.0),
            (-10.0 / 3.0, -10.0 / 3.0),
            f,
        )
    }

    #[test]
    fn straight_handles_give_the_line() {
        for i in 0..=100 {
            let f = i as f32 / 10.0;
            assert!((lerp_seg(f) - f).abs() < 1e-5, "{f}");
        }
    }

    #[test]
    fn ends_are_exact() {
        let right = (2.0, 7.0);
        let left = (-1.0, -3.0);
        assert_eq!(
            segment_value((2.0, 1.5), right, (8.0, -4.0), left, 2.0),
            1.5
        );
        assert_eq!(
            segment_value((2.0, 1.5), right, (8.0, -4.0), left, 8.0),
            -4.0
        );
        assert_eq!(
            segment_value((2.0, 1.5), right, (8.0, -4.0), left, f32::NAN),
            1.5
        );
    }

    #[test]
    fn matches_the_bernstein_form_against_a_dense_parameter_scan() {
        // Free handles that bend time: compare with the curve traced by its parameter.
        let (p0, p1, p2, p3) = ((0.0f64, 1.0f64), (5.0, 4.0), (6.0, -2.0), (10.0, 3.0));
        let bern = |s: f64, a: f64, b: f64, c: f64, d: f64| {
            let m = 1.0 - s;
            m * m * m * a + 3.0 * m * m * s * b + 3.0 * m * s * s * c + s * s * s * d
        };
        for i in 1..200 {
            let s = i as f64 / 200.0;
            let x = bern(s, p0.0, p1.0, p2.0, p3.0);
            let y = bern(s, p0.1, p1.1, p2.1, p3.1);
            let got = segment_value((0.0, 1.0), (5.0, 3.0), (10.0, 3.0), (-4.0, -5.0), x as f32);
            assert!((got as f64 - y).abs() < 1e-4, "s {s}: {got} vs {y}");
        }
    }

    #[test]
    fn handles_that_run_time_backwards_are_clamped_and_scaled() {
        // Right handle pointing back in time, left past the start: still a function of time, finite.
        // They act as zero-length in time (dt clamped to 0), so the value still runs from 0 to 10.
        for i in 0..=1000 {
            let f = i as f32 / 100.0;
            let v = segment_value((0.0, 0.0), (-5.0, 8.0), (10.0, 10.0), (30.0, -2.0), f);
            assert!(v.is_finite());
        }
        assert_eq!(
            segment_value((0.0, 0.0), (-5.0, 8.0), (10.0, 10.0), (30.0, -2.0), 10.0),
            10.0
        );
        // Overlapping handles (reach 16 over 10 frames) are scaled to reach exactly 10: time stays monotone, so
        // a sample at every frame fraction is well defined and continuous.
        let g = |f: f32| segment_value((0.0, 0.0), (8.0, 20.0), (10.0, 10.0), (-8.0, -20.0), f);
        let mut prev = g(0.0);
        for i in 1..=1000 {
            let v = g(i as f32 / 100.0);
            assert!(v.is_finite());
            assert!((v - prev).abs() < 1.0, "jump at {i}: {prev} -> {v}");
            prev = v;
        }
        // The scaled curve is the scaled control polygon: P1 = (5, 12.5), P2 = (5, -2.5) + (10, 10)... at the
        // midpoint of time (s = 1/2 by symmetry) the value is the mean of the symmetric polygon: 5.
        assert!((g(5.0) - 5.0).abs() < 1e-4, "{}", g(5.0));
    }

    #[test]
    fn zero_length_and_non_finite_segments_give_no_nan() {
        for f in [-1.0, 0.0, 0.5, 1.0, f32::NAN, f32::INFINITY] {
            let v = segment_value((3.0, 1.0), (1.0, 1.0), (3.0, 2.0), (-1.0, 1.0), f);
            assert!(v.is_finite(), "{f}");
            let v = segment_value(
                (0.0, 1.0),
                (f32::NAN, f32::INFINITY),
                (4.0, 2.0),
                (f32::NAN, 1.0),
                2.0,
            );
            assert!(v.is_finite());
        }
    }

    #[test]
    fn auto_slopes() {
        // Auto: the neighbours' secant.
        let m = auto_slope(Some((0.0, 0.0)), (1.0, 5.0), Some((3.0, 3.0)), false);
        assert!((m - 1.0).abs() < 1e-6);
        // Clamped: zero at an extreme, and at the ends.
        assert_eq!(
            auto_slope(Some((0.0, 0.0)), (1.0, 5.0), Some((3.0, 3.0)), true),
            0.0
        );
        assert_eq!(auto_slope(None, (1.0, 5.0), Some((3.0, 3.0)), true), 0.0);
        assert_eq!(auto_slope(Some((0.0, 0.0)), (1.0, 5.0), None, false), 0.0);
        // Clamped: limited to 3 x the smaller secant (0.1 here; auto would give 50.05/11 = 4.55).
        let m = auto_slope(Some((0.0, 0.0)), (1.0, 0.1), Some((11.0, 100.1)), true);
        assert!((m - 0.3).abs() < 1e-6, "{m}");
    }

    #[test]
    fn vector_and_aligned() {
        assert_eq!(
            vector_side(Some((0.0, 3.0)), (6.0, 0.0), None, Side::Left),
            (-2.0, 1.0)
        );
        assert_eq!(
            vector_side(Some((0.0, 3.0)), (6.0, 0.0), None, Side::Right),
            (2.0, 0.0)
        );
        let a = aligned_to((3.0, 4.0), (-1.0, 0.0));
        assert!(
            (a.0 + 0.6).abs() < 1e-6 && (a.1 + 0.8).abs() < 1e-6,
            "{a:?}"
        );
        assert_eq!(aligned_to((0.0, 0.0), (-1.0, 2.0)), (-1.0, 2.0));
    }

    #[test]
    fn equality_ignores_derived_offsets() {
        let a = Handle::new(HandleKind::Auto, 1.0, 2.0);
        let b = Handle::new(HandleKind::Auto, 3.0, 4.0);
        assert_eq!(a, b);
        let a = Handle::new(HandleKind::Free, 1.0, 2.0);
        let b = Handle::new(HandleKind::Free, 1.0, 2.5);
        assert_ne!(a, b);
    }
}
