//! The graph editor's view: which frames and values the plot shows, the map between them and
//! screen pixels, zoom and pan about a point, framing a set of keys, the per-channel
//! normalisation, and the pure hit tests and retiming maths the gestures use. No egui state and
//! no ECS here, so all of it is unit tested.
//!
//! The map is affine on each axis: `x = left + (frame - first_frame) * px_per_frame` and
//! `y = bottom - (value - low_value) * px_per_value` (values grow upwards, as in every curve
//! editor).

/// Smallest value span the view shows (a flat channel still gets a usable axis).
pub const MIN_VALUE_SPAN: f64 = 1e-3;
/// Largest value span (beyond it zooming out stops; also keeps the maths finite).
pub const MAX_VALUE_SPAN: f64 = 1e12;
/// Fewest frames across the plot.
pub const MIN_FRAME_SPAN: f64 = 2.0;
/// Most frames across the plot.
pub const MAX_FRAME_SPAN: f64 = 1e7;
/// Largest magnitude a key value may take by a drag or a scale; beyond it the old value stays.
pub const MAX_VALUE: f64 = 1e9;

/// The plot's rectangle on screen and the frames and values it shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraphView {
    /// Screen rectangle of the plot: min x, min y, max x, max y.
    pub rect: [f32; 4],
    /// The frame at the left edge (a fraction when panned).
    pub first_frame: f64,
    /// Frames across the plot.
    pub frame_span: f64,
    /// The value at the bottom edge.
    pub low_value: f64,
    /// Values from the bottom edge to the top.
    pub value_span: f64,
}

impl Default for GraphView {
    fn default() -> Self {
        Self {
            rect: [0.0, 0.0, 100.0, 100.0],
            first_frame: 0.0,
            frame_span: 100.0,
            low_value: -1.0,
            value_span: 2.0,
        }
    }
}

/// Frames and values a set of points covers (`None` when empty or all non-finite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// First and last frame.
    pub frames: (f64, f64),
    /// Lowest and highest value.
    pub values: (f64, f64),
}

impl Bounds {
    /// The bounds of `(frame, value)` points, ignoring non-finite values.
    pub fn of(points: impl IntoIterator<Item = (f64, f64)>) -> Option<Self> {
        let mut out: Option<Bounds> = None;
        for (f, v) in points {
            if !f.is_finite() || !v.is_finite() {
                continue;
            }
            let b = out.get_or_insert(Bounds {
                frames: (f, f),
                values: (v, v),
            });
            b.frames = (b.frames.0.min(f), b.frames.1.max(f));
            b.values = (b.values.0.min(v), b.values.1.max(v));
        }
        out
    }
}

impl GraphView {
    fn width(&self) -> f64 {
        f64::from((self.rect[2] - self.rect[0]).max(1.0))
    }

    fn height(&self) -> f64 {
        f64::from((self.rect[3] - self.rect[1]).max(1.0))
    }

    /// Pixels per frame.
    pub fn px_per_frame(&self) -> f64 {
        self.width() / self.frame_span
    }

    /// Pixels per value unit.
    pub fn px_per_value(&self) -> f64 {
        self.height() / self.value_span
    }

    /// Screen x of a frame.
    pub fn x_of(&self, frame: f64) -> f32 {
        (f64::from(self.rect[0]) + (frame - self.first_frame) * self.px_per_frame()) as f32
    }

    /// The (fractional) frame at screen x.
    pub fn frame_at(&self, x: f32) -> f64 {
        self.first_frame + f64::from(x - self.rect[0]) / self.px_per_frame()
    }

    /// The whole frame nearest screen x, never below 0.
    pub fn whole_frame_at(&self, x: f32) -> u32 {
        whole_frame(self.frame_at(x))
    }

    /// Screen y of a value (clamped far outside the plot, so a huge value draws off-screen
    /// rather than overflowing).
    pub fn y_of(&self, value: f64) -> f32 {
        let y = f64::from(self.rect[3]) - (value - self.low_value) * self.px_per_value();
        y.clamp(-1e6, 1e6) as f32
    }

    /// The value at screen y.
    pub fn value_at(&self, y: f32) -> f64 {
        self.low_value + f64::from(self.rect[3] - y) / self.px_per_value()
    }

    /// Whether a screen point lies on the plot.
    pub fn contains(&self, x: f32, y: f32) -> bool {
        x >= self.rect[0] && x <= self.rect[2] && y >= self.rect[1] && y <= self.rect[3]
    }

