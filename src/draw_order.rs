//! Draw order: raise, lower, bring to front, send to back. Shapes draw back to front by world
//! depth (z), ties by id, in the editor, a game and export alike (`inbetween_shapes::order`). A
//! step moves the selected shapes among their siblings (the shapes with the same parent, so a
//! part keeps its children with it) and renumbers the siblings' depths 1, 2, 3, ... in the new
//! order, one `SetTransforms` command; with auto-key on, or on shapes whose draw order is keyed,
//! the new depths are keyed at the playhead (a draw-order key, stepped), so an arm can pass behind
//! the body from that frame on.

use bevy::prelude::*;
use inbetween_shapes::ShapeId;

use crate::document::ShapeIndex;
use crate::history::{Change, EditorCommand};

/// A draw-order step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OrderStep {
    /// One place towards the front.
    Raise,
    /// One place towards the back.
    Lower,
    /// In front of every sibling.
    ToFront,
    /// Behind every sibling.
    ToBack,
}

impl OrderStep {
    /// The Edit menu's name.
    pub fn label(self) -> &'static str {
        match self {
            OrderStep::Raise => "Raise",
            OrderStep::Lower => "Lower",
            OrderStep::ToFront => "Bring to Front",
            OrderStep::ToBack => "Send to Back",
        }
    }
}

/// `order` (back to front) with the entries `selected` marks moved by `step`, keeping the
/// selected entries' order among themselves.
pub fn reordered<T: Copy>(order: &[T], selected: impl Fn(&T) -> bool, step: OrderStep) -> Vec<T> {
    let mut out = order.to_vec();
    match step {
        OrderStep::ToFront | OrderStep::ToBack => {
            let (chosen, rest): (Vec<T>, Vec<T>) = order.iter().partition(|t| selected(t));
            out = if step == OrderStep::ToFront {
                [rest, chosen].concat()
            } else {
                [chosen, rest].concat()
            };
        }
        OrderStep::Raise => {
            // From the front: each selected entry swaps with the unselected one above it.
            for i in (0..out.len().saturating_sub(1)).rev() {
                if selected(&out[i]) && !selected(&out[i + 1]) {
                    out.swap(i, i + 1);
                }
            }
        }
        OrderStep::Lower => {
            for i in 1..out.len() {
                if selected(&out[i]) && !selected(&out[i - 1]) {
                    out.swap(i, i - 1);
                }
            }
        }
    }
    out
}

/// The command that moves the selected shapes by `step` among their siblings; `None` when
/// nothing would move.
pub fn order_command(
    world: &mut World,
    selected: &[ShapeId],
    step: OrderStep,
) -> Option<EditorCommand> {
    let mut q = world.query::<(Entity, &ShapeId, &Transform, Option<&ChildOf>)>();
    let shapes: Vec<(Entity, ShapeId, Transform, Option<Entity>)> = q
        .iter(world)
        .map(|(e, id, t, parent)| (e, *id, *t, parent.map(ChildOf::parent)))
        .collect();
    let index = world.resource::<ShapeIndex>();
    let mut parents: Vec<Option<Entity>> = selected
        .iter()
        .filter_map(|id| index.get(*id))
        .filter_map(|e| shapes.iter().find(|s| s.0 == e).map(|s| s.3))
        .collect();
    parents.sort();
    parents.dedup();
    let mut changes = Vec::new();
    let mut moved = false;
    for parent in parents {
        let mut siblings: Vec<&(Entity, ShapeId, Transform, Option<Entity>)> =
            shapes.iter().filter(|s| s.3 == parent).collect();
        siblings.sort_by(|a, b| {
            a.2.translation
                .z
                .total_cmp(&b.2.translation.z)
                .then(a.1.cmp(&b.1))
        });
        let new = reordered(&siblings, |s| selected.contains(&s.1), step);
        moved |= new.iter().map(|s| s.1).ne(siblings.iter().map(|s| s.1));
        for (i, s) in new.iter().enumerate() {
            let z = (i + 1) as f32;
            if s.2.translation.z != z {
                let mut after = s.2;
                after.translation.z = z;
                changes.push(Change {
                    id: s.1,
                    before: s.2,
                    after,
                });
            }
        }
    }
    // Renumbering alone (the order unchanged) is no step.
    (moved && !changes.is_empty()).then(|| EditorCommand::Group {
        label: step.label().into(),
        commands: vec![EditorCommand::SetTransforms(changes)],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_move_the_selection_and_keep_its_own_order() {
        let order = [1, 2, 3, 4, 5];
        let sel = |t: &i32| *t == 2 || *t == 3;
        assert_eq!(
            reordered(&order, sel, OrderStep::Raise),
            vec![1, 4, 2, 3, 5]
        );
        assert_eq!(
            reordered(&order, sel, OrderStep::Lower),
            vec![2, 3, 1, 4, 5]
        );
        assert_eq!(
            reordered(&order, sel, OrderStep::ToFront),
            vec![1, 4, 5, 2, 3]
        );
        assert_eq!(
            reordered(&order, sel, OrderStep::ToBack),
            vec![2, 3, 1, 4, 5]
        );
        // At the front already: nothing moves.
        assert_eq!(
            reordered(&order, |t| *t == 5, OrderStep::Raise),
            order.to_vec()
        );
        assert_eq!(
            reordered(&order, |t| *t == 1, OrderStep::Lower),
            order.to_vec()
        );
    }
}
