use super::*;
use approx::assert_abs_diff_eq;
use bevy::time::TimeUpdateStrategy;
use bevy_math::curve::EaseFunction;
use core::f32::consts::{PI, TAU};
use core::time::Duration;
use inbetween_curves::Path2;

fn scalar(a: f32, b: f32, timing: Timing) -> Track<f32> {
    Track::from_keys([Key::new(0, a, timing), Key::linear(10, b)]).expect("finite keys")
}

fn s(track: &Track<f32>, f: f32) -> f32 {
    track.sample(f).expect("non-empty track")
}

// ---------------------------------------------------------------- sampling per interpolation kind

#[test]
fn step_holds_until_the_next_key() {
    let t = scalar(0.0, 10.0, Timing::Step);
    assert_eq!(s(&t, 0.0), 0.0);
    assert_eq!(s(&t, 5.0), 0.0);
    assert_eq!(s(&t, 9.99), 0.0);
    assert_eq!(s(&t, 10.0), 10.0);
}

#[test]
fn linear_is_proportional() {
    let t = scalar(0.0, 10.0, Timing::Linear);
    for f in 0..=10 {
        assert_abs_diff_eq!(s(&t, f as f32), f as f32, epsilon = 1e-5);
    }
    assert_abs_diff_eq!(s(&t, 2.5), 2.5, epsilon = 1e-6);
}

#[test]
fn sine_blend_is_sin_squared() {
    let t = scalar(0.0, 10.0, Timing::SineBlend);
    assert_abs_diff_eq!(s(&t, 5.0), 5.0, epsilon = 1e-5);
    let expected = 10.0 * (PI / 8.0).sin().powi(2);
    assert_abs_diff_eq!(s(&t, 2.5), expected, epsilon = 1e-5);
}

#[test]
fn cubic_is_smoothstep() {
    let t = scalar(0.0, 10.0, Timing::Cubic);
    // t = 0.25: 3 t^2 - 2 t^3 = 0.15625.
    assert_abs_diff_eq!(s(&t, 2.5), 1.5625, epsilon = 1e-5);
    assert_abs_diff_eq!(s(&t, 5.0), 5.0, epsilon = 1e-5);
}

#[test]
fn eases_follow_bevy_math() {
    let t = scalar(0.0, 10.0, Timing::Ease(EaseFunction::QuadraticIn));
    assert_abs_diff_eq!(s(&t, 5.0), 2.5, epsilon = 1e-5);
    let t = scalar(0.0, 10.0, Timing::Ease(EaseFunction::CubicOut));
    // 1 - (1 - 0.5)^3 = 0.875.
    assert_abs_diff_eq!(s(&t, 5.0), 8.75, epsilon = 1e-5);
    // Back overshoots below the first key: not clamped on scalar tracks.
    let t = scalar(0.0, 10.0, Timing::Ease(EaseFunction::BackIn));
    assert!(s(&t, 2.0) < 0.0);
}

#[test]
fn cubic_bezier_timing_matches_the_solver() {
    let c = CubicBezierTiming::EASE_IN_OUT;
    let t = scalar(0.0, 10.0, Timing::CubicBezier(c));
    assert_abs_diff_eq!(s(&t, 5.0), 5.0, epsilon = 1e-4); // symmetric curve
    for f in [1.0f32, 2.0, 3.0, 7.0] {
        assert_abs_diff_eq!(s(&t, f), 10.0 * c.apply(f / 10.0), epsilon = 1e-5);
    }
    assert!(s(&t, 2.0) < 2.0); // eases in
}

#[test]
fn keys_are_hit_exactly_and_held_outside() {
    let t = Track::from_keys([
        Key::new(5, 1.0f32, Timing::Ease(EaseFunction::ElasticOut)),
        Key::new(15, -3.0, Timing::CubicBezier(CubicBezierTiming::EASE)),
        Key::linear(40, 7.0),
    ])
    .expect("finite");
    assert_eq!(s(&t, 0.0), 1.0);
    assert_eq!(s(&t, 5.0), 1.0);
    assert_eq!(s(&t, 15.0), -3.0);
    assert_eq!(s(&t, 40.0), 7.0);
    assert_eq!(s(&t, 1e9), 7.0);
    assert_eq!(s(&t, f32::NAN), 1.0);
    assert_eq!(s(&t, f32::NEG_INFINITY), 1.0);
    assert_eq!(s(&t, f32::INFINITY), 7.0);
    assert_eq!(Track::<f32>::new().sample(3.0), None);
    let one = Track::from_keys([Key::linear(3, 2.0f32)]).expect("finite");
    assert_eq!(s(&one, 0.0), 2.0);
    assert_eq!(s(&one, 9.0), 2.0);
}

#[test]
fn each_segment_uses_the_leaving_keys_timing() {
    let t = Track::from_keys([
        Key::new(0, 0.0f32, Timing::Step),
        Key::new(10, 10.0, Timing::Linear),
        Key::linear(20, 20.0),
    ])
    .expect("finite");
    assert_eq!(s(&t, 5.0), 0.0);
    assert_abs_diff_eq!(s(&t, 15.0), 15.0, epsilon = 1e-5);
}

