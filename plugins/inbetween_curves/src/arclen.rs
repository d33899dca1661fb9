//! Arc length of cubic Beziers and paths, its inverse, and constant-speed reparameterisation.
//!
//! **Length.** `L(t0, t1) = integral_{t0}^{t1} |B'(t)| dt`, computed in f64 by Gauss-Legendre quadrature
//! (8 nodes, exact for polynomials of degree 15; nodes and weights from Abramowitz & Stegun, table 25.4) with
//! adaptive bisection: an interval's 8-point estimate is compared with the sum of its halves' and is accepted
//! (as the finer sum) when they agree to the tolerance, which halves with each level (at most 24 levels); where the
//! speed dips below 1/16 of the piece's mean (a near-cusp) the piece is also split until shorter than the tolerance.
//! `|B'|` is the square root of a quartic, smooth except near a cusp (`B' = 0`), where the subdivision concentrates.
//!
//! **Accuracy** is *relative*: `accuracy = 1e-6` asks for an error below about `1e-6 x length`. It is clamped to
//! `[1e-12, 0.1]`; NaN means `1e-6`. (kurbo's `accuracy` is absolute; for curves of length about 1 they agree.)
//!
//! **Inverse.** [`inv_arclen`] finds `t` with `L(0, t) = s`: it walks the adaptive subdivision left to right until
//! the accepted piece that contains `s`, then runs Newton's method (`t <- t - (L(a, t) - s_a) / |B'(t)|`) inside that
//! piece, bisecting whenever a step would leave the bracket or the speed vanishes.
//!
//! **Tables.** [`ArcLengthTable`] stores, for a whole [`Path2`], the adaptive pieces with their cumulative lengths,
//! and on each piece a monotone cubic Hermite approximation of `t(s)` (end slopes `dt/ds = 1/|B'|`, limited to
//! three times the secant slope per Fritsch & Carlson 1980, so `t(s)` is monotone). Each piece is checked at three
//! interior points against the quadrature and split until it meets the accuracy (relative to its segment's
//! length). A query is then a bucket lookup plus a cubic: [`ConstantSpeed::sample`] is `path(t(s))`.
//!
//! Non-finite control points: [`arclen`] returns `f64::NAN` if any coordinate is NaN and `f64::INFINITY` otherwise;
//! [`inv_arclen`] returns 0. Paths never hold non-finite points (their constructors check).

use bevy_math::{DVec2, Vec2};

use crate::bezier::{CubicBez, CubicPoly};
use crate::path::Path2;
use crate::util::{clamp01_f64, d};

/// Default relative accuracy used where none is given: `1e-6`.
pub const DEFAULT_ACCURACY: f64 = 1e-6;

const MAX_DEPTH: u32 = 24;

