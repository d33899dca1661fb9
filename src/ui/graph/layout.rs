//! What the graph drew last frame, for hit tests, and the keys that drive it.

use bevy_egui::egui;
use inbetween_shapes::ShapeId;

use crate::animation::{Channel, KeyRef};
use crate::ui::graph_channels::Component;
use crate::ui::graph_view::{GraphView, Normalise};
use inbetween_keyframes::{HandleKind, Side};

/// The keys the graph reacts to, pressed this frame (read from the keyboard by the caller, so
/// the graph sees the same presses the shortcuts do).
#[derive(Clone, Debug, Default)]
pub struct GraphKeys {
    /// S (scale).
    pub scale: bool,
    /// F (frame the selection).
    pub frame_selection: bool,
    /// Home (frame everything).
    pub frame_all: bool,
    /// X (delete keys).
    pub delete: bool,
    /// Escape.
    pub cancel: bool,
    /// Enter.
    pub confirm: bool,
    /// Backspace (edits a typed factor).
    pub backspace: bool,
    /// Digits, a point or a minus typed (a scale factor).
    pub typed: String,
    /// V (the handle type menu).
    pub handle_menu: bool,
    /// T (the interpolation menu).
    pub timing_menu: bool,
}

/// One key dot drawn: which key, which component, where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawnKey {
    /// The key.
    pub key: KeyRef,
    /// Its component.
    pub index: u8,
    /// Screen position.
    pub pos: egui::Pos2,
}

/// One Bezier handle end drawn (a picked key's, on a side whose segment is `Timing::Bezier`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawnHandle {
    /// The key.
    pub key: KeyRef,
    /// Its component.
    pub index: u8,
    /// Which handle.
    pub side: Side,
    /// Its offset from the key (frames, stored value units) when drawn.
    pub offset: (f32, f32),
    /// Screen position of its end.
    pub pos: egui::Pos2,
    /// Whether it is selected.
    pub picked: bool,
    /// Its kind.
    pub kind: HandleKind,
}

impl DrawnHandle {
    /// Which handle this is.
    pub fn id(&self) -> HandleRef {
        (self.key, self.index, self.side)
    }
}

/// A handle in the graph: its key, component and side.
pub type HandleRef = (KeyRef, u8, Side);

/// The menus V and T open at the pointer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyMenu {
    /// Handle types.
    HandleType,
    /// How the key leaves for the next.
    Interpolation,
}

/// Where the panel drew things last frame, for hit tests and for tests.
#[derive(Clone, Debug, Default)]
pub struct GraphLayout {
    /// The plot's view transform.
    pub view: GraphView,
    /// The ruler's rectangle (min x, min y, max x, max y).
    pub ruler: [f32; 4],
    /// Every key dot drawn.
    pub keys: Vec<DrawnKey>,
    /// Every handle end drawn (hit before the keys).
    pub handles: Vec<DrawnHandle>,
    /// Tree rows: shape, channel (`None`: the shape's row), component, y centre.
    pub tree: Vec<(ShapeId, Option<Channel>, Option<u8>, f32)>,
    /// Screen x of each channel row's visibility and lock toggles.
    pub toggles: [f32; 2],
    /// The box around the picked keys (drawn when it holds two or more): its screen rectangle
    /// (a margin outside the dots; drag a side to scale) and the first and last frame and lowest
    /// and highest shown value inside.
    pub selection_box: Option<(egui::Rect, [f64; 4])>,
    /// The shown-value map of each drawn component (identity unless normalised), with its
    /// stored-to-shown factor folded in.
    pub maps: Vec<(ShapeId, Component, Normalise)>,
    /// The menu V or T opened, and its entries' labels and screen rectangles.
    pub menu: Option<(KeyMenu, Vec<(String, egui::Rect)>)>,
    /// How many curves were sampled anew this frame (the rest were kept from the last).
    pub resampled: usize,
}

impl GraphLayout {
    /// The screen position of a key's component dot.
    pub fn key_pos(&self, key: KeyRef, index: u8) -> Option<egui::Pos2> {
        self.keys
            .iter()
            .find(|d| d.key == key && d.index == index)
            .map(|d| d.pos)
    }

    /// The screen position of a key's handle end, when drawn.
    pub fn handle_pos(&self, key: KeyRef, index: u8, side: Side) -> Option<egui::Pos2> {
        self.handles
            .iter()
            .find(|h| h.key == key && h.index == index && h.side == side)
            .map(|h| h.pos)
    }

    /// The map from stored to shown values of a component.
    pub fn map_of(&self, id: ShapeId, c: Component) -> Normalise {
        self.maps
            .iter()
            .find(|(i, cc, _)| *i == id && *cc == c)
            .map_or(Normalise::IDENTITY, |m| m.2)
    }

    /// Whether a handle is drawn selected.
    pub fn handle_picked(&self, key: KeyRef, index: u8, side: Side) -> bool {
        self.handles
            .iter()
            .any(|h| h.id() == (key, index, side) && h.picked)
    }

    /// The centre of the open menu's entry `label`.
    pub fn menu_item(&self, label: &str) -> Option<egui::Pos2> {
        let (_, items) = self.menu.as_ref()?;
        items
            .iter()
            .find(|(l, _)| l == label)
            .map(|(_, r)| r.center())
    }

    /// The y centre of a tree row.
    pub fn row_y(&self, id: ShapeId, channel: Option<Channel>, index: Option<u8>) -> Option<f32> {
        self.tree
            .iter()
            .find(|r| r.0 == id && r.1 == channel && r.2 == index)
            .map(|r| r.3)
    }
}
