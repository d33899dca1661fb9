//! Interpolating values other than points: scalars (angles, scale), 2D vectors and colours (in Oklab).
//!
//! The same timing applies to every value: `lerp(a, b, timing.apply(t))` ([`interpolate`]). Angles are plain `f32`
//! radians interpolated linearly, so a key of 0 and a key of `2 pi` give a full turn (no shortest-path wrapping).
//! For smooth curves through several scalar keys, [`hermite_scalar`] and [`catmull_rom_scalar`] are the 1D versions
//! of [`crate::hermite`] and [`crate::spline`].
//!
//! **Colours** are interpolated in Oklab (Bjorn Ottosson, *A perceptual color space for image processing*, 2020,
//! <https://bottosson.github.io/posts/oklab/>), which keeps perceived lightness and hue even: sRGB -> linear
//! (IEC 61966-2-1 transfer function) -> LMS (Ottosson's M1) -> cube root -> Lab (M2), lerp, and back. bevy_math has no
//! colour types and bevy_color would pull in more than these 30 lines, so the conversion is written here; the
//! round trip is exact to about 1e-6.

use bevy_math::Vec2;
use serde::{Deserialize, Serialize};

use crate::timing::Timing;

/// A value a track can interpolate.
pub trait Interpolate: Copy {
    /// The value at fraction `t` from `a` to `b` (`t` is used as given: timings may overshoot).
    fn lerp(a: Self, b: Self, t: f32) -> Self;
}

impl Interpolate for f32 {
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        a + (b - a) * t
    }
}

impl Interpolate for Vec2 {
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        a + (b - a) * t
    }
}

impl Interpolate for Srgba {
    /// Interpolates in Oklab (see the module docs); the result is clamped to `[0, 1]` per channel.
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        let (la, lb) = (Oklab::from_srgba(a), Oklab::from_srgba(b));
        Oklab {
            l: <f32 as Interpolate>::lerp(la.l, lb.l, t),
            a: <f32 as Interpolate>::lerp(la.a, lb.a, t),
            b: <f32 as Interpolate>::lerp(la.b, lb.b, t),
            alpha: <f32 as Interpolate>::lerp(la.alpha, lb.alpha, t),
        }
        .to_srgba()
    }
}

/// `a` to `b` at key fraction `t` reshaped by `timing`: `T::lerp(a, b, timing.apply(t))`.
/// With finite `a`, `b` the result is finite (`apply` always is).
#[inline]
pub fn interpolate<T: Interpolate>(timing: &Timing, a: T, b: T, t: f32) -> T {
    T::lerp(a, b, timing.apply(t))
}

/// 1D cubic Hermite: `h00 p0 + h10 m0 + h01 p1 + h11 m1` with `t` clamped to `[0, 1]` (see [`crate::hermite`]).
pub fn hermite_scalar(p0: f32, m0: f32, p1: f32, m1: f32, t: f32) -> f32 {
    let [h00, h10, h01, h11] = crate::hermite::Hermite::basis(t);
    h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
}

/// 1D uniform cardinal spline segment between `p1` and `p2` with neighbours `p0`, `p3` and tension `c`
/// (`c = 0` is Catmull-Rom): tangents `(1 - c)(p2 - p0)/2` and `(1 - c)(p3 - p1)/2`. `t` is clamped.
pub fn cardinal_scalar(p0: f32, p1: f32, p2: f32, p3: f32, tension: f32, t: f32) -> f32 {
    let c = if tension.is_finite() { tension } else { 0.0 };
    let k = 0.5 * (1.0 - c);
    hermite_scalar(p1, k * (p2 - p0), p2, k * (p3 - p1), t)
}

/// 1D uniform Catmull-Rom segment between `p1` and `p2` (Catmull & Rom 1974); `t` is clamped.
pub fn catmull_rom_scalar(p0: f32, p1: f32, p2: f32, p3: f32, t: f32) -> f32 {
    cardinal_scalar(p0, p1, p2, p3, 0.0, t)
}

