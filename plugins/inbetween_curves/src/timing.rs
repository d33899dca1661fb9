//! Timing curves: how a parameter `t` in `[0, 1]` between two keys is reshaped before interpolation.
//!
//! [`Timing::apply`] is what a keyframe track calls for each in-between frame: the value is then
//! `a + (b - a) * timing.apply(t)` (see [`crate::value`]).
//!
//! * `Step`: hold the first key, `f(t) = 0` for `t < 1`, `f(1) = 1`.
//! * `Linear`: `f(t) = t`.
//! * `SineBlend`: the seed's trigonometric blend. With `theta = t * pi / 2` the two keys are weighted by
//!   `cos^2(theta)` and `sin^2(theta)`, which sum to 1 (Nait-Charif, *Interpolation* lecture notes), so
//!   `f(t) = sin^2(pi t / 2) = (1 - cos(pi t)) / 2`.
//! * `Cubic`: smoothstep, `f(t) = 3t^2 - 2t^3` (the Hermite basis with zero end tangents).
//! * `Ease(EaseFunction)`: bevy_math's ease family (quadratic..quintic, sine, circular, exponential, elastic, back,
//!   bounce, steps, smoothstep/smootherstep) in and out and in-out, taken as is.
//! * `CubicBezier(x1, y1, x2, y2)`: the CSS `cubic-bezier()` / After Effects timing curve: the Bezier from (0,0) to (1,1)
//!   with handles (x1,y1), (x2,y2), read as y against x (W3C CSS Easing Functions Level 1, section 2.2).
//!   See [`CubicBezierTiming`] for the solver.
//! * `Bezier`: the segment is the cubic Bezier in (frame, value) of the two keys' graph handles
//!   ([`crate::graph_curve`]); a track evaluates it from the keys. `apply` alone has no handles and is linear.
//!
//! [`Timing::check`] says whether a timing is usable as written (finite parameters, a `Steps` count in
//! `1..=`[`MAX_EASE_STEPS`]); files and editors refuse the others ([`TimingError`]).

use bevy_math::curve::{Curve, EaseFunction};
use serde::{Deserialize, Serialize};

use crate::util::clamp01;

/// Most steps an [`EaseFunction::Steps`] timing may have (and the fewest is 1). bevy_math computes with the
/// count as an `isize` and an `f32`, so a count near `usize::MAX` overflows there (a panic in debug builds) and
/// counts past about 2^24 are no longer exact in `f32`; no animation needs more steps than frames, and
/// 10,000 frames is over six minutes at 24 fps.
pub const MAX_EASE_STEPS: usize = 10_000;

/// Why a [`Timing`] is refused ([`Timing::check`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum TimingError {
    /// A parameter is NaN or infinite, or the ease gives a non-finite value (e.g. `Elastic(0.0)`).
    #[error("the timing's parameters are not finite")]
    NotFinite,
    /// An [`EaseFunction::Steps`] count outside `1..=`[`MAX_EASE_STEPS`].
    #[error("Steps has {count} steps; a Steps ease has 1 to {MAX_EASE_STEPS} steps")]
    StepCount {
        /// The count given.
        count: usize,
    },
}

/// How a key leaves for the next one: a monotone-in-time reshaping of `t` in `[0, 1]`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub enum Timing {
    /// Hold the value until the next key: `f(t) = 0` for `t < 1`, `1` at `t = 1`.
    Step,
    /// `f(t) = t`.
    #[default]
    Linear,
    /// The seed's trigonometric blend: `f(t) = sin^2(pi t / 2)`, i.e. weights `cos^2`/`sin^2` over `[0, pi/2]`.
    SineBlend,
    /// Cubic smoothstep `f(t) = 3t^2 - 2t^3`.
    Cubic,
    /// One of bevy_math's ease functions.
    Ease(EaseFunction),
    /// A CSS / After Effects cubic-Bezier timing curve.
    CubicBezier(CubicBezierTiming),
    /// The graph editor's curve: the segment is the cubic Bezier in (frame, value) whose inner control points
    /// are the leaving key's right handle and the next key's left handle, per value component
    /// ([`crate::graph_curve::segment_value`]). Tracks evaluate it from their keys; [`Timing::apply`], which
    /// sees no handles, treats it as `Linear`.
    Bezier,
}

