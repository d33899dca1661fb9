//! One edit session: how every gesture (a tool's drag, a panel's drag, a picker, a typed field)
//! changes the document.
//!
//! While a gesture runs it *previews* commands: they are applied but not recorded. Each preview's
//! `before` is the document as the gesture found it. The gesture then either *commits*, recording
//! one command (one undo step), or is *cancelled* (Escape, the window losing focus, undo, opening
//! another document, another tool), which applies the inverse of the last preview: the document
//! is back to its bytes before the gesture and the history is untouched.
//!
//! Every owner of sessions (each tool's state, the panels) registers one [`CancelGestures`]
//! implementation with [`AddGestures::add_gestures`]; [`cancel_all`] reaches all of them.

use bevy::prelude::*;

use crate::history::{EditorCommand, SubmitCommand};

/// One gesture's edit in progress: the last command it previewed.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct EditSession {
    /// Boxed: sessions sit in tool states, whose other variants are small.
    shown: Option<Box<EditorCommand>>,
    /// Cancelled while a button was down: the rest of that drag changes nothing.
    cancelled: bool,
}

impl EditSession {
    /// True while a preview is showing.
    pub fn is_open(&self) -> bool {
        self.shown.is_some()
    }

    /// Shows `command` (its `before` is the document before the gesture) without recording it.
    pub fn preview(&mut self, command: EditorCommand) -> SubmitCommand {
        self.shown = Some(Box::new(command.clone()));
        SubmitCommand::preview(command)
    }

    /// Ends the gesture by recording `command` (normally the last preview, or its final form).
    pub fn commit(&mut self, command: EditorCommand) -> SubmitCommand {
        self.shown = None;
        SubmitCommand::record(command)
    }

    /// Ends the gesture without a change it would record: forgets the preview, which the caller
    /// has already undone or which showed nothing.
    pub fn close(&mut self) {
        self.shown = None;
    }

    /// Abandons the gesture: the preview that puts the document back as it was before it.
    pub fn cancel(&mut self) -> Option<SubmitCommand> {
        self.cancelled |= self.shown.is_some();
        self.shown
            .take()
            .and_then(|c| c.inverse())
            .map(SubmitCommand::preview)
    }

    /// True while the drag of a cancelled gesture goes on, up to and including the frame its
    /// button comes up (`button_down` false): a widget still being dragged, or reporting the
    /// drag's last change on release, must not start the gesture again.
    pub fn held_after_cancel(&mut self, button_down: bool) -> bool {
        let held = self.cancelled;
        self.cancelled &= button_down;
        held
    }

    /// [`cancel`](Self::cancel) into `restore`; true when a gesture was open.
    pub fn cancel_into(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        let open = self.is_open();
        restore.extend(self.cancel());
        open
    }
}

/// An owner of gestures that [`cancel_all`] reaches (a tool's state, the panels).
pub trait CancelGestures: Resource + Component<Mutability = bevy::ecs::component::Mutable> {
    /// Abandons every gesture in progress: pushes the previews that put the document back as it
    /// was before them, and forgets them. True when there was one.
    fn cancel_gestures(&mut self, restore: &mut Vec<SubmitCommand>) -> bool;
}

/// A function that abandons the gestures of one owner in the world (see [`CancelGestures`]).
pub type CancelFn = fn(&mut World, &mut Vec<SubmitCommand>) -> bool;

/// The registered owners' cancel functions.
#[derive(Resource, Default)]
pub struct GestureRegistry {
    cancels: Vec<CancelFn>,
}

impl GestureRegistry {
    /// Adds an owner's cancel function (the tools register their states through this).
    pub fn register(&mut self, cancel: CancelFn) {
        self.cancels.push(cancel);
    }
}

fn cancel_resource<R: CancelGestures>(world: &mut World, restore: &mut Vec<SubmitCommand>) -> bool {
    world
        .get_resource_mut::<R>()
        .is_some_and(|mut r| r.cancel_gestures(restore))
}

/// Registers an owner of gestures on the editor's `App`.
pub trait AddGestures {
    /// Makes [`cancel_all`] reach `R`'s gestures.
    fn add_gestures<R: CancelGestures>(&mut self) -> &mut Self;
}

impl AddGestures for App {
    fn add_gestures<R: CancelGestures>(&mut self) -> &mut Self {
        self.init_resource::<GestureRegistry>();
        self.world_mut()
            .resource_mut::<GestureRegistry>()
            .register(cancel_resource::<R>);
        self
    }
}

/// Abandons every registered gesture; true when any was in progress.
pub fn cancel_all(world: &mut World, restore: &mut Vec<SubmitCommand>) -> bool {
    let cancels = world
        .get_resource::<GestureRegistry>()
        .map(|r| r.cancels.clone())
        .unwrap_or_default();
    let mut any = false;
    for cancel in cancels {
        any |= cancel(world, restore);
    }
    any
}

