//! Which z range a 2D camera must see so that every shape draws, and where a backdrop (a page, a
//! grid) sits behind all of them.
//!
//! Shapes are drawn in Bevy's transparent 2D phase (see [`crate::ShapesPlugin`]), which orders them
//! by z on the CPU and writes no depth, so any finite z draws in the right order however large it
//! is. The camera still clips: an orthographic camera at z = `c` sees world z in
//! `[c - far, c - near]`. [`DepthSpan`] turns the shapes' z range into those planes, with a margin
//! of `1 + 1%` of the largest magnitude so that the backdrop's z differs from the lowest shape's in
//! f32 even at z = 1e9.

/// The z range of a set of shapes, and the planes and backdrop that go with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthSpan {
    /// Lowest shape z (0 when there are no shapes).
    pub min: f32,
    /// Highest shape z (0 when there are no shapes).
    pub max: f32,
}

impl DepthSpan {
    /// The span of `zs`, skipping non-finite values; `[0, 0]` when none is left.
    pub fn of(zs: impl IntoIterator<Item = f32>) -> Self {
        let (min, max) = zs
            .into_iter()
            .filter(|z| z.is_finite())
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), z| {
                (lo.min(z), hi.max(z))
            });
        if min > max {
            Self { min: 0.0, max: 0.0 }
        } else {
            Self { min, max }
        }
    }

    fn margin(&self) -> f32 {
        1.0 + 0.01 * self.min.abs().max(self.max.abs())
    }

    /// A z behind every shape, `layer` margins below the lowest (layer 1 for a page, 2 for a grid
    /// behind it).
    pub fn behind(&self, layer: f32) -> f32 {
        self.min.min(0.0) - layer * self.margin()
    }

    /// The orthographic `(near, far)` for a camera at `camera_z` that sees every shape and the
    /// backdrop down to layer 3.
    pub fn clip_planes(&self, camera_z: f32) -> (f32, f32) {
        let lo = self.behind(3.0);
        let hi = self.max.max(0.0) + self.margin();
        (camera_z - hi, camera_z - lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shape_and_the_backdrop_lie_between_the_planes() {
        for zs in [
            vec![],
            vec![0.0],
            vec![-1e8, 1e8],
            vec![1e9, 5.0],
            vec![-1e9, -1e9],
        ] {
            let span = DepthSpan::of(zs.iter().copied());
            let (near, far) = span.clip_planes(0.0);
            assert!(near < far);
            let page = span.behind(1.0);
            let grid = span.behind(2.0);
            for z in zs.iter().copied().chain([page, grid]) {
                assert!((-far..=-near).contains(&z), "{z} outside {near}..{far}");
            }
            // Distinct in f32, in order, below every shape.
            assert!(grid < page);
            assert!(zs.iter().all(|z| page < *z));
        }
    }

    #[test]
    fn non_finite_z_is_skipped() {
        let span = DepthSpan::of([f32::NAN, 3.0, f32::INFINITY]);
        assert_eq!(span, DepthSpan { min: 3.0, max: 3.0 });
    }
}