// Gauss-Legendre 8-point rule on [-1, 1]: positive nodes and their weights (as tabulated, 16 digits).
#[allow(clippy::excessive_precision)]
const GL8_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329_0,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
#[allow(clippy::excessive_precision)]
const GL8_W: [f64; 4] = [
    0.362_683_783_378_362_0,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// `B'(t) = a t^2 + b t + c` of a cubic, in f64.
#[derive(Clone, Copy)]
struct Deriv {
    a: DVec2,
    b: DVec2,
    c: DVec2,
}

impl Deriv {
    #[inline(always)]
    fn new(cb: &CubicBez) -> Self {
        let (p0, p1, p2, p3) = (d(cb.p0), d(cb.p1), d(cb.p2), d(cb.p3));
        Deriv {
            a: 3.0 * (p3 - 3.0 * p2 + 3.0 * p1 - p0),
            b: 6.0 * (p2 - 2.0 * p1 + p0),
            c: 3.0 * (p1 - p0),
        }
    }

    #[inline(always)]
    fn speed(&self, t: f64) -> f64 {
        let x = (self.a.x * t + self.b.x) * t + self.c.x;
        let y = (self.a.y * t + self.b.y) * t + self.c.y;
        (x * x + y * y).sqrt()
    }

    /// 8-point estimate and the smallest speed at its nodes.
    #[inline(always)]
    fn gl8_min(&self, a: f64, b: f64) -> (f64, f64) {
        let h = 0.5 * (b - a);
        let m = 0.5 * (a + b);
        let mut sum = 0.0;
        let mut min = f64::INFINITY;
        for i in 0..4 {
            let dx = h * GL8_X[i];
            let (u, v) = (self.speed(m - dx), self.speed(m + dx));
            min = min.min(u.min(v));
            sum += GL8_W[i] * (u + v);
        }
        (sum * h, min)
    }

    /// Whether the halves `(l, lmin)`, `(r, rmin)` of `[a, b]` (whose own estimate is `whole`) are accurate enough.
    /// Besides the halves agreeing with the whole, a piece where the speed dips below 1/16 of its mean (a near-cusp,
    /// where `|B'|` has a kink and the two estimates can agree by coincidence) is kept splitting until it is shorter
    /// than the tolerance.
    #[inline(always)]
    fn accept(
        a: f64,
        b: f64,
        whole: f64,
        (l, lmin): (f64, f64),
        (r, rmin): (f64, f64),
        tol: f64,
    ) -> bool {
        let sum = l + r;
        (sum - whole).abs() <= tol && (16.0 * lmin.min(rmin) * (b - a) >= sum || sum <= tol)
    }

    /// 8-point Gauss-Legendre estimate of the length over `[a, b]`.
    #[inline(always)]
    fn gl8(&self, a: f64, b: f64) -> f64 {
        let h = 0.5 * (b - a);
        let m = 0.5 * (a + b);
        let mut sum = 0.0;
        for i in 0..4 {
            let dx = h * GL8_X[i];
            sum += GL8_W[i] * (self.speed(m - dx) + self.speed(m + dx));
        }
        sum * h
    }
}

fn sanitize_accuracy(accuracy: f64) -> f64 {
    if accuracy.is_nan() {
        DEFAULT_ACCURACY
    } else {
        accuracy.clamp(1e-12, 0.1)
    }
}

fn non_finite_length(c: &CubicBez) -> f64 {
    if c.points().iter().any(|p| p.is_nan()) {
        f64::NAN
    } else {
        f64::INFINITY
    }
}

/// Adaptive integration of `[a, b]` whose 8-point estimate is `whole`; calls `emit(a, b, len)` for every accepted
/// piece, left to right.
fn adapt(
    d: &Deriv,
    a: f64,
    b: f64,
    whole: f64,
    tol: f64,
    depth: u32,
    emit: &mut impl FnMut(f64, f64, f64),
) -> f64 {
    let m = 0.5 * (a + b);
    let (lm, rm) = (d.gl8_min(a, m), d.gl8_min(m, b));
    let (l, r) = (lm.0, rm.0);
    if depth >= MAX_DEPTH || Deriv::accept(a, b, whole, lm, rm, tol) {
        emit(a, m, l);
        emit(m, b, r);
        return l + r;
    }
    adapt(d, a, m, l, 0.5 * tol, depth + 1, emit) + adapt(d, m, b, r, 0.5 * tol, depth + 1, emit)
}

/// Like [`adapt`] but stops at the accepted piece containing arc length `target` (measured from `a` plus
/// `*base`). Returns that piece `(a, b, len)` with `*base` the length before it, or `None` if the whole interval
/// is shorter than `target`.
#[allow(clippy::too_many_arguments)]
fn find_piece(
    d: &Deriv,
    a: f64,
    b: f64,
    whole: f64,
    tol: f64,
    depth: u32,
    target: f64,
    base: &mut f64,
) -> Option<(f64, f64, f64)> {
    let m = 0.5 * (a + b);
    let (lm, rm) = (d.gl8_min(a, m), d.gl8_min(m, b));
    let (l, r) = (lm.0, rm.0);
    if depth >= MAX_DEPTH || Deriv::accept(a, b, whole, lm, rm, tol) {
        if *base + l >= target {
            return Some((a, m, l));
        }
        *base += l;
        if *base + r >= target {
            return Some((m, b, r));
        }
        *base += r;
        return None;
    }
    if let Some(p) = find_piece(d, a, m, l, 0.5 * tol, depth + 1, target, base) {
        return Some(p);
    }
    find_piece(d, m, b, r, 0.5 * tol, depth + 1, target, base)
}

/// Arc length of `c` over `[0, 1]` to relative `accuracy` (see the module docs for the method and for
/// non-finite input). Coincident control points give 0.
pub fn arclen(c: &CubicBez, accuracy: f64) -> f64 {
    arclen_range(c, 0.0, 1.0, accuracy)
}

/// Arc length of `c` between parameters `t0` and `t1` (each clamped to `[0, 1]`, NaN counts as 0; the order does not
/// matter, the result is never negative).
pub fn arclen_range(c: &CubicBez, t0: f64, t1: f64, accuracy: f64) -> f64 {
    if !c.is_finite() {
        return non_finite_length(c);
    }
    let (mut t0, mut t1) = (clamp01_f64(t0), clamp01_f64(t1));
    if t1 < t0 {
        core::mem::swap(&mut t0, &mut t1);
    }
    let dv = Deriv::new(c);
    let whole = dv.gl8(t0, t1);
    if !(whole > 0.0) {
        return 0.0;
    }
    let tol = sanitize_accuracy(accuracy) * whole;
    adapt(&dv, t0, t1, whole, tol, 0, &mut |_, _, _| {})
}

/// A brute-force reference length: the 8-point rule on `pieces` equal sub-intervals (at least 1, at most 2^20),
/// without adaptivity. Slow; for tests and benchmark error measurements.
pub fn arclen_reference(c: &CubicBez, pieces: usize) -> f64 {
    if !c.is_finite() {
        return non_finite_length(c);
    }
    let n = pieces.clamp(1, 1 << 20);
    let dv = Deriv::new(c);
    let h = 1.0 / n as f64;
    (0..n)
        .map(|i| dv.gl8(i as f64 * h, (i + 1) as f64 * h))
        .sum()
}

/// The parameter `t` in `[0, 1]` at which the arc length from the start equals `s`, to relative `accuracy`.
///
/// `s <= 0` (or NaN) gives 0; `s` at or beyond the length gives 1; a zero-length curve gives 0 for `s <= 0` and 1
/// otherwise; non-finite control points give 0. Monotone in `s` up to the accuracy.
pub fn inv_arclen(c: &CubicBez, s: f64, accuracy: f64) -> f32 {
    if !(s > 0.0) || !c.is_finite() {
        return 0.0;
    }
    let dv = Deriv::new(c);
    let whole = dv.gl8(0.0, 1.0);
    if !(whole > 0.0) {
        return 1.0;
    }
    let acc = sanitize_accuracy(accuracy);
    let tol = acc * whole;
    let mut base = 0.0;
    let Some((a, b, len)) = find_piece(&dv, 0.0, 1.0, whole, tol, 0, s, &mut base) else {
        return 1.0;
    };
    newton_in_piece(&dv, a, b, len, s - base, 0.25 * tol) as f32
}

/// Solves `L(a, t) = r` for `t` in `[a, b]` where `L(a, b) = len >= r >= 0`.
#[inline]
fn newton_in_piece(dv: &Deriv, a: f64, b: f64, len: f64, r: f64, tol: f64) -> f64 {
    if !(len > 0.0) {
        return a;
    }
    let (mut lo, mut hi) = (a, b);
    let mut t = a + (b - a) * (r / len).clamp(0.0, 1.0);
    for _ in 0..16 {
        let f = dv.gl8(a, t) - r;
        if f.abs() <= tol {
            break;
        }
        if f < 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let sp = dv.speed(t);
        let next = t - f / sp;
        t = if sp > 0.0 && next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
    }
    t
}

/// A parameter on a [`Path2`]: segment index and local `t` in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathParam {
    /// Segment index.
    pub segment: usize,
    /// Parameter within the segment, in `[0, 1]`.
    pub t: f32,
}

