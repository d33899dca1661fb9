//! The selection frame and the pure maths of transforming shapes with its handles.
//!
//! A frame is a box `bounds` in a frame space mapped to the world by `affine`. For one shape the
//! frame space is the shape's local space (so handles sit on its rotated, scaled outline); for
//! several it is the world and the box is their world bounds. A handle drag is the map
//! `W(x) = A(a + f * (A^-1(x) - a))`: scale by `f` about the anchor `a` in frame space, which keeps
//! the anchor (the opposite corner or side, or the centre) fixed in the world.
//!
//! Shapes may be children of other shapes. A [`FrameShape`] keeps its local `Transform` and its
//! parent's world affine `P`; the frame maths works in the world (`P * L`) and every new pivot is
//! taken back into the parent's space with `P^-1` before it becomes a local transform.

use bevy::math::{Affine2, Rect, Vec2};
use bevy::prelude::{Quat, Transform};
use inbetween_shapes::{Shape, ShapeId};

/// Snap step for Shift-rotation.
pub const ROTATION_SNAP: f32 = std::f32::consts::PI / 12.0;
/// No scale factor gets closer to zero than this (a zero scale cannot be inverted or undone).
pub const MIN_SCALE_FACTOR: f32 = 1.0e-3;

/// A shape as the transform maths sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameShape {
    /// Its id.
    pub id: ShapeId,
    /// Its local transform (relative to its parent; the world for a top-level shape).
    pub transform: Transform,
    /// Its geometry.
    pub shape: Shape,
    /// The world affine of its parent (`IDENTITY` for a top-level shape).
    pub parent: Affine2,
}

impl FrameShape {
    /// A top-level shape.
    pub fn top_level(id: ShapeId, transform: Transform, shape: Shape) -> Self {
        Self {
            id,
            transform,
            shape,
            parent: Affine2::IDENTITY,
        }
    }

    /// Local space to world: `P * L`.
    pub fn world(&self) -> Affine2 {
        if self.parent == Affine2::IDENTITY {
            affine_of(&self.transform)
        } else {
            self.parent * affine_of(&self.transform)
        }
    }

    /// World position of the pivot (the local origin).
    pub fn world_pivot(&self) -> Vec2 {
        if self.parent == Affine2::IDENTITY {
            self.transform.translation.truncate()
        } else {
            self.parent
                .transform_point2(self.transform.translation.truncate())
        }
    }

    /// A world point in the parent's space (where the local translation lives).
    pub fn to_parent(&self, p: Vec2) -> Vec2 {
        if self.parent == Affine2::IDENTITY {
            p
        } else {
            self.parent.inverse().transform_point2(p)
        }
    }

    /// The world angle of the shape's rotation (its own plus its parent's turn).
    pub fn world_angle(&self) -> f32 {
        if self.parent == Affine2::IDENTITY {
            angle_of(&self.transform)
        } else {
            angle_of(&self.transform) + self.parent.matrix2.x_axis.to_angle()
        }
    }

    /// `+1`, or `-1` when the parent mirrors (a world turn is the opposite local turn).
    fn parent_handedness(&self) -> f32 {
        if self.parent.matrix2.determinant() < 0.0 {
            -1.0
        } else {
            1.0
        }
    }
}

pub use crate::document::{affine_of, angle_of};

/// The box handles sit on, and where it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectionFrame {
    /// Frame space to world.
    pub affine: Affine2,
    /// The box in frame space.
    pub bounds: Rect,
    /// The world point rotation turns about.
    pub pivot: Vec2,
    /// True when the frame is one shape's own space.
    pub single: bool,
}

/// A handle on the frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HandleKind {
    /// A corner (both components +-1) or side (one component 0) scale handle.
    Scale(bevy::math::IVec2),
    /// The rotate handle above the top side.
    Rotate,
    /// The pivot (single selection only).
    Pivot,
}

/// Every scale handle's direction, corners first.
pub const SCALE_HANDLES: [(i32, i32); 8] = [
    (-1, -1),
    (1, -1),
    (1, 1),
    (-1, 1),
    (0, -1),
    (1, 0),
    (0, 1),
    (-1, 0),
];

