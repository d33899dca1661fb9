//! The inspector's Images section, for one selected image part: its images in order, the one
//! showing at the playhead marked. Clicking an image shows it: a key of the image channel at the
//! playhead when the part has image keys or auto-key is on (an image swap, Spine's attachment
//! key; a first key after frame 0 keys frame 0 with the image shown before, so the swap happens
//! on its frame), else it becomes the part's first image, the one it shows with no keys. Images
//! can be renamed, moved up and down (image keys follow their image), removed (not the last), and
//! added from files.

use bevy_egui::egui;
use inbetween_keyframes::{ChannelSpec, ImageSpec, Pose};
use inbetween_scene::PartImages;
use inbetween_shapes::ShapeId;

use super::UiIntent;
use crate::actions::EditorAction;
use crate::animation::TrackSet;
use crate::history::{Change, EditorCommand, SubmitCommand};

/// One selected image part, as the section shows it.
#[derive(Clone, Debug)]
pub struct PartView<'a> {
    /// The part.
    pub id: ShapeId,
    /// Its images.
    pub images: &'a PartImages,
    /// The index showing now.
    pub shown: usize,
    /// Its tracks.
    pub tracks: &'a TrackSet,
    /// The playhead.
    pub frame: u32,
    /// Whether auto-key is on.
    pub auto_key: bool,
}

/// The section's state across frames: the name being typed.
#[derive(Default, Debug)]
pub struct ImagesSection {
    editing: Option<(ShapeId, usize, String)>,
}

/// `tracks` with the image channel keyed to `index` at `frame` (and at 0 to `before`, when this
/// is the part's first image key and it is later than frame 0).
fn keyed(tracks: &TrackSet, frame: u32, index: usize, before: usize) -> TrackSet {
    let channel = ImageSpec::CHANNEL;
    let mut after = tracks.clone();
    let mut pose = Pose::new();
    if frame > 0 && tracks.frames(channel).is_empty() {
        pose.set_numbers(channel, vec![before as f32]);
        after.record(0, &pose, &[channel]);
    }
    pose.set_numbers(channel, vec![index as f32]);
    after.record(frame, &pose, &[channel]);
    after
}

/// `tracks` with every image key's index moved as `map` moves the images (`None`: a removed
/// image, whose keys show the first image).
fn remapped(tracks: &TrackSet, map: impl Fn(usize) -> Option<usize>) -> TrackSet {
    let channel = ImageSpec::CHANNEL;
    let mut after = tracks.clone();
    for frame in tracks.frames(channel) {
        let Some(value) = tracks.sample_component(channel, 0, frame as f32) else {
            continue;
        };
        let index = map(inbetween_shapes::ShownImage::of(value).0 as usize).unwrap_or(0);
        let mut pose = Pose::new();
        pose.set_numbers(channel, vec![index as f32]);
        after.record(frame, &pose, &[channel]);
    }
    after
}

/// A symbol in the monospace font, which has the shapes the proportional fonts lack.
fn symbol(s: &str) -> egui::RichText {
    egui::RichText::new(s).monospace()
}

