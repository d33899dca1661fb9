//! Arc length of cubic Beziers and paths, its inverse, and constant-speed reparameterisation.
//!
//! **Length.** `L(t0, t1) = integral_{t0}^{t1} |B'(t)| dt`, computed in f64 by Gauss-Legendre quadrature with the
//! number of nodes (4 to 32) chosen per piece from an *a priori* error estimate, splitting a piece only where the
//! estimate says no rule is enough.
//!
//! The estimate knows where the difficulty lies. `|B'(t)|^2 = x'(t)^2 + y'(t)^2 = |z(t)|^2` with the complex
//! quadratic `z(t) = x'(t) + i y'(t)`, so the speed `|B'|` is analytic except at the (at most two) complex roots of
//! `z` and their conjugates, where it has square-root branch points; a near-cusp or a sharp turn is a root close to
//! the real axis. The n-point Gauss-Legendre error of a function analytic inside the Bernstein ellipse `E_rho` of
//! the interval (foci at its ends, semi-axes summing to `rho`) decays like `rho^(-2n)` (Trefethen, *Approximation
//! Theory and Approximation Practice*, ch. 19). Each piece takes the smallest rule with
//! `C_n rho^(-2n) <= accuracy` for its nearest singularity, where `C_n = 0.4 (4 / n)^1.5`: on 100,000 random
//! cubics `max(relative error x rho^(2n))` is `0.2 (4 / n)^1.5` to within 15% for every rule and every `rho`
//! from 1 to 10, and the factor 2 is the margin. (`rho` comes from the distances to the ends:
//! `|r - a| + |r - b| = (rho + 1/rho) (b - a) / 2`, compared with per-rule thresholds; equivalently `r` lies
//! outside an ellipse with foci `a` and `b`, a quadratic test, so a piece costs no square root to classify.) If even 32 nodes are not enough the piece is split at the singularity's real part (both
//! halves then see it at an end, where it costs far less), or, when that is within a twentieth of the piece from
//! an end or beyond it, a quarter of the piece from that end (a geometric grading towards it). A root within
//! `0.01 sqrt(accuracy)` half-widths of the real axis is taken as real: an exact cusp (`B' = 0`) is a kink of
//! `|B'|`, not a branch point, on either side of it, so the piece is split at it, and it is ignored at an end. The
//! budget is relative per piece, so the errors add up to at most about `accuracy x length`.
//!
//! **Accuracy** is *relative*: `accuracy = 1e-6` asks for an error below about `1e-6 x length`. It is clamped to
//! `[1e-12, 0.1]`; NaN means `1e-6`. (kurbo's `accuracy` is absolute; for curves of length about 1 they agree.)
//! The per-accuracy thresholds are cached per thread for the last accuracy used (those of the default accuracy are
//! computed once and shared; the one-shot inverse reads them without copying).
//!
//! **Inverse.** [`inv_arclen`] finds `t` with `L(0, t) = s` without the total length: `s` is a distance from
//! the start, so only `[0, t]` needs integrating. A rough profile (the 8-point rule on `[0, 1]`, whose weights
//! partition it into eight cells, each holding its node's share of the length) gives a starting guess `t0`;
//! `L(0, t0)` is integrated once: by the 12-point rule when the error model says it is enough for `[0, t0]`
//! (60% of random queries), else by the 32-point rule when that is enough (23%; two fixed choices are cheaper
//! than the smallest rule, whose data-dependent pick the processor mostly mispredicts), else, split where
//! [`arclen`] would split `[0, t0]`, by the 32-point rule on both halves when it is enough for each (15%; again
//! a fixed choice rather than each half's smallest rule), else as above (the pieces and rules of `[0, t0]`
//! alone, 2%). At accuracies of `1e-6` and coarser these quadratures take their
//! square roots in f32 (a third of the f64 ones' cost), whose relative error, with the rounding of the
//! argument, is below `1e-7` at each node, so at most a tenth of the budget; the sums stay in f64. That needs
//! `|B'|^2` well inside f32's range, which holds when the profile's length is within `2^-30` to `2^30` (the
//! speed, a quadratic's modulus, is bounded by its values at three of the profile's nodes); other curves keep
//! f64 throughout. The rest,
//! `L(t0, t) = s - L(0, t0)`, is solved with the Taylor series of the length at `t0`: the speed is the square
//! root of a quartic, so its series to order 4 follows from a recurrence; it is inverted by series reversion,
//! whose computed residual plus Cauchy's bound on the truncation (in the disc out to the nearest singularity)
//! certifies it in 96% of queries, else by one Newton step more, whose error is bounded the same way (formulas
//! on `Curve::taylor_solve`). About 97% of queries end there, with one quadrature and no second evaluation of
//! the length. A step within half that radius that the bound does not certify (2%; the bound is pessimistic)
//! is checked instead by the 8-point rule over it, which is exact to 1e-13 there. Otherwise up to two safe
//! steps (0.4 of that radius, integrated by the 8-point rule) and new Taylor steps follow, and as a last resort
//! Halley's method (Newton with `d|B'|/dt = B'.B'' / |B'|`) on `L(0, t) - s`, which integrates only the
//! increments between iterates, accepts its last step unchecked when its leading error term, computed exactly
//! (with a bound on the higher terms), is below the tolerance, and bisects inside a bracket whenever a step
//! would leave it or the speed vanishes. The bracket starts as `[0, 1]` with the end 1 unconfirmed: a step
//! beyond it goes to 1, and if `L(0, 1) <= s` there the answer is 1, so the length is integrated (in
//! increments) only for queries at or beyond it. The tolerance is `0.4 accuracy` of the larger of `s` and half
//! the rough length. Measured on 20,000 random cubics at `1e-6`: error / length p99 1.3e-7, max 3.3e-7 (the
//! answer is an f32, whose rounding is part of that; the f32 square roots moved neither figure).
//!
//! **Tables.** [`ArcLengthTable`] stores, for a whole [`Path2`], the pieces with their cumulative lengths, and on
//! each piece a monotone cubic Hermite approximation of `t(s)` (end slopes `dt/ds = 1/|B'|`, limited to three times
//! the secant slope per Fritsch & Carlson 1980, so `t(s)` is monotone). Each piece is checked at three interior
//! points against the quadrature (with the rule its sub-interval needs) and split until it meets the accuracy
//! (relative to its segment's length). A query is then a bucket lookup plus a cubic: [`ConstantSpeed::sample`] is
//! `path(t(s))`.
//!
//! Non-finite control points: [`arclen`] returns `f64::NAN` if any coordinate is NaN and `f64::INFINITY` otherwise;
//! [`inv_arclen`] returns 0. Paths never hold non-finite points (their constructors check).