#[test]
fn rotation_turns_past_half_a_turn() {
    let t = RotationTrack(
        Track::from_keys([Key::linear(0, 0.0), Key::linear(8, TAU)]).expect("finite"),
    );
    assert_abs_diff_eq!(t.sample(4.0).expect("keys"), PI, epsilon = 1e-5);
    assert_abs_diff_eq!(t.sample(6.0).expect("keys"), 1.5 * PI, epsilon = 1e-5);
}

#[test]
fn vectors_vertices_and_colours() {
    let sc = ScaleTrack(
        Track::from_keys([
            Key::linear(0, Vec2::ONE),
            Key::linear(4, Vec2::new(3.0, 5.0)),
        ])
        .expect("finite"),
    );
    assert_eq!(sc.sample(2.0), Some(Vec2::new(2.0, 3.0)));

    let a = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
    let b = a.map(|v| v * 3.0);
    let vt =
        VerticesTrack(Track::from_keys([Key::linear(0, a), Key::linear(2, b)]).expect("finite"));
    assert_eq!(vt.sample(1.0), Some(a.map(|v| v * 2.0)));

    let red = Srgba::new(1.0, 0.0, 0.0, 1.0);
    let blue = Srgba::new(0.0, 0.0, 1.0, 0.5);
    let ft =
        FillTrack(Track::from_keys([Key::linear(0, red), Key::linear(10, blue)]).expect("finite"));
    assert_eq!(ft.sample(0.0), Some(red));
    assert_eq!(ft.sample(10.0), Some(blue));
    let mid = ft.sample(5.0).expect("keys");
    let expected = inbetween_curves::interpolate(&Timing::Linear, red, blue, 0.5);
    assert_eq!(mid, expected);
    // Oklab is not sRGB: the mix is not the channel average.
    assert!((mid.r - 0.5).abs() > 0.01);
    assert_abs_diff_eq!(mid.a, 0.75, epsilon = 1e-5);
}

/// The playback path (segment copy) and the search path agree bit for bit, in any order of frames.
#[test]
fn sample_mut_matches_sample() {
    let timings = [
        Timing::Step,
        Timing::Linear,
        Timing::SineBlend,
        Timing::Cubic,
        Timing::Ease(EaseFunction::BackInOut),
        Timing::CubicBezier(CubicBezierTiming::EASE_OUT),
        Timing::Bezier,
    ];
    let colours = Track::from_keys((0..12u32).map(|i| {
        let x = i as f32 / 11.0;
        Key::new(
            i * 3 + 2,
            Srgba::new(x, 1.0 - x, (x * 7.0).fract(), 1.0),
            timings[i as usize % 7],
        )
    }))
    .expect("finite");
    let scalars = Track::from_keys(
        (0..12u32).map(|i| Key::new(i * 3 + 2, (i as f32).sin(), timings[i as usize % 7])),
    )
    .expect("finite");
    let one = Track::from_keys([Key::linear(4, 1.5f32)]).expect("finite");
    let mut frames: Vec<f32> = (0..160).map(|i| i as f32 * 0.25).collect();
    frames.extend([
        f32::NAN,
        5.0,
        5.0,
        2.0,
        2.0,
        1.0,
        f32::INFINITY,
        35.0,
        36.0,
        f32::NEG_INFINITY,
        11.0,
        10.5,
    ]);
    frames.extend((0..160).rev().map(|i| i as f32 * 0.3));
    let (mut c, mut s_, mut o) = (colours.clone(), scalars.clone(), one.clone());
    for &f in &frames {
        assert_eq!(c.sample_mut(f), colours.sample(f), "colour at {f}");
        let (a, b) = (s_.sample_mut(f).expect("k"), scalars.sample(f).expect("k"));
        assert_eq!(a.to_bits(), b.to_bits(), "scalar at {f}");
        assert_eq!(o.sample_mut(f), one.sample(f));
    }
    // A key's own frame gives its stored value exactly, colours included.
    for k in colours.keys() {
        assert_eq!(colours.sample(k.frame as f32), Some(k.value));
    }
    // Edits drop the copy.
    c.set_value(5, Srgba::new(0.0, 0.0, 0.0, 1.0))
        .expect("key at 5");
    assert_eq!(c.sample_mut(6.0), c.sample(6.0));
}

// ---------------------------------------------------------------- translation paths and timing modes

fn path_keys() -> Vec<Key<PathKey>> {
    let p = [
        Vec2::ZERO,
        Vec2::new(10.0, 10.0),
        Vec2::new(20.0, 0.0),
        Vec2::new(30.0, 5.0),
    ];
    p.iter()
        .enumerate()
        .map(|(i, &pos)| {
            Key::new(
                i as u32 * 10,
                PathKey {
                    position: pos,
                    handle_in: Vec2::new(-3.0, 1.0),
                    handle_out: Vec2::new(3.0, -1.0),
                },
                if i == 1 {
                    Timing::Ease(EaseFunction::SineInOut)
                } else {
                    Timing::Linear
                },
            )
        })
        .collect()
}

