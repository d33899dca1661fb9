//! Mouse and keyboard become editor input: pointer events in world space for the active tool,
//! pan and zoom for the view, and key bindings (data, in [`Keymap`]) that become [`EditorAction`]s.
//!
//! The pointer reaches the canvas only where egui does not want it; a drag that began on the
//! canvas keeps the pointer until the button is released, even over a panel.

use bevy::input::ButtonState;
use bevy::input::keyboard::KeyboardInput;
use bevy::input::mouse::MouseScrollUnit;
use bevy::prelude::*;
use bevy::window::WindowEvent;
use bevy_egui::input::EguiWantsInput;

use crate::actions::EditorAction;
use crate::view::CanvasView;

/// Modifier keys held with a pointer event.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Modifiers {
    /// Shift: constrain (square shapes, keep aspect, snap rotation), or add to the selection.
    pub shift: bool,
    /// Alt: scale about the centre.
    pub alt: bool,
    /// Control (or Command).
    pub ctrl: bool,
}

impl Modifiers {
    fn read(keys: &ButtonInput<KeyCode>) -> Self {
        Self {
            shift: keys.any_pressed([KeyCode::ShiftLeft, KeyCode::ShiftRight]),
            alt: keys.any_pressed([KeyCode::AltLeft, KeyCode::AltRight]),
            ctrl: keys.any_pressed([
                KeyCode::ControlLeft,
                KeyCode::ControlRight,
                KeyCode::SuperLeft,
                KeyCode::SuperRight,
            ]),
        }
    }
}

/// What happened to the pointer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointerKind {
    /// The primary button went down.
    Press,
    /// The pointer moved (with or without the button held).
    Move,
    /// The primary button went up.
    Release,
}

/// A pointer event on the canvas, for the active tool.
#[derive(Message, Clone, Copy, Debug, PartialEq)]
pub struct PointerEvent {
    /// Press, move or release.
    pub kind: PointerKind,
    /// Logical window pixels, y down.
    pub screen: Vec2,
    /// World units, y up.
    pub world: Vec2,
    /// Modifier keys at the time.
    pub modifiers: Modifiers,
}

/// Where the pointer is and who owns it.
#[derive(Resource, Default, Debug)]
pub struct PointerState {
    /// Last known cursor position in logical window pixels.
    pub screen: Option<Vec2>,
    /// The primary button went down on the canvas and is still held.
    pub tool_drag: bool,
    /// A pan (middle button, or Space + primary) is in progress.
    pub panning: bool,
    /// Hovering over the canvas this frame (not over a panel).
    pub over_canvas: bool,
    /// Space was used to pan while held, so its release does not toggle playback.
    pub space_panned: bool,
}

/// A key chord bound to an action.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyBinding {
    /// The key that triggers it.
    pub key: KeyCode,
    /// Control (or Command) must be held.
    pub ctrl: bool,
    /// Shift must be held.
    pub shift: bool,
    /// What it does.
    pub action: EditorAction,
}

impl KeyBinding {
    fn new(key: KeyCode, action: EditorAction) -> Self {
        Self {
            key,
            ctrl: false,
            shift: false,
            action,
        }
    }
    fn ctrl(key: KeyCode, action: EditorAction) -> Self {
        Self {
            key,
            ctrl: true,
            shift: false,
            action,
        }
    }
    fn ctrl_shift(key: KeyCode, action: EditorAction) -> Self {
        Self {
            key,
            ctrl: true,
            shift: true,
            action,
        }
    }
}

/// The key bindings, as data.
#[derive(Resource, Clone, Debug)]
pub struct Keymap(pub Vec<KeyBinding>);

