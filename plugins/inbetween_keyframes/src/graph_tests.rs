//! Graph curves on tracks: automatic handles, the handle-type rules, bad input.

use bevy_math::Vec2;
use inbetween_curves::{HandleKind, PathKey, PathKind, Side, Srgba, Timing};

use crate::{GraphEdit, Key, KeyframeError, Track, TrackSet, TranslationTrack};

/// splitmix64, a fixed-seed source for the random key sets.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn bezier(frame: u32, v: f32) -> Key<f32> {
    Key::new(frame, v, Timing::Bezier)
}

#[test]
fn auto_clamped_is_monotone_on_monotone_keys() {
    let mut rng = Rng(14);
    for set in 0..200 {
        let n = 2 + (rng.next() % 10) as usize;
        let mut frame = (rng.next() % 5) as u32;
        let mut v = rng.unit() * 10.0 - 5.0;
        let down = set % 2 == 1;
        let mut keys = Vec::new();
        for _ in 0..n {
            keys.push(bezier(frame, v));
            frame += 1 + (rng.next() % 30) as u32;
            // Steps of very different sizes (and some plateaus), where plain auto handles overshoot.
            let step = match rng.next() % 4 {
                0 => 0.0,
                1 => rng.unit() * 0.01,
                2 => rng.unit() * 100.0,
                _ => rng.unit(),
            };
            v += if down { -step } else { step };
        }
        let track = Track::from_keys(keys.clone()).unwrap();
        for w in keys.windows(2) {
            let (a, b) = (w[0].frame as f32, w[1].frame as f32);
            let mut prev = track.sample(a).unwrap();
            for i in 1..=100 {
                let s = track.sample(a + (b - a) * i as f32 / 100.0).unwrap();
                let tol = 1e-5 * (1.0 + s.abs());
                if down {
                    assert!(s <= prev + tol, "set {set}: {prev} -> {s} on {a}..{b}");
                } else {
                    assert!(s >= prev - tol, "set {set}: {prev} -> {s} on {a}..{b}");
                }
                let (lo, hi) = (w[0].value.min(w[1].value), w[0].value.max(w[1].value));
                assert!(
                    s >= lo - tol && s <= hi + tol,
                    "set {set}: {s} outside {lo}..{hi}"
                );
                prev = s;
            }
        }
    }
}

#[test]
fn plain_auto_overshoots_where_clamped_does_not() {
    // The same keys with Auto handles overshoot the small step; the default (AutoClamped) does not.
    let keys = [bezier(0, 0.0), bezier(10, 0.1), bezier(20, 100.0)];
    let clamped = Track::from_keys(keys).unwrap();
    let mut auto = clamped.clone();
    for f in [0, 10, 20] {
        auto.set_handle_kinds(f, HandleKind::Auto).unwrap();
    }
    let below = |t: &Track<f32>| (0..100).any(|i| t.sample(i as f32 / 10.0).unwrap() < -1e-6);
    assert!(
        below(&auto),
        "auto handles should dip below the first key here"
    );
    assert!(!below(&clamped));
}

#[test]
fn extreme_key_has_zero_slope() {
    let track = Track::from_keys([bezier(0, 0.0), bezier(10, 5.0), bezier(24, 1.0)]).unwrap();
    let k = track.graph_key(1, 0).unwrap();
    assert_eq!(k.left.dv, 0.0);
    assert_eq!(k.right.dv, 0.0);
    let h = 1e-2;
    let slope_in = (track.sample(10.0).unwrap() - track.sample(10.0 - h).unwrap()) / h;
    let slope_out = (track.sample(10.0 + h).unwrap() - track.sample(10.0).unwrap()) / h;
    // The secants are 0.5 and -0.29; at the peak the curve is flat (to the finite difference's error).
    assert!(
        slope_in.abs() < 5e-3 && slope_out.abs() < 5e-3,
        "{slope_in} {slope_out}"
    );
    // The first and last keys are flat too.
    assert_eq!(track.graph_key(0, 0).unwrap().right.dv, 0.0);
    assert_eq!(track.graph_key(2, 0).unwrap().left.dv, 0.0);
}

