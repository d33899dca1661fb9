//! A headless editor driven like a user: cursor moves, button presses, wheel turns and keys.

use bevy::input::ButtonState;
use bevy::input::keyboard::{Key, KeyboardInput};
use bevy::input::mouse::{MouseButtonInput, MouseScrollUnit, MouseWheel};
use bevy::input::touch::TouchPhase;
use bevy::prelude::*;
use bevy::window::{CursorMoved, PrimaryWindow, WindowEvent};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};

use inbetween::document::ShapeData;
use inbetween::document_session::Autosave;
use inbetween::history::shape_data;
use inbetween::selection::Selection;
use inbetween::tools::{ActiveTool, Tool};
use inbetween::viewport::CanvasView;
use inbetween_shapes::ShapeId;

/// Window size of the test editor.
pub const WINDOW: Vec2 = Vec2::new(1280.0, 800.0);

/// How long one frame of the test clock lasts (60 frames a second).
pub const FRAME: std::time::Duration = std::time::Duration::from_micros(16_667);

/// A headless editor.
pub struct Editor {
    pub app: App,
    window: Entity,
    cursor: Vec2,
}

impl Editor {
    /// The editor with a 1280x800 window that no window system backs and no renderer, and a
    /// data folder of its own.
    pub fn new() -> Self {
        Self::with_data_dir(fresh_dir("data"))
    }

    /// The editor keeping its autosave and recent files in `dir`.
    pub fn with_data_dir(dir: PathBuf) -> Self {
        Self::with_app(inbetween::headless::headless_editor(
            WINDOW.as_uvec2(),
            Autosave::in_folder(Some(dir), std::time::Duration::from_secs(3600)),
            None,
        ))
    }

    /// The editor with a renderer (see `inbetween::headless::rendering_editor`).
    pub fn rendering() -> Self {
        Self::with_app(inbetween::headless::rendering_editor(
            WINDOW.as_uvec2(),
            Autosave::in_folder(
                Some(fresh_dir("data")),
                std::time::Duration::from_secs(3600),
            ),
        ))
    }

