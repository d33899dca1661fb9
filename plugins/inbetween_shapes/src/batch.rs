//! A character's shapes as few meshes as their textures allow: the parts in draw order, cut into
//! runs that show one texture each, every run one triangle list with the tint and the image's
//! atlas region in each vertex. Spine's and DragonBones' runtimes batch a skeleton the same way:
//! a run breaks only where the next part in draw order shows another texture page, so a
//! character packed into one atlas page is one draw call.
//!
//! Within a run, triangles draw in index order (the 2D pass blends without a depth test), so
//! the parts are laid in the order [`crate::order`] gives separate meshes: by world z, ties by
//! [`crate::ShapeId`]. A flat part needs no texture and joins whichever run it falls in.

use bevy::math::{Affine3A, Vec2, Vec3, Vec4};

use crate::Shape;
use crate::geometry::{QUAD_UVS, quad_triangles};

/// The region a flat part's vertices carry: the shader draws its tint alone.
pub const FLAT: Vec4 = Vec4::new(-1.0, 0.0, 0.0, 0.0);

/// One part as the batch draws it.
#[derive(Clone, Debug)]
pub struct BatchPart<'a, T> {
    /// The part's transform in the batch's space (the root's).
    pub transform: Affine3A,
    /// Its geometry, in its own space.
    pub shape: &'a Shape,
    /// Its tint, linear light, straight alpha.
    pub tint: [f32; 4],
    /// The texture it shows, `None` when flat.
    pub texture: Option<T>,
    /// The part of the texture that is its image, `(x, y, width, height)` in texels; zeros: the
    /// whole texture.
    pub region: Vec4,
    /// Its world z: the draw order.
    pub z: f32,
    /// Its id: the order at equal z.
    pub id: u64,
}

/// One run of parts that share a texture: one mesh, one draw call.
#[derive(Clone, Debug, PartialEq)]
pub struct Run<T> {
    /// The texture the run shows (`None`: its parts are all flat).
    pub texture: Option<T>,
    /// Vertex positions in the batch's space (z 0: the order is the index order).
    pub positions: Vec<[f32; 3]>,
    /// Texture coordinates within each part's image.
    pub uvs: Vec<[f32; 2]>,
    /// Each vertex's tint.
    pub colors: Vec<[f32; 4]>,
    /// Each vertex's image region ([`FLAT`] for a flat part).
    pub regions: Vec<[f32; 4]>,
    /// A triangle list.
    pub indices: Vec<u32>,
}

impl<T> Default for Run<T> {
    fn default() -> Self {
        Self {
            texture: None,
            positions: Vec::new(),
            uvs: Vec::new(),
            colors: Vec::new(),
            regions: Vec::new(),
            indices: Vec::new(),
        }
    }
}