#[test]
fn translation_follows_every_path_kind() {
    let kinds = [
        PathKind::Linear,
        PathKind::Bezier,
        PathKind::Hermite,
        PathKind::Cardinal { tension: 0.5 },
        PathKind::CatmullRom(CatmullRomParam::Uniform),
        PathKind::CatmullRom(CatmullRomParam::Centripetal),
        PathKind::CatmullRom(CatmullRomParam::Chordal),
    ];
    let keys = path_keys();
    let values: Vec<PathKey> = keys.iter().map(|k| k.value).collect();
    for kind in kinds {
        let track = TranslationTrack::from_track(Track::from_keys(keys.clone()).expect("finite"))
            .with_path_kind(kind)
            .expect("finite kind");
        let path = Path2::from_keys(kind, &values).expect("path");
        for k in &keys {
            let p = track.sample(k.frame as f32).expect("keys");
            assert_abs_diff_eq!(p.x, k.value.position.x, epsilon = 1e-4);
            assert_abs_diff_eq!(p.y, k.value.position.y, epsilon = 1e-4);
        }
        for f in [3.0f32, 12.5, 17.0, 26.0] {
            let i = (f / 10.0) as usize;
            let t = (f - i as f32 * 10.0) / 10.0;
            let want = path.eval(i, keys[i].timing.apply(t));
            let got = track.sample(f).expect("keys");
            assert_abs_diff_eq!(got.x, want.x, epsilon = 1e-4);
            assert_abs_diff_eq!(got.y, want.y, epsilon = 1e-4);
        }
    }
    // The curved kinds really differ from the line.
    let lin = TranslationTrack::from_track(Track::from_keys(keys.clone()).expect("finite"));
    let cr = lin
        .clone()
        .with_path_kind(PathKind::CatmullRom(CatmullRomParam::Uniform))
        .expect("finite");
    assert!((lin.sample(5.0).expect("k") - cr.sample(5.0).expect("k")).length() > 0.1);
}

#[test]
fn constant_speed_ignores_inner_key_times() {
    // Straight line, keys unevenly spaced in time: x = 1 at frame 5 by key times, x = 5 at constant speed.
    let track = TranslationTrack::from_positions([
        (0, Vec2::ZERO, Timing::Linear),
        (5, Vec2::new(1.0, 0.0), Timing::Linear),
        (10, Vec2::new(10.0, 0.0), Timing::Linear),
    ])
    .expect("finite");
    assert_abs_diff_eq!(track.sample(5.0).expect("k").x, 1.0, epsilon = 1e-5);
    let mut even = track.with_timing_mode(TranslationTiming::ConstantSpeed);
    for f in 0..=10 {
        assert_abs_diff_eq!(
            even.sample(f as f32).expect("k").x,
            f as f32,
            epsilon = 1e-3
        );
    }
    // Editing drops the cached table: a new last key makes the path longer.
    even.insert_position(20, Vec2::new(30.0, 0.0), Timing::Linear)
        .expect("finite");
    assert_abs_diff_eq!(even.sample(10.0).expect("k").x, 15.0, epsilon = 1e-3);
    assert_abs_diff_eq!(even.path_length().expect("k"), 30.0, epsilon = 1e-4);
    assert!(even.heap_bytes() > even.keys().heap_bytes());
}

#[test]
fn speed_graph_drives_distance() {
    let profile = SpeedProfile::new(vec![
        SpeedKey {
            time: 0.0,
            speed: 1.0,
        },
        SpeedKey {
            time: 4.0,
            speed: 1.0,
        },
        SpeedKey {
            time: 8.0,
            speed: 3.0,
        },
    ])
    .expect("valid profile");
    let track = TranslationTrack::from_positions([
        (0, Vec2::ZERO, Timing::Linear),
        (30, Vec2::new(0.0, 20.0), Timing::Linear),
    ])
    .expect("finite")
    .with_timing_mode(TranslationTiming::SpeedGraph(profile));
    assert_abs_diff_eq!(track.sample(2.0).expect("k").y, 2.0, epsilon = 1e-3);
    // 4 at frame 4, then speed 1 -> 3 over 4 frames: + 8.
    assert_abs_diff_eq!(track.sample(8.0).expect("k").y, 12.0, epsilon = 1e-3);
    // Clamped at the end of the path.
    assert_abs_diff_eq!(track.sample(100.0).expect("k").y, 20.0, epsilon = 1e-3);
}

#[test]
fn bad_path_kind_is_an_error() {
    let mut t = TranslationTrack::new();
    assert_eq!(
        t.set_path_kind(PathKind::Cardinal { tension: f32::NAN }),
        Err(KeyframeError::NonFinitePathKind)
    );
    assert_eq!(t.path_kind(), PathKind::Linear);
    assert_eq!(t.sample(0.0), None);
}

