//! Motion along a translation path, as the editor edits it: the path kind, the timing mode, a
//! key's position and handles with its continuity, and the speed graph's keys. Pure functions over
//! `inbetween_keyframes::TranslationTrack` values (no ECS), each returning the new track or the
//! reason the input was refused (shown in the status bar); the canvas, the inspector and the
//! speed panel turn the new track into one `EditorCommand::SetTracks`.

use bevy::math::Vec2;
use inbetween_curves::{ConstantSpeed, Continuity, Path2};
use inbetween_keyframes::{
    ARC_LENGTH_ACCURACY, PathKey, PathKind, SpeedKey, SpeedProfile, TranslationTiming,
    TranslationTrack,
};

/// Tensions a cardinal path accepts: `c` in `M_i = (1 - c)(P_{i+1} - P_{i-1}) / 2`; 0 is
/// Catmull-Rom, 1 stops at every key, below 0 overshoots and past -1 loops.
pub const TENSION_RANGE: std::ops::RangeInclusive<f32> = -1.0..=1.0;

/// Largest speed (world units per frame) the speed graph accepts.
pub const MAX_SPEED: f32 = 1.0e5;

/// Which handle of a key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HandleSide {
    /// The incoming handle.
    In,
    /// The outgoing handle.
    Out,
}

/// True for the path kinds that read the keys' handles.
pub fn uses_handles(kind: PathKind) -> bool {
    matches!(kind, PathKind::Bezier | PathKind::Hermite)
}

/// Where a handle is drawn, as an offset from its key: a Bezier handle is the control point
/// itself; a Hermite tangent `M` is drawn at `M / 3`, the Bezier control point of the same curve
/// (`P0 + M0 / 3`, see `inbetween_curves::path`), so both kinds look and drag alike.
pub fn handle_display(kind: PathKind, handle: Vec2) -> Vec2 {
    match kind {
        PathKind::Hermite => handle / 3.0,
        _ => handle,
    }
}

/// The stored handle for a handle drawn at `offset` from its key (inverse of [`handle_display`]).
pub fn handle_stored(kind: PathKind, offset: Vec2) -> Vec2 {
    match kind {
        PathKind::Hermite => offset * 3.0,
        _ => offset,
    }
}

/// Catmull-Rom tangents `M_i = (P_{i+1} - P_{i-1}) / 2`, one-sided at the ends
/// (`P_1 - P_0`, `P_n - P_{n-1}`), zero for a single key (Catmull and Rom 1974).
fn catmull_rom_tangents(points: &[Vec2]) -> Vec<Vec2> {
    let n = points.len();
    (0..n)
        .map(|i| match (i.checked_sub(1), points.get(i + 1)) {
            _ if n < 2 => Vec2::ZERO,
            (Some(a), Some(b)) => (*b - points[a]) * 0.5,
            (None, Some(b)) => *b - points[i],
            (Some(a), None) => points[i] - points[a],
            (None, None) => Vec2::ZERO,
        })
        .collect()
}

fn with_keys(track: &TranslationTrack, values: &[PathKey]) -> TranslationTrack {
    let mut out = track.clone();
    for (k, v) in track.keys().keys().iter().zip(values) {
        // Same frame, finite values: cannot fail.
        let _ = out.set_value(k.frame, *v);
    }
    out
}

/// The track with another path kind. Switching to Bezier or Hermite when every handle is zero
/// gives the keys Catmull-Rom handles (mirrored), so the path stays smooth and has handles to
/// drag. Refused: a non-finite tension, or one outside [`TENSION_RANGE`].
pub fn set_path_kind(track: &TranslationTrack, kind: PathKind) -> Result<TranslationTrack, String> {
    if let PathKind::Cardinal { tension } = kind
        && !(tension.is_finite() && TENSION_RANGE.contains(&tension))
    {
        return Err(format!(
            "refused tension {tension}: a tension is {} to {}",
            TENSION_RANGE.start(),
            TENSION_RANGE.end()
        ));
    }
    let mut out = track.clone();
    out.set_path_kind(kind).map_err(|e| e.to_string())?;
    let keys: Vec<PathKey> = track.keys().keys().iter().map(|k| k.value).collect();
    let no_handles = keys
        .iter()
        .all(|k| k.handle_in == Vec2::ZERO && k.handle_out == Vec2::ZERO);
    if uses_handles(kind) && no_handles && keys.len() > 1 {
        let points: Vec<Vec2> = keys.iter().map(|k| k.position).collect();
        let filled: Vec<PathKey> = keys
            .iter()
            .zip(catmull_rom_tangents(&points))
            .map(|(k, m)| {
                let out = handle_stored(kind, m / 3.0);
                PathKey {
                    handle_in: -out,
                    handle_out: out,
                    ..*k
                }
            })
            .collect();
        out = with_keys(&out, &filled);
        // Smooth handles, tied as mirrored.
        for k in track.keys().keys() {
            let _ = out.set_continuity(k.frame, Continuity::Mirrored);
        }
    }
    Ok(out)
}