#[test]
fn auto_handles_follow_edits() {
    let mut track = Track::from_keys([bezier(0, 0.0), bezier(12, 6.0), bezier(24, 12.0)]).unwrap();
    // Straight line: the middle key's handles lie on it (slope 0.5, a third of each segment).
    let k = track.graph_key(1, 0).unwrap();
    assert_eq!((k.left.dt, k.right.dt), (-4.0, 4.0));
    assert!((k.right.dv - 2.0).abs() < 1e-6);
    // Raising the last key makes the middle key an extreme: flat.
    track.set_value(24, 0.0).unwrap();
    assert_eq!(track.graph_key(1, 0).unwrap().right.dv, 0.0);
    // Inserting and removing re-derives the neighbours.
    track.insert(bezier(6, 1.0)).unwrap();
    assert_eq!(track.graph_key(2, 0).unwrap().left.dt, -2.0);
    track.remove(6).unwrap();
    assert_eq!(track.graph_key(1, 0).unwrap().left.dt, -4.0);
}

#[test]
fn vector_points_at_the_neighbour() {
    let mut track = Track::from_keys([bezier(0, 0.0), bezier(9, 6.0), bezier(18, 0.0)]).unwrap();
    track
        .set_handle_kind(9, 0, Side::Right, HandleKind::Vector)
        .unwrap();
    let k = track.graph_key(1, 0).unwrap();
    assert_eq!(k.right_point(), (12.0, 4.0));
    assert_eq!(k.right.kind, HandleKind::Vector);
    // Moving a vector handle makes it free; the other side is untouched.
    let left = k.left;
    track.move_handle(9, 0, Side::Right, 2.0, 1.0).unwrap();
    let k = track.graph_key(1, 0).unwrap();
    assert_eq!(k.right.kind, HandleKind::Free);
    assert_eq!((k.right.dt, k.right.dv), (2.0, 1.0));
    assert_eq!(
        (k.left.kind, k.left.dt, k.left.dv),
        (left.kind, left.dt, left.dv)
    );
}

#[test]
fn moving_an_auto_handle_aligns_both_sides() {
    let mut track = Track::from_keys([bezier(0, 0.0), bezier(9, 3.0), bezier(18, 6.0)]).unwrap();
    let before = track.graph_key(1, 0).unwrap();
    let left_len = before.left.length();
    track.move_handle(9, 0, Side::Right, 3.0, 4.0).unwrap();
    let k = track.graph_key(1, 0).unwrap();
    assert_eq!(k.right.kind, HandleKind::Aligned);
    assert_eq!(k.left.kind, HandleKind::Aligned);
    // The left side keeps its length and points the opposite way: (-3, -4) / 5 * len.
    assert!((k.left.length() - left_len).abs() < 1e-5);
    assert!((k.left.dt + 0.6 * left_len).abs() < 1e-5 && (k.left.dv + 0.8 * left_len).abs() < 1e-5);
    // Moving the left side now drags the right one round, keeping the right's length 5.
    track.move_handle(9, 0, Side::Left, -1.0, 0.0).unwrap();
    let k = track.graph_key(1, 0).unwrap();
    assert!(
        (k.right.dt - 5.0).abs() < 1e-5 && k.right.dv.abs() < 1e-5,
        "{k:?}"
    );
}

#[test]
fn free_handles_are_independent() {
    let mut track = Track::from_keys([bezier(0, 0.0), bezier(9, 3.0), bezier(18, 6.0)]).unwrap();
    track.set_handle_kinds(9, HandleKind::Free).unwrap();
    let left = track.graph_key(1, 0).unwrap().left;
    track.move_handle(9, 0, Side::Right, 1.0, -7.0).unwrap();
    let k = track.graph_key(1, 0).unwrap();
    assert_eq!((k.left.dt, k.left.dv), (left.dt, left.dv));
    assert_eq!((k.right.dt, k.right.dv), (1.0, -7.0));
}

