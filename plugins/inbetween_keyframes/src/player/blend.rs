//! How a cross-fade or a layer mixes two values of a channel ([`Blend`]): pure maths.

use inbetween_curves::Blend;

/// `a` mixed towards `b` by `w` in `0..=1` as `kind` says, into `a`; a [`Blend::Step`] value
/// switches to `b` when `w >= switch` (a cross-fade's halfway point, 0.5, unless a threshold
/// says otherwise). Extra numbers of the longer side are left as they are.
///
/// Angles take the shortest arc: `a + wrap(b - a) w` with `wrap` into `[-pi, pi)`, so a mix from
/// 350 to 10 degrees passes 0, not 180. Colours mix in linear light (sRGB decoded with the
/// IEC 61966-2-1 transfer function, mixed, encoded), the alpha linearly, so a fade from red to
/// green passes through a bright yellow-brown, not a dark one.
pub fn mix_into(kind: Blend, a: &mut [f32], b: &[f32], w: f32, switch: f32) {
    let w = if w.is_nan() { 0.0 } else { w.clamp(0.0, 1.0) };
    match kind {
        Blend::Linear => {
            for (x, y) in a.iter_mut().zip(b) {
                *x += (y - *x) * w;
            }
        }
        Blend::Angle => {
            for (x, y) in a.iter_mut().zip(b) {
                *x += shortest_arc(*x, *y) * w;
            }
        }
        Blend::Colour => {
            for (i, (x, y)) in a.iter_mut().zip(b).enumerate() {
                *x = if i == 3 {
                    *x + (y - *x) * w
                } else {
                    let l = srgb_to_linear(*x) + (srgb_to_linear(*y) - srgb_to_linear(*x)) * w;
                    linear_to_srgb(l)
                };
            }
        }
        Blend::Step => {
            if w >= switch {
                for (x, y) in a.iter_mut().zip(b) {
                    *x = *y;
                }
            }
        }
    }
}

/// `b - a` wrapped into `[-pi, pi)`: the shortest turn from angle `a` to angle `b`.
pub fn shortest_arc(a: f32, b: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    (b - a + PI).rem_euclid(TAU) - PI
}

/// An sRGB-encoded component to linear light (IEC 61966-2-1, as `bevy_color` computes it).
pub fn srgb_to_linear(c: f32) -> f32 {
    bevy::color::Srgba::gamma_function(c)
}

/// A linear-light component to sRGB encoding (IEC 61966-2-1, as `bevy_color` computes it).
pub fn linear_to_srgb(l: f32) -> f32 {
    bevy::color::Srgba::gamma_function_inverse(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_take_the_short_way_round() {
        let (a, b) = (350f32.to_radians(), 10f32.to_radians());
        let mut x = [a];
        mix_into(Blend::Angle, &mut x, &[b], 0.5, 0.5);
        assert!(
            (x[0] - 360f32.to_radians()).abs() < 1e-5,
            "{}",
            x[0].to_degrees()
        );
        let mut y = [0.0];
        mix_into(
            Blend::Angle,
            &mut y,
            &[std::f32::consts::TAU * 3.0 + 0.2],
            1.0,
            0.5,
        );
        assert!((y[0] - 0.2).abs() < 1e-4);
    }

    #[test]
    fn colours_mix_in_linear_light_and_steps_switch_at_the_threshold() {
        let mut c = [1.0, 0.0, 0.0, 1.0];
        mix_into(Blend::Colour, &mut c, &[0.0, 1.0, 0.0, 0.0], 0.5, 0.5);
        // Half of linear 1.0 is 0.5, encoded 0.735 (a straight sRGB mix would give 0.5).
        assert!((c[0] - 0.7354).abs() < 1e-3 && (c[1] - 0.7354).abs() < 1e-3);
        assert!((c[3] - 0.5).abs() < 1e-6);
        for (w, want) in [(0.49, 2.0), (0.5, 5.0), (1.0, 5.0)] {
            let mut s = [2.0];
            mix_into(Blend::Step, &mut s, &[5.0], w, 0.5);
            assert_eq!(s[0], want, "at {w}");
        }
        let mut n = [1.0, 2.0];
        mix_into(Blend::Linear, &mut n, &[3.0, 6.0], f32::NAN, 0.5);
        assert_eq!(n, [1.0, 2.0], "a NaN weight is no mix");
    }
}