impl SelectionFrame {
    /// The frame around `shapes`; `None` for an empty selection or degenerate data.
    pub fn around(shapes: &[FrameShape]) -> Option<Self> {
        match shapes {
            [] => None,
            [one] => {
                let affine = one.world();
                Some(Self {
                    affine,
                    bounds: one.shape.local_bounds(),
                    pivot: one.world_pivot(),
                    single: true,
                })
            }
            many => {
                let mut points = many.iter().flat_map(|s| {
                    let a = s.world();
                    s.shape
                        .outline()
                        .into_iter()
                        .map(move |p| a.transform_point2(p))
                });
                let first = points.next()?;
                let bounds = points.fold(Rect::from_center_size(first, Vec2::ZERO), |r, p| {
                    r.union_point(p)
                });
                Some(Self {
                    affine: Affine2::IDENTITY,
                    bounds,
                    pivot: bounds.center(),
                    single: false,
                })
            }
        }
    }

    /// World position of a scale handle.
    pub fn scale_handle(&self, dir: bevy::math::IVec2) -> Vec2 {
        let local = self.bounds.center() + dir.as_vec2() * self.bounds.half_size();
        self.affine.transform_point2(local)
    }

    /// World position of the rotate handle, `offset` world units above the top side.
    pub fn rotate_handle(&self, offset: f32) -> Vec2 {
        let top = self.scale_handle(bevy::math::IVec2::new(0, 1));
        let up = self.affine.matrix2 * Vec2::Y;
        let up = up.try_normalize().unwrap_or(Vec2::Y);
        top + up * offset
    }

    /// The world corners of the box, in outline order.
    pub fn corners(&self) -> [Vec2; 4] {
        SCALE_HANDLES[..4]
            .iter()
            .map(|(x, y)| self.scale_handle(bevy::math::IVec2::new(*x, *y)))
            .collect::<Vec<_>>()
            .try_into()
            .unwrap_or([Vec2::ZERO; 4])
    }

    /// The handle within `radius` world units of `p`, if any (rotate and pivot first). The pivot
    /// counts only when `pivot` is true (the select tool moves it with Alt held, so a plain drag
    /// on the pivot marker, which sits in the middle of a shape, moves the shape).
    pub fn handle_at(
        &self,
        p: Vec2,
        radius: f32,
        rotate_offset: f32,
        pivot: bool,
    ) -> Option<HandleKind> {
        if pivot && self.single && self.pivot.distance(p) <= radius {
            return Some(HandleKind::Pivot);
        }
        if self.rotate_handle(rotate_offset).distance(p) <= radius {
            return Some(HandleKind::Rotate);
        }
        SCALE_HANDLES.iter().find_map(|(x, y)| {
            let dir = bevy::math::IVec2::new(*x, *y);
            (self.scale_handle(dir).distance(p) <= radius).then_some(HandleKind::Scale(dir))
        })
    }

    /// Scale factors in frame space for dragging handle `dir` to world point `p`, and the anchor
    /// in frame space they scale about. Shift keeps the aspect ratio (projection onto the
    /// handle's diagonal for corners); Alt scales about the centre.
    pub fn scale_factors(
        &self,
        dir: bevy::math::IVec2,
        p: Vec2,
        keep_aspect: bool,
        from_center: bool,
    ) -> Option<(Vec2, Vec2)> {
        if self.affine.matrix2.determinant().abs() < f32::EPSILON || !p.is_finite() {
            return None;
        }
        let q = self.affine.inverse().transform_point2(p);
        let d = dir.as_vec2();
        let half = self.bounds.half_size();
        let center = self.bounds.center();
        let anchor = if from_center {
            center
        } else {
            center - d * half
        };
        let handle = center + d * half;
        let span = handle - anchor;
        let axis = |k: usize| {
            if d[k] == 0.0 || span[k].abs() < f32::EPSILON {
                1.0
            } else {
                (q[k] - anchor[k]) / span[k]
            }
        };
        let mut f = Vec2::new(axis(0), axis(1));
        if keep_aspect {
            let u = if d.x != 0.0 && d.y != 0.0 {
                let s = span.length_squared();
                if s < f32::EPSILON {
                    1.0
                } else {
                    (q - anchor).dot(span) / s
                }
            } else if d.x != 0.0 {
                f.x
            } else {
                f.y
            };
            f = Vec2::splat(u);
        }
        let clamp = |v: f32| {
            if !v.is_finite() {
                1.0
            } else if v.abs() < MIN_SCALE_FACTOR {
                MIN_SCALE_FACTOR.copysign(if v == 0.0 { 1.0 } else { v })
            } else {
                v
            }
        };
        Some((Vec2::new(clamp(f.x), clamp(f.y)), anchor))
    }