#[test]
fn handles_that_would_run_time_backwards_are_clamped() {
    let mut track = Track::from_keys([bezier(0, 0.0), bezier(10, 10.0)]).unwrap();
    track.move_handle(0, 0, Side::Right, -5.0, 8.0).unwrap();
    track.move_handle(10, 0, Side::Left, 40.0, -3.0).unwrap();
    assert_eq!(track.graph_key(0, 0).unwrap().right.dt, 0.0);
    assert_eq!(track.graph_key(1, 0).unwrap().left.dt, 0.0);
    // Handles longer than the segment: scaled at sampling, time stays a function (finite, continuous).
    track.move_handle(0, 0, Side::Right, 9.0, 30.0).unwrap();
    track.move_handle(10, 0, Side::Left, -9.0, -30.0).unwrap();
    let mut prev = track.sample(0.0).unwrap();
    for i in 1..=1000 {
        let v = track.sample(i as f32 / 100.0).unwrap();
        assert!(
            v.is_finite() && (v - prev).abs() < 2.0,
            "{i}: {prev} -> {v}"
        );
        prev = v;
    }
}

#[test]
fn bad_handle_input_keeps_the_old_value() {
    let mut track = Track::from_keys([bezier(0, 0.0), bezier(10, 10.0)]).unwrap();
    track.move_handle(0, 0, Side::Right, 2.0, 1.0).unwrap();
    let before = track.graph_keys(0);
    for (dt, dv) in [
        (f32::NAN, 1.0),
        (1.0, f32::NAN),
        (f32::INFINITY, 0.0),
        (1.0, 1e30),
    ] {
        assert_eq!(
            track.move_handle(0, 0, Side::Right, dt, dv),
            Err(KeyframeError::NonFiniteHandle { frame: 0 })
        );
    }
    assert_eq!(track.graph_keys(0), before);
    assert_eq!(
        track.move_handle(0, 1, Side::Right, 1.0, 1.0),
        Err(KeyframeError::NoComponent {
            component: 1,
            count: 1
        })
    );
    assert_eq!(
        track.move_handle(3, 0, Side::Right, 1.0, 1.0),
        Err(KeyframeError::NoKeyAt { frame: 3 })
    );
    assert!(track.set_component(10, 0, f32::NAN).is_err());
    assert_eq!(track.graph_keys(0), before);
}

#[test]
fn a_single_key_and_short_segments_give_no_nan() {
    let mut one = Track::from_keys([bezier(5, 2.0)]).unwrap();
    one.move_handle(5, 0, Side::Right, 3.0, 1e6).unwrap();
    for f in [-1e9, 0.0, 5.0, 5.5, 1e9, f32::NAN] {
        assert_eq!(one.sample(f), Some(2.0));
    }
    let k = one.graph_key(0, 0).unwrap();
    assert!(k.left.dt.is_finite() && k.left.dv.is_finite());
    // One-frame segments with long handles.
    let mut t = Track::from_keys([bezier(0, 0.0), bezier(1, 1.0), bezier(2, -1.0)]).unwrap();
    t.move_handle(1, 0, Side::Left, -1e8, 1e8).unwrap();
    for i in 0..=200 {
        assert!(t.sample(i as f32 / 100.0).unwrap().is_finite());
    }
}

#[test]
fn playback_path_equals_sample_bit_for_bit() {
    let mut t = Track::from_keys([
        bezier(0, 0.0),
        Key::linear(7, 3.0),
        bezier(12, -2.0),
        bezier(30, 5.0),
        Key::new(40, 1.0, Timing::Step),
        bezier(41, 9.0),
        bezier(50, 0.0),
    ])
    .unwrap();
    t.move_handle(12, 0, Side::Right, 10.0, 20.0).unwrap();
    let reference = t.clone();
    for i in 0..600 {
        let f = i as f32 / 10.0 - 3.0;
        assert_eq!(
            t.sample_mut(f).map(f32::to_bits),
            reference.sample(f).map(f32::to_bits),
            "{f}"
        );
    }
}

