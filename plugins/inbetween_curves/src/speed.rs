//! Speed control: a speed-time profile integrated to distance, key times solved from speeds, and the speed graph
//! implied by key times.
//!
//! **Profile.** Speeds `v_i` at times `T_i`, linear in between, so the distance is piecewise quadratic:
//! on `[T_i, T_{i+1}]` with `h = t - T_i`, `s(t) = S_i + v_i h + (v_{i+1} - v_i) h^2 / (2 (T_{i+1} - T_i))`, with
//! `S_i` the cumulative distance at key `i` (trapezoid rule, exact for linear speed). Before the first key the
//! distance is 0; after the last key the last speed is held. The position at time `t` is `path(s(t))` through a
//! [`ConstantSpeed`] path.
//!
//! **Key times from speeds.** The keys stay where they are (distances `D_i` along the path); if the speed is `v_i` at
//! each key and linear in time between keys, the interval between keys takes `dt_i = 2 (D_{i+1} - D_i) / (v_i + v_{i+1})`.
//!
//! **Speed implied by key times.** When a path is played by key times, segment `i` is traversed with local
//! `u = (t - T_i) / (T_{i+1} - T_i)`, so the speed is `|B_i'(u)| / (T_{i+1} - T_i)`; [`key_time_speed`] samples it
//! for the graph editor, [`mean_speeds`] gives each interval's average `(D_{i+1} - D_i) / (T_{i+1} - T_i)`.

use bevy_math::Vec2;
use serde::{Deserialize, Serialize};

use crate::arclen::ConstantSpeed;
use crate::bezier::ParamCurve;
use crate::error::CurveError;
use crate::path::Path2;

/// A speed at a time.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedKey {
    /// Time (seconds or frames: the profile does not care, as long as speeds use the same unit).
    pub time: f32,
    /// Speed (distance per time unit), at least 0.
    pub speed: f32,
}

/// A piecewise-linear speed-time graph, integrated to distance (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedProfile {
    keys: Vec<SpeedKey>,
    /// Cumulative distance at each key.
    cumulative: Vec<f64>,
}

impl SpeedProfile {
    /// Builds a profile. Errors: no keys, a non-finite time or speed, a negative speed, or unsorted times.
    pub fn new(keys: Vec<SpeedKey>) -> Result<Self, CurveError> {
        if keys.is_empty() {
            return Err(CurveError::NoKeys);
        }
        for (i, k) in keys.iter().enumerate() {
            if !k.time.is_finite() || !k.speed.is_finite() {
                return Err(CurveError::NonFinite { index: i });
            }
            if k.speed < 0.0 {
                return Err(CurveError::NegativeSpeed { index: i });
            }
            if i > 0 && k.time < keys[i - 1].time {
                return Err(CurveError::NotSorted { index: i });
            }
        }
        let mut cumulative = Vec::with_capacity(keys.len());
        let mut s = 0.0f64;
        cumulative.push(0.0);
        for w in keys.windows(2) {
            s += 0.5
                * (w[0].speed as f64 + w[1].speed as f64)
                * (w[1].time as f64 - w[0].time as f64);
            cumulative.push(s);
        }
        Ok(Self { keys, cumulative })
    }

    /// The keys.
    pub fn keys(&self) -> &[SpeedKey] {
        &self.keys
    }

    fn interval(&self, t: f32) -> usize {
        // Last key with time <= t (0 if before the first).
        self.keys.partition_point(|k| k.time <= t).saturating_sub(1)
    }

    /// Speed at time `t`: linear between keys, held outside them. NaN `t` counts as the first key's time.
    pub fn speed_at(&self, t: f32) -> f32 {
        let t = if t.is_nan() { self.keys[0].time } else { t };
        let i = self.interval(t);
        let a = self.keys[i];
        match self.keys.get(i + 1) {
            Some(b) if b.time > a.time && t > a.time => {
                let u = ((t - a.time) / (b.time - a.time)).min(1.0);
                a.speed + (b.speed - a.speed) * u
            }
            _ if t < a.time => a.speed,
            _ => self.keys[i].speed,
        }
    }

    /// Distance travelled from the first key's time to `t` (0 before it; NaN `t` counts as that time). Finite for
    /// finite `t`.
    pub fn distance_at(&self, t: f32) -> f64 {
        if !(t > self.keys[0].time) {
            return 0.0;
        }
        let i = self.interval(t);
        let a = self.keys[i];
        let h = (t - a.time) as f64;
        match self.keys.get(i + 1) {
            Some(b) if b.time > a.time => {
                let dt = (b.time - a.time) as f64;
                let h = h.min(dt);
                self.cumulative[i]
                    + a.speed as f64 * h
                    + (b.speed as f64 - a.speed as f64) * h * h / (2.0 * dt)
            }
            _ => self.cumulative[i] + a.speed as f64 * h,
        }
    }