// ---------------------------------------------------------------- editing

#[test]
fn duplicates_merge_and_edits_report_what_they_replaced() {
    let mut t = Track::from_keys([
        Key::linear(10, 1.0f32),
        Key::linear(0, 0.0),
        Key::linear(10, 2.0),
    ])
    .expect("finite");
    assert_eq!(
        t.keys().iter().map(|k| k.frame).collect::<Vec<_>>(),
        [0, 10]
    );
    assert_eq!(t.get(10).map(|k| k.value), Some(2.0)); // later one wins
    let old = t.insert(Key::new(10, 5.0, Timing::Step)).expect("finite");
    assert_eq!(old, Some(Key::linear(10, 2.0)));
    assert_eq!(t.len(), 2);
    assert_eq!(t.insert(Key::linear(5, 3.0)), Ok(None));
    assert_eq!(
        t.keys().iter().map(|k| k.frame).collect::<Vec<_>>(),
        [0, 5, 10]
    );

    // Move onto an occupied frame: the moved key wins, the replaced one comes back.
    assert_eq!(t.move_key(5, 10), Ok(Some(Key::new(10, 5.0, Timing::Step))));
    assert_eq!(t.get(10), Some(&Key::linear(10, 3.0)));
    assert_eq!(t.len(), 2);
    assert_eq!(t.move_key(10, 20), Ok(None));
    assert_eq!(t.move_key(20, 20), Ok(None));
    assert_eq!(t.move_key(7, 8), Err(KeyframeError::NoKeyAt { frame: 7 }));
    assert_eq!(t.remove(7), Err(KeyframeError::NoKeyAt { frame: 7 }));
    assert_eq!(t.remove(20), Ok(Key::linear(20, 3.0)));
    assert_eq!(t.set_timing(0, Timing::Cubic), Ok(Timing::Linear));
    assert_eq!(
        t.set_timing(1, Timing::Cubic),
        Err(KeyframeError::NoKeyAt { frame: 1 })
    );
    assert_eq!(t.set_value(0, 4.0), Ok(0.0));
    assert_eq!(t.keys(), &[Key::new(0, 4.0, Timing::Cubic)]);
}

#[test]
fn non_finite_input_is_refused_and_leaves_the_track_alone() {
    let mut t = Track::from_keys([Key::linear(0, 1.0f32)]).expect("finite");
    let before = t.clone();
    for v in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(
            t.insert(Key::linear(3, v)),
            Err(KeyframeError::NonFiniteValue { frame: 3 })
        );
        assert_eq!(
            t.set_value(0, v),
            Err(KeyframeError::NonFiniteValue { frame: 0 })
        );
    }
    let bad_timings = [
        Timing::CubicBezier(CubicBezierTiming::new(f32::NAN, 0.0, 1.0, 1.0)),
        Timing::CubicBezier(CubicBezierTiming::new(0.2, f32::INFINITY, 1.0, 1.0)),
        Timing::Ease(EaseFunction::Elastic(f32::NAN)),
    ];
    for timing in bad_timings {
        assert_eq!(
            t.insert(Key::new(3, 1.0, timing)),
            Err(KeyframeError::NonFiniteTiming { frame: 3 })
        );
        assert_eq!(
            t.set_timing(0, timing),
            Err(KeyframeError::NonFiniteTiming { frame: 0 })
        );
    }
    assert_eq!(t, before);
    assert!(Track::from_keys([Key::linear(0, Vec2::new(0.0, f32::NAN))]).is_err());
    assert!(
        Track::from_keys([Key::linear(
            0,
            [Vec2::ZERO, Vec2::ZERO, Vec2::INFINITY, Vec2::ZERO]
        )])
        .is_err()
    );
    assert!(Track::from_keys([Key::linear(0, Srgba::new(0.0, 0.0, 0.0, f32::NAN))]).is_err());
    let mut tr = TranslationTrack::new();
    assert!(tr.insert_position(0, Vec2::NAN, Timing::Linear).is_err());
    let bad_handle = PathKey {
        position: Vec2::ZERO,
        handle_in: Vec2::new(f32::NAN, 0.0),
        handle_out: Vec2::ZERO,
    };
    assert!(tr.insert(Key::linear(0, bad_handle)).is_err());
    assert!(tr.keys().is_empty());
}

#[test]
fn previous_and_next_keys() {
    let t = Track::from_keys([
        Key::linear(2, 0.0f32),
        Key::linear(8, 1.0),
        Key::linear(9, 1.0),
    ])
    .expect("finite");
    assert_eq!(t.prev_key(8).map(|k| k.frame), Some(2));
    assert_eq!(t.prev_key(2), None);
    assert_eq!(t.next_key(8).map(|k| k.frame), Some(9));
    assert_eq!(t.next_key(0).map(|k| k.frame), Some(2));
    assert_eq!(t.next_key(9), None);
    assert_eq!(t.frame_span(), Some((2, 9)));
}