/// One piece of an [`ArcLengthTable`]: `t(s0 + x) = t0 + x (c1 + x (c2 + x c3))` for `x` in `[0, len]`.
#[derive(Debug, Clone, Copy)]
struct Piece {
    s0: f64,
    t0: f64,
    c1: f64,
    c2: f64,
    c3: f64,
    seg: u32,
}

/// Cumulative arc length of a [`Path2`] with a fast, monotone inverse (see the module docs).
#[derive(Debug, Clone)]
pub struct ArcLengthTable {
    pieces: Vec<Piece>,
    /// `seg_start[i]` is the arc length at the start of segment `i`; the last entry is the total.
    seg_start: Vec<f64>,
    /// `buckets[k]` is the index of the piece containing arc length `k * length / buckets.len()`.
    buckets: Vec<u32>,
    inv_bucket_width: f64,
    accuracy: f64,
}

impl ArcLengthTable {
    /// Builds the table of `path` to relative `accuracy` (per segment; clamped to `[1e-12, 0.1]`, NaN = `1e-6`).
    pub fn new(path: &Path2, accuracy: f64) -> Self {
        let acc = sanitize_accuracy(accuracy);
        let mut pieces = Vec::with_capacity(path.segments().len() * 8);
        let mut seg_start = Vec::with_capacity(path.segments().len() + 1);
        let mut total = 0.0f64;
        for (j, seg) in path.segments().iter().enumerate() {
            seg_start.push(total);
            let dv = Deriv::new(seg);
            let whole = dv.gl8(0.0, 1.0);
            if !(whole > 0.0) || !whole.is_finite() {
                pieces.push(Piece {
                    s0: total,
                    t0: 0.0,
                    c1: 0.0,
                    c2: 0.0,
                    c3: 0.0,
                    seg: j as u32,
                });
                continue;
            }
            let tol = acc * whole;
            // First the quadrature pieces, then each is fitted (and split) for the inverse.
            let mut raw: Vec<(f64, f64, f64)> = Vec::new();
            adapt(&dv, 0.0, 1.0, whole, tol, 0, &mut |a, b, l| {
                raw.push((a, b, l))
            });
            let mut s = total;
            for (a, b, l) in raw {
                fit_piece(&dv, a, b, l, s, 0.5 * tol, 0, j as u32, &mut pieces);
                s += l;
            }
            total = s;
        }
        seg_start.push(total);
        let n_buckets = pieces.len().max(1);
        let inv_bucket_width = if total > 0.0 {
            n_buckets as f64 / total
        } else {
            0.0
        };
        let mut buckets = Vec::with_capacity(n_buckets);
        let mut i = 0usize;
        for k in 0..n_buckets {
            let s = k as f64 / inv_bucket_width.max(f64::MIN_POSITIVE);
            while i + 1 < pieces.len() && pieces[i + 1].s0 <= s {
                i += 1;
            }
            buckets.push(i as u32);
        }
        Self {
            pieces,
            seg_start,
            buckets,
            inv_bucket_width,
            accuracy: acc,
        }
    }