impl Default for Keymap {
    fn default() -> Self {
        use crate::actions::Tool;
        use crate::clip_list::ClipEdit;
        use crate::draw_order::OrderStep;
        use EditorAction as A;
        Keymap(vec![
            KeyBinding::new(KeyCode::KeyV, A::SelectTool(Tool::Select)),
            KeyBinding::new(KeyCode::KeyR, A::SelectTool(Tool::Rectangle)),
            KeyBinding::new(KeyCode::KeyE, A::SelectTool(Tool::Ellipse)),
            KeyBinding::new(KeyCode::KeyA, A::SelectTool(Tool::Vertex)),
            KeyBinding::new(KeyCode::KeyF, A::SelectTool(Tool::Fill)),
            KeyBinding::new(KeyCode::KeyJ, A::SelectTool(Tool::Joint)),
            KeyBinding::new(KeyCode::KeyI, A::SelectTool(Tool::IkHandle)),
            KeyBinding::new(KeyCode::Delete, A::DeleteSelection),
            KeyBinding::new(KeyCode::Backspace, A::DeleteSelection),
            KeyBinding::new(KeyCode::Escape, A::Cancel),
            KeyBinding::ctrl_shift(KeyCode::KeyZ, A::Redo),
            KeyBinding::ctrl(KeyCode::KeyZ, A::Undo),
            KeyBinding::ctrl(KeyCode::KeyY, A::Redo),
            KeyBinding::ctrl(KeyCode::KeyA, A::SelectAll),
            KeyBinding::ctrl_shift(KeyCode::BracketRight, A::Order(OrderStep::ToFront)),
            KeyBinding::ctrl_shift(KeyCode::BracketLeft, A::Order(OrderStep::ToBack)),
            KeyBinding::ctrl(KeyCode::BracketRight, A::Order(OrderStep::Raise)),
            KeyBinding::ctrl(KeyCode::BracketLeft, A::Order(OrderStep::Lower)),
            KeyBinding::ctrl(KeyCode::PageUp, A::Clip(ClipEdit::Step(-1))),
            KeyBinding::ctrl(KeyCode::PageDown, A::Clip(ClipEdit::Step(1))),
            KeyBinding::new(KeyCode::PageUp, A::Order(OrderStep::Raise)),
            KeyBinding::new(KeyCode::PageDown, A::Order(OrderStep::Lower)),
            KeyBinding::ctrl(KeyCode::KeyD, A::Duplicate),
            KeyBinding::ctrl(KeyCode::KeyX, A::Cut),
            KeyBinding::new(KeyCode::End, A::LastFrame),
            KeyBinding::new(KeyCode::Equal, A::ZoomIn),
            KeyBinding::new(KeyCode::NumpadAdd, A::ZoomIn),
            KeyBinding::new(KeyCode::Minus, A::ZoomOut),
            KeyBinding::new(KeyCode::NumpadSubtract, A::ZoomOut),
            KeyBinding::new(KeyCode::Home, A::FitPage),
            KeyBinding::ctrl(KeyCode::KeyN, A::New),
            KeyBinding::ctrl(KeyCode::KeyO, A::Open),
            KeyBinding::ctrl_shift(KeyCode::KeyS, A::SaveAs),
            KeyBinding::ctrl(KeyCode::KeyS, A::Save),
            KeyBinding::ctrl(KeyCode::KeyE, A::ShowExport),
            KeyBinding::ctrl(KeyCode::KeyQ, A::Quit),
            KeyBinding::ctrl(KeyCode::KeyC, A::Copy),
            KeyBinding::ctrl(KeyCode::KeyV, A::Paste),
            KeyBinding::new(KeyCode::KeyK, A::RecordKey),
            KeyBinding::new(KeyCode::KeyO, A::ToggleOnionSkins),
            KeyBinding {
                key: KeyCode::ArrowLeft,
                ctrl: false,
                shift: true,
                action: A::PrevKey,
            },
            KeyBinding {
                key: KeyCode::ArrowRight,
                ctrl: false,
                shift: true,
                action: A::NextKey,
            },
            KeyBinding::new(KeyCode::ArrowLeft, A::StepFrames(-1)),
            KeyBinding::new(KeyCode::ArrowRight, A::StepFrames(1)),
            KeyBinding::new(KeyCode::Comma, A::PrevKey),
            KeyBinding::new(KeyCode::Period, A::NextKey),
        ])
    }
}

impl Keymap {
    /// The first binding matching a key press with these modifiers (exact on Ctrl and, for
    /// bindings that name Shift, on Shift, so Ctrl+Shift+Z is redo while Ctrl+Z is undo).
    pub fn lookup(&self, key: KeyCode, modifiers: Modifiers) -> Option<&EditorAction> {
        self.0
            .iter()
            .find(|b| b.key == key && b.ctrl == modifiers.ctrl && (!b.shift || modifiers.shift))
            .map(|b| &b.action)
    }

    /// The shortcut text of an action, for tooltips and menus ("Ctrl+Z").
    pub fn shortcut(&self, action: &EditorAction) -> Option<String> {
        let b = self.0.iter().find(|b| &b.action == action)?;
        let key = format!("{:?}", b.key);
        let key = match b.key {
            KeyCode::BracketLeft => "[".to_string(),
            KeyCode::BracketRight => "]".to_string(),
            _ => key.strip_prefix("Key").unwrap_or(&key).to_string(),
        };
        Some(match (b.ctrl, b.shift) {
            (true, true) => format!("Ctrl+Shift+{key}"),
            (true, false) => format!("Ctrl+{key}"),
            _ => key,
        })
    }
}