impl ImagesSection {
    /// Draws the section for `part` (`None`: no single image part selected).
    pub fn ui(&mut self, ui: &mut egui::Ui, part: Option<PartView>) -> Vec<UiIntent> {
        let mut out = Vec::new();
        let Some(part) = part.filter(|p| !p.images.0.is_empty()) else {
            self.editing = None;
            return out;
        };
        let record = |command| UiIntent::Submit(SubmitCommand::record(command));
        let set_images = |after: PartImages, tracks: Option<TrackSet>| {
            let images = EditorCommand::SetImages(vec![Change {
                id: part.id,
                before: part.images.clone(),
                after,
            }]);
            match tracks.filter(|t| t != part.tracks) {
                Some(after) => EditorCommand::Group {
                    label: "Edit Images".into(),
                    commands: vec![
                        images,
                        EditorCommand::SetTracks(vec![Change {
                            id: part.id,
                            before: part.tracks.clone(),
                            after,
                        }]),
                    ],
                },
                None => images,
            }
        };
        ui.separator();
        ui.label("Images");
        let keyed_part = !part.tracks.frames(ImageSpec::CHANNEL).is_empty();
        let n = part.images.0.len();
        for (i, image) in part.images.0.iter().enumerate() {
            ui.horizontal(|ui| {
                let shown = i == part.shown;
                if ui
                    .selectable_label(shown, symbol(if shown { "●" } else { "○" }))
                    .on_hover_text(if keyed_part || part.auto_key {
                        "Show this image from the playhead on (a key)"
                    } else {
                        "Show this image (it becomes the first)"
                    })
                    .clicked()
                    && !shown
                {
                    if keyed_part || part.auto_key {
                        let after = keyed(part.tracks, part.frame, i, part.shown);
                        out.push(record(EditorCommand::SetTracks(vec![Change {
                            id: part.id,
                            before: part.tracks.clone(),
                            after,
                        }])));
                    } else {
                        let mut after = part.images.clone();
                        let chosen = after.0.remove(i);
                        after.0.insert(0, chosen);
                        out.push(record(set_images(after, None)));
                    }
                }
                let editing = self
                    .editing
                    .as_mut()
                    .filter(|(id, at, _)| *id == part.id && *at == i);
                match editing {
                    Some((_, _, name)) => {
                        let response =
                            ui.add(egui::TextEdit::singleline(name).desired_width(110.0));
                        if response.lost_focus() {
                            let typed = name.trim().to_string();
                            if !typed.is_empty() && typed != image.name {
                                let mut after = part.images.clone();
                                after.0[i].name = typed;
                                out.push(record(set_images(after, None)));
                            }
                            self.editing = None;
                        } else {
                            response.request_focus();
                        }
                    }
                    None => {
                        if ui
                            .add(egui::Label::new(&image.name).sense(egui::Sense::click()))
                            .on_hover_text(format!("{}\nDouble-click to rename", image.path))
                            .double_clicked()
                        {
                            self.editing = Some((part.id, i, image.name.clone()));
                        }
                    }
                }
                let swap = |a: usize, b: usize| {
                    let mut after = part.images.clone();
                    after.0.swap(a, b);
                    let tracks = remapped(part.tracks, |k| {
                        Some(if k == a {
                            b
                        } else if k == b {
                            a
                        } else {
                            k
                        })
                    });
                    set_images(after, Some(tracks))
                };
                if ui
                    .add_enabled(i > 0, egui::Button::new(symbol("▲")).small())
                    .on_hover_text("Move up")
                    .clicked()
                {
                    out.push(record(swap(i, i - 1)));
                }
                if ui
                    .add_enabled(i + 1 < n, egui::Button::new(symbol("▼")).small())
                    .on_hover_text("Move down")
                    .clicked()
                {
                    out.push(record(swap(i, i + 1)));
                }
                if ui
                    .add_enabled(n > 1, egui::Button::new(symbol("×")).small())
                    .on_hover_text("Remove this image from the part")
                    .clicked()
                {
                    let mut after = part.images.clone();
                    after.0.remove(i);
                    let tracks = remapped(part.tracks, |k| match k.cmp(&i) {
                        std::cmp::Ordering::Less => Some(k),
                        std::cmp::Ordering::Equal => None,
                        std::cmp::Ordering::Greater => Some(k - 1),
                    });
                    out.push(record(set_images(after, Some(tracks))));
                }
            });
        }
        if ui
            .button("Add Images…")
            .on_hover_text("Add image files to this part (mouth shapes, hands, blinks)")
            .clicked()
        {
            out.push(UiIntent::Action(EditorAction::AddPartImages(part.id)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_first_image_key_after_frame_zero_keeps_the_earlier_image_until_its_frame() {
        let tracks = TrackSet::default();
        let after = keyed(&tracks, 6, 2, 0);
        let channel = ImageSpec::CHANNEL;
        assert_eq!(after.frames(channel), vec![0, 6]);
        assert_eq!(after.sample_component(channel, 0, 5.0), Some(0.0));
        assert_eq!(after.sample_component(channel, 0, 6.0), Some(2.0));
        // Moving image 2 to 0 moves its key with it.
        let moved = remapped(&after, |k| Some(if k == 2 { 0 } else { k + 1 }));
        assert_eq!(moved.sample_component(channel, 0, 0.0), Some(1.0));
        assert_eq!(moved.sample_component(channel, 0, 6.0), Some(0.0));
    }
}