    /// Total length of the path.
    pub fn length(&self) -> f64 {
        self.seg_start.last().copied().unwrap_or(0.0)
    }

    /// Arc length at the start of segment `i` (`i = segment count` gives the total; larger `i` is clamped).
    /// These are the distances of a path's keys.
    pub fn segment_start(&self, i: usize) -> f64 {
        self.seg_start[i.min(self.seg_start.len() - 1)]
    }

    /// Distances of all keys: `segment_start(0..=n)`.
    pub fn key_distances(&self) -> &[f64] {
        &self.seg_start
    }

    /// The accuracy the table was built to.
    pub fn accuracy(&self) -> f64 {
        self.accuracy
    }

    /// Number of pieces (a measure of memory use: 48 bytes each).
    pub fn piece_count(&self) -> usize {
        self.pieces.len()
    }

    /// The path parameter at arc length `s` from the start (clamped to `[0, length]`, NaN counts as 0).
    #[inline]
    pub fn param_at(&self, s: f64) -> PathParam {
        let (seg, t) = self.param_at_f64(s);
        PathParam {
            segment: seg,
            t: t as f32,
        }
    }

    #[inline(always)]
    fn param_at_f64(&self, s: f64) -> (usize, f64) {
        let s = s.max(0.0).min(self.length());
        let k = ((s * self.inv_bucket_width) as usize).min(self.buckets.len() - 1);
        let mut i = self.buckets[k] as usize;
        while i + 1 < self.pieces.len() && self.pieces[i + 1].s0 <= s {
            i += 1;
        }
        let p = &self.pieces[i];
        let x = s - p.s0;
        let t = p.t0 + x * (p.c1 + x * (p.c2 + x * p.c3));
        (p.seg as usize, t.clamp(0.0, 1.0))
    }
}

