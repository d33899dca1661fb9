//! Joint kinds and their limits, and the 2D angle helpers the solvers share.
//!
//! Angles are radians, counter-clockwise positive. A revolute limit `(min, max)` bounds a node's
//! *local* rotation (relative to its parent's frame), wrapped to `(-pi, pi]` before clamping, so
//! `min <= max` must both lie in `[-pi, pi]`; a limit is normalised by [`JointKind::sanitized`]
//! (swapped if reversed, non-finite bounds dropped).

use bevy::math::Vec2;
use core::f32::consts::{PI, TAU};

/// What a node of a [`Skeleton`](crate::skeleton::Skeleton) may do when solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// The node rotates about its own origin (rotating its child links); the link from the parent
    /// keeps its length. `limits` bound the local rotation angle, `None` is free.
    Revolute {
        /// `(min, max)` local angle in radians, within `[-pi, pi]`.
        limits: Option<(f32, f32)>,
    },
    /// The node slides along `axis` in the parent's frame (its local rotation is kept): its offset
    /// becomes `axis * s` with `s` in `limits` (signed, in the skeleton's length units).
    Prismatic {
        /// Slide direction in the parent's frame (normalised by [`JointKind::sanitized`]; zero or
        /// non-finite becomes `+x`).
        axis: Vec2,
        /// `(min, max)` signed extension along `axis`.
        limits: (f32, f32),
    },
    /// The node neither rotates nor slides.
    Fixed,
}

impl Default for JointKind {
    fn default() -> Self {
        JointKind::Revolute { limits: None }
    }
}

impl JointKind {
    /// The same kind with its limits made usable: bounds ordered, non-finite angle limits dropped,
    /// angle bounds clamped to `[-pi, pi]`, non-finite prismatic bounds replaced by `0.0`.
    pub fn sanitized(self) -> Self {
        match self {
            JointKind::Revolute {
                limits: Some((a, b)),
            } => {
                if a.is_finite() && b.is_finite() {
                    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
                    JointKind::Revolute {
                        limits: Some((lo.clamp(-PI, PI), hi.clamp(-PI, PI))),
                    }
                } else {
                    JointKind::Revolute { limits: None }
                }
            }
            JointKind::Prismatic {
                axis,
                limits: (a, b),
            } => {
                let a = if a.is_finite() { a } else { 0.0 };
                let b = if b.is_finite() { b } else { 0.0 };
                JointKind::Prismatic {
                    axis: axis.try_normalize().unwrap_or(Vec2::X),
                    limits: if a <= b { (a, b) } else { (b, a) },
                }
            }
            other => other,
        }
    }

    /// Whether the node has a rotational degree of freedom.
    pub fn rotates(&self) -> bool {
        matches!(self, JointKind::Revolute { .. })
    }

    /// Whether the node's link from its parent can change length.
    pub fn slides(&self) -> bool {
        matches!(self, JointKind::Prismatic { .. })
    }

    /// `angle` clamped to the revolute limits (wrapped to `(-pi, pi]` first when limited).
    pub fn clamp_angle(&self, angle: f32) -> f32 {
        match self {
            JointKind::Revolute {
                limits: Some((lo, hi)),
            } => clamp(wrap_angle(angle), *lo, *hi),
            _ => angle,
        }
    }

    /// `s` clamped to the prismatic limits (unchanged for other kinds).
    pub fn clamp_extension(&self, s: f32) -> f32 {
        match self {
            JointKind::Prismatic {
                limits: (lo, hi), ..
            } => clamp(s, *lo, *hi),
            _ => s,
        }
    }

    /// The smallest and largest link length the joint allows, given its current `length` (>= 0).
    pub fn length_range(&self, length: f32) -> (f32, f32) {
        match self {
            JointKind::Prismatic {
                limits: (lo, hi), ..
            } => {
                let max = lo.abs().max(hi.abs());
                let min = if *lo <= 0.0 && *hi >= 0.0 {
                    0.0
                } else {
                    lo.abs().min(hi.abs())
                };
                (min, max)
            }
            _ => (length, length),
        }
    }
}

/// `x` limited to `[lo, hi]` without panicking on reversed or NaN bounds (unlike `f32::clamp`):
/// joints edited through [`Skeleton::nodes_mut`](crate::skeleton::Skeleton::nodes_mut) are not
/// sanitized.
#[inline]
pub fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    x.max(lo).min(hi)
}

/// `angle` wrapped to `(-pi, pi]`; non-finite input gives `0.0`.
pub fn wrap_angle(angle: f32) -> f32 {
    if !angle.is_finite() {
        return 0.0;
    }
    let mut a = angle % TAU;
    if a > PI {
        a -= TAU;
    } else if a <= -PI {
        a += TAU;
    }
    a
}

/// The unit complex number (cos a, sin a).
#[inline]
pub fn rotor(angle: f32) -> Vec2 {
    let (s, c) = angle.sin_cos();
    Vec2::new(c, s)
}

/// The angle of a unit complex number (or of any non-zero vector).
#[inline]
pub fn angle_of(v: Vec2) -> f32 {
    v.y.atan2(v.x)
}

/// Complex product `a * b` (rotate `b` by `a`).
#[inline]
pub fn cmul(a: Vec2, b: Vec2) -> Vec2 {
    Vec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

/// Complex product `a * conj(b)` (rotate `a` back by `b`).
#[inline]
pub fn cmul_conj(a: Vec2, b: Vec2) -> Vec2 {
    Vec2::new(a.x * b.x + a.y * b.y, a.y * b.x - a.x * b.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_keeps_range() {
        for a in [-10.0f32, -PI, -1.0, 0.0, 1.0, PI, 7.0, 100.0] {
            let w = wrap_angle(a);
            assert!(w > -PI - 1e-6 && w <= PI + 1e-6, "{a} -> {w}");
            assert!((rotor(w) - rotor(a)).length() < 1e-4);
        }
        assert_eq!(wrap_angle(f32::NAN), 0.0);
    }

    #[test]
    fn sanitize_orders_and_drops() {
        assert_eq!(
            JointKind::Revolute {
                limits: Some((1.0, -1.0))
            }
            .sanitized(),
            JointKind::Revolute {
                limits: Some((-1.0, 1.0))
            }
        );
        assert_eq!(
            JointKind::Revolute {
                limits: Some((f32::NAN, 1.0))
            }
            .sanitized(),
            JointKind::Revolute { limits: None }
        );
        assert_eq!(
            JointKind::Prismatic {
                axis: Vec2::X,
                limits: (2.0, 0.5)
            }
            .sanitized()
            .length_range(1.0),
            (0.5, 2.0)
        );
        assert_eq!(
            JointKind::Prismatic {
                axis: Vec2::X,
                limits: (-1.0, 0.5)
            }
            .length_range(1.0),
            (0.0, 1.0)
        );
    }
}
