//! The panels: clicks on egui reach egui, not the canvas; the tool box and menus work by clicking.

use bevy::prelude::*;
use inbetween::tools::Tool;

use crate::harness::{Editor, WINDOW};

#[test]
fn a_click_on_a_panel_does_not_reach_the_canvas() {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-50.0, -50.0), Vec2::new(50.0, 50.0));
    editor.use_tool(KeyCode::KeyR, Tool::Rectangle);
    let canvas = editor.view().viewport;
    assert!(
        canvas.min.x > 0.0 && canvas.max.x < WINDOW.x && canvas.max.y < WINDOW.y,
        "panels take room: {canvas:?}"
    );
    // A drag over the inspector (right panel) and over the timeline (bottom panel).
    let inspector = Vec2::new((canvas.max.x + WINDOW.x) / 2.0, 400.0);
    editor.drag(inspector, inspector + Vec2::new(-20.0, 60.0));
    let timeline = Vec2::new(600.0, (canvas.max.y + WINDOW.y) / 2.0);
    editor.drag(timeline, timeline + Vec2::new(50.0, 10.0));
    assert_eq!(editor.shapes().len(), 1, "no shape was drawn under a panel");
    assert_eq!(editor.selection(), vec![shape.id]);
}

#[test]
fn the_tool_box_buttons_pick_tools() {
    let mut editor = Editor::new();
    let canvas = editor.view().viewport;
    let x = canvas.min.x / 2.0;
    // The buttons stack from the top of the tool box, one per tool, in `Tool::ALL` order.
    let mut seen = Vec::new();
    let mut y = canvas.min.y + 4.0;
    while y < canvas.min.y + 300.0 {
        editor.click(Vec2::new(x, y));
        if seen.last() != Some(&editor.tool()) {
            seen.push(editor.tool());
        }
        y += 6.0;
    }
    assert_eq!(
        seen,
        Tool::ALL.to_vec(),
        "clicking down the tool box visits every tool in order"
    );
}

#[test]
fn a_drag_that_starts_on_the_canvas_keeps_the_pointer_over_a_panel() {
    let mut editor = Editor::new();
    editor.use_tool(KeyCode::KeyR, Tool::Rectangle);
    let canvas = editor.view().viewport;
    let from = canvas.center();
    let to = Vec2::new(canvas.max.x + 30.0, canvas.center().y + 50.0);
    editor.drag(from, to);
    let shape = editor.only_shape();
    let width = shape.shape.local_bounds().size().x;
    assert!(
        (width - (to.x - from.x) / editor.view().zoom).abs() < 0.1,
        "the drag reached the release point: {width}"
    );
}

mod inspector_fields {
    use bevy::prelude::*;
    use bevy_egui::egui;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;
    use inbetween::document::{MAX_COORDINATE, ShapeData};
    use inbetween::history::EditorCommand;
    use inbetween::ui::UiIntent;
    use inbetween::ui::inspector::InspectorPanel;
    use inbetween_shapes::{Shape, ShapeId};

    type State = (InspectorPanel, Vec<ShapeData>, Vec<UiIntent>);

    fn harness() -> Harness<'static, State> {
        let shape = ShapeData {
            id: ShapeId(7),
            name: "Box".into(),
            transform: Transform::from_xyz(12.0, 34.0, 1.0),
            shape: Shape::rectangle(Vec2::new(40.0, 20.0)),
            fill: Color::WHITE,
        };
        Harness::builder()
            .with_size(egui::vec2(300.0, 500.0))
            .build_ui_state(
                |ui, state: &mut State| {
                    let intents = state.0.ui(ui, &state.1, Color::WHITE);
                    state.2.extend(intents);
                },
                (InspectorPanel::default(), vec![shape], Vec::new()),
            )
    }

    /// Types `text` into the X field and presses Enter; returns the recorded commands. Panics
    /// unless the field showed `text` before Enter (so the text really reached the field).
    fn type_into_x(harness: &mut Harness<'static, State>, text: &str) -> Vec<EditorCommand> {
        harness.state_mut().2.clear();
        let x = harness
            .get_all_by_role(egui::accesskit::Role::SpinButton)
            .next()
            .expect("the X field");
        x.click();
        harness.run();
        let field = harness
            .get_all_by_role(egui::accesskit::Role::SpinButton)
            .find(|n| n.is_focused())
            .expect("a click puts the X field into text editing");
        // Replace what the field shows.
        harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
        field.type_text(text);
        harness.run();
        let shown = harness
            .get_all_by_role(egui::accesskit::Role::SpinButton)
            .find(|n| n.is_focused())
            .and_then(|n| n.value());
        assert_eq!(
            shown.as_deref(),
            Some(text),
            "the X field shows what was typed"
        );
        harness.key_press(egui::Key::Enter);
        harness.run();
        harness
            .state()
            .2
            .iter()
            .filter_map(|i| match i {
                UiIntent::Submit(s) if !s.preview => Some(s.command.clone()),
                _ => None,
            })
            .collect()
    }

    fn recorded_x(commands: &[EditorCommand]) -> Option<f32> {
        commands.iter().find_map(|c| match c {
            EditorCommand::SetTransforms(changes) => changes.first().map(|c| c.after.translation.x),
            _ => None,
        })
    }

    #[test]
    fn typing_nan_into_a_numeric_field_stores_nothing_non_finite() {
        let mut harness = harness();
        harness.run();
        let commands = type_into_x(&mut harness, "NaN");
        for c in &commands {
            if let EditorCommand::SetTransforms(changes) = c {
                assert!(changes.iter().all(|c| c.after.is_finite()), "{changes:?}");
            }
        }
        assert!(
            recorded_x(&commands).is_none_or(|x| x == 12.0),
            "NaN keeps the old value: {commands:?}"
        );
        // The same field takes a valid number (so typing did reach it).
        let commands = type_into_x(&mut harness, "3.5");
        assert_eq!(recorded_x(&commands), Some(3.5));
    }

    #[test]
    fn typing_a_huge_number_clamps_it_and_a_normal_one_sets_it() {
        let mut harness = harness();
        harness.run();
        let commands = type_into_x(&mut harness, "1e30");
        assert_eq!(recorded_x(&commands), Some(MAX_COORDINATE));
        let commands = type_into_x(&mut harness, "-5.5");
        assert_eq!(recorded_x(&commands), Some(-5.5));
    }

    /// A drag on the X field previews; cancelling it halfway (what Escape and focus loss do
    /// through `cancel_all`) gives the preview that puts the shape back, and the release that
    /// follows records nothing.
    #[test]
    fn a_field_drag_cancelled_halfway_restores_and_records_nothing() {
        let mut harness = harness();
        harness.run();
        let x = harness
            .get_all_by_role(egui::accesskit::Role::SpinButton)
            .next()
            .expect("the X field")
            .rect()
            .center();
        let restore = crate::harness::widget_drag_cancelled_halfway(
            &mut harness,
            x,
            |s| &mut s.2,
            |s, r| s.0.cancel(r),
        );
        let EditorCommand::SetTransforms(c) = &restore.command else {
            panic!("{:?}", restore.command)
        };
        assert_eq!(c[0].after, Transform::from_xyz(12.0, 34.0, 1.0));
    }
}