#[test]
fn tracks_round_trip_through_ron() {
    let rot = RotationTrack(
        Track::from_keys([
            Key::new(0, 0.0, Timing::CubicBezier(CubicBezierTiming::EASE)),
            Key::new(12, TAU, Timing::Ease(EaseFunction::BounceOut)),
            Key::linear(20, 1.0),
        ])
        .expect("finite"),
    );
    let text = ron::to_string(&rot).expect("serialise");
    let back: RotationTrack = ron::from_str(&text).expect("deserialise");
    assert_eq!(back, rot);

    let tr = TranslationTrack::from_track(Track::from_keys(path_keys()).expect("finite"))
        .with_path_kind(PathKind::Cardinal { tension: 0.25 })
        .expect("finite")
        .with_timing_mode(TranslationTiming::SpeedGraph(
            SpeedProfile::new(vec![SpeedKey {
                time: 0.0,
                speed: 2.0,
            }])
            .expect("valid"),
        ));
    let _ = tr.sample(5.0); // builds the cache, which must not be serialised or compared
    let text = ron::to_string(&tr).expect("serialise");
    let back: TranslationTrack = ron::from_str(&text).expect("deserialise");
    assert_eq!(back, tr);
    assert_eq!(back.sample(5.0), tr.sample(5.0));

    // Unsorted input is sorted, a duplicate frame merges, NaN is refused.
    let t: Track<f32> = ron::from_str(
        "[(frame: 5, value: 1.0, timing: Linear), (frame: 1, value: 0.0), (frame: 5, value: 2.0, timing: Step)]",
    )
    .expect("valid");
    assert_eq!(
        t.keys(),
        &[Key::linear(1, 0.0), Key::new(5, 2.0, Timing::Step)]
    );
    assert!(ron::from_str::<Track<f32>>("[(frame: 1, value: NaN)]").is_err());
    assert!(ron::from_str::<TranslationTrack>("(keys: [], path: Cardinal(tension: inf))").is_err());

    let clock =
        KeyframeClock::new(30, FrameRange { start: 2, end: 90 }, LoopMode::PingPong).expect("fps");
    let back: KeyframeClock = ron::from_str(&ron::to_string(&clock).expect("ser")).expect("de");
    assert_eq!(back, clock);
    assert!(
        ron::from_str::<KeyframeClock>(
            "(fps: 0, time: 0.0, playing: false, loop_mode: Loop, range: (start: 0, end: 1))"
        )
        .is_err()
    );
}

#[test]
fn key_sizes_are_small() {
    use core::mem::size_of;
    // Timing is 24 bytes (EaseFunction::Steps holds a usize); keys are frame + value + timing, 8-aligned.
    // Graph handles are the track's, beside the keys (one pointer, null until a key needs them).
    assert!(size_of::<Timing>() <= 24, "{}", size_of::<Timing>());
    assert!(size_of::<Key<f32>>() <= 32, "{}", size_of::<Key<f32>>());
    assert!(size_of::<Key<Vec2>>() <= 40, "{}", size_of::<Key<Vec2>>());
    assert!(
        size_of::<Key<PathKey>>() <= 56,
        "{}",
        size_of::<Key<PathKey>>()
    );
    // Components stay small: sampling streams through them every frame.
    // (The playback copy keeps its key index and two timing shapes in one word, not the 24-byte
    // `Timing`.)
    let sizes = (
        size_of::<TranslationTrack>(),
        size_of::<RotationTrack>(),
        size_of::<ScaleTrack>(),
    );
    assert!(
        sizes.0 <= 112 && sizes.1 <= 48 && sizes.2 <= 56,
        "{sizes:?}"
    );
    let t = Track::from_keys((0..30).map(|i| Key::linear(i, i as f32))).expect("finite");
    assert!(!t.has_handle_table());
    assert_eq!(t.heap_bytes(), 30 * size_of::<Key<f32>>());
}

// ---------------------------------------------------------------- clock

#[test]
fn fps_is_validated() {
    let mut c = KeyframeClock::default();
    assert!(matches!(
        c.set_fps(0),
        Err(KeyframeError::InvalidFps { .. })
    ));
    assert!(c.set_fps(241).is_err());
    assert!(KeyframeClock::new(0, FrameRange { start: 0, end: 1 }, LoopMode::Loop).is_err());
    for bad in [0.0, -1.0, -24.0, f64::NAN, f64::INFINITY, 2.5, 241.0] {
        assert!(fps_from_f64(bad).is_err(), "{bad}");
    }
    assert_eq!(fps_from_f64(24.0), Ok(24));
    assert_eq!(fps_from_f64(240.0), Ok(240));
    assert_eq!(fps_from_f64(1.0), Ok(1));
    assert_eq!(c.fps(), 24);
    c.seek_frame(12);
    c.set_fps(48).expect("valid");
    assert_eq!(c.frame(), 12); // the playhead stays on its frame
}

