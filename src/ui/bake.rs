//! The bake entries of the Key menu and of the dope sheet's key menu (see `crate::bake`).

use bevy_egui::egui;

use super::UiIntent;

/// The bake entries of the Key menu and of the dope sheet's key menu.
pub fn bake_items(ui: &mut egui::Ui, out: &mut Vec<UiIntent>) {
    use crate::actions::EditorAction;
    for (label, every) in [
        ("Bake on ones", 1),
        ("Bake on twos", 2),
        ("Bake on threes", 3),
    ] {
        if ui
            .button(label)
            .on_hover_text(
                "A stepped key on every Nth frame of the selected keys' span (or of the \
                 selected shapes' tracks), holding the smooth motion's value",
            )
            .clicked()
        {
            out.push(UiIntent::Action(EditorAction::BakeKeys(every)));
            ui.close();
        }
    }
    if ui
        .button("Unbake (stepped to linear)")
        .on_hover_text("The selected stepped keys leave linearly again")
        .clicked()
    {
        out.push(UiIntent::Action(EditorAction::UnbakeKeys));
        ui.close();
    }
}