    /// New transforms of `shapes` after scaling the frame by `factors` about `anchor` (frame space).
    ///
    /// Each pivot maps through `W`. A single shape's scale is multiplied by the factors exactly.
    /// For several shapes the factors apply along world axes; a rotated shape gets the factor
    /// along each of its own axes (`|F u|`), exact for uniform factors and unrotated shapes (a
    /// rotated shape under a non-uniform world scale would need a shear, which a `Transform`
    /// cannot hold). The results are local transforms (the new pivot in the parent's space).
    pub fn scaled(&self, shapes: &[FrameShape], factors: Vec2, anchor: Vec2) -> Vec<Transform> {
        let inverse = self.affine.inverse();
        shapes
            .iter()
            .map(|s| {
                let t = s.transform;
                let local = inverse.transform_point2(s.world_pivot());
                let moved = s.to_parent(
                    self.affine
                        .transform_point2(anchor + factors * (local - anchor)),
                );
                let scale = if self.single {
                    t.scale.truncate() * factors
                } else {
                    let (u, v) = if s.parent == Affine2::IDENTITY {
                        let u = Vec2::from_angle(angle_of(&t));
                        (u, u.perp())
                    } else {
                        // The shape's own axes in the world.
                        let m = s.world().matrix2;
                        (
                            m.x_axis.try_normalize().unwrap_or(Vec2::X),
                            m.y_axis.try_normalize().unwrap_or(Vec2::Y),
                        )
                    };
                    let sign = factors.signum();
                    t.scale.truncate()
                        * Vec2::new(
                            (factors * u).length() * sign.x,
                            (factors * v).length() * sign.y,
                        )
                };
                Transform {
                    translation: moved.extend(t.translation.z),
                    rotation: t.rotation,
                    scale: scale.extend(t.scale.z),
                }
            })
            .collect()
    }

    /// The rotation from dragging the rotate handle from `start` to `p`, snapped if asked: a single
    /// shape snaps its absolute angle to [`ROTATION_SNAP`], several shapes snap the turn.
    pub fn rotation_delta(&self, shapes: &[FrameShape], start: Vec2, p: Vec2, snap: bool) -> f32 {
        let a0 = (start - self.pivot).to_angle();
        let a1 = (p - self.pivot).to_angle();
        if !a0.is_finite() || !a1.is_finite() || start == self.pivot || p == self.pivot {
            return 0.0;
        }
        let delta = wrap_angle(a1 - a0);
        if !snap {
            return delta;
        }
        match shapes {
            [one] => {
                let base = one.world_angle();
                (((base + delta) / ROTATION_SNAP).round() * ROTATION_SNAP) - base
            }
            _ => (delta / ROTATION_SNAP).round() * ROTATION_SNAP,
        }
    }

    /// New local transforms of `shapes` after turning by `delta` radians about the pivot.
    pub fn rotated(&self, shapes: &[FrameShape], delta: f32) -> Vec<Transform> {
        let turn = Vec2::from_angle(delta);
        shapes
            .iter()
            .map(|s| {
                let t = s.transform;
                let p = s.to_parent(self.pivot + turn.rotate(s.world_pivot() - self.pivot));
                Transform {
                    translation: p.extend(t.translation.z),
                    rotation: Quat::from_rotation_z(angle_of(&t) + delta * s.parent_handedness()),
                    scale: t.scale,
                }
            })
            .collect()
    }
}

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(a: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    let w = (a + std::f32::consts::PI).rem_euclid(tau) - std::f32::consts::PI;
    if w <= -std::f32::consts::PI {
        w + tau
    } else {
        w
    }
}

/// Moves a single shape's pivot to world point `p` without moving the shape: the geometry moves by
/// `-d` in local space and the translation to `p`, where `d = A^-1(p)`.
pub fn move_pivot(shape: &FrameShape, p: Vec2) -> Option<(Transform, Shape)> {
    let affine = shape.world();
    if affine.matrix2.determinant().abs() < f32::EPSILON || !p.is_finite() {
        return None;
    }
    let d = affine.inverse().transform_point2(p);
    let mut t = shape.transform;
    t.translation = shape.to_parent(p).extend(t.translation.z);
    Some((t, shape.shape.translated(-d)))
}