#[test]
fn times_and_ranges_are_validated() {
    let mut c = KeyframeClock::default();
    for bad in [f64::NAN, -1.0, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(c.seek_time(bad).is_err());
        assert!(c.seek_frame_f64(bad).is_err());
        c.advance(bad); // ignored, no panic
    }
    assert_eq!(c.time(), 0.0);
    assert_eq!(
        c.set_range(5, 2),
        Err(KeyframeError::InvalidRange { start: 5, end: 2 })
    );
    c.set_range(10, 20).expect("valid");
    assert_eq!(c.frame(), 10); // clamped into the range
    c.seek_frame(100);
    assert_eq!(c.frame(), 20);
    c.step(-3);
    assert_eq!(c.frame(), 17);
    c.step(-100);
    assert_eq!(c.frame(), 10);
    c.step(i64::MAX);
    assert_eq!(c.frame(), 20);
}

#[test]
fn loop_wraps_after_the_last_frame_and_skips_ahead() {
    let mut c =
        KeyframeClock::new(10, FrameRange::new(0, 9).expect("range"), LoopMode::Loop).expect("fps");
    c.play();
    c.advance(0.95);
    assert_eq!(c.frame(), 9);
    c.advance(0.1);
    assert_eq!(c.frame(), 0);
    // A slow frame skips ahead (4.3 s later = 43 frames = 4 loops + 3 frames).
    c.seek_frame(0);
    c.advance(4.3);
    assert_eq!(c.frame(), 3);
    assert!(c.is_playing());
}

#[test]
fn once_stops_on_the_last_frame() {
    let mut c = KeyframeClock::new(24, FrameRange::new(0, 24).expect("range"), LoopMode::Once)
        .expect("fps");
    c.play();
    c.advance(0.5);
    assert_eq!(c.frame(), 12);
    c.advance(10.0);
    assert_eq!(c.frame(), 24);
    assert!(!c.is_playing());
    c.play(); // restarts
    assert_eq!(c.frame(), 0);
    c.pause();
    c.advance(1.0);
    assert_eq!(c.frame(), 0);
}

#[test]
fn ping_pong_bounces() {
    let mut c = KeyframeClock::new(
        10,
        FrameRange::new(0, 10).expect("range"),
        LoopMode::PingPong,
    )
    .expect("fps");
    c.play();
    c.advance(0.7);
    assert_eq!(c.frame(), 7);
    c.advance(0.5); // 1.2 s: bounced at 1.0, back to 0.8
    assert_eq!(c.frame(), 8);
    assert!(c.is_reversed());
    c.advance(0.9); // 2.1 s: bounced at 2.0, forwards to 0.1
    assert_eq!(c.frame(), 1);
    assert!(!c.is_reversed());
    c.advance(1e9);
    assert!(c.time().is_finite() && c.frame() <= 10);
}

/// The same frame samples the same values whether reached by scrubbing, playing or looping (bitwise).
#[test]
fn sampling_depends_only_on_the_frame() {
    let keys: Vec<Key<f32>> = (0..30)
        .map(|i| {
            let timing = match i % 5 {
                0 => Timing::Linear,
                1 => Timing::Ease(EaseFunction::ElasticInOut),
                2 => Timing::CubicBezier(CubicBezierTiming::EASE),
                3 => Timing::SineBlend,
                _ => Timing::Step,
            };
            Key::new(i * 4, (i as f32 * 0.7).sin() * 10.0, timing)
        })
        .collect();
    let reference = Track::from_keys(keys.clone()).expect("finite");
    let curved = TranslationTrack::from_track(
        Track::from_keys(keys.iter().map(|k| {
            Key::new(
                k.frame,
                PathKey::at(Vec2::new(k.frame as f32, k.value)),
                k.timing,
            )
        }))
        .expect("finite"),
    )
    .with_path_kind(PathKind::CatmullRom(CatmullRomParam::Centripetal))
    .expect("finite");
    // Fresh tracks (cold cursor) give the expected value for each frame.
    let fresh = |f: f32| {
        (
            Track::from_keys(keys.clone()).expect("finite").sample(f),
            curved.clone().sample(f),
        )
    };

    let mut clock = KeyframeClock::new(24, FrameRange::new(0, 119).expect("range"), LoopMode::Loop)
        .expect("fps");
    // Playback uses the cached-segment path (`sample_mut`), scrubbing below the binary search.
    let mut playing_track = reference.clone();
    let mut playing_curve = curved.clone();
    clock.play();
    // Play with irregular deltas through three loops.
    let deltas = [0.016, 0.033, 0.008, 0.25, 0.041, 1.3];
    for i in 0..400 {
        clock.advance(deltas[i % deltas.len()]);
        let f = clock.sample_frame(false);
        let played = (playing_track.sample_mut(f), playing_curve.sample_mut(f));
        assert_eq!(played, fresh(f), "frame {f}");
    }
    // Scrub in a jumpy order on a warm track.
    let scrub = reference.clone();
    for f in [117u32, 3, 64, 64, 2, 119, 0, 45, 46, 44, 90] {
        clock.seek_frame(f);
        let sf = clock.sample_frame(false);
        assert_eq!(sf, f as f32);
        assert_eq!(scrub.sample(sf), fresh(f as f32).0);
        assert_eq!(curved.sample(sf), fresh(f as f32).1);
    }
    // Reaching frame 7 by looping around lands on the same frame as seeking to it.
    clock.seek_frame(119);
    clock.advance(8.0 / 24.0);
    let looped = clock.sample_frame(false);
    clock.seek_frame(7);
    assert_eq!(looped, clock.sample_frame(false));
}