/// Lays `parts` out in runs, in draw order, into `runs`, reusing their buffers (a character
/// re-laid out every frame allocates nothing once its buffers have grown). Parts whose geometry
/// or transform is not finite are left out (a shape's own mesh keeps its last good mesh; a batch
/// cannot keep one part's).
pub fn batch_into<T: Clone + PartialEq>(parts: &mut [BatchPart<'_, T>], runs: &mut Vec<Run<T>>) {
    parts.sort_by(|a, b| a.z.total_cmp(&b.z).then(a.id.cmp(&b.id)));
    let mut used = 0;
    for part in parts.iter() {
        if !part.shape.is_finite() || !part.transform.is_finite() {
            continue;
        }
        let joins = used > 0 && {
            let run: &Run<T> = &runs[used - 1];
            part.texture.is_none() || run.texture.is_none() || run.texture == part.texture
        };
        if !joins {
            if runs.len() == used {
                runs.push(Run::default());
            }
            runs[used].clear();
            used += 1;
        }
        let run = &mut runs[used - 1];
        if run.texture.is_none() {
            run.texture = part.texture.clone();
        }
        let region = if part.texture.is_some() {
            part.region
        } else {
            FLAT
        };
        run.add(part, region.to_array());
    }
    runs.truncate(used);
}

impl<T> Run<T> {
    fn clear(&mut self) {
        self.texture = None;
        self.positions.clear();
        self.uvs.clear();
        self.colors.clear();
        self.regions.clear();
        self.indices.clear();
    }

    /// Appends `part`'s triangles (a quad's without allocating).
    fn add<U>(&mut self, part: &BatchPart<'_, U>, region: [f32; 4]) {
        let base = self.positions.len() as u32;
        let mut vertex = |p: Vec2, uv: Vec2| {
            let at = part.transform.transform_point3(Vec3::new(p.x, p.y, 0.0));
            self.positions.push([at.x, at.y, 0.0]);
            self.uvs.push(uv.to_array());
            self.colors.push(part.tint);
            self.regions.push(region);
        };
        match part.shape {
            Shape::Quad { vertices } => {
                for (p, uv) in vertices.iter().zip(QUAD_UVS) {
                    vertex(*p, uv);
                }
                let triangles = quad_triangles(vertices);
                self.indices.extend(triangles.iter().map(|i| base + i));
            }
            shape => {
                let (points, indices) = shape.triangulate();
                for (p, uv) in points.iter().zip(shape.uvs(&points)) {
                    vertex(*p, uv);
                }
                self.indices.extend(indices.iter().map(|i| base + i));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::math::Quat;

    /// The runs of `parts`, laid out into fresh buffers.
    fn batch(parts: &mut [BatchPart<'_, u8>]) -> Vec<Run<u8>> {
        let mut runs = Vec::new();
        batch_into(parts, &mut runs);
        runs
    }

    fn part(shape: &Shape, z: f32, id: u64, texture: Option<u8>) -> BatchPart<'_, u8> {
        BatchPart {
            transform: Affine3A::from_translation(Vec3::new(id as f32 * 10.0, 0.0, z)),
            shape,
            tint: [1.0, 0.5, 0.25, 1.0],
            texture,
            region: Vec4::new(1.0, 2.0, 3.0, 4.0),
            z,
            id,
        }
    }

    #[test]
    fn one_texture_is_one_run_in_draw_order() {
        let quad = Shape::rectangle(Vec2::new(2.0, 2.0));
        let mut parts = vec![
            part(&quad, 3.0, 1, Some(7)),
            part(&quad, 1.0, 2, Some(7)),
            part(&quad, 1.0, 0, None),
        ];
        let runs = batch(&mut parts);
        assert_eq!(runs.len(), 1, "one texture and a flat part: one run");
        let run = &runs[0];
        assert_eq!(run.texture, Some(7));
        assert_eq!(run.positions.len(), 12);
        assert_eq!(run.indices.len(), 18);
        // Draw order: z 1 id 0 (flat), z 1 id 2, z 3 id 1: each part's first vertex is moved
        // by 10 x its id.
        let firsts: Vec<f32> = (0..3).map(|i| run.positions[i * 4][0]).collect();
        let corner = quad.triangulate().0[0].x;
        assert_eq!(firsts, vec![corner, corner + 20.0, corner + 10.0]);
        assert_eq!(
            run.regions[0],
            FLAT.to_array(),
            "the flat part draws its tint"
        );
        assert_eq!(run.regions[4], [1.0, 2.0, 3.0, 4.0]);
        assert!(run.indices[6..].iter().all(|i| (4..12).contains(i)));
    }

    #[test]
    fn laying_out_again_into_used_runs_gives_the_same_runs() {
        let quad = Shape::rectangle(Vec2::ONE);
        let ellipse = Shape::Ellipse {
            center: Vec2::ZERO,
            radii: Vec2::new(3.0, 2.0),
        };
        let mut parts = vec![
            part(&quad, 0.0, 0, Some(1)),
            part(&ellipse, 1.0, 1, Some(2)),
            part(&quad, 2.0, 2, Some(1)),
        ];
        let fresh = batch(&mut parts);
        let mut used = batch(&mut parts.clone());
        used.push(Run::default());
        used[0].positions.push([9.0; 3]);
        batch_into(&mut parts, &mut used);
        assert_eq!(used, fresh);
        parts.truncate(1);
        batch_into(&mut parts, &mut used);
        assert_eq!(used, batch(&mut parts), "fewer runs after fewer parts");
    }

    #[test]
    fn a_part_of_another_texture_between_two_of_one_splits_the_run() {
        let quad = Shape::rectangle(Vec2::ONE);
        let mut parts = vec![
            part(&quad, 0.0, 0, Some(1)),
            part(&quad, 1.0, 1, Some(2)),
            part(&quad, 2.0, 2, Some(1)),
        ];
        let runs = batch(&mut parts);
        let textures: Vec<_> = runs.iter().map(|r| r.texture).collect();
        assert_eq!(textures, vec![Some(1), Some(2), Some(1)]);
    }

    #[test]
    fn vertices_are_placed_by_the_part_transform_and_broken_parts_left_out() {
        let quad = Shape::rectangle(Vec2::new(4.0, 2.0));
        let broken = Shape::Quad {
            vertices: [Vec2::NAN; 4],
        };
        let turn = Affine3A::from_scale_rotation_translation(
            Vec3::new(2.0, 1.0, 1.0),
            Quat::from_rotation_z(0.5),
            Vec3::new(5.0, -3.0, 0.0),
        );
        let mut parts = vec![part(&quad, 0.0, 0, None), part(&broken, 1.0, 1, None)];
        parts[0].transform = turn;
        let runs = batch(&mut parts);
        assert_eq!(runs.len(), 1);
        assert_eq!(runs[0].positions.len(), 4, "the NaN part is left out");
        for (p, at) in quad.triangulate().0.iter().zip(&runs[0].positions) {
            let want = turn.transform_point3(p.extend(0.0)).truncate();
            assert!((want - Vec2::new(at[0], at[1])).length() < 1e-5);
        }
    }
}