impl Timing {
    /// True when the timing is usable as written ([`Timing::check`] is `Ok`): its parameters are finite and a
    /// `Steps` count is in `1..=`[`MAX_EASE_STEPS`], so it shapes `t` as written with no silent fallback to
    /// linear (files and editors refuse a timing for which this is false).
    pub fn is_finite(&self) -> bool {
        self.check().is_ok()
    }

    /// Whether the timing is usable as written, and why not. The integers are range-checked before any
    /// ease is sampled (a huge `Steps` count overflows inside bevy_math); the floats are checked by
    /// sampling, which also catches an ease that divides by its parameter (`Elastic(0.0)`).
    pub fn check(&self) -> Result<(), TimingError> {
        match self {
            Timing::CubicBezier(c) => {
                if [c.x1, c.y1, c.x2, c.y2].iter().all(|v| v.is_finite()) {
                    Ok(())
                } else {
                    Err(TimingError::NotFinite)
                }
            }
            Timing::Ease(f) => {
                if let Some(count) = bad_step_count(f) {
                    return Err(TimingError::StepCount { count });
                }
                if [0.25f32, 0.5, 0.75]
                    .iter()
                    .all(|&t| f.sample_clamped(t).is_finite())
                {
                    Ok(())
                } else {
                    Err(TimingError::NotFinite)
                }
            }
            Timing::Step | Timing::Linear | Timing::SineBlend | Timing::Cubic | Timing::Bezier => {
                Ok(())
            }
        }
    }

    /// Reshapes `t`. `t` is clamped to `[0, 1]` first (NaN counts as 0), and `apply(0) = 0`, `apply(1) = 1` exactly
    /// for every variant (so a key's value is hit exactly); overshooting eases may leave `[0, 1]` in between. The result is always
    /// finite: an ease that produced a non-finite value (e.g. `Elastic(NaN)`), or a `Steps` count outside
    /// `1..=`[`MAX_EASE_STEPS`] (never sampled: it overflows inside bevy_math), falls back to linear.
    #[inline]
    pub fn apply(&self, t: f32) -> f32 {
        let t = clamp01(t);
        // Exact at the keys for every variant (some eases miss by an ulp or, like ElasticOut, by 5e-4).
        if t <= 0.0 {
            return 0.0;
        }
        if t >= 1.0 {
            return 1.0;
        }
        match *self {
            Timing::Step => {
                if t >= 1.0 {
                    1.0
                } else {
                    0.0
                }
            }
            // Bezier without its keys' handles: linear (the track evaluates the real curve).
            Timing::Linear | Timing::Bezier => t,
            Timing::SineBlend => {
                let s = (t * core::f32::consts::FRAC_PI_2).sin();
                s * s
            }
            Timing::Cubic => t * t * (3.0 - 2.0 * t),
            Timing::Ease(f) => {
                if bad_step_count(&f).is_some() {
                    return t;
                }
                let y = f.sample_clamped(t);
                if y.is_finite() { y } else { t }
            }
            Timing::CubicBezier(c) => c.apply(t),
        }
    }
}

/// The count of a `Steps` ease outside `1..=MAX_EASE_STEPS` (the only integer in an [`EaseFunction`]).
#[inline]
fn bad_step_count(f: &EaseFunction) -> Option<usize> {
    match *f {
        EaseFunction::Steps(count, _) if !(1..=MAX_EASE_STEPS).contains(&count) => Some(count),
        _ => None,
    }
}