/// An sRGB-encoded colour with straight alpha, channels nominally in `[0, 1]` (how files store fills).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Srgba {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Alpha (linear, not gamma-encoded).
    pub a: f32,
}

impl Srgba {
    /// A colour from its channels.
    pub const fn new(r: f32, g: f32, b: f32, a: f32) -> Self {
        Self { r, g, b, a }
    }
}

/// A colour in Oklab: lightness `l` (0 black, 1 white), opponent axes `a` (green-red) and `b` (blue-yellow), alpha.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Oklab {
    /// Perceived lightness.
    pub l: f32,
    /// Green (-) to red (+).
    pub a: f32,
    /// Blue (-) to yellow (+).
    pub b: f32,
    /// Alpha.
    pub alpha: f32,
}

fn finite_or_zero(v: f32) -> f32 {
    if v.is_finite() { v } else { 0.0 }
}

/// sRGB transfer function, decode (IEC 61966-2-1); odd-symmetric for negative inputs.
fn srgb_to_linear(c: f32) -> f32 {
    let a = c.abs();
    let l = if a <= 0.04045 {
        a / 12.92
    } else {
        ((a + 0.055) / 1.055).powf(2.4)
    };
    l.copysign(c)
}

/// sRGB transfer function, encode.
fn linear_to_srgb(l: f32) -> f32 {
    let a = l.abs();
    let c = if a <= 0.003_130_8 {
        a * 12.92
    } else {
        1.055 * a.powf(1.0 / 2.4) - 0.055
    };
    c.copysign(l)
}

impl Oklab {
    /// From sRGB-encoded channels. Non-finite channels count as 0 (alpha included).
    pub fn from_srgba(c: Srgba) -> Self {
        let r = srgb_to_linear(finite_or_zero(c.r));
        let g = srgb_to_linear(finite_or_zero(c.g));
        let b = srgb_to_linear(finite_or_zero(c.b));
        let l = 0.412_221_46 * r + 0.536_332_55 * g + 0.051_445_995 * b;
        let m = 0.211_903_5 * r + 0.680_699_5 * g + 0.107_396_96 * b;
        let s = 0.088_302_46 * r + 0.281_718_85 * g + 0.629_978_7 * b;
        let (l, m, s) = (l.cbrt(), m.cbrt(), s.cbrt());
        Oklab {
            l: 0.210_454_26 * l + 0.793_617_8 * m - 0.004_072_047 * s,
            a: 1.977_998_5 * l - 2.428_592_2 * m + 0.450_593_7 * s,
            b: 0.025_904_037 * l + 0.782_771_77 * m - 0.808_675_77 * s,
            alpha: finite_or_zero(c.a),
        }
    }

    /// To sRGB-encoded channels, each clamped to `[0, 1]` (a simple gamut clip). Non-finite fields count as 0.
    pub fn to_srgba(self) -> Srgba {
        let (ol, oa, ob) = (
            finite_or_zero(self.l),
            finite_or_zero(self.a),
            finite_or_zero(self.b),
        );
        let l = ol + 0.396_337_78 * oa + 0.215_803_76 * ob;
        let m = ol - 0.105_561_346 * oa - 0.063_854_17 * ob;
        let s = ol - 0.089_484_18 * oa - 1.291_485_5 * ob;
        let (l, m, s) = (l * l * l, m * m * m, s * s * s);
        let r = 4.076_741_7 * l - 3.307_711_6 * m + 0.230_969_94 * s;
        let g = -1.268_438 * l + 2.609_757_4 * m - 0.341_319_38 * s;
        let b = -0.004_196_086_3 * l - 0.703_418_6 * m + 1.707_614_7 * s;
        let enc = |v: f32| finite_or_zero(linear_to_srgb(v)).clamp(0.0, 1.0);
        Srgba {
            r: enc(r),
            g: enc(g),
            b: enc(b),
            a: finite_or_zero(self.alpha).clamp(0.0, 1.0),
        }
    }
}
