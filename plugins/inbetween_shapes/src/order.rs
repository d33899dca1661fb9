//! Draw order at equal z: shapes at the same world z draw in `ShapeId` order (a document's
//! order), as export does, not in whatever order Bevy happens to queue them.
//!
//! Bevy 0.19 draws blended 2D meshes in its `Transparent2d` phase, sorted by
//! `FloatOrd(world z + material depth_bias)` with a stable sort over a retained list whose order
//! changes as meshes are re-queued (an item is swap-removed and appended whenever its mesh or
//! material changes). So equal keys draw in an order that depends on the editing history. Each
//! shape's [`ShapeMaterial`](crate::ShapeMaterial) therefore carries a depth bias that makes its
//! key unique: walking the shapes by (world z, id), each key is the shape's z, or the next `f32`
//! above the previous key when that is not already above:
//!
//! ```text
//! key_i = max(z_i, next_up(key_{i-1})),   bias_i = key_i - z_i
//! ```
//!
//! Untied shapes keep a bias of 0; a tie moves by a few units in the last place only, so the
//! order against anything else at another z is unchanged. World transforms are never touched.

/// The depth biases for shapes at world depths `z` (any order; `ids` break ties): for every
/// shape, the bias to add to its z so that `z + bias` (in `f32`, as Bevy adds them) strictly
/// increases in (z, id) order. Non-finite depths get a bias of 0 and take no part.
pub fn depth_biases(z: &[f32], ids: &[u64]) -> Vec<f32> {
    let mut order: Vec<usize> = (0..z.len().min(ids.len()))
        .filter(|i| z[*i].is_finite())
        .collect();
    order.sort_by(|a, b| z[*a].total_cmp(&z[*b]).then(ids[*a].cmp(&ids[*b])));
    let mut biases = vec![0.0; z.len()];
    let mut previous: Option<f32> = None;
    for i in order {
        let zi = z[i];
        let Some(prev) = previous else {
            previous = Some(zi);
            continue;
        };
        if zi > prev {
            previous = Some(zi);
            continue;
        }
        // The smallest bias whose sum with z lands above the previous key.
        // `prev.next_up() - zi` is exact when both have one sign (Sterbenz); else rounding may
        // leave the sum at `prev`, and a few ulps, then doubling, get past it.
        let mut bias = prev.next_up() - zi;
        let mut steps = 0;
        while zi + bias <= prev && bias.is_finite() {
            bias = if steps < 8 {
                bias.next_up()
            } else {
                bias * 2.0
            };
            steps += 1;
        }
        if !(zi + bias).is_finite() {
            // Past f32::MAX: leave the tie to Bevy rather than draw it out of place.
            continue;
        }
        biases[i] = bias;
        previous = Some(zi + bias);
    }
    biases
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(z: &[f32], ids: &[u64]) -> Vec<f32> {
        depth_biases(z, ids)
            .iter()
            .zip(z)
            .map(|(b, z)| z + b)
            .collect()
    }

    /// Keys strictly increase in (z, id) order, and untied shapes keep their z.
    fn check(z: &[f32], ids: &[u64]) {
        let k = keys(z, ids);
        let mut order: Vec<usize> = (0..z.len()).collect();
        order.sort_by(|a, b| z[*a].total_cmp(&z[*b]).then(ids[*a].cmp(&ids[*b])));
        for w in order.windows(2) {
            assert!(k[w[0]] < k[w[1]], "{z:?} {ids:?}: {k:?}");
        }
        for (i, zi) in z.iter().enumerate() {
            let tied = z.iter().enumerate().any(|(j, zj)| j != i && zj == zi);
            if !tied && order.first() == Some(&i) {
                assert_eq!(k[i], *zi);
            }
        }
    }

    #[test]
    fn ties_order_by_id_and_nothing_else_moves() {
        check(&[1.0, 0.0, 1.0, 2.0], &[3, 1, 2, 4]);
        let k = keys(&[1.0, 0.0, 1.0, 2.0], &[3, 1, 2, 4]);
        assert_eq!(k[1], 0.0);
        assert_eq!(k[2], 1.0, "id 2 first at z 1");
        assert!(k[0] > 1.0 && k[0] < 2.0, "id 3 just above");
        assert_eq!(k[3], 2.0);
        // Many ties at zero, at a large z, at negative z, and runs that reach the next z.
        check(&vec![0.0; 1000], &(0..1000).rev().collect::<Vec<_>>());
        check(&[1e7, 1e7, 1e7, -3.5, -3.5], &[5, 4, 3, 2, 1]);
        let next = 1.0f32.next_up();
        check(&[1.0, 1.0, 1.0, next], &[1, 2, 3, 4]);
        check(&[-0.0, 0.0, -0.0], &[1, 2, 3]);
    }

    #[test]
    fn non_finite_depths_take_no_part() {
        let b = depth_biases(&[f32::NAN, 0.0, f32::INFINITY, 0.0], &[1, 2, 3, 4]);
        assert_eq!(b[0], 0.0);
        assert_eq!(b[2], 0.0);
        assert!(b[3] > 0.0);
        let b = depth_biases(&[f32::MAX, f32::MAX], &[1, 2]);
        assert_eq!(b, vec![0.0, 0.0], "no finite key above f32::MAX");
    }
}