// ---------------------------------------------------------------- plugin

fn app(fps: u32) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        bevy::transform::TransformPlugin,
        KeyframePlugin,
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / fps as f64,
    )))
    .insert_resource(
        KeyframeClock::new(
            fps,
            FrameRange::new(0, 1000).expect("range"),
            LoopMode::Loop,
        )
        .expect("fps"),
    );
    app.world_mut().resource_mut::<KeyframeClock>().play();
    app
}

fn slide() -> TranslationTrack {
    TranslationTrack::from_positions([
        (0, Vec2::ZERO, Timing::Linear),
        (100, Vec2::new(100.0, -50.0), Timing::Linear),
    ])
    .expect("finite")
}

#[test]
fn plugin_plays_tracks_into_transforms() {
    let mut app = app(24);
    let e = app
        .world_mut()
        .spawn((
            Transform::from_xyz(0.0, 0.0, 3.0),
            slide(),
            RotationTrack(
                Track::from_keys([Key::linear(0, 0.0), Key::linear(100, TAU)]).expect("finite"),
            ),
            ScaleTrack(
                Track::from_keys([
                    Key::linear(0, Vec2::ONE),
                    Key::linear(100, Vec2::splat(2.0)),
                ])
                .expect("finite"),
            ),
        ))
        .id();
    for _ in 0..30 {
        app.update();
        let frame = app.world().resource::<KeyframeClock>().frame() as f32;
        let t = app.world().get::<Transform>(e).expect("entity");
        assert_abs_diff_eq!(t.translation.x, frame, epsilon = 1e-4);
        assert_abs_diff_eq!(t.translation.y, -frame / 2.0, epsilon = 1e-4);
        assert_eq!(t.translation.z, 3.0); // the layer is kept
        assert_abs_diff_eq!(t.scale.x, 1.0 + frame / 100.0, epsilon = 1e-5);
        assert_eq!(t.scale.z, 1.0);
        let (axis, angle) = t.rotation.to_axis_angle();
        if frame > 0.0 {
            assert_abs_diff_eq!(axis.z, 1.0, epsilon = 1e-4);
            assert_abs_diff_eq!(angle, frame / 100.0 * TAU, epsilon = 1e-3);
        }
    }
    // Real time advances one frame per update at 24 fps.
    let frame = app.world().resource::<KeyframeClock>().frame();
    assert!((28..=30).contains(&frame), "{frame}");
}

#[test]
fn children_compose_through_the_hierarchy() {
    let mut app = app(24);
    let parent = app.world_mut().spawn((Transform::default(), slide())).id();
    let child = app
        .world_mut()
        .spawn((
            Transform::default(),
            ChildOf(parent),
            TranslationTrack::from_positions([
                (0, Vec2::new(0.0, 10.0), Timing::Linear),
                (100, Vec2::new(0.0, 110.0), Timing::Linear),
            ])
            .expect("finite"),
        ))
        .id();
    for _ in 0..10 {
        app.update();
    }
    let frame = app.world().resource::<KeyframeClock>().frame() as f32;
    assert!(frame > 0.0);
    let g = app
        .world()
        .get::<GlobalTransform>(child)
        .expect("child")
        .translation();
    assert_abs_diff_eq!(g.x, frame, epsilon = 1e-3);
    assert_abs_diff_eq!(g.y, -frame / 2.0 + 10.0 + frame, epsilon = 1e-3);
}

#[test]
fn paused_edits_stay_until_the_playhead_moves() {
    let mut app = app(24);
    let e = app.world_mut().spawn((Transform::default(), slide())).id();
    app.world_mut().resource_mut::<KeyframeClock>().pause();
    app.world_mut()
        .resource_mut::<KeyframeClock>()
        .seek_frame(40);
    app.update();
    assert_eq!(
        app.world().get::<Transform>(e).expect("e").translation.x,
        40.0
    );
    // A hand edit while paused is not overwritten...
    app.world_mut()
        .get_mut::<Transform>(e)
        .expect("e")
        .translation
        .x = -7.0;
    app.update();
    app.update();
    assert_eq!(
        app.world().get::<Transform>(e).expect("e").translation.x,
        -7.0
    );
    assert_eq!(app.world().resource::<KeyframeClock>().frame(), 40);
    // ...until the playhead moves, a resample is asked for, or the track changes.
    app.world_mut()
        .resource_mut::<KeyframeClock>()
        .request_resample();
    app.update();
    assert_eq!(
        app.world().get::<Transform>(e).expect("e").translation.x,
        40.0
    );
    app.world_mut().resource_mut::<KeyframeClock>().step(1);
    app.update();
    assert_eq!(
        app.world().get::<Transform>(e).expect("e").translation.x,
        41.0
    );
    app.world_mut()
        .get_mut::<TranslationTrack>(e)
        .expect("e")
        .insert_position(41, Vec2::new(5.0, 5.0), Timing::Linear)
        .expect("finite");
    app.update();
    assert_eq!(
        app.world().get::<Transform>(e).expect("e").translation.x,
        5.0
    );
}