/// Builds the monotone Hermite inverse on `[a, b]` (length `len`, starting at cumulative `s0`); splits until the
/// fit is within `tol` at x = 1/4, 1/2, 3/4 of the piece.
#[allow(clippy::too_many_arguments)]
fn fit_piece(
    dv: &Deriv,
    a: f64,
    b: f64,
    len: f64,
    s0: f64,
    tol: f64,
    depth: u32,
    seg: u32,
    out: &mut Vec<Piece>,
) {
    let piece = hermite_inverse(dv, a, b, len, s0, seg);
    if depth < MAX_DEPTH && len > 0.0 {
        let mut worst = 0.0f64;
        for frac in [0.25, 0.5, 0.75] {
            let x = frac * len;
            let t = (piece.t0 + x * (piece.c1 + x * (piece.c2 + x * piece.c3))).clamp(a, b);
            worst = worst.max((dv.gl8(a, t) - x).abs());
        }
        if worst > tol {
            let m = 0.5 * (a + b);
            let l = dv.gl8(a, m);
            let r = (len - l).max(0.0);
            fit_piece(dv, a, m, l, s0, tol, depth + 1, seg, out);
            fit_piece(dv, m, b, r, s0 + l, tol, depth + 1, seg, out);
            return;
        }
    }
    out.push(piece);
}

fn hermite_inverse(dv: &Deriv, a: f64, b: f64, len: f64, s0: f64, seg: u32) -> Piece {
    if !(len > 0.0) {
        return Piece {
            s0,
            t0: a,
            c1: 0.0,
            c2: 0.0,
            c3: 0.0,
            seg,
        };
    }
    let dt = b - a;
    let secant = dt / len;
    let slope = |sp: f64| {
        if sp > 0.0 {
            (1.0 / sp).min(3.0 * secant)
        } else {
            3.0 * secant
        }
    };
    let (d0, d1) = (slope(dv.speed(a)) * len, slope(dv.speed(b)) * len);
    // t(x) in normalised x = s / len: a + d0 x + (3 dt - 2 d0 - d1) x^2 + (d0 + d1 - 2 dt) x^3.
    Piece {
        s0,
        t0: a,
        c1: d0 / len,
        c2: (3.0 * dt - 2.0 * d0 - d1) / (len * len),
        c3: (d0 + d1 - 2.0 * dt) / (len * len * len),
        seg,
    }
}

/// A path reparameterised by arc length: `sample(s)` moves at constant speed.
#[derive(Debug, Clone)]
pub struct ConstantSpeed {
    path: Path2,
    polys: Vec<CubicPoly>,
    table: ArcLengthTable,
}

impl ConstantSpeed {
    /// Builds the arc-length table of `path` to relative `accuracy` (see [`ArcLengthTable::new`]).
    pub fn new(path: Path2, accuracy: f64) -> Self {
        let table = ArcLengthTable::new(&path, accuracy);
        let polys = path.segments().iter().map(CubicBez::to_poly).collect();
        Self { path, polys, table }
    }

    /// Total length.
    pub fn length(&self) -> f64 {
        self.table.length()
    }

    /// The underlying path.
    pub fn path(&self) -> &Path2 {
        &self.path
    }

    /// The arc-length table.
    pub fn table(&self) -> &ArcLengthTable {
        &self.table
    }

    /// The path parameter at distance `s` (clamped to `[0, length]`, NaN counts as 0).
    pub fn param_at(&self, s: f64) -> PathParam {
        self.table.param_at(s)
    }

    /// Position at distance `s` along the path (clamped to `[0, length]`, NaN counts as 0).
    #[inline]
    pub fn sample(&self, s: f64) -> Vec2 {
        let (seg, t) = self.table.param_at_f64(s);
        self.polys[seg].eval(t as f32)
    }

    /// Position at fraction `u` of the length (`u` clamped to `[0, 1]`).
    pub fn sample_fraction(&self, u: f32) -> Vec2 {
        self.sample(clamp01_f64(u as f64) * self.length())
    }
}