    /// Drives `app`, an editor app, on a test clock: every frame is [`FRAME`] long, whatever the
    /// wall clock says, so playback, egui's double clicks and its smooth scrolling advance by
    /// frames and a slow machine sees the same frames as a quick one.
    pub fn with_app(mut app: App) -> Self {
        app.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(FRAME));
        let mut editor = Self {
            app,
            window: Entity::PLACEHOLDER,
            cursor: Vec2::ZERO,
        };
        editor.frames(3);
        editor.window = editor
            .app
            .world_mut()
            .query_filtered::<Entity, With<PrimaryWindow>>()
            .single(editor.app.world())
            .expect("primary window");
        // Let the panels lay out so the canvas viewport is known.
        editor.frames(2);
        editor
    }

    /// Writes an input message the way winit does: as itself and on the window event stream.
    pub fn send<M: Message + Clone + Into<WindowEvent>>(&mut self, message: M) {
        let world = self.app.world_mut();
        world.write_message(message.clone());
        world.write_message(message.into());
    }

    /// The primary window.
    pub fn window(&self) -> Entity {
        self.window
    }

    /// Runs `n` frames.
    pub fn frames(&mut self, n: usize) {
        for _ in 0..n {
            self.app.update();
        }
    }

    /// The view transform.
    pub fn view(&self) -> CanvasView {
        *self.app.world().resource::<CanvasView>()
    }

    /// Screen position of a world point.
    pub fn screen_of(&self, world: Vec2) -> Vec2 {
        self.view().world_to_screen(world)
    }

    /// World position of a screen point.
    pub fn world_of(&self, screen: Vec2) -> Vec2 {
        self.view().screen_to_world(screen)
    }

    /// Moves the cursor and runs a frame.
    pub fn move_to(&mut self, screen: Vec2) {
        let delta = screen - self.cursor;
        self.cursor = screen;
        self.send(CursorMoved {
            window: self.window,
            position: screen,
            delta: Some(delta),
        });
        self.app.update();
    }

    /// Presses a mouse button where the cursor is and runs a frame.
    pub fn press(&mut self, button: MouseButton) {
        self.button(button, ButtonState::Pressed);
    }

    /// Releases a mouse button and runs a frame.
    pub fn release(&mut self, button: MouseButton) {
        self.button(button, ButtonState::Released);
    }

    fn button(&mut self, button: MouseButton, state: ButtonState) {
        self.send(MouseButtonInput {
            button,
            state,
            window: self.window,
        });
        self.app.update();
    }

    /// Clicks the left button at a screen position.
    pub fn click(&mut self, screen: Vec2) {
        self.move_to(screen);
        self.press(MouseButton::Left);
        self.release(MouseButton::Left);
    }

    /// Runs frames until earlier clicks are older than egui's triple-click window (twice the
    /// double-click time).
    pub fn age_clicks(&mut self) {
        let window = 2.0 * inbetween::ui::DOUBLE_CLICK_SECONDS;
        self.frames((window / FRAME.as_secs_f64()).ceil() as usize + 2);
    }

    /// Two clicks where the cursor is, in one frame (a slow debug frame would otherwise space them
    /// further apart than a double click).
    pub fn double_click(&mut self) {
        use bevy::input::ButtonState;
        use bevy::input::mouse::MouseButtonInput;
        // egui counts clicks by its input time, the test clock's: let an earlier click (the drag's
        // release, an earlier double click) age past its triple-click window, so these two make
        // a double click and not the tail of a triple.
        self.age_clicks();
        for state in [
            ButtonState::Pressed,
            ButtonState::Released,
            ButtonState::Pressed,
            ButtonState::Released,
        ] {
            let window = self.window();
            self.send(MouseButtonInput {
                button: MouseButton::Left,
                state,
                window,
            });
        }
        self.frames(2);
    }

    /// Drags with `button` from `from` to `to` in `steps` moves.
    pub fn drag_with(&mut self, button: MouseButton, from: Vec2, to: Vec2, steps: usize) {
        self.move_to(from);
        self.press(button);
        for i in 1..=steps {
            self.move_to(from.lerp(to, i as f32 / steps as f32));
        }
        self.release(button);
    }

    /// Left-drags from `from` to `to` (screen).
    pub fn drag(&mut self, from: Vec2, to: Vec2) {
        self.drag_with(MouseButton::Left, from, to, 6);
    }

    /// Left-drags between two world points.
    pub fn drag_world(&mut self, from: Vec2, to: Vec2) {
        let (a, b) = (self.screen_of(from), self.screen_of(to));
        self.drag(a, b);
    }

    /// Turns the wheel by `lines` at the cursor.
    pub fn wheel(&mut self, lines: f32) {
        self.send(MouseWheel {
            unit: MouseScrollUnit::Line,
            x: 0.0,
            y: lines,
            window: self.window,
            phase: TouchPhase::Moved,
        });
        self.app.update();
    }

    fn key_event(&mut self, key: KeyCode, state: ButtonState) {
        self.send_key(key, state);
        self.app.update();
    }

    /// Writes a key press or release as winit does, without running a frame.
    pub fn send_key(&mut self, key: KeyCode, state: ButtonState) {
        let logical_key = match key {
            KeyCode::Escape => Key::Escape,
            KeyCode::Delete => Key::Delete,
            KeyCode::ShiftLeft => Key::Shift,
            KeyCode::AltLeft => Key::Alt,
            KeyCode::ControlLeft => Key::Control,
            KeyCode::Space => Key::Space,
            _ => Key::Unidentified(bevy::input::keyboard::NativeKey::Unidentified),
        };
        self.send(KeyboardInput {
            key_code: key,
            logical_key,
            state,
            text: None,
            repeat: false,
            window: self.window,
        });
    }

    /// Holds a key down (a modifier, or Space) and runs a frame.
    pub fn key_down(&mut self, key: KeyCode) {
        self.key_event(key, ButtonState::Pressed);
    }

    /// Lets a key go and runs a frame.
    pub fn key_up(&mut self, key: KeyCode) {
        self.key_event(key, ButtonState::Released);
    }

    /// Presses and releases a key.
    pub fn tap(&mut self, key: KeyCode) {
        self.key_down(key);
        self.key_up(key);
    }

    /// The playhead's frame.
    pub fn current_frame(&self) -> u32 {
        self.app
            .world()
            .resource::<inbetween_keyframes::KeyframeClock>()
            .frame()
    }

    /// Steps the playhead to `target` with the arrow keys, as a user would, then runs a frame.
    pub fn go_to(&mut self, target: u32) {
        while self.current_frame() < target {
            self.tap(KeyCode::ArrowRight);
        }
        while self.current_frame() > target {
            self.tap(KeyCode::ArrowLeft);
        }
        self.frames(1);
    }

    /// Presses and releases `modifier` + `key` within one frame, as a quick keystroke on a slow
    /// frame arrives.
    pub fn chord_in_one_frame(&mut self, modifier: KeyCode, key: KeyCode) {
        for (k, state) in [
            (modifier, ButtonState::Pressed),
            (key, ButtonState::Pressed),
            (key, ButtonState::Released),
            (modifier, ButtonState::Released),
        ] {
            self.send_key(k, state);
        }
        self.app.update();
    }

    /// Presses `key` with `modifier` held.
    pub fn chord(&mut self, modifier: KeyCode, key: KeyCode) {
        self.key_down(modifier);
        self.tap(key);
        self.key_up(modifier);
    }

    /// Every shape of the document, in id order.
    pub fn shapes(&mut self) -> Vec<ShapeData> {
        let world = self.app.world_mut();
        let mut ids: Vec<ShapeId> = world.query::<&ShapeId>().iter(world).copied().collect();
        ids.sort();
        ids.into_iter()
            .filter_map(|id| shape_data(world, id))
            .collect()
    }

    /// The one shape of the document (panics if there is not exactly one).
    pub fn only_shape(&mut self) -> ShapeData {
        let shapes = self.shapes();
        assert_eq!(
            shapes.len(),
            1,
            "expected exactly one shape, got {shapes:?}"
        );
        shapes[0].clone()
    }

    /// The selection.
    pub fn selection(&self) -> Vec<ShapeId> {
        self.app.world().resource::<Selection>().0.clone()
    }

    /// The active tool.
    pub fn tool(&self) -> Tool {
        self.app.world().resource::<ActiveTool>().0
    }

    /// Picks a tool by its shortcut key.
    pub fn use_tool(&mut self, key: KeyCode, expected: Tool) {
        self.tap(key);
        assert_eq!(self.tool(), expected);
    }

    /// Draws a rectangle between two world corners with the rectangle tool and returns it.
    pub fn draw_rectangle(&mut self, a: Vec2, b: Vec2) -> ShapeData {
        self.use_tool(KeyCode::KeyR, Tool::Rectangle);
        let before = self.shapes().len();
        self.drag_world(a, b);
        let shapes = self.shapes();
        assert_eq!(shapes.len(), before + 1, "the drag drew one shape");
        shapes.last().cloned().expect("a shape")
    }
}

