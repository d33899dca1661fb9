//! Pure geometry of a shape in its local space: outline, bounds, hit test and triangulation.
//!
//! Everything here takes and returns plain values, so it tests without an `App`.

use bevy::ecs::component::Component;
use bevy::ecs::reflect::ReflectComponent;
use bevy::math::{Rect, Vec2};
use bevy::reflect::{Reflect, std_traits::ReflectDefault};
use bevy::transform::components::Transform;

/// Number of segments used to flatten an ellipse into a polygon (mesh and outline).
pub const ELLIPSE_SEGMENTS: usize = 64;

/// The geometry of a shape in local space; the entity's `Transform` places it in the world.
///
/// The local origin is the shape's pivot: rotation and scale happen about it. Moving the pivot
/// means moving the geometry the other way and the `Transform` by the same amount in the world.
#[derive(Component, Clone, Debug, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
#[require(Transform, crate::Fill)]
pub enum Shape {
    /// A quadrilateral with four editable vertices, in order around the outline. A rectangle is a
    /// quad whose vertices start as its corners.
    Quad {
        /// The corners, counter-clockwise for a freshly drawn rectangle. Any order that makes a
        /// simple polygon (convex or concave) renders correctly.
        vertices: [Vec2; 4],
    },
    /// An axis-aligned ellipse in local space (rotation comes from the `Transform`).
    Ellipse {
        /// Centre in local space (not at the origin once the pivot has been moved).
        center: Vec2,
        /// Half-width and half-height.
        radii: Vec2,
    },
}

impl Default for Shape {
    fn default() -> Self {
        Shape::rectangle(Vec2::splat(100.0))
    }
}

impl Shape {
    /// A rectangle of `size` centred on the pivot, vertices counter-clockwise from bottom-left.
    pub fn rectangle(size: Vec2) -> Self {
        let h = size * 0.5;
        Shape::Quad {
            vertices: [
                Vec2::new(-h.x, -h.y),
                Vec2::new(h.x, -h.y),
                Vec2::new(h.x, h.y),
                Vec2::new(-h.x, h.y),
            ],
        }
    }

    /// An ellipse of `size` (full width and height) centred on the pivot.
    pub fn ellipse(size: Vec2) -> Self {
        Shape::Ellipse {
            center: Vec2::ZERO,
            radii: size * 0.5,
        }
    }