#[test]
fn bezier_changes_the_motion_and_presets_do_not_use_handles() {
    let keys = [
        Key::linear(0, 0.0),
        Key::linear(10, 0.0),
        Key::linear(20, 10.0),
    ];
    let mut t = Track::from_keys(keys).unwrap();
    let linear = t.sample(5.0).unwrap();
    assert_eq!(linear, 0.0);
    // A free handle on a linear key changes nothing until the key leaves with Bezier.
    t.move_handle(0, 0, Side::Right, 3.0, 9.0).unwrap();
    assert_eq!(t.sample(5.0).unwrap(), 0.0);
    t.set_timing(0, Timing::Bezier).unwrap();
    assert!(t.sample(5.0).unwrap() > 1.0);
}

#[test]
fn fill_under_bezier_is_per_channel_and_clamped() {
    let mut t = Track::from_keys([
        Key::new(0, Srgba::new(0.2, 0.9, 0.0, 1.0), Timing::Bezier),
        Key::new(10, Srgba::new(0.8, 1.0, 0.0, 1.0), Timing::Bezier),
    ])
    .unwrap();
    t.move_handle(0, 1, Side::Right, 3.0, 2.0).unwrap();
    let c = t.sample(5.0).unwrap();
    assert_eq!(c.g, 1.0, "overshoot clamped");
    assert!(
        (c.r - 0.5).abs() < 1e-5,
        "flat auto handles, symmetric: {c:?}"
    );
}

#[test]
fn translation_follows_the_graph_only_on_a_linear_path() {
    let mut t = TranslationTrack::from_positions([
        (0, Vec2::ZERO, Timing::Bezier),
        (10, Vec2::new(10.0, 0.0), Timing::Bezier),
    ])
    .unwrap();
    assert!(t.graph_editable());
    t.move_handle(0, 1, Side::Right, 3.0, 6.0).unwrap();
    let p = t.sample(5.0).unwrap();
    assert!((p.x - 5.0).abs() < 1e-5 && p.y > 1.0, "{p}");
    let mut curved = t
        .clone()
        .with_path_kind(PathKind::CatmullRom(Default::default()))
        .unwrap();
    assert!(!curved.graph_editable());
    // Bezier on a path is linear in time along it.
    assert!(curved.sample_mut(5.0).unwrap().y.abs() < 1e-5);
    // The spatial handles are not graph components.
    assert_eq!(
        TrackSet::component_names(inbetween_curves::Channel::Translation),
        ["x", "y"]
    );
    let _ = PathKey::at(Vec2::ZERO);
}

#[test]
fn track_set_edits_by_channel() {
    use inbetween_curves::Channel;
    let mut set = TrackSet::default().with(crate::ScaleTrack(
        Track::from_keys([
            Key::new(0, Vec2::ONE, Timing::Bezier),
            Key::new(10, Vec2::splat(2.0), Timing::Bezier),
        ])
        .unwrap(),
    ));
    let before = set.sample_component(Channel::Scale, 1, 3.0).unwrap();
    let x_before = set.sample_component(Channel::Scale, 0, 3.0).unwrap();
    set.edit_graph(
        Channel::Scale,
        GraphEdit::MoveHandle {
            frame: 0,
            component: 1,
            side: Side::Right,
            dt: 3.0,
            dv: 3.0,
        },
    )
    .unwrap();
    assert!(set.sample_component(Channel::Scale, 1, 3.0).unwrap() > before);
    // The other component keeps its curve.
    assert_eq!(
        set.sample_component(Channel::Scale, 0, 3.0).unwrap(),
        x_before
    );
    let keys = set.graph_keys(Channel::Scale, 1);
    assert_eq!(keys[0].right_point(), (3.0, 4.0));
    assert!(
        set.edit_graph(
            Channel::Rotation,
            GraphEdit::SetTiming {
                frame: 0,
                timing: Timing::Step
            }
        )
        .is_err()
    );
    set.set_handle_kinds(Channel::Scale, &[0, 10], HandleKind::Vector);
    assert_eq!(
        set.graph_keys(Channel::Scale, 0)[0].right.kind,
        HandleKind::Vector
    );
    // Retiming (a dope-sheet move) keeps the stored handles.
    set.edit_graph(
        Channel::Scale,
        GraphEdit::MoveHandle {
            frame: 10,
            component: 0,
            side: Side::Left,
            dt: -2.0,
            dv: 0.5,
        },
    )
    .unwrap();
    set.shift(Channel::Scale, &[10], 5);
    let k = set.graph_keys(Channel::Scale, 0)[1];
    assert_eq!(
        (k.frame, k.left.kind, k.left.dt, k.left.dv),
        (15, HandleKind::Free, -2.0, 0.5)
    );
}

