//! Pan and zoom as a pure view transform, and the screen sizes hit tests use.
//!
//! Screen coordinates are logical pixels from the window's top-left, y down; world coordinates
//! are y up. With `c` the world point at the viewport's centre `v` and zoom `z` (screen pixels per
//! world unit): `world = c + (s - v) * (1, -1) / z`.

use bevy::prelude::*;

/// Handle hit radius in screen pixels.
pub const HANDLE_RADIUS_PX: f32 = 7.0;
/// Handles have a dark ring so they show on light and dark fills alike.
pub const HANDLE_RING: Color = Color::srgb(0.08, 0.08, 0.1);

/// Smallest zoom (screen pixels per world unit).
pub const MIN_ZOOM: f32 = 0.01;
/// Largest zoom.
pub const MAX_ZOOM: f32 = 256.0;
/// The view centre stays within this many world units of the origin.
pub const MAX_CENTER: f32 = 1.0e5;

/// The view of the canvas: which world point is at the centre of the viewport, and how big.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct CanvasView {
    /// World point at the viewport's centre.
    pub center: Vec2,
    /// Screen pixels per world unit.
    pub zoom: f32,
    /// The part of the window the canvas occupies (what the panels leave), logical pixels.
    pub viewport: Rect,
}

impl Default for CanvasView {
    fn default() -> Self {
        Self {
            center: Vec2::ZERO,
            zoom: 1.0,
            viewport: Rect::new(0.0, 0.0, 1280.0, 720.0),
        }
    }
}

impl CanvasView {
    /// Screen (logical pixels) to world.
    pub fn screen_to_world(&self, screen: Vec2) -> Vec2 {
        let d = screen - self.viewport.center();
        self.center + Vec2::new(d.x, -d.y) / self.zoom
    }

    /// World to screen (logical pixels).
    pub fn world_to_screen(&self, world: Vec2) -> Vec2 {
        let d = (world - self.center) * self.zoom;
        self.viewport.center() + Vec2::new(d.x, -d.y)
    }

    /// World units per screen pixel: converts handle sizes given in pixels.
    pub fn pixel(&self) -> f32 {
        1.0 / self.zoom
    }

    /// The world rectangle the canvas shows.
    pub fn visible_world(&self) -> Rect {
        Rect::from_center_half_size(
            self.center,
            self.viewport.half_size() / self.zoom.max(f32::MIN_POSITIVE),
        )
    }

    /// True when a screen point lies on the canvas (not under a panel).
    pub fn contains_screen(&self, screen: Vec2) -> bool {
        self.viewport.contains(screen)
    }

    /// Moves the view by a screen-space drag of `delta` pixels (the canvas follows the pointer).
    pub fn pan(&mut self, delta: Vec2) {
        if !delta.is_finite() {
            return;
        }
        self.center -= Vec2::new(delta.x, -delta.y) / self.zoom;
        self.center = self
            .center
            .clamp(Vec2::splat(-MAX_CENTER), Vec2::splat(MAX_CENTER));
    }

    /// Multiplies the zoom by `factor`, keeping the world point under `anchor` (screen) fixed.
    /// The zoom is clamped to [`MIN_ZOOM`, `MAX_ZOOM`]; non-finite input changes nothing.
    pub fn zoom_about(&mut self, anchor: Vec2, factor: f32) {
        if !factor.is_finite() || factor <= 0.0 || !anchor.is_finite() {
            return;
        }
        let fixed = self.screen_to_world(anchor);
        self.zoom = (self.zoom * factor).clamp(MIN_ZOOM, MAX_ZOOM);
        let d = anchor - self.viewport.center();
        self.center = fixed - Vec2::new(d.x, -d.y) / self.zoom;
        self.center = self
            .center
            .clamp(Vec2::splat(-MAX_CENTER), Vec2::splat(MAX_CENTER));
    }

    /// Centres the page and zooms so it fills the viewport with a margin.
    pub fn fit(&mut self, page_size: Vec2) {
        let size = self.viewport.size();
        if page_size.min_element() <= 0.0 || size.min_element() <= 0.0 || !page_size.is_finite() {
            return;
        }
        let zoom = (size / page_size).min_element() * 0.9;
        self.zoom = zoom.clamp(MIN_ZOOM, MAX_ZOOM);
        self.center = Vec2::ZERO;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_screen_world() {
        let view = CanvasView {
            center: Vec2::new(10.0, -5.0),
            zoom: 2.5,
            viewport: Rect::new(100.0, 50.0, 900.0, 650.0),
        };
        let s = Vec2::new(123.0, 456.0);
        assert!((view.world_to_screen(view.screen_to_world(s)) - s).length() < 1e-3);
        assert_eq!(view.screen_to_world(view.viewport.center()), view.center);
    }

    #[test]
    fn zoom_keeps_point_under_cursor_and_clamps() {
        let mut view = CanvasView::default();
        let anchor = Vec2::new(300.0, 200.0);
        let before = view.screen_to_world(anchor);
        view.zoom_about(anchor, 3.0);
        assert!((view.screen_to_world(anchor) - before).length() < 1e-3);
        for _ in 0..100 {
            view.zoom_about(anchor, 10.0);
        }
        assert_eq!(view.zoom, MAX_ZOOM);
        for _ in 0..100 {
            view.zoom_about(anchor, 0.1);
        }
        assert_eq!(view.zoom, MIN_ZOOM);
        view.zoom_about(anchor, f32::NAN);
        view.pan(Vec2::new(f32::INFINITY, 0.0));
        assert!(view.center.is_finite() && view.zoom.is_finite());
    }
}