/// Zoom factor per wheel line.
const WHEEL_ZOOM_STEP: f32 = 1.1;

/// Turns this frame's mouse messages into pointer events, pans and zooms.
///
/// Reads the window's event stream (as winit writes it, and as bevy_egui reads it) so that moves,
/// presses and wheel turns keep their order within a frame.
pub fn read_pointer(
    mut window_events: MessageReader<WindowEvent>,
    keys: Res<ButtonInput<KeyCode>>,
    egui: Option<Res<EguiWantsInput>>,
    mut state: ResMut<PointerState>,
    mut view: ResMut<CanvasView>,
    mut events: MessageWriter<PointerEvent>,
) {
    let modifiers = Modifiers::read(&keys);
    // Panels are outside the canvas viewport; egui still owns the pointer over its popups and
    // menus, and while it is dragging one of its widgets.
    let egui_owns_pointer = egui
        .as_ref()
        .is_some_and(|e| e.is_popup_open() || e.is_using_pointer() || e.is_pointer_over_area());
    let emit = |events: &mut MessageWriter<PointerEvent>, view: &CanvasView, kind, screen: Vec2| {
        events.write(PointerEvent {
            kind,
            screen,
            world: view.screen_to_world(screen),
            modifiers,
        });
    };
    let space = keys.pressed(KeyCode::Space);

    for event in window_events.read() {
        match event {
            WindowEvent::CursorMoved(moved) => {
                let position = moved.position;
                if !position.is_finite() {
                    continue;
                }
                if state.panning
                    && let Some(last) = state.screen
                {
                    view.pan(position - last);
                }
                state.screen = Some(position);
                state.over_canvas = view.contains_screen(position) && !egui_owns_pointer;
                if state.tool_drag || (!state.panning && state.over_canvas) {
                    emit(&mut events, &view, PointerKind::Move, position);
                }
            }
            WindowEvent::MouseButtonInput(input) => {
                let Some(screen) = state.screen else { continue };
                state.over_canvas = view.contains_screen(screen) && !egui_owns_pointer;
                let pan_button = input.button == MouseButton::Middle
                    || (input.button == MouseButton::Left && space);
                match input.state {
                    ButtonState::Pressed if pan_button && state.over_canvas && !state.tool_drag => {
                        state.panning = true;
                        state.space_panned |= space;
                    }
                    ButtonState::Released
                        if state.panning && (pan_button || input.button == MouseButton::Left) =>
                    {
                        state.panning = false;
                    }
                    ButtonState::Pressed
                        if input.button == MouseButton::Left
                            && state.over_canvas
                            && !state.panning =>
                    {
                        state.tool_drag = true;
                        emit(&mut events, &view, PointerKind::Press, screen);
                    }
                    ButtonState::Released
                        if input.button == MouseButton::Left && state.tool_drag =>
                    {
                        state.tool_drag = false;
                        emit(&mut events, &view, PointerKind::Release, screen);
                    }
                    _ => {}
                }
            }
            WindowEvent::MouseWheel(scroll) => {
                let Some(screen) = state.screen else { continue };
                if !view.contains_screen(screen) || egui_owns_pointer {
                    continue;
                }
                let lines = match scroll.unit {
                    MouseScrollUnit::Line => scroll.y,
                    MouseScrollUnit::Pixel => scroll.y / 40.0,
                };
                view.zoom_about(screen, WHEEL_ZOOM_STEP.powf(lines));
            }
            _ => {}
        }
    }
}

/// Keys a panel takes for itself while the pointer is over it (the graph editor's F, Home, S, X;
/// Escape during its gestures): the keymap leaves them alone. Set by the panels each frame, so
/// it holds what they asked for last frame.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct PanelKeys(pub Vec<KeyCode>);

/// The modifiers as the keyboard's press and release messages left them, in the order they
/// came: a chord pressed and released within one frame still sees Ctrl held when its key goes
/// down (the `ButtonInput` state at the end of that frame has already forgotten it).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HeldModifiers {
    shift: [bool; 2],
    alt: [bool; 2],
    ctrl: [bool; 4],
}