/// A cubic-Bezier timing curve `(x1, y1, x2, y2)` as in CSS `cubic-bezier()`.
///
/// The curve is `B(u) = 3(1-u)^2 u P1 + 3(1-u) u^2 P2 + u^3 (1, 1)` with `P0 = (0, 0)`. For input time `x` we solve
/// `Bx(u) = x` for `u` and return `By(u)`. `x1` and `x2` are clamped to `[0, 1]` (as CSS requires), which makes
/// `Bx` monotone, so the solution is unique. The solver is Newton's method from `u = x` in f64, kept inside a
/// bisection bracket (a step that leaves the bracket, or a vanishing derivative, bisects instead), so it always
/// converges; `x <= 0` gives exactly 0 and `x >= 1` exactly 1. Non-finite fields are replaced by the linear curve's
/// handles (1/3, 1/3) and (2/3, 2/3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubicBezierTiming {
    /// First handle, time coordinate (clamped to `[0, 1]`).
    pub x1: f32,
    /// First handle, value coordinate (may overshoot).
    pub y1: f32,
    /// Second handle, time coordinate (clamped to `[0, 1]`).
    pub x2: f32,
    /// Second handle, value coordinate (may overshoot).
    pub y2: f32,
}

impl CubicBezierTiming {
    /// CSS `ease`.
    pub const EASE: Self = Self::new(0.25, 0.1, 0.25, 1.0);
    /// CSS `ease-in`.
    pub const EASE_IN: Self = Self::new(0.42, 0.0, 1.0, 1.0);
    /// CSS `ease-out`.
    pub const EASE_OUT: Self = Self::new(0.0, 0.0, 0.58, 1.0);
    /// CSS `ease-in-out`.
    pub const EASE_IN_OUT: Self = Self::new(0.42, 0.0, 0.58, 1.0);

    /// Builds a timing curve from its two handles.
    pub const fn new(x1: f32, y1: f32, x2: f32, y2: f32) -> Self {
        Self { x1, y1, x2, y2 }
    }

    fn sanitized(&self) -> [f64; 4] {
        let f = |v: f32, default: f64| if v.is_finite() { v as f64 } else { default };
        [
            f(self.x1, 1.0 / 3.0).clamp(0.0, 1.0),
            f(self.y1, 1.0 / 3.0),
            f(self.x2, 2.0 / 3.0).clamp(0.0, 1.0),
            f(self.y2, 2.0 / 3.0),
        ]
    }

    /// Solves `Bx(u) = x` for the curve parameter `u` in `[0, 1]` (see the type docs). NaN `x` counts as 0.
    pub fn solve_u(&self, x: f32) -> f64 {
        let [x1, _, x2, _] = self.sanitized();
        solve_monotone_cubic(x1, x2, clamp01(x) as f64)
    }

    /// The eased value `By(u)` where `Bx(u) = x`. Exactly 0 at `x <= 0` and 1 at `x >= 1`.
    pub fn apply(&self, x: f32) -> f32 {
        let x = clamp01(x);
        if x <= 0.0 {
            return 0.0;
        }
        if x >= 1.0 {
            return 1.0;
        }
        let [x1, y1, x2, y2] = self.sanitized();
        let u = solve_monotone_cubic(x1, x2, x as f64);
        bez1(y1, y2, u) as f32
    }
}

/// `3(1-u)^2 u a + 3(1-u) u^2 b + u^3`.
#[inline]
pub(crate) fn bez1(a: f64, b: f64, u: f64) -> f64 {
    let mu = 1.0 - u;
    3.0 * mu * mu * u * a + 3.0 * mu * u * u * b + u * u * u
}

#[inline]
fn bez1_deriv(a: f64, b: f64, u: f64) -> f64 {
    let mu = 1.0 - u;
    3.0 * mu * mu * a + 6.0 * mu * u * (b - a) + 3.0 * u * u * (1.0 - b)
}

/// Newton inside a bisection bracket for `bez1(x1, x2, u) = x`, with `x1, x2` in `[0, 1]` (monotone).
/// Shared with [`crate::graph_curve`], whose segments reduce to the same normalised time polynomial.
pub(crate) fn solve_monotone_cubic(x1: f64, x2: f64, x: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut u = x;
    for _ in 0..64 {
        let f = bez1(x1, x2, u) - x;
        if f.abs() < 1e-12 {
            return u;
        }
        if f < 0.0 {
            lo = u;
        } else {
            hi = u;
        }
        let df = bez1_deriv(x1, x2, u);
        let next = u - f / df;
        u = if df > 1e-12 && next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo < 1e-15 {
            break;
        }
    }
    u
}
