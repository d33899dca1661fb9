//! Colours between Bevy and egui.
//!
//! A fill is a Bevy `Color` whose numbers the inspector shows as sRGB components (0.25, 0.55, 0.90
//! for the default fill). egui's colour widgets take either `Color32`, which is sRGB bytes, or
//! `Rgba`, which is *linear*; handing the sRGB numbers to the linear type shows the swatch too light
//! ((137, 196, 243) instead of the (64, 140, 229) the canvas draws). Every swatch and picker goes
//! through here, which converts to linear light on the way in and back to sRGB on the way out, so
//! the swatch shows the canvas's colour and a picked colour lands on the canvas exactly as picked.

use bevy::color::{ColorToComponents, LinearRgba, Srgba};
use bevy::prelude::Color;
use bevy_egui::egui;

/// A colour as egui's linear, unmultiplied RGBA components.
pub fn to_egui_linear(colour: Color) -> [f32; 4] {
    colour.to_linear().to_f32_array()
}

/// The colour back from egui's linear, unmultiplied RGBA components (as sRGB, what files and the
/// inspector show); `None` for a non-finite component. Components are clamped to `[0, 1]`.
pub fn from_egui_linear(rgba: [f32; 4]) -> Option<Color> {
    rgba.iter().all(|c| c.is_finite()).then(|| {
        let c = rgba.map(|c| c.clamp(0.0, 1.0));
        Color::Srgba(Srgba::from(LinearRgba::from_f32_array(c)))
    })
}

/// The sRGB bytes egui paints a swatch of `colour` with (what the canvas draws for that fill).
pub fn swatch_color32(colour: Color) -> egui::Color32 {
    let [r, g, b, a] = to_egui_linear(colour);
    egui::Color32::from(egui::Rgba::from_rgba_unmultiplied(r, g, b, a))
}

/// A swatch that opens egui's colour picker; returns the picked colour when it changed.
pub fn colour_button(ui: &mut egui::Ui, colour: Color, tip: Option<&str>) -> Option<Color> {
    let mut rgba = to_egui_linear(colour);
    let mut response = ui.color_edit_button_rgba_unmultiplied(&mut rgba);
    if let Some(tip) = tip {
        response = response.on_hover_text(tip);
    }
    if response.changed() {
        from_egui_linear(rgba)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_fill_shows_as_the_canvas_draws_it() {
        let c = swatch_color32(Color::srgb(0.25, 0.55, 0.90));
        // 0.25 * 255 = 63.75, 0.55 * 255 = 140.25, 0.90 * 255 = 229.5; never (137, 196, 243).
        for (got, want) in [c.r(), c.g(), c.b()].into_iter().zip([64u8, 140, 229]) {
            assert!(got.abs_diff(want) <= 1, "{c:?}");
        }
    }

    #[test]
    fn colours_come_back_as_they_went() {
        for c in [
            Color::srgb(0.25, 0.55, 0.90),
            Color::srgba(1.0, 0.0, 0.5, 0.3),
            Color::srgb(0.0, 0.0, 0.0),
        ] {
            let back = from_egui_linear(to_egui_linear(c)).map(|b| b.to_srgba().to_f32_array());
            let want = c.to_srgba().to_f32_array();
            for (a, b) in back.unwrap_or_default().iter().zip(want) {
                assert!((a - b).abs() < 1e-5, "{c:?}");
            }
        }
        assert_eq!(from_egui_linear([f32::NAN, 0.0, 0.0, 1.0]), None);
    }
}
