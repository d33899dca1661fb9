//! Small shared helpers (crate-private).

use bevy_math::{DVec2, Vec2};

/// Clamps `t` to `[0, 1]`; NaN becomes 0 (`NaN > 0` is false). Written as two comparisons so it compiles to
/// one `maxss` and one `minss` on x86.
#[inline(always)]
#[allow(clippy::manual_clamp)] // `f32::clamp` would let NaN through
pub(crate) fn clamp01(t: f32) -> f32 {
    let t = if t > 0.0 { t } else { 0.0 };
    if t < 1.0 { t } else { 1.0 }
}

/// Clamps `t` to `[0, 1]` in f64; NaN becomes 0.
#[inline(always)]
#[allow(clippy::manual_clamp)] // maps NaN to 0, unlike `f64::clamp`
pub(crate) fn clamp01_f64(t: f64) -> f64 {
    t.max(0.0).min(1.0)
}

/// `true` if both components are finite.
#[inline(always)]
pub(crate) fn finite2(p: Vec2) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

/// Widen to f64.
#[inline(always)]
pub(crate) fn d(p: Vec2) -> DVec2 {
    DVec2::new(p.x as f64, p.y as f64)
}