    /// Distance covered between the first and the last key.
    pub fn total_distance(&self) -> f64 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// Position at time `t` on a constant-speed path: `path.sample(distance_at(t))` (clamped at the path's end).
    pub fn position(&self, path: &ConstantSpeed, t: f32) -> Vec2 {
        path.sample(self.distance_at(t))
    }
}

/// Key times from desired speeds at keys whose distances along the path are fixed: `times[0] = start_time`,
/// `dt_i = 2 (D_{i+1} - D_i) / (v_i + v_{i+1})` (zero distance gives `dt_i = 0`).
///
/// Errors: length mismatch, no keys, non-finite or negative values, distances that decrease, or both speeds
/// zero around a non-zero distance.
pub fn key_times_from_speeds(
    distances: &[f64],
    speeds: &[f32],
    start_time: f32,
) -> Result<Vec<f32>, CurveError> {
    if distances.len() != speeds.len() {
        return Err(CurveError::LengthMismatch {
            expected: distances.len(),
            found: speeds.len(),
        });
    }
    if distances.is_empty() {
        return Err(CurveError::NoKeys);
    }
    if !start_time.is_finite() {
        return Err(CurveError::NonFinite { index: 0 });
    }
    for i in 0..distances.len() {
        if !distances[i].is_finite() || !speeds[i].is_finite() {
            return Err(CurveError::NonFinite { index: i });
        }
        if speeds[i] < 0.0 {
            return Err(CurveError::NegativeSpeed { index: i });
        }
        if i > 0 && distances[i] < distances[i - 1] {
            return Err(CurveError::NotSorted { index: i });
        }
    }
    let mut times = Vec::with_capacity(distances.len());
    let mut t = start_time as f64;
    times.push(start_time);
    for i in 0..distances.len() - 1 {
        let dd = distances[i + 1] - distances[i];
        let vsum = speeds[i] as f64 + speeds[i + 1] as f64;
        if dd > 0.0 {
            if !(vsum > 0.0) {
                return Err(CurveError::ZeroSpeedInterval { index: i });
            }
            t += 2.0 * dd / vsum;
        }
        if !t.is_finite() || t > f32::MAX as f64 {
            return Err(CurveError::NonFinite { index: i + 1 });
        }
        times.push(t as f32);
    }
    Ok(times)
}

/// The average speed of each interval between keys, `(D_{i+1} - D_i) / (T_{i+1} - T_i)`; an interval of zero
/// duration gives 0 if it has no distance and `f32::MAX` otherwise (an instantaneous jump).
/// Errors: length mismatch, no keys, non-finite values, unsorted times.
pub fn mean_speeds(times: &[f32], distances: &[f64]) -> Result<Vec<f32>, CurveError> {
    if distances.len() != times.len() {
        return Err(CurveError::LengthMismatch {
            expected: times.len(),
            found: distances.len(),
        });
    }
    if times.is_empty() {
        return Err(CurveError::NoKeys);
    }
    for i in 0..times.len() {
        if !times[i].is_finite() || !distances[i].is_finite() {
            return Err(CurveError::NonFinite { index: i });
        }
        if i > 0 && times[i] < times[i - 1] {
            return Err(CurveError::NotSorted { index: i });
        }
    }
    Ok((0..times.len() - 1)
        .map(|i| {
            let dt = times[i + 1] as f64 - times[i] as f64;
            let dd = (distances[i + 1] - distances[i]).abs();
            if dt > 0.0 {
                ((dd / dt) as f32).min(f32::MAX)
            } else if dd > 0.0 {
                f32::MAX
            } else {
                0.0
            }
        })
        .collect())
}

/// The speed at time `t` when `path` is played by key times (`times[i]` is when segment `i` starts; one time per
/// key, so `segment_count + 1` of them): `|B_i'(u)| / (T_{i+1} - T_i)`. Outside the key times, and for
/// zero-duration segments, 0. Errors: wrong number of times, non-finite or unsorted times.
pub fn key_time_speed(path: &Path2, times: &[f32], t: f32) -> Result<f32, CurveError> {
    let n = path.segment_count();
    if times.len() != n + 1 {
        return Err(CurveError::LengthMismatch {
            expected: n + 1,
            found: times.len(),
        });
    }
    for i in 0..times.len() {
        if !times[i].is_finite() {
            return Err(CurveError::NonFinite { index: i });
        }
        if i > 0 && times[i] < times[i - 1] {
            return Err(CurveError::NotSorted { index: i });
        }
    }
    if !(t >= times[0] && t <= times[n]) {
        return Ok(0.0);
    }
    let i = times
        .partition_point(|&k| k <= t)
        .saturating_sub(1)
        .min(n - 1);
    let dt = times[i + 1] - times[i];
    if !(dt > 0.0) {
        return Ok(0.0);
    }
    let u = (t - times[i]) / dt;
    let v = path.segment(i).deriv_at(u).length() / dt;
    Ok(if v.is_finite() { v } else { f32::MAX })
}