    /// True when every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            Shape::Quad { vertices } => vertices.iter().all(|v| v.is_finite()),
            Shape::Ellipse { center, radii } => center.is_finite() && radii.is_finite(),
        }
    }

    /// The outline as a closed polygon (the last point is not repeated).
    pub fn outline(&self) -> Vec<Vec2> {
        match self {
            Shape::Quad { vertices } => vertices.to_vec(),
            Shape::Ellipse { center, radii } => (0..ELLIPSE_SEGMENTS)
                .map(|i| {
                    let a = i as f32 / ELLIPSE_SEGMENTS as f32 * std::f32::consts::TAU;
                    *center + *radii * Vec2::new(a.cos(), a.sin())
                })
                .collect(),
        }
    }

    /// The local axis-aligned bounds of the exact geometry.
    pub fn local_bounds(&self) -> Rect {
        match self {
            Shape::Quad { vertices } => {
                let mut r = Rect::from_center_size(vertices[0], Vec2::ZERO);
                for v in &vertices[1..] {
                    r = r.union_point(*v);
                }
                r
            }
            Shape::Ellipse { center, radii } => Rect::from_center_half_size(*center, radii.abs()),
        }
    }

    /// Exact hit test in local space: inside the quad's polygon (even-odd rule, so a concave quad
    /// has no phantom area) or inside the ellipse `((x - cx)/rx)^2 + ((y - cy)/ry)^2 <= 1`.
    /// A degenerate shape (zero area) contains nothing; a NaN point is outside.
    pub fn contains(&self, p: Vec2) -> bool {
        if !p.is_finite() {
            return false;
        }
        match self {
            Shape::Quad { vertices } => polygon_contains(vertices, p),
            Shape::Ellipse { center, radii } => {
                if radii.x == 0.0 || radii.y == 0.0 {
                    return false;
                }
                let d = (p - *center) / *radii;
                d.length_squared() <= 1.0
            }
        }
    }

    /// Scales the geometry about the local origin by `factor` (per axis). Used by the inspector's
    /// size fields, which change the geometry rather than the `Transform`.
    pub fn scaled(&self, factor: Vec2) -> Self {
        match self {
            Shape::Quad { vertices } => Shape::Quad {
                vertices: vertices.map(|v| v * factor),
            },
            Shape::Ellipse { center, radii } => Shape::Ellipse {
                center: *center * factor,
                radii: *radii * factor.abs(),
            },
        }
    }

    /// The geometry moved by `offset` in local space (what moving the pivot by `-offset` needs).
    pub fn translated(&self, offset: Vec2) -> Self {
        match self {
            Shape::Quad { vertices } => Shape::Quad {
                vertices: vertices.map(|v| v + offset),
            },
            Shape::Ellipse { center, radii } => Shape::Ellipse {
                center: *center + offset,
                radii: *radii,
            },
        }
    }

    /// Triangles covering the shape: positions and a triangle list of indices into them.
    pub fn triangulate(&self) -> (Vec<Vec2>, Vec<u32>) {
        match self {
            Shape::Quad { vertices } => (vertices.to_vec(), quad_triangles(vertices).to_vec()),
            Shape::Ellipse { center, .. } => {
                let mut points = vec![*center];
                points.extend(self.outline());
                let n = ELLIPSE_SEGMENTS as u32;
                let indices = (0..n).flat_map(|i| [0, 1 + i, 1 + (i + 1) % n]).collect();
                (points, indices)
            }
        }
    }
}

/// The texture coordinates of a quad's four vertices: the first vertex takes the image's
/// bottom-left corner and the rest go round as a freshly drawn rectangle's do (u right, v down,
/// as images and Bevy's UVs run). Moving a vertex drags its corner of the image with it.
pub const QUAD_UVS: [Vec2; 4] = [
    Vec2::new(0.0, 1.0),
    Vec2::new(1.0, 1.0),
    Vec2::new(1.0, 0.0),
    Vec2::new(0.0, 0.0),
];

impl Shape {
    /// Triangles over the points of [`Shape::outline`] (indices into it): a quad's two, split
    /// as its mesh is ([`quad_triangles`]), so an image part's texture lies on the export's
    /// outline exactly as on the canvas's mesh; an ellipse's fan from its first point.
    pub fn outline_triangles(&self) -> Vec<[u32; 3]> {
        match self {
            Shape::Quad { vertices } => {
                let t = quad_triangles(vertices);
                vec![[t[0], t[1], t[2]], [t[3], t[4], t[5]]]
            }
            Shape::Ellipse { .. } => (1..ELLIPSE_SEGMENTS as u32 - 1)
                .map(|i| [0, i, i + 1])
                .collect(),
        }
    }

    /// The texture coordinates of the points [`Shape::triangulate`] gives: a quad's corners
    /// ([`QUAD_UVS`]); an ellipse's points over its local bounds.
    pub fn uvs(&self, points: &[Vec2]) -> Vec<Vec2> {
        match self {
            Shape::Quad { .. } if points.len() == 4 => QUAD_UVS.to_vec(),
            _ => {
                let bounds = self.local_bounds();
                let size = bounds.size().max(Vec2::splat(f32::MIN_POSITIVE));
                points
                    .iter()
                    .map(|p| {
                        let uv = (*p - bounds.min) / size;
                        Vec2::new(uv.x, 1.0 - uv.y)
                    })
                    .collect()
            }
        }
    }
}

