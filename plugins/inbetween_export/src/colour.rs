//! sRGB transfer functions and the linear-light to sRGB8 table used once per pixel at the end.
//!
//! The curve is the IEC 61966-2-1 sRGB transfer function, the one Bevy's `Color` conversions and
//! the GPU's `Rgba8UnormSrgb` render target use:
//! `lin(c) = c / 12.92` for `c <= 0.04045`, else `((c + 0.055) / 1.055)^2.4`.

use std::sync::LazyLock;

/// Entries in the linear to sRGB8 table: the linear value is quantised to 1/65535, finer than the
/// smallest sRGB8 step in linear light (about 3e-4 near black), so the table rounds as the exact
/// curve would except within 1e-5 of a rounding boundary.
const TABLE_SIZE: usize = 1 << 16;

static LINEAR_TO_SRGB8: LazyLock<Box<[u8]>> = LazyLock::new(|| {
    (0..TABLE_SIZE)
        .map(|i| {
            let v = i as f64 / (TABLE_SIZE - 1) as f64;
            (linear_to_srgb(v) * 255.0).round() as u8
        })
        .collect()
});

/// The sRGB transfer function's inverse: an sRGB component (0..=1) to linear light.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer function: linear light (0..=1) to an sRGB component, in f64 for the table
/// and for tests that compute expected pixels.
pub fn linear_to_srgb(v: f64) -> f64 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The lookup table from linear light quantised to 16 bits to sRGB8.
pub(crate) fn linear_to_srgb8_table() -> &'static [u8] {
    &LINEAR_TO_SRGB8
}

/// Linear light (clamped to 0..=1) to an sRGB8 component through the table.
#[inline]
pub(crate) fn lookup(table: &[u8], v: f32) -> u8 {
    // `as` saturates: negative and NaN give 0, above 1 is capped below.
    let i = (v * (TABLE_SIZE - 1) as f32 + 0.5) as usize;
    table[i.min(TABLE_SIZE - 1)]
}

/// An sRGB colour with straight alpha to premultiplied linear light, components clamped to
/// 0..=1; `None` when a component is not finite.
pub(crate) fn premultiplied_linear(srgba: [f32; 4]) -> Option<[f32; 4]> {
    if srgba.iter().any(|c| !c.is_finite()) {
        return None;
    }
    let [r, g, b, a] = srgba.map(|c| c.clamp(0.0, 1.0));
    Some([
        srgb_to_linear(r) * a,
        srgb_to_linear(g) * a,
        srgb_to_linear(b) * a,
        a,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_rounds_like_the_curve() {
        let table = linear_to_srgb8_table();
        for n in 0..=255u32 {
            let lin = srgb_to_linear(n as f32 / 255.0);
            assert_eq!(
                lookup(table, lin),
                n as u8,
                "sRGB8 {n} survives the round trip"
            );
        }
        assert_eq!(lookup(table, -1.0), 0);
        assert_eq!(lookup(table, 2.0), 255);
        assert_eq!(lookup(table, f32::NAN), 0);
    }
}