/// World-space corners of a shape's local bounds, counter-clockwise from bottom-left.
pub fn world_corners(data: &ShapeData) -> [Vec2; 4] {
    let a = inbetween::tools::frame::affine_of(&data.transform);
    let b = data.shape.local_bounds();
    [
        a.transform_point2(b.min),
        a.transform_point2(Vec2::new(b.max.x, b.min.y)),
        a.transform_point2(b.max),
        a.transform_point2(Vec2::new(b.min.x, b.max.y)),
    ]
}

/// Asserts two points agree to `eps`.
#[track_caller]
pub fn assert_near(a: Vec2, b: Vec2, eps: f32) {
    assert!(
        (a - b).length() <= eps,
        "{a} and {b} differ by {} (> {eps})",
        (a - b).length()
    );
}

/// A new empty folder under the system's temp folder, unique to this test run.
pub fn fresh_dir(tag: &str) -> PathBuf {
    static NEXT: AtomicU32 = AtomicU32::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("inbetween-test-{}-{tag}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    dir
}

/// Rigging helpers: entities, parents, joints and propagated world poses.
impl Editor {
    /// The live entity of a shape.
    pub fn entity(&self, id: ShapeId) -> Entity {
        self.app
            .world()
            .resource::<inbetween::document::ShapeIndex>()
            .get(id)
            .expect("a live shape")
    }

    /// The shape a shape hangs from, through `ChildOf`.
    pub fn parent_of(&self, id: ShapeId) -> Option<ShapeId> {
        let world = self.app.world();
        let parent = world.get::<ChildOf>(self.entity(id))?.parent();
        world.get::<ShapeId>(parent).copied()
    }

    /// A shape's joint component.
    pub fn joint_of(&self, id: ShapeId) -> Option<inbetween_ik::Joint> {
        self.app.world().get(self.entity(id)).copied()
    }

    /// A shape's local transform.
    pub fn local(&self, id: ShapeId) -> Transform {
        *self
            .app
            .world()
            .get::<Transform>(self.entity(id))
            .expect("a transform")
    }

    /// A shape's world transform after Bevy's propagation (run a frame after an edit first).
    pub fn global(&self, id: ShapeId) -> GlobalTransform {
        *self
            .app
            .world()
            .get::<GlobalTransform>(self.entity(id))
            .expect("a global transform")
    }

    /// World-space corners of a shape's local bounds through its propagated `GlobalTransform`,
    /// counter-clockwise from bottom-left.
    pub fn global_corners(&mut self, id: ShapeId) -> [Vec2; 4] {
        let g = self.global(id);
        let b = self
            .app
            .world()
            .get::<inbetween_shapes::Shape>(self.entity(id))
            .expect("a shape")
            .local_bounds();
        [
            b.min,
            Vec2::new(b.max.x, b.min.y),
            b.max,
            Vec2::new(b.min.x, b.max.y),
        ]
        .map(|p| g.transform_point(p.extend(0.0)).truncate())
    }

    /// The message the file flow shows (a file that could not be read, imported or pasted).
    pub fn file_error(&self) -> Option<String> {
        self.app
            .world()
            .resource::<inbetween::actions::FileFlow>()
            .error
            .clone()
    }

    /// The last refused command's message (the status line).
    pub fn last_error(&self) -> Option<String> {
        self.app
            .world()
            .resource::<inbetween::history::History>()
            .last_error
            .clone()
    }

    /// Where the dope sheet draws the key of `id`'s shape row at `frame` (screen).
    pub fn dope_sheet_key(&self, id: ShapeId, frame: u32) -> Vec2 {
        let l = self
            .app
            .world()
            .resource::<inbetween::ui::Panels>()
            .timeline
            .layout
            .clone();
        let (_, _, y) = l
            .rows
            .iter()
            .find(|(i, c, _)| *i == id && c.is_none())
            .copied()
            .expect("the shape's row");
        Vec2::new(l.x_of(frame), y)
    }

    /// Applies and records a command, as a panel would (for setting up a scene).
    /// Points the canvas camera at an image the size of the window (a rendering editor), for
    /// [`Editor::capture`].
    pub fn canvas_target(&mut self) -> Handle<Image> {
        use bevy::render::render_resource::{TextureFormat, TextureUsages};
        let size = WINDOW.as_uvec2();
        let mut image =
            Image::new_target_texture(size.x, size.y, TextureFormat::Rgba8UnormSrgb, None);
        image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
        let world = self.app.world_mut();
        let target = world.resource_mut::<Assets<Image>>().add(image);
        let camera = world
            .query_filtered::<Entity, With<inbetween::viewport::camera::CanvasCamera>>()
            .single(world)
            .expect("the canvas camera");
        world
            .entity_mut(camera)
            .insert(bevy::camera::RenderTarget::Image(target.clone().into()));
        target
    }

    /// What the canvas camera draws into `target`, once its pipelines are ready.
    pub fn capture(&mut self, target: &Handle<Image>) -> image::RgbaImage {
        use inbetween::capture::{CaptureRequest, CaptureTarget, CapturedFrame};
        self.app.insert_resource(CaptureRequest::new(
            CaptureTarget::Image(target.clone()),
            None,
            false,
        ));
        let frame = self.app.world().resource::<CapturedFrame>().clone();
        for _ in 0..4000 {
            self.app.update();
            if let Some(image) = frame.take() {
                return image;
            }
        }
        panic!("no frame was captured");
    }

    pub fn execute(&mut self, command: inbetween::history::EditorCommand) {
        inbetween::history::execute(self.app.world_mut(), command).expect("the command applies");
        self.frames(1);
    }
}

/// Drags the panel widget at `at` halfway (press, two steps right), checks the drag previewed,
/// abandons it through `cancel` (what `cancel_all` calls on Escape or focus loss), then drags on
/// and releases and checks that nothing more was sent. Returns the one restore the cancel gave,
/// for the caller to check against the value before the drag.
pub fn widget_drag_cancelled_halfway<S>(
    harness: &mut egui_kittest::Harness<'_, S>,
    at: bevy_egui::egui::Pos2,
    intents: impl Fn(&mut S) -> &mut Vec<inbetween::ui::UiIntent>,
    cancel: impl FnOnce(&mut S, &mut Vec<inbetween::history::SubmitCommand>) -> bool,
) -> inbetween::history::SubmitCommand {
    use bevy_egui::egui;
    use inbetween::ui::UiIntent;
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    harness.event(egui::Event::PointerMoved(at));
    harness.event(button(at, true));
    harness.run();
    for dx in [15.0, 30.0] {
        harness.event(egui::Event::PointerMoved(at + egui::vec2(dx, 0.0)));
        harness.run();
    }
    let sent = intents(harness.state_mut());
    assert!(
        sent.iter()
            .any(|i| matches!(i, UiIntent::Submit(s) if s.preview)),
        "the drag previews: {sent:?}"
    );
    let mut restore = Vec::new();
    assert!(
        cancel(harness.state_mut(), &mut restore),
        "a gesture was open"
    );
    let [restore] = <[_; 1]>::try_from(restore).unwrap_or_else(|r| panic!("one restore: {r:?}"));
    assert!(restore.preview, "a restore is not recorded");
    intents(harness.state_mut()).clear();
    let end = at + egui::vec2(45.0, 0.0);
    harness.event(egui::Event::PointerMoved(end));
    harness.run();
    harness.event(button(end, false));
    harness.run();
    harness.run();
    let sent = intents(harness.state_mut());
    assert!(
        sent.iter().all(|i| !matches!(i, UiIntent::Submit(_))),
        "after the cancel the drag changes nothing: {sent:?}"
    );
    restore
}