#[test]
fn the_editor_can_drive_the_clock() {
    let mut app = app(24);
    app.world_mut()
        .resource_mut::<KeyframeSettings>()
        .auto_advance = false;
    let e = app.world_mut().spawn((Transform::default(), slide())).id();
    for _ in 0..5 {
        app.update();
    }
    assert_eq!(app.world().resource::<KeyframeClock>().frame(), 0);
    app.world_mut()
        .resource_mut::<KeyframeClock>()
        .seek_frame(12);
    app.update();
    assert_eq!(
        app.world().get::<Transform>(e).expect("e").translation.x,
        12.0
    );
    // Subframe sampling shows the in-between of a fractional playhead.
    app.world_mut().resource_mut::<KeyframeSettings>().subframe = true;
    app.world_mut()
        .resource_mut::<KeyframeClock>()
        .seek_frame_f64(12.5)
        .expect("finite");
    app.update();
    assert_abs_diff_eq!(
        app.world().get::<Transform>(e).expect("e").translation.x,
        12.5,
        epsilon = 1e-4
    );
}

#[cfg(feature = "shapes")]
#[test]
fn shapes_get_vertices_and_fill() {
    use inbetween_shapes::{Fill, Shape};
    let mut app = app(24);
    app.world_mut()
        .resource_mut::<KeyframeSettings>()
        .auto_advance = false;
    let Shape::Quad { vertices: a } = Shape::rectangle(Vec2::splat(10.0)) else {
        unreachable!("rectangle is a quad")
    };
    let b = a.map(|v| v * 2.0);
    let e = app
        .world_mut()
        .spawn((
            Shape::rectangle(Vec2::splat(10.0)),
            VerticesTrack(
                Track::from_keys([Key::linear(0, a), Key::linear(10, b)]).expect("finite"),
            ),
            FillTrack(
                Track::from_keys([
                    Key::linear(0, Srgba::new(1.0, 0.0, 0.0, 1.0)),
                    Key::linear(10, Srgba::new(0.0, 0.0, 1.0, 1.0)),
                ])
                .expect("finite"),
            ),
        ))
        .id();
    let ellipse = app
        .world_mut()
        .spawn((
            Shape::ellipse(Vec2::splat(4.0)),
            VerticesTrack(Track::from_keys([Key::linear(0, a)]).expect("finite")),
        ))
        .id();
    app.world_mut()
        .resource_mut::<KeyframeClock>()
        .seek_frame(5);
    app.update();
    assert_eq!(
        app.world().get::<Shape>(e),
        Some(&Shape::Quad {
            vertices: a.map(|v| v * 1.5)
        })
    );
    let fill = app.world().get::<Fill>(e).expect("fill").0.to_srgba();
    let want = inbetween_curves::interpolate(
        &Timing::Linear,
        Srgba::new(1.0, 0.0, 0.0, 1.0),
        Srgba::new(0.0, 0.0, 1.0, 1.0),
        0.5,
    );
    assert_abs_diff_eq!(fill.red, want.r, epsilon = 1e-5);
    assert_abs_diff_eq!(fill.blue, want.b, epsilon = 1e-5);
    assert_eq!(
        app.world().get::<Shape>(ellipse),
        Some(&Shape::ellipse(Vec2::splat(4.0)))
    );
}

#[test]
fn every_built_in_channel_submits_itself_without_a_clash() {
    assert_eq!(
        inbetween_curves::channel::clashing_submissions(),
        Vec::<Channel>::new()
    );
    let here = [
        Channel::Translation,
        Channel::Rotation,
        Channel::Scale,
        Channel::Vertices,
        Channel::Fill,
        OpacitySpec::CHANNEL,
        ImageSpec::CHANNEL,
        DrawOrderSpec::CHANNEL,
    ];
    // The format's registry knows each (it is read before any app exists), and so do the entries.
    for channel in here {
        assert!(
            inbetween_curves::channel::info(channel).is_some(),
            "{channel}"
        );
    }
    let entries: Vec<Channel> = registry::entries().iter().map(|e| e.info.channel).collect();
    for channel in here {
        assert!(entries.contains(&channel), "{channel} has no entry");
    }
}