use bevy_math::{DVec2, Vec2};

use crate::bezier::{CubicBez, CubicPoly};
use crate::path::Path2;
use crate::util::{clamp01_f64, d};

/// Default relative accuracy used where none is given: `1e-6`.
pub const DEFAULT_ACCURACY: f64 = 1e-6;

/// At this accuracy and coarser the one-shot inverse takes its quadratures' square roots in f32: their error,
/// below `1e-7` of each node's value, is then at most a tenth of the budget.
const FAST_ACCURACY: f64 = 1e-6;

/// Deepest subdivision (the geometric grading towards a near-cusp shrinks the piece next to it 4x per level).
const MAX_DEPTH: u32 = 48;

/// Error model: `error / length <= C_n rho^(-2n)` for the n-point rule, `C_n = 0.4 (4 / n)^1.5` (see the module
/// docs for the calibration). These are `ln(C_n)` for [`RULE_N`].
const LN_ERR_C: [f64; 7] = [
    -0.916290731874155,
    -1.5244883940364016,
    -1.9560115027140728,
    -2.5642091648763197,
    -2.995732273553991,
    -3.6039299357162373,
    -4.0354530443939085,
];

// Gauss-Legendre rules on [-1, 1]: positive nodes (ascending) and their weights, 20 significant digits
// (computed with mpmath at 40 digits; the 8-point rule agrees with Abramowitz & Stegun table 25.4).
#[allow(clippy::excessive_precision)]
const GL4: [(f64, f64); 2] = [
    (0.3399810435848562648, 0.65214515486254614263),
    (0.86113631159405257522, 0.34785484513745385737),
];
#[allow(clippy::excessive_precision)]
const GL6: [(f64, f64); 3] = [
    (0.23861918608319690863, 0.46791393457269104739),
    (0.66120938646626451366, 0.36076157304813860757),
    (0.93246951420315202781, 0.17132449237917034504),
];
#[allow(clippy::excessive_precision)]
const GL8: [(f64, f64); 4] = [
    (0.18343464249564980494, 0.36268378337836198297),
    (0.52553240991632898582, 0.31370664587788728734),
    (0.79666647741362673959, 0.22238103445337447054),
    (0.96028985649753623168, 0.10122853629037625915),
];
#[allow(clippy::excessive_precision)]
const GL12: [(f64, f64); 6] = [
    (0.12523340851146891547, 0.249147045813402785),
    (0.36783149899818019375, 0.23349253653835480876),
    (0.5873179542866174473, 0.20316742672306592175),
    (0.76990267419430468704, 0.16007832854334622633),
    (0.90411725637047485668, 0.10693932599531843096),
    (0.98156063424671925069, 0.047175336386511827195),
];
#[allow(clippy::excessive_precision)]
const GL16: [(f64, f64); 8] = [
    (0.095012509837637440185, 0.18945061045506849629),
    (0.28160355077925891323, 0.18260341504492358887),
    (0.45801677765722738634, 0.16915651939500253819),
    (0.61787624440264374845, 0.14959598881657673208),
    (0.7554044083550030339, 0.12462897125553387205),
    (0.86563120238783174388, 0.09515851168249278481),
    (0.94457502307323257608, 0.062253523938647892863),
    (0.9894009349916499326, 0.027152459411754094852),
];
#[allow(clippy::excessive_precision)]
const GL24: [(f64, f64); 12] = [
    (0.064056892862605626085, 0.12793819534675215697),
    (0.19111886747361630916, 0.12583745634682829612),
    (0.31504267969616337439, 0.1216704729278033912),
    (0.43379350762604513849, 0.11550566805372560135),
    (0.54542147138883953566, 0.10744427011596563478),
    (0.64809365193697556925, 0.09761865210411388827),
    (0.74012419157855436424, 0.086190161531953275917),
    (0.82000198597390292195, 0.073346481411080305734),
    (0.88641552700440103421, 0.059298584915436780746),
    (0.93827455200273275852, 0.044277438817419806169),
    (0.9747285559713094982, 0.028531388628933663181),
    (0.99518721999702136018, 0.012341229799987199547),
];
#[allow(clippy::excessive_precision)]
const GL32: [(f64, f64); 16] = [
    (0.048307665687738316235, 0.096540088514727800567),
    (0.14447196158279649349, 0.095638720079274859419),
    (0.23928736225213707454, 0.093844399080804565639),
    (0.33186860228212764978, 0.091173878695763884713),
    (0.42135127613063534536, 0.087652093004403811143),
    (0.50689990893222939002, 0.083311924226946755222),
    (0.58771575724076232904, 0.078193895787070306472),
    (0.66304426693021520098, 0.072345794108848506225),
    (0.73218211874028968039, 0.065822222776361846838),
    (0.79448379596794240696, 0.058684093478535547145),
    (0.84936761373256997013, 0.050998059262376176196),
    (0.89632115576605212397, 0.042835898022226680657),
    (0.93490607593773968917, 0.034273862913021433103),
    (0.96476225558750643077, 0.025392065309262059456),
    (0.9856115115452683354, 0.016274394730905670605),
    (0.99726386184948156354, 0.0070186100094700966004),
];

/// The rules the one-shot inverse tries on `[0, t0]`, in turn, before choosing: 12 points (enough for 60% of
/// random queries), then 32 (a further 23%). Two tests whose outcomes the branch predictor mostly guesses,
/// instead of a choice among seven whose jump it mostly misses; the second is the largest rule, so the choice
/// that follows it is left with the pieces that must be split (17%; see [`Curve::split_start`]). BENCHMARKS.md
/// ("inbetween_curves") compares this pair with other first rules.
const FIRST_RULES: [usize; 2] = [3, 6];
/// The cells of the rough profile: the 8-point rule's weights (halved, for `[0, 1]`) in the order of its nodes.
const CELL_WIDTH: [f64; 8] = {
    let w = [GL8[3].1, GL8[2].1, GL8[1].1, GL8[0].1];
    [
        0.5 * w[0],
        0.5 * w[1],
        0.5 * w[2],
        0.5 * w[3],
        0.5 * w[3],
        0.5 * w[2],
        0.5 * w[1],
        0.5 * w[0],
    ]
};
/// Left ends of [`CELL_WIDTH`]'s cells.
const CELL_START: [f64; 8] = {
    let mut s = [0.0; 8];
    let mut k = 1;
    while k < 8 {
        s[k] = s[k - 1] + CELL_WIDTH[k - 1];
        k += 1;
    }
    s
};
/// The rules by size.
const RULES: [&[(f64, f64)]; 7] = [&GL4, &GL6, &GL8, &GL12, &GL16, &GL24, &GL32];
/// Node counts of [`RULES`].
const RULE_N: [f64; 7] = [4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0];