    /// Zooms time by `factor` (> 1 zooms in) keeping the frame under screen x where it is.
    pub fn zoom_time(&mut self, x: f32, factor: f64) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let at = self.frame_at(x);
        self.frame_span = (self.frame_span / factor).clamp(MIN_FRAME_SPAN, MAX_FRAME_SPAN);
        self.first_frame = at - f64::from(x - self.rect[0]) / self.px_per_frame();
    }

    /// Zooms values by `factor` (> 1 zooms in) keeping the value under screen y where it is.
    pub fn zoom_value(&mut self, y: f32, factor: f64) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let at = self.value_at(y);
        self.value_span = (self.value_span / factor).clamp(MIN_VALUE_SPAN, MAX_VALUE_SPAN);
        self.low_value = at - f64::from(self.rect[3] - y) / self.px_per_value();
    }

    /// Pans by a screen offset (the content follows the pointer).
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let (df, dv) = (
            f64::from(dx) / self.px_per_frame(),
            f64::from(dy) / self.px_per_value(),
        );
        if df.is_finite() && dv.is_finite() {
            self.first_frame -= df;
            self.low_value += dv;
        }
    }

    /// Shows `bounds` with a margin: a tenth of the span on each side, at least a frame and a
    /// small value either way, so one key or keys on one frame still frame sensibly.
    pub fn frame_bounds(&mut self, bounds: Bounds) {
        let (f0, f1) = bounds.frames;
        let (v0, v1) = bounds.values;
        let fs = (f1 - f0).max(MIN_FRAME_SPAN);
        let vs = (v1 - v0).max((v0.abs().max(v1.abs()) * 0.1).max(1.0));
        let vs = vs.clamp(MIN_VALUE_SPAN, MAX_VALUE_SPAN);
        let fm = fs * 0.1 + 1.0;
        let vm = vs * 0.1;
        let (fc, vc) = ((f0 + f1) / 2.0, (v0 + v1) / 2.0);
        self.frame_span = (fs + 2.0 * fm).clamp(MIN_FRAME_SPAN, MAX_FRAME_SPAN);
        self.first_frame = fc - self.frame_span / 2.0;
        self.value_span = (vs + 2.0 * vm).clamp(MIN_VALUE_SPAN, MAX_VALUE_SPAN);
        self.low_value = vc - self.value_span / 2.0;
    }
}

/// The whole frame nearest `frame`, never below 0 (NaN is frame 0; `as` saturates huge ones).
pub fn whole_frame(frame: f64) -> u32 {
    if frame.is_nan() {
        0
    } else {
        frame.round().max(0.0) as u32
    }
}

/// How a channel's values map onto the plot when the view is normalised: its range onto
/// `[-1, 1]`. The identity when not normalised, and for a flat channel a shift only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normalise {
    /// The value shown at 0.
    pub centre: f64,
    /// Shown values per real value.
    pub scale: f64,
}

impl Default for Normalise {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Normalise {
    /// Values shown as they are.
    pub const IDENTITY: Normalise = Normalise {
        centre: 0.0,
        scale: 1.0,
    };

    /// The map of the range `lo..=hi` onto `[-1, 1]`.
    pub fn of_range(lo: f64, hi: f64) -> Self {
        if !(lo.is_finite() && hi.is_finite()) {
            return Self::IDENTITY;
        }
        let half = (hi - lo) / 2.0;
        Normalise {
            centre: (lo + hi) / 2.0,
            scale: if half > 1e-12 { 1.0 / half } else { 1.0 },
        }
    }

    /// The shown value of a real one.
    pub fn show(&self, v: f64) -> f64 {
        (v - self.centre) * self.scale
    }

    /// The real change of a shown change.
    pub fn real_delta(&self, shown: f64) -> f64 {
        shown / self.scale
    }
}

/// Where to draw a curve: for each pixel column from `x0` to `x1` (inclusive, a step apart), the
/// frame there and the sampled value. `sample` is called with increasing frames, so a track
/// sampled through its cursor walks its keys once. Non-finite samples break the line (`None`).
pub fn sample_columns(
    view: &GraphView,
    x0: f32,
    x1: f32,
    step: f32,
    mut sample: impl FnMut(f64) -> Option<f64>,
) -> Vec<Option<(f32, f32)>> {
    let step = step.max(0.25);
    let n = ((x1 - x0) / step).floor().max(0.0) as usize;
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let x = x0 + i as f32 * step;
        let v = sample(view.frame_at(x)).filter(|v| v.is_finite());
        out.push(v.map(|v| (x, view.y_of(v))));
    }
    out
}

/// The point nearest `p` among `points` within `radius` pixels.
pub fn nearest(points: &[(f32, f32)], p: (f32, f32), radius: f32) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
    for (i, q) in points.iter().enumerate() {
        let d = (q.0 - p.0).powi(2) + (q.1 - p.1).powi(2);
        if d <= radius * radius && best.is_none_or(|(_, b)| d < b) {
            best = Some((i, d));
        }
    }
    best.map(|(i, _)| i)
}