impl EditorCommand {
    /// The command that undoes this one, for the commands that set values (`None` for creating,
    /// deleting, linking and unlinking, which no gesture previews).
    pub fn inverse(&self) -> Option<EditorCommand> {
        fn swapped<T: Clone>(
            changes: &[crate::history::Change<T>],
        ) -> Vec<crate::history::Change<T>> {
            changes
                .iter()
                .map(|c| crate::history::Change {
                    id: c.id,
                    before: c.after.clone(),
                    after: c.before.clone(),
                })
                .collect()
        }
        Some(match self {
            EditorCommand::SetTransforms(c) => EditorCommand::SetTransforms(swapped(c)),
            EditorCommand::SetShapes(c) => EditorCommand::SetShapes(swapped(c)),
            EditorCommand::SetFills(c) => EditorCommand::SetFills(swapped(c)),
            EditorCommand::SetImages(c) => EditorCommand::SetImages(swapped(c)),
            EditorCommand::Rename(c) => {
                EditorCommand::Rename(swapped(std::slice::from_ref(c)).pop()?)
            }
            EditorCommand::SetJoint(c) => {
                EditorCommand::SetJoint(swapped(std::slice::from_ref(c)).pop()?)
            }
            EditorCommand::SetTracks(c) => EditorCommand::SetTracks(swapped(c)),
            EditorCommand::SetIkChains { before, after } => EditorCommand::SetIkChains {
                before: after.clone(),
                after: before.clone(),
            },
            EditorCommand::SetTiming { before, after } => EditorCommand::SetTiming {
                before: *after,
                after: *before,
            },
            EditorCommand::SetPageColour { before, after } => EditorCommand::SetPageColour {
                before: *after,
                after: *before,
            },
            EditorCommand::SetOnion { before, after } => EditorCommand::SetOnion {
                before: *after,
                after: *before,
            },
            EditorCommand::SetClips { before, after } => EditorCommand::SetClips {
                before: after.clone(),
                after: before.clone(),
            },
            EditorCommand::Group { label, commands } => EditorCommand::Group {
                label: label.clone(),
                commands: commands
                    .iter()
                    .rev()
                    .map(EditorCommand::inverse)
                    .collect::<Option<_>>()?,
            },
            EditorCommand::CreateShape(_)
            | EditorCommand::DeleteShapes { .. }
            | EditorCommand::LinkJoint { .. }
            | EditorCommand::UnlinkJoint { .. } => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::history::Change;
    use inbetween_shapes::ShapeId;

    #[test]
    fn cancel_undoes_the_last_preview_and_commit_records_it() {
        let move_to = |x: f32| {
            EditorCommand::SetTransforms(vec![Change {
                id: ShapeId(1),
                before: Transform::IDENTITY,
                after: Transform::from_xyz(x, 0.0, 0.0),
            }])
        };
        let mut s = EditSession::default();
        assert!(s.cancel().is_none());
        assert!(s.preview(move_to(1.0)).preview);
        s.preview(move_to(2.0));
        let back = s.cancel().expect("an open session restores");
        assert!(back.preview);
        assert_eq!(
            back.command,
            EditorCommand::SetTransforms(vec![Change {
                id: ShapeId(1),
                before: Transform::from_xyz(2.0, 0.0, 0.0),
                after: Transform::IDENTITY,
            }])
        );
        assert!(!s.is_open());
        s.preview(move_to(3.0));
        let done = s.commit(move_to(3.0));
        assert!(!done.preview);
        assert_eq!(done.command, move_to(3.0));
        assert!(
            s.cancel().is_none(),
            "a committed gesture has nothing to cancel"
        );
    }

    #[test]
    fn a_cancelled_drag_is_held_through_its_release() {
        let mut s = EditSession::default();
        assert!(!s.held_after_cancel(true), "nothing was cancelled");
        s.preview(EditorCommand::SetTiming {
            before: (24, 10),
            after: (30, 10),
        });
        s.cancel();
        assert!(s.held_after_cancel(true), "still dragging");
        assert!(s.held_after_cancel(false), "the release frame");
        assert!(!s.held_after_cancel(false), "after the release");
    }

    #[test]
    fn a_group_inverts_in_reverse_order() {
        let group = EditorCommand::Group {
            label: "two".into(),
            commands: vec![
                EditorCommand::SetTiming {
                    before: (24, 10),
                    after: (30, 10),
                },
                EditorCommand::SetPageColour {
                    before: Color::WHITE,
                    after: Color::BLACK,
                },
            ],
        };
        let EditorCommand::Group { commands, .. } = group.inverse().expect("invertible") else {
            panic!("a group")
        };
        assert_eq!(
            commands,
            vec![
                EditorCommand::SetPageColour {
                    before: Color::BLACK,
                    after: Color::WHITE,
                },
                EditorCommand::SetTiming {
                    before: (30, 10),
                    after: (24, 10),
                },
            ]
        );
    }
}