type Rule = &'static [(f64, f64)];

#[inline(always)]
fn cmul(a: DVec2, b: DVec2) -> DVec2 {
    DVec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

#[inline(always)]
fn cdiv(a: DVec2, b: DVec2) -> DVec2 {
    DVec2::new(a.x * b.x + a.y * b.y, a.y * b.x - a.x * b.y) / b.length_squared()
}

/// Principal complex square root.
#[inline(always)]
fn csqrt(z: DVec2) -> DVec2 {
    let r = z.length();
    DVec2::new(
        (0.5 * (r + z.x)).max(0.0).sqrt(),
        (0.5 * (r - z.x)).max(0.0).sqrt().copysign(z.y),
    )
}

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
        ((self.a * t + self.b) * t + self.c).length()
    }

    /// `rule` over `[a, b]` (signed: `b < a` gives minus the length). `B'` is expanded about the midpoint so each
    /// symmetric pair of nodes shares most of the work. `F32`: square roots in f32 (for the one-shot inverse at
    /// coarse accuracies, on curves of moderate scale; see the module docs).
    #[inline(always)]
    fn gl<const F32: bool>(&self, rule: Rule, a: f64, b: f64) -> f64 {
        // Dispatch to a fixed-size copy of the loop (unrolled: no data-dependent loop exit to mispredict).
        match rule.len() {
            2 => self.gl_fixed::<F32, _>(&GL4, a, b),
            3 => self.gl_fixed::<F32, _>(&GL6, a, b),
            4 => self.gl_fixed::<F32, _>(&GL8, a, b),
            6 => self.gl_fixed::<F32, _>(&GL12, a, b),
            8 => self.gl_fixed::<F32, _>(&GL16, a, b),
            12 => self.gl_fixed::<F32, _>(&GL24, a, b),
            16 => self.gl_fixed::<F32, _>(&GL32, a, b),
            _ => self.gl_slice::<F32>(rule, a, b),
        }
    }

    /// [`Deriv::gl`] for a rule of known size: the same sum, with the length a constant for the
    /// compiler to unroll once inlined.
    #[inline(always)]
    fn gl_fixed<const F32: bool, const K: usize>(
        &self,
        rule: &[(f64, f64); K],
        a: f64,
        b: f64,
    ) -> f64 {
        self.gl_slice::<F32>(rule, a, b)
    }

    #[inline(always)]
    fn gl_slice<const F32: bool>(&self, rule: &[(f64, f64)], a: f64, b: f64) -> f64 {
        let h = 0.5 * (b - a);
        let m = 0.5 * (a + b);
        let p0 = (self.a * m + self.b) * m + self.c;
        let p1 = (2.0 * m * self.a + self.b) * h;
        let p2 = self.a * (h * h);
        // Two pairs of nodes at a time, in plain f64 lanes (the compiler packs each line of the pair into one
        // SIMD instruction, and the two running sums halve the dependency chain of the sum).
        let pair = |x: f64, w: f64| {
            let x2 = x * x;
            let (bx, by) = (p0.x + p2.x * x2, p0.y + p2.y * x2);
            let (ox, oy) = (p1.x * x, p1.y * x);
            let (mx, my, px, py) = (bx - ox, by - oy, bx + ox, by + oy);
            w * ((mx * mx + my * my).sqrt() + (px * px + py * py).sqrt())
        };
        let mut chunks = rule.chunks_exact(2);
        if F32 {
            // The same sum with the square roots in f32 (a fraction of the f64 one's cost; with the rounding
            // of the argument, relative error below 1e-7 at each node).
            let sq = |x: f64| {
                let x2 = x * x;
                let (bx, by) = (p0.x + p2.x * x2, p0.y + p2.y * x2);
                let (ox, oy) = (p1.x * x, p1.y * x);
                let (mx, my, px, py) = (bx - ox, by - oy, bx + ox, by + oy);
                [(mx * mx + my * my) as f32, (px * px + py * py) as f32]
            };
            let mut sum = [0.0f64; 4];
            for c in &mut chunks {
                let (u, v) = (sq(c[0].0), sq(c[1].0));
                let r = [u[0], u[1], v[0], v[1]].map(f32::sqrt);
                sum[0] += c[0].1 * r[0] as f64;
                sum[1] += c[0].1 * r[1] as f64;
                sum[2] += c[1].1 * r[2] as f64;
                sum[3] += c[1].1 * r[3] as f64;
            }
            let rest: f64 = chunks
                .remainder()
                .iter()
                .map(|&(x, w)| {
                    let r = sq(x).map(f32::sqrt);
                    w * (r[0] as f64 + r[1] as f64)
                })
                .sum();
            return ((sum[0] + sum[1]) + (sum[2] + sum[3]) + rest) * h;
        }
        let mut sum = [0.0f64; 2];
        for c in &mut chunks {
            let (u, v) = (pair(c[0].0, c[0].1), pair(c[1].0, c[1].1));
            sum[0] += u;
            sum[1] += v;
        }
        let rest: f64 = chunks.remainder().iter().map(|&(x, w)| pair(x, w)).sum();
        (sum[0] + sum[1] + rest) * h
    }

    /// Like [`Deriv::gl`] (for `a < b`), also storing each node's contribution: `out[2i]` and `out[2i + 1]` are
    /// those at `-x_i` and `+x_i` of `rule[i]`.
    #[inline(always)]
    fn gl_nodes(&self, rule: Rule, a: f64, b: f64, out: &mut [f64; 32]) -> f64 {
        let h = 0.5 * (b - a);
        let m = 0.5 * (a + b);
        let p0 = (self.a * m + self.b) * m + self.c;
        let p1 = (2.0 * m * self.a + self.b) * h;
        let p2 = self.a * (h * h);
        let mut sum = 0.0;
        for (&(x, w), o) in rule.iter().zip(out.chunks_exact_mut(2)) {
            let base = p0 + p2 * (x * x);
            let off = p1 * x;
            let wh = w * h;
            let (u, v) = (wh * (base - off).length(), wh * (base + off).length());
            o[0] = u;
            o[1] = v;
            sum += u + v;
        }
        sum
    }
}