/// The indices of `points` inside the box with corners `a` and `b`.
pub fn inside_box(points: &[(f32, f32)], a: (f32, f32), b: (f32, f32)) -> Vec<usize> {
    let (x0, x1) = (a.0.min(b.0), a.0.max(b.0));
    let (y0, y1) = (a.1.min(b.1), a.1.max(b.1));
    points
        .iter()
        .enumerate()
        .filter(|(_, q)| q.0 >= x0 && q.0 <= x1 && q.1 >= y0 && q.1 <= y1)
        .map(|(i, _)| i)
        .collect()
}

/// Frames scaled by `factor` about `pivot`: `round(pivot + (f - pivot) * factor)`, clamped at 0.
/// The result keeps the input's order; keys that would land on one frame (a shrink) or cross
/// are pushed one frame on (away from the pivot), so they stay distinct. `frames` must be
/// sorted ascending and distinct; a non-finite or non-positive factor leaves them as they are.
pub fn scale_frames(frames: &[u32], pivot: f64, factor: f64) -> Vec<u32> {
    if !(factor.is_finite() && factor > 0.0 && pivot.is_finite()) {
        return frames.to_vec();
    }
    let target: Vec<i64> = frames
        .iter()
        .map(|f| {
            let t = pivot + (f64::from(*f) - pivot) * factor;
            t.round().clamp(0.0, f64::from(u32::MAX)) as i64
        })
        .collect();
    // Keys at or after the pivot are pushed right when they collide, those before it left
    // (towards frame 0), so the ones nearest the pivot keep their computed frames.
    let mut out = target;
    let split = frames.partition_point(|f| f64::from(*f) < pivot);
    for i in split.max(1)..out.len() {
        if i > split && out[i] <= out[i - 1] {
            out[i] = out[i - 1] + 1;
        }
    }
    for i in (0..split).rev() {
        if let Some(&next) = out.get(i + 1)
            && out[i] >= next
        {
            out[i] = next - 1;
        }
    }
    // A run pushed left past frame 0 cannot stay there: shift it right instead.
    let mut last = -1i64;
    for v in &mut out {
        if *v <= last {
            *v = last + 1;
        }
        last = *v;
    }
    out.into_iter()
        .map(|v| v.clamp(0, i64::from(u32::MAX)) as u32)
        .collect()
}

/// A value changed by `delta`, or `None` when the result is not finite or beyond
/// [`MAX_VALUE`] (the key keeps its old value).
pub fn moved_value(value: f32, delta: f64) -> Option<f32> {
    let v = f64::from(value) + delta;
    (v.is_finite() && v.abs() <= MAX_VALUE).then_some(v as f32)
}