/// Translation of every shape by a world offset (as new local transforms).
pub fn translated(shapes: &[FrameShape], offset: Vec2) -> Vec<Transform> {
    shapes
        .iter()
        .map(|s| {
            let mut t = s.transform;
            if s.parent == Affine2::IDENTITY {
                t.translation += offset.extend(0.0);
            } else {
                let local = s.to_parent(s.world_pivot() + offset);
                t.translation = local.extend(t.translation.z);
            }
            t
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::math::IVec2;

    fn shape(t: Transform) -> FrameShape {
        FrameShape::top_level(ShapeId(1), t, Shape::rectangle(Vec2::new(100.0, 50.0)))
    }

    fn world_corner(s: &FrameShape, t: &Transform, dir: IVec2) -> Vec2 {
        let b = s.shape.local_bounds();
        affine_of(t).transform_point2(b.center() + dir.as_vec2() * b.half_size())
    }

    #[test]
    fn corner_drag_on_rotated_shape_keeps_opposite_corner() {
        let t = Transform::from_xyz(30.0, -20.0, 1.0)
            .with_rotation(Quat::from_rotation_z(0.7))
            .with_scale(Vec3::new(1.5, 0.8, 1.0));
        let s = shape(t);
        let frame = SelectionFrame::around(std::slice::from_ref(&s)).unwrap();
        let fixed = world_corner(&s, &t, IVec2::new(-1, -1));
        let target = Vec2::new(140.0, 90.0);
        let (f, a) = frame
            .scale_factors(IVec2::new(1, 1), target, false, false)
            .unwrap();
        let new = frame.scaled(std::slice::from_ref(&s), f, a)[0];
        assert!((world_corner(&s, &new, IVec2::new(-1, -1)) - fixed).length() < 1e-4);
        // The dragged corner lands on the cursor.
        assert!((world_corner(&s, &new, IVec2::new(1, 1)) - target).length() < 1e-3);
    }

    use bevy::math::Vec3;

    #[test]
    fn side_drag_scales_one_axis_and_alt_keeps_centre() {
        let s = shape(Transform::default());
        let frame = SelectionFrame::around(std::slice::from_ref(&s)).unwrap();
        let (f, _) = frame
            .scale_factors(IVec2::new(1, 0), Vec2::new(100.0, 999.0), false, false)
            .unwrap();
        assert!((f - Vec2::new(1.5, 1.0)).length() < 1e-5);
        let (f, a) = frame
            .scale_factors(IVec2::new(1, 0), Vec2::new(100.0, 0.0), false, true)
            .unwrap();
        assert_eq!(a, Vec2::ZERO);
        assert!((f.x - 2.0).abs() < 1e-5);
        let (f, _) = frame
            .scale_factors(IVec2::new(1, 1), Vec2::new(150.0, 30.0), true, false)
            .unwrap();
        assert_eq!(f.x, f.y, "shift keeps the aspect ratio");
    }

    #[test]
    fn factors_never_reach_zero() {
        let s = shape(Transform::default());
        let frame = SelectionFrame::around(std::slice::from_ref(&s)).unwrap();
        let (f, _) = frame
            .scale_factors(IVec2::new(1, 1), Vec2::new(-50.0, -25.0), false, false)
            .unwrap();
        assert!(f.x.abs() >= MIN_SCALE_FACTOR && f.y.abs() >= MIN_SCALE_FACTOR);
        assert!(
            frame
                .scale_factors(IVec2::new(1, 1), Vec2::NAN, false, false)
                .is_none()
        );
    }

    #[test]
    fn rotation_snaps_absolute_angle() {
        let s = shape(Transform::from_rotation(Quat::from_rotation_z(0.1)));
        let frame = SelectionFrame::around(std::slice::from_ref(&s)).unwrap();
        let d = frame.rotation_delta(
            std::slice::from_ref(&s),
            Vec2::new(0.0, 100.0),
            Vec2::new(-70.0, 70.0),
            true,
        );
        let total = 0.1 + d;
        assert!(((total / ROTATION_SNAP).round() * ROTATION_SNAP - total).abs() < 1e-5);
        let new = frame.rotated(std::slice::from_ref(&s), d)[0];
        assert_eq!(new.translation, s.transform.translation);
    }

    #[test]
    fn moving_the_pivot_keeps_the_outline() {
        let t = Transform::from_xyz(5.0, 6.0, 0.0)
            .with_rotation(Quat::from_rotation_z(1.0))
            .with_scale(Vec3::new(2.0, 0.5, 1.0));
        let s = shape(t);
        let (nt, nshape) = move_pivot(&s, Vec2::new(40.0, 10.0)).unwrap();
        let before: Vec<Vec2> = s
            .shape
            .outline()
            .iter()
            .map(|p| affine_of(&t).transform_point2(*p))
            .collect();
        let after: Vec<Vec2> = nshape
            .outline()
            .iter()
            .map(|p| affine_of(&nt).transform_point2(*p))
            .collect();
        for (a, b) in before.iter().zip(&after) {
            assert!((*a - *b).length() < 1e-3);
        }
        assert_eq!(nt.translation.truncate(), Vec2::new(40.0, 10.0));
    }

    /// A child of a turned, stretched parent: the frame is on its world outline and the results
    /// are local transforms that put it where the world maths says.
    #[test]
    fn child_frames_work_in_the_world_and_write_local_transforms() {
        let parent =
            Affine2::from_scale_angle_translation(Vec2::new(1.4, 0.7), 0.5, Vec2::new(-30.0, 12.0));
        let child = FrameShape {
            parent,
            ..shape(Transform::from_xyz(40.0, 10.0, 1.0))
        };
        let world_of = |t: &Transform, b: IVec2| {
            let bounds = child.shape.local_bounds();
            (parent * affine_of(t))
                .transform_point2(bounds.center() + b.as_vec2() * bounds.half_size())
        };
        let frame = SelectionFrame::around(std::slice::from_ref(&child)).unwrap();
        assert!((frame.pivot - parent.transform_point2(Vec2::new(40.0, 10.0))).length() < 1e-4);
        // Corner drag.
        let fixed = world_of(&child.transform, IVec2::new(-1, -1));
        let target = world_of(&child.transform, IVec2::new(1, 1)) + Vec2::new(20.0, 5.0);
        let (f, a) = frame
            .scale_factors(IVec2::new(1, 1), target, false, false)
            .unwrap();
        let new = frame.scaled(std::slice::from_ref(&child), f, a)[0];
        assert!((world_of(&new, IVec2::new(-1, -1)) - fixed).length() < 1e-3);
        assert!((world_of(&new, IVec2::new(1, 1)) - target).length() < 1e-3);
        // Translation by a world offset.
        let moved = translated(std::slice::from_ref(&child), Vec2::new(7.0, -3.0))[0];
        let c = world_of(&child.transform, IVec2::ZERO);
        assert!((world_of(&moved, IVec2::ZERO) - (c + Vec2::new(7.0, -3.0))).length() < 1e-3);
        // Rotation about the pivot keeps the pivot; the world angle turns by delta.
        let turned = frame.rotated(std::slice::from_ref(&child), 0.3)[0];
        assert!((turned.translation - child.transform.translation).length() < 1e-3);
        assert!((angle_of(&turned) - angle_of(&child.transform) - 0.3).abs() < 1e-5);
        // Pivot move keeps the outline.
        let p = Vec2::new(5.0, 40.0);
        let (t, s) = move_pivot(&child, p).unwrap();
        let moved = FrameShape {
            transform: t,
            shape: s,
            ..child.clone()
        };
        assert!((moved.world_pivot() - p).length() < 1e-3);
        for (a, b) in child.shape.outline().iter().zip(moved.shape.outline()) {
            let wa = child.world().transform_point2(*a);
            let wb = moved.world().transform_point2(b);
            assert!((wa - wb).length() < 1e-3);
        }
    }

    #[test]
    fn multi_selection_frame_and_scale() {
        let a = shape(Transform::from_xyz(-100.0, 0.0, 0.0));
        let mut b = shape(Transform::from_xyz(100.0, 0.0, 0.0));
        b.id = ShapeId(2);
        let shapes = [a, b];
        let frame = SelectionFrame::around(&shapes).unwrap();
        assert_eq!(frame.bounds, Rect::new(-150.0, -25.0, 150.0, 25.0));
        let (f, anchor) = frame
            .scale_factors(IVec2::new(1, 0), Vec2::new(450.0, 0.0), false, false)
            .unwrap();
        let out = frame.scaled(&shapes, f, anchor);
        assert!((out[0].translation.x - -50.0).abs() < 1e-3);
        // -150 + 2 * (100 - -150): the right shape keeps its distance from the anchor, doubled.
        assert!((out[1].translation.x - 350.0).abs() < 1e-3);
        assert!((out[0].scale.x - 2.0).abs() < 1e-5);
    }
}