/// What to do with a piece.
enum Step {
    /// Integrate it with `RULES[i]`.
    Rule(usize),
    /// Split it at this parameter.
    Split(f64),
}

/// A cubic's derivative with the singularities of its speed (see the module docs).
struct Curve {
    dv: Deriv,
    /// Roots of `z(t) = x'(t) + i y'(t)` as `(re, im)`; their conjugates are the other singularities. A curve
    /// with fewer has `(0, 1e150)` in their place.
    roots: [DVec2; 2],
}

/// Per-call constants of the error model.
#[derive(Clone, Copy)]
struct Budget {
    /// The accuracy these are for.
    acc: f64,
    /// `RULES[i]` is enough on a piece `[a, b]` where every singularity `r` has
    /// `|r - a| + |r - b| >= thr[i] (b - a)`: that sum is `(rho + 1/rho) (b - a) / 2` for the Bernstein ellipse
    /// through `r`, so this is `C_n rho^(-2n) <= accuracy`. Stored as `1 / thr[i]^2` and `1 / (thr[i]^2 - 1)`
    /// (the ellipse's squared semi-axes in half-widths, inverted; the second capped at 1e300), so the test
    /// needs no square roots.
    ia: [f64; 7],
    ib: [f64; 7],
    /// A root this close to the real axis (relative to the piece's half-width) is taken as real.
    tiny: f64,
}

/// The budget of [`DEFAULT_ACCURACY`], shared by all threads (read without copying it).
static DEFAULT_BUDGET: std::sync::LazyLock<Budget> =
    std::sync::LazyLock::new(|| Budget::compute(DEFAULT_ACCURACY));

thread_local! {
    /// The last budget computed on this thread (most callers use one accuracy throughout).
    static LAST_BUDGET: core::cell::Cell<Option<Budget>> = const { core::cell::Cell::new(None) };
}

impl Budget {
    /// The budget for a sanitised accuracy.
    fn new(acc: f64) -> Self {
        if let Some(b) = LAST_BUDGET.with(|c| c.get())
            && b.acc == acc
        {
            return b;
        }
        let b = Self::compute(acc);
        LAST_BUDGET.with(|c| c.set(Some(b)));
        b
    }

    /// The budget for a sanitised accuracy, computed.
    fn compute(acc: f64) -> Self {
        let ln_inv_acc = (1.0 / acc).ln();
        let mut thr = [1.0; 7];
        for i in 0..7 {
            let need = (LN_ERR_C[i] + ln_inv_acc) / (2.0 * RULE_N[i]);
            thr[i] = need.max(0.0).cosh();
        }
        let ia = thr.map(|t| 1.0 / (t * t));
        let ib = thr.map(|t| (1.0 / (t * t - 1.0)).min(1e300));
        Self {
            acc,
            ia,
            ib,
            tiny: 0.01 * acc.sqrt(),
        }
    }
}

impl Curve {
    fn new(c: &CubicBez) -> Self {
        Self::from_deriv(Deriv::new(c))
    }

    #[inline(always)]
    fn from_deriv(dv: Deriv) -> Self {
        let (ca, cb, cc) = (dv.a, dv.b, dv.c);
        let disc = cmul(cb, cb) - 4.0 * cmul(ca, cc);
        let sq = csqrt(disc);
        let sq = sq * (1.0 - 2.0 * ((cb.dot(sq) < 0.0) as u8 as f64));
        // Stable quadratic formula: q = -(B + sqrt(D)) / 2 with the sign that avoids cancellation.
        let q = -0.5 * (cb + sq);
        // Both quotients, without branches: a zero divisor (a quadratic or linear `z`, or none) gives a
        // non-finite root, which is parked far away (harmless: no piece is near it).
        let park = |r: DVec2| {
            if r.is_finite() {
                r
            } else {
                DVec2::new(0.0, 1e150)
            }
        };
        let roots = [park(cdiv(q, ca)), park(cdiv(cc, q))];
        Self { dv, roots }
    }

    /// The smallest rule that integrates `[a, b]` to the budget, or where to split it (see the module docs).
    #[inline(always)]
    fn choose(&self, a: f64, b: f64, bud: &Budget) -> Step {
        let w = b - a;
        if !(w > 0.0) {
            return Step::Rule(0);
        }
        let tiny = 0.5 * w * bud.tiny;
        let [r0, r1] = self.roots;
        // Non-short-circuit `&`: one rarely taken branch instead of several data-dependent ones.
        let (real0, real1) = (
            (r0.y.abs() <= tiny) & (r0.x > a) & (r0.x < b),
            (r1.y.abs() <= tiny) & (r1.x > a) & (r1.x < b),
        );
        if real0 | real1 {
            // (Nearly) a real root inside: a kink of |B'|; split there. At or beyond an end it is harmless.
            return Step::Split(if real0 { r0.x } else { r1.x });
        }
        // Rule i is enough iff every singularity lies outside the Bernstein ellipse of [a, b] whose
        // distance sum is thr[i] w: with centre m and half-width h, `(re - m)^2 / thr^2 + im^2 / (thr^2 - 1) >= h^2`
        // (no square roots). The thresholds decrease, so count the rules that are not enough.
        let (m, h) = (0.5 * (a + b), 0.5 * w);
        let h2 = h * h;
        let (x0, y0) = ((r0.x - m) * (r0.x - m), r0.y * r0.y);
        let (x1, y1) = ((r1.x - m) * (r1.x - m), r1.y * r1.y);
        let (k0, k1) = (r0.y.abs() > tiny, r1.y.abs() > tiny);
        let mut short = 0usize;
        for i in 0..RULES.len() {
            let (ia, ib) = (bud.ia[i], bud.ib[i]);
            let in0 = k0 & (x0 * ia + y0 * ib < h2);
            let in1 = k1 & (x1 * ia + y1 * ib < h2);
            short += (in0 | in1) as usize;
        }
        if short < RULES.len() {
            return Step::Rule(short);
        }
        // The sum of distances to the ends, for each singularity (only to pick where to split).
        let dist = |r: DVec2| {
            let (da, db, y2) = (r.x - a, r.x - b, r.y * r.y);
            let (sa, sb) = ((da * da + y2).sqrt(), (db * db + y2).sqrt());
            if r.y.abs() <= tiny {
                f64::INFINITY
            } else {
                sa + sb
            }
        };
        let (s0, s1) = (dist(r0), dist(r1));
        let best_re = if s0 <= s1 { r0.x } else { r1.x };
        let x = (best_re - m) / h;
        let x = if x.abs() < 0.9 { x } else { 0.5f64.copysign(x) };
        Step::Split(m + h * x)
    }