#[test]
fn handles_live_beside_the_keys_and_follow_them() {
    // No table while every key is automatic and no segment is Bezier.
    let mut t = Track::from_keys([
        Key::linear(0, 0.0f32),
        Key::linear(10, 1.0),
        Key::linear(20, 0.0),
    ])
    .unwrap();
    assert!(!t.has_handle_table());
    // Reading still gives the derived sides (the extreme key at 10 is flat).
    let mid = t.graph_key(1, 0).unwrap();
    assert_eq!(mid.right.kind, HandleKind::AutoClamped);
    assert!(mid.right.dt > 0.0 && mid.right.dv == 0.0);
    let plain = t.clone();
    // A Bezier timing allocates it; equality is by meaning, so an automatic table equals none.
    t.set_timing(0, Timing::Bezier).unwrap();
    assert!(t.has_handle_table());
    t.set_timing(0, Timing::Linear).unwrap();
    assert_eq!(t, plain);
    // A moved (now aligned) handle moves with its key: insert before it, move it, remove its neighbour.
    t.move_handle(10, 0, Side::Left, -3.0, 0.25).unwrap();
    let free = |t: &Track<f32>, frame: u32| {
        let i = t.keys().iter().position(|k| k.frame == frame).unwrap();
        t.graph_key(i, 0).unwrap().left
    };
    assert_eq!(free(&t, 10).kind, HandleKind::Aligned);
    t.insert(Key::linear(5, 0.5)).unwrap();
    assert_eq!((free(&t, 10).dt, free(&t, 10).dv), (-3.0, 0.25));
    t.move_key(10, 30).unwrap();
    assert_eq!((free(&t, 30).dt, free(&t, 30).dv), (-3.0, 0.25));
    assert_eq!(free(&t, 20).kind, HandleKind::AutoClamped);
    t.remove(5).unwrap();
    assert_eq!(free(&t, 30).kind, HandleKind::Aligned);
    // Re-keying a value keeps the key's handle kinds; moving onto a key replaces its handles.
    t.insert(Key::linear(30, 2.0)).unwrap();
    assert_eq!(free(&t, 30).kind, HandleKind::Aligned);
    t.move_key(20, 30).unwrap();
    assert_eq!(free(&t, 30).kind, HandleKind::AutoClamped);
}

#[test]
fn records_round_trip_the_handles() {
    let mut t = Track::from_keys([bezier(0, 0.0), bezier(12, 3.0)]).unwrap();
    t.move_handle(0, 0, Side::Right, 4.0, 2.0).unwrap();
    let text = ron::to_string(&t).unwrap();
    let back: Track<f32> = ron::from_str(&text).unwrap();
    assert_eq!(back, t);
    assert_eq!(back.sample(5.0), t.sample(5.0));
    let rebuilt = Track::from_records(t.records()).unwrap();
    assert_eq!(rebuilt.handles(0), t.handles(0));
    // Retiming through a track set keeps them too.
    let mut set = TrackSet::default().with(crate::RotationTrack(t.clone()));
    set.shift(inbetween_curves::Channel::Rotation, &[0, 12], 3);
    let k = set.graph_keys(inbetween_curves::Channel::Rotation, 0)[0];
    assert_eq!(
        (k.frame, k.right.kind, k.right.dt, k.right.dv),
        (3, HandleKind::Aligned, 4.0, 2.0)
    );
}
