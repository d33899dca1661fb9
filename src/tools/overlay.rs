//! Overlays drawn over the shapes with gizmos: selection outlines and handles, the pivot, the
//! selection box, the shape being drawn, and vertex handles. Sizes are in screen pixels.

use bevy::prelude::*;

use crate::selection::Selection;
use crate::tools::draw::DrawTool;
use crate::tools::frame::{SCALE_HANDLES, SelectionFrame};
use crate::tools::select::SelectTool;
use crate::tools::vertex::vertex_handles;
use crate::tools::{
    ActiveTool, HANDLE_RADIUS_PX, ROTATE_OFFSET_PX, ShapeQuery, Tool, frame_shapes,
};
use crate::view::CanvasView;

pub(crate) const ACCENT: Color = Color::srgb(0.05, 0.5, 1.0);
pub(crate) use crate::view::HANDLE_RING;

fn closed(points: &[Vec2]) -> impl Iterator<Item = Vec2> + '_ {
    points.iter().copied().chain(points.first().copied())
}

/// Outlines the selected shapes, whatever the tool (each tool adds its own overlay).
pub fn draw_overlays(mut gizmos: Gizmos, selection: Res<Selection>, shapes: ShapeQuery) {
    for s in &frame_shapes(&shapes, &selection) {
        let a = s.world();
        let outline: Vec<Vec2> = s
            .shape
            .outline()
            .iter()
            .map(|p| a.transform_point2(*p))
            .collect();
        gizmos.linestrip_2d(closed(&outline), HANDLE_RING);
    }
}

/// The select tool's overlay: the selection frame with its handles and pivot, the selection box.
pub fn select_overlay(
    mut gizmos: Gizmos,
    view: Res<CanvasView>,
    active: Res<ActiveTool>,
    selection: Res<Selection>,
    shapes: ShapeQuery,
    select: Res<SelectTool>,
) {
    if active.0 != Tool::Select {
        return;
    }
    let selected = frame_shapes(&shapes, &selection);
    if let Some(frame) = SelectionFrame::around(&selected) {
        draw_frame(&mut gizmos, &frame, view.pixel());
    }
    if let SelectTool::BoxSelecting { start, current, .. } = *select {
        let r = Rect::from_corners(start, current);
        gizmos.rect_2d(r.center(), r.size(), ACCENT.with_alpha(0.8));
    }
}

/// The vertex tool's overlay: a handle on every vertex of the selected quads.
pub fn vertex_overlay(
    mut gizmos: Gizmos,
    view: Res<CanvasView>,
    active: Res<ActiveTool>,
    selection: Res<Selection>,
    shapes: ShapeQuery,
) {
    if active.0 != Tool::Vertex {
        return;
    }
    let px = view.pixel();
    for s in &frame_shapes(&shapes, &selection) {
        for v in vertex_handles(&s.shape, &s.world()) {
            gizmos.circle_2d(v, HANDLE_RADIUS_PX * 0.7 * px, HANDLE_RING);
            gizmos.circle_2d(v, HANDLE_RADIUS_PX * 0.5 * px, ACCENT);
        }
    }
}

/// The drawing tools' overlay: the rectangle or ellipse being dragged out.
pub fn draw_tool_overlay(mut gizmos: Gizmos, active: Res<ActiveTool>, draw: Res<DrawTool>) {
    if let DrawTool::Drawing { start, current } = *draw {
        let r = Rect::from_corners(start, current);
        match active.0 {
            Tool::Ellipse => {
                gizmos.ellipse_2d(r.center(), r.half_size(), ACCENT);
            }
            Tool::Rectangle => gizmos.rect_2d(r.center(), r.size(), ACCENT),
            _ => {}
        }
    }
}

/// For tools that draw nothing of their own.
pub fn no_overlay() {}

fn draw_frame(gizmos: &mut Gizmos, frame: &SelectionFrame, px: f32) {
    gizmos.linestrip_2d(closed(&frame.corners()), ACCENT.with_alpha(0.6));
    let size = Vec2::splat(HANDLE_RADIUS_PX * px * 1.2);
    for (x, y) in SCALE_HANDLES {
        let p = frame.scale_handle(IVec2::new(x, y));
        gizmos.rect_2d(p, size, HANDLE_RING);
        gizmos.rect_2d(p, size * 0.55, ACCENT);
    }
    let top = frame.scale_handle(IVec2::new(0, 1));
    let rotate = frame.rotate_handle(ROTATE_OFFSET_PX * px);
    gizmos.line_2d(top, rotate, ACCENT);
    gizmos.circle_2d(rotate, HANDLE_RADIUS_PX * 0.7 * px, HANDLE_RING);
    gizmos.circle_2d(rotate, HANDLE_RADIUS_PX * 0.4 * px, ACCENT);
    if frame.single {
        let r = HANDLE_RADIUS_PX * px;
        gizmos.circle_2d(frame.pivot, r * 0.6, ACCENT);
        gizmos.line_2d(frame.pivot - Vec2::X * r, frame.pivot + Vec2::X * r, ACCENT);
        gizmos.line_2d(frame.pivot - Vec2::Y * r, frame.pivot + Vec2::Y * r, ACCENT);
    }
}