    /// Whether `RULES[i]` integrates `[a, b]` (`a < b`) to the budget: [`Curve::choose`] for one rule.
    #[inline(always)]
    fn enough(&self, a: f64, b: f64, i: usize, bud: &Budget) -> bool {
        let w = b - a;
        let tiny = 0.5 * w * bud.tiny;
        let [r0, r1] = self.roots;
        let (k0, k1) = (r0.y.abs() > tiny, r1.y.abs() > tiny);
        let inside = |r: DVec2| (r.x > a) & (r.x < b);
        let real = (!k0 & inside(r0)) | (!k1 & inside(r1));
        let (m, h) = (0.5 * (a + b), 0.5 * w);
        let h2 = h * h;
        let (x0, y0) = ((r0.x - m) * (r0.x - m), r0.y * r0.y);
        let (x1, y1) = ((r1.x - m) * (r1.x - m), r1.y * r1.y);
        let (ia, ib) = (bud.ia[i], bud.ib[i]);
        let in0 = k0 & (x0 * ia + y0 * ib < h2);
        let in1 = k1 & (x1 * ia + y1 * ib < h2);
        !(real | in0 | in1)
    }

    /// Distance from the real parameter `t` to the nearest singularity of the speed.
    #[inline(always)]
    fn sing_dist(&self, t: f64) -> f64 {
        let [r0, r1] = self.roots;
        let (d0, d1) = (r0.x - t, r1.x - t);
        let (q0, q1) = (d0 * d0 + r0.y * r0.y, d1 * d1 + r1.y * r1.y);
        q0.min(q1).sqrt()
    }

    /// The rule for a short interval inside an accepted piece (`piece` is that piece's rule).
    #[inline]
    fn rule_within(&self, a: f64, b: f64, bud: &Budget, piece: Rule) -> Rule {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        match self.choose(a, b, bud) {
            Step::Rule(i) if RULES[i].len() <= piece.len() => RULES[i],
            _ => piece,
        }
    }

    /// Calls `f(a, b, rule)` for the pieces of `[t0, t1]` left to right until it returns `false` (then returns
    /// `false`).
    #[inline]
    fn walk(
        &self,
        t0: f64,
        t1: f64,
        bud: &Budget,
        f: &mut impl FnMut(f64, f64, Rule) -> bool,
    ) -> bool {
        self.walk_rec(t0, t1, 0, bud, f)
    }

    fn walk_rec(
        &self,
        a: f64,
        b: f64,
        depth: u32,
        bud: &Budget,
        f: &mut impl FnMut(f64, f64, Rule) -> bool,
    ) -> bool {
        self.walk_step(a, b, self.choose(a, b, bud), depth, bud, f)
    }

    /// [`Curve::walk_rec`] with [`Curve::choose`]'s `step` for `[a, b]` known.
    fn walk_step(
        &self,
        a: f64,
        b: f64,
        step: Step,
        depth: u32,
        bud: &Budget,
        f: &mut impl FnMut(f64, f64, Rule) -> bool,
    ) -> bool {
        let rule = match step {
            Step::Rule(i) => RULES[i],
            Step::Split(t) if depth < MAX_DEPTH && t > a && t < b => {
                return self.walk_rec(a, t, depth + 1, bud, f)
                    && self.walk_rec(t, b, depth + 1, bud, f);
            }
            Step::Split(_) => &GL32,
        };
        f(a, b, rule)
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
    if !(t1 > t0) {
        return 0.0;
    }
    let cv = Curve::new(c);
    let mut sum = 0.0;
    cv.walk(
        t0,
        t1,
        &Budget::new(sanitize_accuracy(accuracy)),
        &mut |a, b, rule| {
            sum += cv.dv.gl::<false>(rule, a, b);
            true
        },
    );
    sum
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
        .map(|i| dv.gl::<false>(&GL8, i as f64 * h, (i + 1) as f64 * h))
        .sum()
}

/// The parameter `t` in `[0, 1]` at which the arc length from the start equals `s`, to relative `accuracy`.
///
/// `s <= 0` (or NaN) gives 0; `s` at or beyond the length gives 1; a zero-length curve gives 0 for `s <= 0` and 1
/// otherwise; non-finite control points give 0. Monotone in `s` up to the accuracy.
pub fn inv_arclen(c: &CubicBez, s: f64, accuracy: f64) -> f32 {
    if !(s > 0.0) {
        return 0.0;
    }
    let dv = Deriv::new(c);
    // The rough profile first: it does not need the roots, so the two overlap.
    let mut nodes = [0.0f64; 32];
    let est = dv.gl_nodes(&GL8, 0.0, 1.0, &mut nodes);
    // Non-finite control points, and only they (f32 coordinates cannot overflow the f64 speed), make `B'` at
    // the nodes, and so `est`, NaN or infinite: this test replaces a check of the eight coordinates.
    if !(est < f64::INFINITY) {
        return 0.0;
    }
    // Ascending in t: the nodes at -x_4, ..., -x_1, x_1, ..., x_4.
    let guess = [
        nodes[6], nodes[4], nodes[2], nodes[0], nodes[1], nodes[3], nodes[5], nodes[7],
    ];
    let cv = Curve::from_deriv(dv);
    let acc = sanitize_accuracy(accuracy);
    let local;
    let bud: &Budget = if acc == DEFAULT_ACCURACY {
        &DEFAULT_BUDGET
    } else {
        local = Budget::new(acc);
        &local
    };
    // Square roots in f32 where their error is at most a tenth of the budget and `|B'|^2` stays far inside
    // f32's range: the rough length within 2^-30 to 2^30 bounds the speed on all of [0, 1] to within a
    // factor of about 40 of it (other curves keep f64).
    let range = (est >= 1.0 / (1u64 << 30) as f64) & (est <= (1u64 << 30) as f64);
    if (acc >= FAST_ACCURACY) & range {
        cv.inv_from_start::<true>(s, guess, est, bud) as f32
    } else {
        cv.inv_from_start::<false>(s, guess, est, bud) as f32
    }
}

impl Curve {
    /// Signed `L(a, b)` (`b < a` gives minus the length), walking pieces as [`arclen_range`] does.
    #[inline]
    fn integrate<const F32: bool>(&self, a: f64, b: f64, bud: &Budget) -> f64 {
        let (lo, hi, sign) = if a <= b { (a, b, 1.0) } else { (b, a, -1.0) };
        // The usual case, one piece, without the walk's recursion.
        let x = match self.choose(lo, hi, bud) {
            Step::Rule(i) => return sign * self.dv.gl::<F32>(RULES[i], lo, hi),
            Step::Split(x) => x,
        };
        // Next most usual (a near-cusp inside): two pieces, each seeing it at an end, without the walk (which
        // would choose for the whole again); a piece that still needs splitting is walked from its own choice.
        if x > lo && x < hi {
            let (l, r) = (self.choose(lo, x, bud), self.choose(x, hi, bud));
            return sign
                * (self.piece::<F32>(lo, x, l, 1, bud) + self.piece::<F32>(x, hi, r, 1, bud));
        }
        sign * self.piece::<F32>(lo, hi, Step::Split(x), 0, bud)
    }