/// The timing modes the inspector offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingKind {
    /// Each key at its frame.
    ByKeyTimes,
    /// Constant speed from the first key's frame to the last's.
    ConstantSpeed,
    /// A speed-time graph.
    SpeedGraph,
}

impl TimingKind {
    /// Every kind, in menu order, with its label.
    pub const ALL: [(TimingKind, &'static str); 3] = [
        (TimingKind::ByKeyTimes, "By key times"),
        (TimingKind::ConstantSpeed, "Constant speed"),
        (TimingKind::SpeedGraph, "Speed graph"),
    ];

    /// The kind of a track's timing.
    pub fn of(timing: &TranslationTiming) -> Self {
        match timing {
            TranslationTiming::ByKeyTimes => TimingKind::ByKeyTimes,
            TranslationTiming::ConstantSpeed => TimingKind::ConstantSpeed,
            TranslationTiming::SpeedGraph(_) => TimingKind::SpeedGraph,
        }
    }
}

/// The track's path with its arc-length table, or `None` without keys.
pub fn constant_speed_path(track: &TranslationTrack) -> Option<ConstantSpeed> {
    let keys: Vec<PathKey> = track.keys().keys().iter().map(|k| k.value).collect();
    let path = Path2::from_keys(track.path_kind(), &keys).ok()?;
    Some(ConstantSpeed::new(path, ARC_LENGTH_ACCURACY))
}

/// The first and last key frames, or `None` without keys.
pub fn key_span(track: &TranslationTrack) -> Option<(u32, u32)> {
    let keys = track.keys().keys();
    Some((keys.first()?.frame, keys.last()?.frame))
}

/// The speed graph a track switches to: constant speed over its keys' span, as two keys at the
/// first and last key frames (`v = length / span`), so switching keeps the motion it had under
/// constant speed; a zero-length path or a single key gives speed 0 (the shape stays put).
pub fn default_speed_graph(track: &TranslationTrack) -> SpeedProfile {
    let (f0, f1) = key_span(track).unwrap_or((0, 0));
    let length = constant_speed_path(track).map_or(0.0, |p| p.length());
    let span = f1.saturating_sub(f0) as f64;
    let v = if span > 0.0 && length.is_finite() {
        ((length / span) as f32).clamp(0.0, MAX_SPEED)
    } else {
        0.0
    };
    let mut keys = vec![SpeedKey {
        time: f0 as f32,
        speed: v,
    }];
    if f1 > f0 {
        keys.push(SpeedKey {
            time: f1 as f32,
            speed: v,
        });
    }
    // Finite, sorted and non-negative by construction.
    SpeedProfile::new(keys).unwrap_or_else(|_| unreachable_profile())
}

fn unreachable_profile() -> SpeedProfile {
    // One key at 0 with speed 0 is always accepted; kept apart so no `unwrap` is needed above.
    match SpeedProfile::new(vec![SpeedKey::default()]) {
        Ok(p) => p,
        Err(_) => unreachable!("a single zero key is a valid profile"),
    }
}

/// The track with another timing mode (the path is kept). A speed graph starts as
/// [`default_speed_graph`], or keeps the graph the track has.
pub fn set_timing_kind(track: &TranslationTrack, kind: TimingKind) -> TranslationTrack {
    let timing = match kind {
        TimingKind::ByKeyTimes => TranslationTiming::ByKeyTimes,
        TimingKind::ConstantSpeed => TranslationTiming::ConstantSpeed,
        TimingKind::SpeedGraph => match track.timing_mode() {
            TranslationTiming::SpeedGraph(p) => TranslationTiming::SpeedGraph(p.clone()),
            _ => TranslationTiming::SpeedGraph(default_speed_graph(track)),
        },
    };
    track.clone().with_timing_mode(timing)
}

/// The track with key `index`'s continuity set; the incoming handle follows the outgoing one as
/// the mode asks (mirrored: opposite and equal; aligned: opposite, its own length; corner: kept).
pub fn set_continuity(
    track: &TranslationTrack,
    index: usize,
    continuity: Continuity,
) -> Option<TranslationTrack> {
    let key = track.keys().keys().get(index)?;
    let mut v = key.value;
    v.handle_in = continuity.constrain(v.handle_out, v.handle_in);
    let mut out = track.clone();
    out.set_continuity(key.frame, continuity).ok()?;
    out.set_value(key.frame, v).ok()?;
    Some(out)
}

/// The track with key `index` moved to `position` (its handles move with it).
pub fn move_key(
    track: &TranslationTrack,
    index: usize,
    position: Vec2,
) -> Option<TranslationTrack> {
    let key = track.keys().keys().get(index)?;
    let mut out = track.clone();
    out.set_value(
        key.frame,
        PathKey {
            position,
            ..key.value
        },
    )
    .ok()?;
    Some(out)
}

/// The track with one handle of key `index` set to the stored offset `handle`; the other handle
/// follows the key's continuity ([`Continuity::constrain`]).
pub fn move_handle(
    track: &TranslationTrack,
    index: usize,
    side: HandleSide,
    handle: Vec2,
) -> Option<TranslationTrack> {
    let key = track.keys().keys().get(index)?;
    let mut v = key.value;
    let c = track.continuity(index)?;
    match side {
        HandleSide::In => {
            v.handle_in = handle;
            v.handle_out = c.constrain(handle, v.handle_out);
        }
        HandleSide::Out => {
            v.handle_out = handle;
            v.handle_in = c.constrain(handle, v.handle_in);
        }
    }
    let mut out = track.clone();
    out.set_value(key.frame, v).ok()?;
    Some(out)
}

/// The speed graph's keys with key `index` set to (`time`, `speed`), kept in time order between
/// its neighbours. Refused (with the reason): a non-finite or negative speed or time, or a speed
/// above [`MAX_SPEED`].
pub fn set_speed_key(
    keys: &[SpeedKey],
    index: usize,
    time: f32,
    speed: f32,
) -> Result<Vec<SpeedKey>, String> {
    if !speed.is_finite() || speed < 0.0 {
        return Err(format!("refused speed {speed}: a speed is 0 or more"));
    }
    if speed > MAX_SPEED {
        return Err(format!(
            "refused speed {speed}: at most {MAX_SPEED} per frame"
        ));
    }
    if !time.is_finite() || time < 0.0 {
        return Err(format!("refused time {time}: a time is a frame, 0 or more"));
    }
    let mut out = keys.to_vec();
    let Some(k) = out.get_mut(index) else {
        return Err("no such speed key".into());
    };
    let lo = index
        .checked_sub(1)
        .and_then(|i| keys.get(i))
        .map_or(0.0, |k| k.time);
    let hi = keys.get(index + 1).map_or(f32::MAX, |k| k.time);
    *k = SpeedKey {
        time: time.clamp(lo, hi),
        speed,
    };
    Ok(out)
}

/// The speed graph's keys with a key added at `time` (on the graph's current speed there, or
/// `speed` if given). Refused as [`set_speed_key`].
pub fn add_speed_key(
    profile: &SpeedProfile,
    time: f32,
    speed: Option<f32>,
) -> Result<Vec<SpeedKey>, String> {
    let speed = speed.unwrap_or_else(|| profile.speed_at(time));
    let mut keys = profile.keys().to_vec();
    let at = keys.partition_point(|k| k.time <= time);
    keys.insert(at, SpeedKey { time, speed });
    set_speed_key(&keys, at, time, speed)
}

/// The speed graph's keys without key `index`. Refused: removing the last key.
pub fn remove_speed_key(keys: &[SpeedKey], index: usize) -> Result<Vec<SpeedKey>, String> {
    if keys.len() <= 1 {
        return Err("a speed graph keeps at least one key".into());
    }
    let mut out = keys.to_vec();
    if index < out.len() {
        out.remove(index);
    }
    Ok(out)
}

/// The track timed by a speed graph with these keys. Refused as [`SpeedProfile::new`] refuses.
pub fn with_speed_keys(
    track: &TranslationTrack,
    keys: Vec<SpeedKey>,
) -> Result<TranslationTrack, String> {
    let profile = SpeedProfile::new(keys).map_err(|e| format!("refused speed graph: {e}"))?;
    Ok(track
        .clone()
        .with_timing_mode(TranslationTiming::SpeedGraph(profile)))
}

/// When a speed graph reaches each key: the first time `t` with `profile.distance_at(t) >= D_i`,
/// `D_i` the key's distance along the path (bisection on the non-decreasing distance, to 1e-4
/// frames); `None` for a key the graph never reaches.
pub fn speed_graph_key_times(profile: &SpeedProfile, key_distances: &[f64]) -> Vec<Option<f32>> {
    let keys = profile.keys();
    let t0 = keys.first().map_or(0.0, |k| k.time);
    let t_last = keys.last().map_or(0.0, |k| k.time);
    let v_last = keys.last().map_or(0.0, |k| k.speed) as f64;
    key_distances
        .iter()
        .map(|&d| {
            if d <= 0.0 {
                return Some(t0);
            }
            // Past the last key the last speed holds: solve that stretch directly.
            let at_last = profile.distance_at(t_last);
            if at_last < d {
                if v_last > 0.0 {
                    let t = t_last as f64 + (d - at_last) / v_last;
                    return (t.is_finite() && t < f32::MAX as f64).then_some(t as f32);
                }
                return None;
            }
            let (mut lo, mut hi) = (t0, t_last);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if profile.distance_at(mid) >= d {
                    hi = mid;
                } else {
                    lo = mid;
                }
                if hi - lo < 1e-4 {
                    break;
                }
            }
            Some(hi)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use inbetween_keyframes::Timing;

    fn track(points: &[(u32, Vec2)]) -> TranslationTrack {
        TranslationTrack::from_positions(points.iter().map(|(f, p)| (*f, *p, Timing::Linear)))
            .expect("valid keys")
    }

    #[test]
    fn bezier_from_linear_gets_mirrored_catmull_rom_handles() {
        let t = track(&[
            (0, Vec2::ZERO),
            (10, Vec2::new(10.0, 10.0)),
            (20, Vec2::new(20.0, 0.0)),
        ]);
        let b = set_path_kind(&t, PathKind::Bezier).expect("accepted");
        let k = b.keys().keys()[1].value;
        // M_1 = (P_2 - P_0) / 2, drawn and stored as M / 3.
        assert_eq!(k.handle_out, Vec2::new(20.0, 0.0) * 0.5 / 3.0);
        assert_eq!(k.handle_in, -k.handle_out);
    }

    #[test]
    fn tension_outside_its_range_is_refused() {
        let t = track(&[(0, Vec2::ZERO), (10, Vec2::X)]);
        for tension in [f32::NAN, 1.5, -3.0] {
            assert!(set_path_kind(&t, PathKind::Cardinal { tension }).is_err());
        }
        assert!(set_path_kind(&t, PathKind::Cardinal { tension: 0.5 }).is_ok());
    }

    #[test]
    fn handles_keep_their_continuity() {
        let t = set_path_kind(
            &track(&[
                (0, Vec2::ZERO),
                (10, Vec2::new(10.0, 10.0)),
                (20, Vec2::new(20.0, 0.0)),
            ]),
            PathKind::Bezier,
        )
        .expect("accepted");
        let mirrored = move_handle(&t, 1, HandleSide::Out, Vec2::new(3.0, 4.0)).expect("moved");
        assert_eq!(
            mirrored.keys().keys()[1].value.handle_in,
            Vec2::new(-3.0, -4.0)
        );
        let aligned = set_continuity(&t, 1, Continuity::Aligned).expect("set");
        let old_in = aligned.keys().keys()[1].value.handle_in.length();
        let a = move_handle(&aligned, 1, HandleSide::Out, Vec2::new(0.0, 5.0)).expect("moved");
        let h = a.keys().keys()[1].value.handle_in;
        assert!(
            (h.length() - old_in).abs() < 1e-4 && h.x.abs() < 1e-6 && h.y < 0.0,
            "{h}"
        );
        let corner = set_continuity(&t, 1, Continuity::Corner).expect("set");
        let before = corner.keys().keys()[1].value.handle_in;
        let c = move_handle(&corner, 1, HandleSide::Out, Vec2::new(0.0, 5.0)).expect("moved");
        assert_eq!(c.keys().keys()[1].value.handle_in, before);
    }

    #[test]
    fn speed_keys_refuse_bad_input_and_stay_sorted() {
        let keys = [
            SpeedKey {
                time: 0.0,
                speed: 1.0,
            },
            SpeedKey {
                time: 10.0,
                speed: 1.0,
            },
        ];
        assert!(set_speed_key(&keys, 0, 0.0, -1.0).is_err());
        assert!(set_speed_key(&keys, 0, 0.0, f32::NAN).is_err());
        let moved = set_speed_key(&keys, 0, 20.0, 2.0).expect("accepted");
        assert_eq!(moved[0].time, 10.0, "kept before its neighbour");
        assert!(remove_speed_key(&keys[..1], 0).is_err());
    }

    #[test]
    fn key_times_of_a_speed_graph() {
        // Speed 2 for 10 frames then held: distance 20 at frame 10.
        let p = SpeedProfile::new(vec![
            SpeedKey {
                time: 0.0,
                speed: 2.0,
            },
            SpeedKey {
                time: 10.0,
                speed: 2.0,
            },
        ])
        .expect("valid");
        let t = speed_graph_key_times(&p, &[0.0, 10.0, 20.0, 30.0]);
        assert_eq!(t[0], Some(0.0));
        assert!((t[1].unwrap_or(0.0) - 5.0).abs() < 1e-3);
        assert!((t[2].unwrap_or(0.0) - 10.0).abs() < 1e-3);
        assert!(
            (t[3].unwrap_or(0.0) - 15.0).abs() < 1e-3,
            "held past the last key"
        );
        let stop = SpeedProfile::new(vec![SpeedKey {
            time: 0.0,
            speed: 0.0,
        }])
        .expect("valid");
        assert_eq!(speed_graph_key_times(&stop, &[5.0]), vec![None]);
    }
}