/// Crossing-number point-in-polygon test (even-odd rule).
///
/// Source: W. R. Franklin, "PNPOLY - Point Inclusion in Polygon Test" (1970s, public note).
pub fn polygon_contains(polygon: &[Vec2], p: Vec2) -> bool {
    let mut inside = false;
    let n = polygon.len();
    for i in 0..n {
        let a = polygon[i];
        let b = polygon[(i + n - 1) % n];
        if (a.y > p.y) != (b.y > p.y) {
            let x = (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x;
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Splits a quad into two triangles along the diagonal that lies inside it.
///
/// For a convex quad both diagonals work. For a concave one only the diagonal from the reflex
/// vertex stays inside: the diagonal 0-2 is inside exactly when vertices 1 and 3 lie on opposite
/// sides of it, otherwise 1-3 is. A self-intersecting ("bow-tie") quad has no valid split; it
/// gets the 0-2 split.
pub fn quad_triangles(v: &[Vec2; 4]) -> [u32; 6] {
    let side = |a: Vec2, b: Vec2, p: Vec2| (b - a).perp_dot(p - a);
    let s1 = side(v[0], v[2], v[1]);
    let s3 = side(v[0], v[2], v[3]);
    if s1 * s3 <= 0.0 {
        [0, 1, 2, 0, 2, 3]
    } else {
        [1, 2, 3, 1, 3, 0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(points: &[Vec2], tris: &[u32]) -> f32 {
        tris.chunks(3)
            .map(|t| {
                let (a, b, c) = (
                    points[t[0] as usize],
                    points[t[1] as usize],
                    points[t[2] as usize],
                );
                0.5 * (b - a).perp_dot(c - a).abs()
            })
            .sum()
    }

    #[test]
    fn rectangle_contains_inside_not_outside() {
        let s = Shape::rectangle(Vec2::new(100.0, 50.0));
        assert!(s.contains(Vec2::new(49.0, 24.0)));
        assert!(!s.contains(Vec2::new(51.0, 0.0)));
        assert!(!s.contains(Vec2::new(0.0, 26.0)));
        assert!(!s.contains(Vec2::NAN));
    }

    #[test]
    fn ellipse_hit_test_is_exact_not_bounding_box() {
        let s = Shape::ellipse(Vec2::new(100.0, 50.0));
        assert!(s.contains(Vec2::new(0.0, 24.9)));
        // Inside the bounding box, outside the ellipse.
        assert!(!s.contains(Vec2::new(45.0, 20.0)));
        assert!(!Shape::ellipse(Vec2::new(0.0, 10.0)).contains(Vec2::ZERO));
    }

    #[test]
    fn concave_quad_triangulates_inside_its_outline() {
        // An arrowhead: vertex 2 is reflex.
        let vertices = [
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 5.0),
            Vec2::new(3.0, 3.0),
            Vec2::new(5.0, 10.0),
        ];
        let s = Shape::Quad { vertices };
        let (points, tris) = s.triangulate();
        // Shoelace area of the polygon.
        let shoelace: f32 = (0..4)
            .map(|i| vertices[i].perp_dot(vertices[(i + 1) % 4]))
            .sum::<f32>()
            .abs()
            * 0.5;
        approx::assert_relative_eq!(area(&points, &tris), shoelace, epsilon = 1e-4);
        assert!(!s.contains(Vec2::new(6.0, 6.0)), "the notch is empty");
        assert!(s.contains(Vec2::new(2.0, 1.5)));
    }

    #[test]
    fn ellipse_mesh_area_approaches_pi_ab() {
        let s = Shape::ellipse(Vec2::new(20.0, 10.0));
        let (points, tris) = s.triangulate();
        let exact = std::f32::consts::PI * 10.0 * 5.0;
        assert!((area(&points, &tris) - exact).abs() / exact < 0.01);
    }

    #[test]
    fn bounds_scale_and_translate() {
        let s = Shape::rectangle(Vec2::new(4.0, 2.0)).translated(Vec2::new(1.0, 0.0));
        let b = s.local_bounds();
        assert_eq!(b.min, Vec2::new(-1.0, -1.0));
        assert_eq!(b.max, Vec2::new(3.0, 1.0));
        let b = s.scaled(Vec2::new(2.0, 3.0)).local_bounds();
        assert_eq!(b.max, Vec2::new(6.0, 3.0));
    }
}