    /// `L(0, t)` where the 32-point rule is not enough for `[0, t]` (17% of random queries): split where
    /// [`Curve::choose`] says, each half by the 32-point rule when that is enough for both (15%), else
    /// [`Curve::integrate`] (2%). The fixed rule costs more nodes than each half's smallest one but no
    /// data-dependent pick among seven: measured about 0.6 fewer mispredicted branches per query (of 1.5) and 2%
    /// less time, the same instruction count.
    #[inline]
    fn split_start<const F32: bool>(&self, t: f64, bud: &Budget) -> f64 {
        if let Step::Split(x) = self.choose(0.0, t, bud)
            && x > 0.0
            && x < t
            && self.enough(0.0, x, 6, bud) & self.enough(x, t, 6, bud)
        {
            return self.dv.gl::<F32>(&GL32, 0.0, x) + self.dv.gl::<F32>(&GL32, x, t);
        }
        self.integrate::<F32>(0.0, t, bud)
    }

    /// `L(a, b)` (`a < b`, `depth` levels below the whole) given [`Curve::choose`]'s `step` for it:
    /// [`Curve::walk`] without choosing again.
    #[inline(always)]
    fn piece<const F32: bool>(&self, a: f64, b: f64, step: Step, depth: u32, bud: &Budget) -> f64 {
        if let Step::Rule(i) = step {
            return self.dv.gl::<F32>(RULES[i], a, b);
        }
        let mut sum = 0.0;
        self.walk_step(a, b, step, depth, bud, &mut |x, y, rule| {
            sum += self.dv.gl::<F32>(rule, x, y);
            true
        });
        sum
    }

    /// Solves `L(0, t) = s` (`s > 0`) without the total length (see the module docs). `guess` holds the
    /// 8-point rule's node contributions on `[0, 1]`, ascending in `t`, and `est` their sum.
    #[inline]
    fn inv_from_start<const F32: bool>(
        &self,
        s: f64,
        guess: [f64; 8],
        est: f64,
        bud: &Budget,
    ) -> f64 {
        let acc = bud.acc;
        if !(est > 0.0) {
            // B' vanishes at eight distinct points: it is identically zero (a point), or (measure zero) the
            // nodes hit its roots; the integral decides.
            let len = self.integrate::<F32>(0.0, 1.0, bud);
            if !(len > s) {
                return 1.0;
            }
            let st = self.integrate::<F32>(0.0, 0.5, bud);
            return self.newton_open::<F32>(0.5, st, s, 0.25 * acc * len, bud);
        }
        // The starting guess: the weights partition [0, 1] into eight cells, each holding its node's share,
        // spread evenly over it. Located without branches (the cell is data-dependent). Eight cells rather than
        // four put the guess close enough for the order-4 Taylor step in 97% of queries (four cells and order 6:
        // 89%).
        let (start, width) = (&CELL_START, &CELL_WIDTH);
        // The cumulative shares by a parallel prefix (at most four additions deep instead of seven).
        let g = guess;
        let (s01, s23, s45) = (g[0] + g[1], g[2] + g[3], g[4] + g[5]);
        let c2 = s01;
        let c4 = s01 + s23;
        let (c3, c5, c6) = (c2 + g[2], c4 + g[4], c4 + s45);
        let cum = [0.0, g[0], c2, c3, c4, c5, c6, c6 + g[6]];
        let i = (1..8).map(|k| (s > cum[k]) as usize).sum::<usize>();
        // s > cum[i], so the quotient is positive; an empty cell (share 0) gives +inf, i.e. its right end.
        let t = clamp01_f64(start[i] + ((s - cum[i]) * width[i] / guess[i]).min(width[i]));
        // The tolerance is relative to the length, of which s and (roughly) est are estimates.
        let tol = 0.4 * acc * s.max(0.5 * est);
        // A larger rule than needed is only more accurate (the thresholds decrease with the rule's size).
        let [r1, r2] = FIRST_RULES;
        let mut st = if self.enough(0.0, t, r1, bud) {
            self.dv.gl::<F32>(RULES[r1], 0.0, t)
        } else if self.enough(0.0, t, r2, bud) {
            self.dv.gl::<F32>(RULES[r2], 0.0, t)
        } else {
            self.split_start::<F32>(t, bud)
        };
        let mut t = t;
        // The Taylor step at t; when it is not certified, a step of at most 0.4 of the convergence radius
        // towards the answer (an increment the 8-point rule integrates to better than 1e-14 of itself: the
        // Bernstein ellipse through the nearest singularity has rho > 7.8) and another Taylor step from there.
        for _ in 0..3 {
            let (x, step, near) = self.taylor_solve(t, s - st, tol);
            if (0.0..=1.0).contains(&x) {
                return x;
            }
            if (0.0..=1.0).contains(&near) {
                // Within half the radius but not certified (the Cauchy bound is pessimistic): the 8-point rule
                // checks it. The increment's Bernstein ellipse through the nearest singularity has rho >= 5.8
                // (it is at least 3 half-widths from the increment's centre), so the rule's error is below
                // 1e-13 of the increment.
                st += self.dv.gl::<F32>(&GL8, t, near);
                t = near;
                if (s - st).abs() <= tol {
                    return t;
                }
                continue;
            }
            if !(step.abs() > 0.0) {
                break;
            }
            let next = clamp01_f64(t + step);
            if next == t {
                break;
            }
            st += self.dv.gl::<F32>(&GL8, t, next);
            t = next;
        }
        self.newton_open::<F32>(t, st, s, tol, bud)
    }