/// A step of 1, 2 or 5 times a power of ten at least `min` (for axis labels).
pub fn nice_step(min: f64) -> f64 {
    if !(min.is_finite() && min > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(min.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * p >= min {
            return m * p;
        }
    }
    10.0 * p
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> GraphView {
        GraphView {
            rect: [100.0, 50.0, 600.0, 250.0],
            first_frame: 10.0,
            frame_span: 50.0,
            low_value: -5.0,
            value_span: 20.0,
        }
    }

    #[test]
    fn screen_and_graph_coordinates_round_trip() {
        let v = view();
        assert_eq!(v.x_of(10.0), 100.0);
        assert_eq!(v.x_of(60.0), 600.0);
        assert_eq!(v.y_of(-5.0), 250.0);
        assert_eq!(v.y_of(15.0), 50.0);
        for (f, val) in [(12.5, 3.25), (0.0, -7.0), (61.0, 100.0)] {
            assert!((v.frame_at(v.x_of(f)) - f).abs() < 1e-4);
            assert!((v.value_at(v.y_of(val)) - val).abs() < 1e-4);
        }
        assert_eq!(v.whole_frame_at(v.x_of(20.4)), 20);
        assert_eq!(v.whole_frame_at(-1e9), 0);
    }

    #[test]
    fn zoom_keeps_the_point_under_the_pointer() {
        let mut v = view();
        let (x, y) = (230.0, 120.0);
        let (f, val) = (v.frame_at(x), v.value_at(y));
        v.zoom_time(x, 2.0);
        v.zoom_value(y, 0.5);
        assert!((v.frame_at(x) - f).abs() < 1e-9);
        assert!((v.value_at(y) - val).abs() < 1e-9);
        assert!((v.frame_span - 25.0).abs() < 1e-9);
        assert!((v.value_span - 40.0).abs() < 1e-9);
        // Bad factors do nothing.
        let before = v;
        v.zoom_time(x, f64::NAN);
        v.zoom_value(y, 0.0);
        assert_eq!(v, before);
        // Zooming stops at the limits.
        for _ in 0..200 {
            v.zoom_value(y, 10.0);
        }
        assert!(v.value_span >= MIN_VALUE_SPAN);
    }

    #[test]
    fn framing_one_key_or_one_frame_gives_a_finite_view() {
        let mut v = view();
        let one = Bounds::of([(5.0, 3.0)]).expect("one point");
        v.frame_bounds(one);
        for x in [v.frame_span, v.first_frame, v.value_span, v.low_value] {
            assert!(x.is_finite() && x.abs() < 1e6, "{v:?}");
        }
        assert!(v.frame_span >= MIN_FRAME_SPAN && v.value_span > 0.0);
        assert!(v.frame_at(v.x_of(5.0)).is_finite());
        assert!(v.y_of(3.0) > v.rect[1] && v.y_of(3.0) < v.rect[3]);
        // Keys on one frame, different values.
        v.frame_bounds(Bounds::of([(7.0, 0.0), (7.0, 10.0)]).expect("points"));
        assert!(v.y_of(0.0) < v.rect[3] && v.y_of(10.0) > v.rect[1]);
        assert!(v.x_of(7.0) > v.rect[0] && v.x_of(7.0) < v.rect[2]);
        // NaN points are ignored.
        assert_eq!(Bounds::of([(f64::NAN, 1.0), (1.0, f64::INFINITY)]), None);
    }

    #[test]
    fn normalising_maps_the_range_to_minus_one_one() {
        let n = Normalise::of_range(10.0, 30.0);
        assert_eq!(n.show(10.0), -1.0);
        assert_eq!(n.show(30.0), 1.0);
        assert_eq!(n.real_delta(0.5), 5.0);
        let flat = Normalise::of_range(4.0, 4.0);
        assert_eq!(flat.show(4.0), 0.0);
        assert!(flat.real_delta(1.0).is_finite());
        assert_eq!(Normalise::of_range(f64::NAN, 1.0), Normalise::IDENTITY);
    }

    #[test]
    fn columns_sample_in_increasing_frames_and_break_on_nan() {
        let v = view();
        let mut last = f64::NEG_INFINITY;
        let cols = sample_columns(&v, 100.0, 600.0, 1.0, |f| {
            assert!(f >= last);
            last = f;
            if (30.0..31.0).contains(&f) {
                Some(f64::NAN)
            } else {
                Some(f * 0.1)
            }
        });
        assert_eq!(cols.len(), 501);
        assert!(cols.iter().any(|c| c.is_none()));
        let (x, y) = cols[50].expect("a sample");
        assert!((v.value_at(y) - v.frame_at(x) * 0.1).abs() < 1e-3);
    }

    #[test]
    fn hit_tests_find_the_nearest_and_the_boxed() {
        let pts = [(10.0, 10.0), (14.0, 10.0), (50.0, 50.0)];
        assert_eq!(nearest(&pts, (13.0, 10.0), 5.0), Some(1));
        assert_eq!(nearest(&pts, (30.0, 30.0), 5.0), None);
        assert_eq!(inside_box(&pts, (60.0, 60.0), (12.0, 0.0)), vec![1, 2]);
    }

    #[test]
    fn scaling_frames_about_a_pivot_keeps_them_whole_and_in_order() {
        assert_eq!(
            scale_frames(&[10, 12, 14, 16], 10.0, 2.0),
            vec![10, 14, 18, 22]
        );
        assert_eq!(scale_frames(&[0, 4, 8], 4.0, 2.0), vec![0, 4, 12]);
        assert_eq!(scale_frames(&[0, 4, 8], 4.0, 3.0), vec![0, 4, 16]);
        // A shrink that would merge keys pushes them apart instead.
        let s = scale_frames(&[10, 11, 12, 13], 10.0, 0.1);
        assert_eq!(s, vec![10, 11, 12, 13]);
        let s = scale_frames(&[0, 1, 2, 20], 20.0, 0.1);
        assert!(s.windows(2).all(|w| w[0] < w[1]), "{s:?}");
        assert_eq!(s[3], 20);
        // Bad factors leave the frames.
        assert_eq!(scale_frames(&[1, 2], 0.0, f64::NAN), vec![1, 2]);
        assert_eq!(scale_frames(&[1, 2], 0.0, -1.0), vec![1, 2]);
        // Far past the end saturates without overflow.
        let s = scale_frames(&[1, 2], 0.0, 1e30);
        assert!(s.windows(2).all(|w| w[0] <= w[1]), "{s:?}");
    }

    #[test]
    fn moved_values_refuse_nan_and_huge() {
        assert_eq!(moved_value(1.0, 2.0), Some(3.0));
        assert_eq!(moved_value(1.0, f64::NAN), None);
        assert_eq!(moved_value(1.0, 1e300), None);
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(7.0), 10.0);
        assert_eq!(nice_step(f64::NAN), 1.0);
    }
}