impl HeldModifiers {
    /// Records a press or release; false when `key` is no modifier.
    fn track(&mut self, key: KeyCode, down: bool) -> bool {
        let slot = match key {
            KeyCode::ShiftLeft => &mut self.shift[0],
            KeyCode::ShiftRight => &mut self.shift[1],
            KeyCode::AltLeft => &mut self.alt[0],
            KeyCode::AltRight => &mut self.alt[1],
            KeyCode::ControlLeft => &mut self.ctrl[0],
            KeyCode::ControlRight => &mut self.ctrl[1],
            KeyCode::SuperLeft => &mut self.ctrl[2],
            KeyCode::SuperRight => &mut self.ctrl[3],
            _ => return false,
        };
        *slot = down;
        true
    }

    /// The modifiers held now.
    pub fn now(&self) -> Modifiers {
        Modifiers {
            shift: self.shift.contains(&true),
            alt: self.alt.contains(&true),
            ctrl: self.ctrl.contains(&true),
        }
    }

    /// Forgets modifiers the window no longer holds (focus lost, a release never delivered).
    fn settle(&mut self, keys: &ButtonInput<KeyCode>) {
        let held = Modifiers::read(keys);
        if !held.shift {
            self.shift = [false; 2];
        }
        if !held.alt {
            self.alt = [false; 2];
        }
        if !held.ctrl {
            self.ctrl = [false; 4];
        }
    }
}

/// Turns key presses into actions through the [`Keymap`], unless egui has the keyboard (a text
/// field has focus) or a panel took the key ([`PanelKeys`]).
///
/// Reads the keyboard's messages in order, each press with the modifiers held when it came
/// ([`HeldModifiers`]), so a chord faster than a frame is not lost. Auto-repeats are ignored.
/// Space plays and pauses when it is let go without having panned the canvas (Space + drag pans).
pub fn read_shortcuts(
    mut keyboard: MessageReader<KeyboardInput>,
    keys: Res<ButtonInput<KeyCode>>,
    keymap: Res<Keymap>,
    egui: Option<Res<EguiWantsInput>>,
    mut held: ResMut<HeldModifiers>,
    mut pointer: ResMut<PointerState>,
    mut actions: MessageWriter<EditorAction>,
    panel_keys: Option<Res<PanelKeys>>,
) {
    let egui_has_keyboard = egui.is_some_and(|e| e.wants_any_keyboard_input());
    let taken = panel_keys.as_deref().map_or(&[][..], |p| p.0.as_slice());
    for input in keyboard.read() {
        let down = input.state == ButtonState::Pressed;
        if held.track(input.key_code, down) || input.repeat {
            continue;
        }
        if egui_has_keyboard {
            // A panel has the keys; Escape still abandons the gesture under way (a widget with
            // the keyboard cannot see the canvas's or the other panels' gestures).
            if down && input.key_code == KeyCode::Escape {
                actions.write(EditorAction::CancelGestures);
            }
            continue;
        }
        let modifiers = held.now();
        match (input.key_code, down) {
            (KeyCode::Space, true) => pointer.space_panned = false,
            (KeyCode::Space, false) if !pointer.space_panned => {
                actions.write(EditorAction::PlayPause);
            }
            (_, false) => {}
            // Only the plain key: Ctrl+S still saves over the graph.
            (key, true) if taken.contains(&key) && !modifiers.ctrl => {}
            (key, true) => {
                if let Some(action) = keymap.lookup(key, modifiers) {
                    actions.write(action.clone());
                }
            }
        }
    }
    held.settle(&keys);
}

/// A file dropped on the window opens it; the window's close button quits (both ask first when
/// there are unsaved changes).
pub fn read_window_requests(
    mut window_events: MessageReader<WindowEvent>,
    mut actions: MessageWriter<EditorAction>,
) {
    // Files dropped together are imported together, as one step.
    let mut images = Vec::new();
    for event in window_events.read() {
        match event {
            WindowEvent::FileDragAndDrop(bevy::window::FileDragAndDrop::DroppedFile {
                path_buf,
                ..
            }) => {
                let name = path_buf.to_string_lossy().to_lowercase();
                if name.ends_with(".ron") {
                    actions.write(EditorAction::OpenPath(path_buf.clone()));
                } else if name.ends_with(".psd") {
                    actions.write(EditorAction::ImportPsdFrom(path_buf.clone()));
                } else {
                    images.push(path_buf.clone());
                }
            }
            WindowEvent::WindowCloseRequested(_) => {
                actions.write(EditorAction::Quit);
            }
            _ => {}
        }
    }
    if !images.is_empty() {
        actions.write(EditorAction::ImportImagesFrom(images));
    }
}