    /// Solves `L(t, t + h) = r` for `h` by the Taylor series of the length at `t` (see the module docs) and
    /// returns `(t + h, step, near)`, with NaN for `t + h` when the error bound does not certify it within `tol`;
    /// `step` is `h` clamped to 0.4 of the convergence radius (NaN when the speed vanishes at `t`) and `near` is
    /// `t + h` when `|h|` is within half that radius, certified or not (else NaN).
    ///
    /// The speed is `F = sqrt(Q)` with the quartic `Q(t + h) = |B'(t) + B''(t) h + a h^2|^2 = sum q_k h^k`, so
    /// its Taylor coefficients follow from `F^2 = Q`: `f_0 = sqrt(q_0)`, `f_k = (q_k - sum_{j=1}^{k-1} f_j f_{k-j})
    /// / (2 f_0)` (Knuth, *TAOCP* vol. 2, 4.7, powers of power series), and `L(t, t + h) = G(h) + tail` with
    /// `G(h) = sum_{k<=4} f_k h^{k+1} / (k + 1)`. `G(h) = r` starts from the fourth-order series reversion
    /// `h0 = y (1 - b_1 y + (2 b_1^2 - b_2) y^2 + (5 b_1 (b_2 - b_1^2) - b_3) y^3)`, `y = r / f_0`,
    /// `b_k = g_k / f_0` (Abramowitz & Stegun 3.6.25). Error bounds: `F` is analytic in the disc of radius `R`
    /// (the distance to the nearest root of `x' + i y'` or its conjugate, capped at 8) and there
    /// `|F| <= M = |B'(t)| + |B''(t)| R + |a| R^2`, so `|f_k| <= M / R^k` (Cauchy's estimate). With `x = |h| / R`
    /// the tail `L(t, t + h) - G(h)` is at most `M |h| x^5 / (6 (1 - x))`. `h0` is accepted when `x < 1/2` and
    /// its residual `|G(h0) - r|`, computed, plus the tail is within `tol` (tested multiplied through by
    /// `1 - x`); so are 96% of queries, with no division after the quadrature. Otherwise one Newton step on `G`,
    /// `h1 = h0 + delta`, whose residual is at most `|G''| delta^2 / 2 <= M delta^2 / (2 R (1 - x_max)^2)`;
    /// accepted when `x_max < 1/2` and the sum is within `tol`, tested as
    /// `M |h| x^5 (1 - x_max) / 6 + M delta^2 / (2 R) <= tol (1 - x_max)^2` (multiplied through by
    /// `(1 - x_max)^2`, with `1 - x >= 1 - x_max` in the tail: slightly stronger, and no division follows the
    /// Newton step's). `1 / (2 f_0)` is computed as `f_0 / (2 q_0)`, so that division runs beside the square
    /// root rather than after it.
    #[inline(always)]
    fn taylor_solve(&self, t: f64, r: f64, tol: f64) -> (f64, f64, f64) {
        let dv = &self.dv;
        let a = dv.a;
        let d1 = (a * t + dv.b) * t + dv.c;
        let d2 = (2.0 * t) * a + dv.b;
        let q0 = d1.length_squared();
        let q1 = 2.0 * d1.dot(d2);
        let q2 = d2.length_squared() + 2.0 * d1.dot(a);
        let q3 = 2.0 * d2.dot(a);
        let q4 = a.length_squared();
        let f0 = q0.sqrt();
        // 1 / (2 f0) as f0 / (2 q0): the division runs beside the square root instead of after it. f0 = 0 (t at
        // a cusp) makes it and everything below NaN: rejected, and no step.
        let inv = f0 * (0.5 / q0);
        let f1 = q1 * inv;
        let f2 = (q2 - f1 * f1) * inv;
        let f3 = (q3 - 2.0 * f1 * f2) * inv;
        let f4 = (q4 - 2.0 * f1 * f3 - f2 * f2) * inv;
        let (g1, g2, g3, g4) = (0.5 * f1, f2 * (1.0 / 3.0), 0.25 * f3, 0.2 * f4);
        let i0 = 2.0 * inv;
        let y = r * i0;
        let (b1, b2, b3) = (g1 * i0, g2 * i0, g3 * i0);
        let (c3, c4) = (2.0 * b1 * b1 - b2, 5.0 * b1 * (b2 - b1 * b1) - b3);
        let h0 = y * ((1.0 - b1 * y) + (y * y) * (c3 + c4 * y));
        // The radius and the bound's constant depend on t alone: computed beside the series.
        let rad = self.sing_dist(t).min(8.0);
        let irad = 1.0 / rad;
        let l1 = |v: DVec2| v.x.abs() + v.y.abs();
        let m = f0 + rad * (l1(d2) + rad * l1(a));
        let safe = 0.4 * rad;
        // G(h0) - r by Estrin's scheme (short dependency chains). Usually the reversion alone is within the
        // tolerance: its residual is computed, so `|G(h0) - r| + tail <= tol` (times 1 - x0 > 0) certifies it
        // without the Newton step's division.
        let (p2, p4) = (h0 * h0, (h0 * h0) * (h0 * h0));
        let gv = h0 * ((f0 + g1 * h0) + p2 * (g2 + g3 * h0) + p4 * g4) - r;
        let a0 = h0.abs();
        let x0 = a0 * irad;
        let om0 = 1.0 - x0;
        let tail0 = (m * a0 * (1.0 / 6.0)) * ((x0 * x0) * (x0 * x0) * x0);
        if (x0 < 0.5) & (gv.abs() * om0 + tail0 <= tol * om0) {
            return (t + h0, h0.clamp(-safe, safe), t + h0);
        }
        let der = (f0 + f1 * h0) + p2 * (f2 + f3 * h0) + p4 * f4;
        let delta = -gv / der;
        let h1 = h0 + delta;
        let ah = h1.abs();
        let x = ah * irad;
        let xm = ah.max(h0.abs()) * irad;
        // tail + newton <= tol multiplied through by (1 - xm)^2 > 0, with 1 - x >= 1 - xm in the tail: no
        // division after the Newton step's.
        let (x2, x3) = (x * x, x * x * x);
        let om = 1.0 - xm;
        let tail = (m * ah * (1.0 / 6.0)) * (x3 * x2) * om;
        let newton = (0.5 * m * irad) * (delta * delta);
        let step = h1.clamp(-safe, safe);
        let near = if xm < 0.5 { t + h1 } else { f64::NAN };
        if (xm < 0.5) & (tail + newton <= tol * (om * om)) {
            (t + h1, step, near)
        } else {
            (f64::NAN, step, near)
        }
    }

    /// Halley's method on `L(0, t) - s` over all of `[0, 1]` from `t` (where `L(0, t) = st`), bracketed, with a
    /// bisection fallback; 1 when `L(0, 1) <= s`.
    #[inline]
    fn newton_open<const F32: bool>(
        &self,
        mut t: f64,
        mut st: f64,
        s: f64,
        tol: f64,
        bud: &Budget,
    ) -> f64 {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        // Whether f(1) > 0 is known (then 1 is a proper upper end of the bracket).
        let mut hi_known = false;
        // |B'''| = 2 |a|, bounded above without a square root.
        let d3 = 2.0 * (self.dv.a.x.abs() + self.dv.a.y.abs());
        for _ in 0..60 {
            let f = st - s;
            if f.abs() <= tol {
                break;
            }
            let below = f < 0.0;
            if below && t >= 1.0 {
                return 1.0;
            }
            // The side is data-dependent: selects rather than branches.
            lo = if below { t } else { lo };
            hi = if below { hi } else { t };
            hi_known |= !below;
            let dv = &self.dv;
            let sd = self.sing_dist(t);
            let reach = 0.1 * sd;
            let d1 = (dv.a * t + dv.b) * t + dv.c;
            let d2 = (2.0 * t) * dv.a + dv.b;
            let q = d1.length_squared();
            let sp = q.sqrt();
            let mut next = if hi_known { 0.5 * (lo + hi) } else { 1.0 };
            if sp > 0.0 {
                let g = d1.dot(d2);
                let den = sp * q - 0.5 * f * g;
                let dt = if den > 0.5 * sp * q {
                    f * q / den
                } else {
                    f / sp
                };
                let cand = t - dt;
                if cand > lo && cand < hi {
                    next = cand;
                    let adt = dt.abs();
                    // Halley's leading error term in length, (F''^2 / (4 F') - F''' / 6) dt^3 with F' = |B'|,
                    // F'' = g / |B'| and F''' = (|B''|^2 + B'.B''') / |B'| - g^2 / |B'|^3, taken twice, plus a
                    // bound on that coefficient (|F''| <= |B''|, |F'''| <= (2 |B''|^2 + |B'| |B'''|) / |B'|)
                    // scaled by dt / R for the higher terms.
                    let d2q = d2.length_squared();
                    let lead =
                        (5.0 / 12.0) * g * g / (q * sp) - (d2q + 2.0 * d1.dot(dv.a)) / (6.0 * sp);
                    let bound = (0.6 * d2q + sp * d3 * (1.0 / 6.0)) / sp;
                    let accept = adt <= 2.0 * reach
                        && (2.0 * lead.abs() + bound * adt / sd) * adt * adt * adt <= tol;
                    if accept {
                        return next;
                    }
                } else if !hi_known && cand >= hi {
                    next = 1.0;
                }
            }
            if next == t {
                break;
            }
            // An increment within a fraction of the distance `sd` to the nearest singularity needs few nodes:
            // the Bernstein ellipse through it has rho > 11 within 0.3 sd (4 nodes: below 1e-8 of the
            // increment) and rho > 4.4 within 0.6 sd (8 nodes: below 1e-10).
            let step = (next - t).abs();
            let inc = if step <= 3.0 * reach {
                dv.gl::<F32>(&GL4, t, next)
            } else if step <= 6.0 * reach {
                dv.gl::<F32>(&GL8, t, next)
            } else {
                self.integrate::<F32>(t, next, bud)
            };
            st += inc;
            t = next;
        }
        t
    }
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
            let cv = Curve::new(seg);
            let bud = Budget::new(acc);
            let mut raw: Vec<(f64, f64, f64, Rule)> = Vec::new();
            cv.walk(0.0, 1.0, &bud, &mut |a, b, rule| {
                raw.push((a, b, cv.dv.gl::<false>(rule, a, b), rule));
                true
            });
            let whole: f64 = raw.iter().map(|p| p.2).sum();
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
            let mut s = total;
            for (a, b, l, rule) in raw {
                fit_piece(
                    &cv,
                    &bud,
                    rule,
                    a,
                    b,
                    l,
                    s,
                    0.5 * tol,
                    0,
                    j as u32,
                    &mut pieces,
                );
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
    cv: &Curve,
    bud: &Budget,
    rule: Rule,
    a: f64,
    b: f64,
    len: f64,
    s0: f64,
    tol: f64,
    depth: u32,
    seg: u32,
    out: &mut Vec<Piece>,
) {
    let dv = &cv.dv;
    let piece = hermite_inverse(dv, a, b, len, s0, seg);
    if depth < MAX_DEPTH && len > 0.0 {
        // The checks integrate inside [a, b]: a (sub-)piece usually needs fewer nodes than its quadrature piece.
        let rule = cv.rule_within(a, b, bud, rule);
        let mut worst = 0.0f64;
        for frac in [0.25, 0.5, 0.75] {
            let x = frac * len;
            let t = (piece.t0 + x * (piece.c1 + x * (piece.c2 + x * piece.c3))).clamp(a, b);
            worst = worst.max((dv.gl::<false>(rule, a, t) - x).abs());
        }
        if worst > tol {
            let m = 0.5 * (a + b);
            let l = dv.gl::<false>(rule, a, m);
            let r = (len - l).max(0.0);
            fit_piece(cv, bud, rule, a, m, l, s0, tol, depth + 1, seg, out);
            fit_piece(cv, bud, rule, m, b, r, s0 + l, tol, depth + 1, seg, out);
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
