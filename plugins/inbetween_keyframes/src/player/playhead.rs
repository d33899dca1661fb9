//! A clip's playhead and the event keys it crosses: pure maths, no Bevy.
//!
//! Time is in frames, **unwrapped**: it runs on past the clip's length (or below 0 when playing
//! backwards) and the frame shown is `time mod length` for a looping clip, `time` clamped to
//! `0..=length - 1` for one that plays once. An event key at frame `e` of a looping clip of
//! length `L` sits at every `e + k L`; one step of the playhead from `a` to `b` fires the keys in
//! `(a, b]` going forwards and `[b, a)` going backwards, in the order it meets them, so a key
//! fires exactly once per crossing however the steps fall: across the wrap, when one step spans
//! several keys or several loops (a hitch), at any frame rate. The first step of a playback
//! also fires the keys at its start (`[a, b]`). A seek moves the playhead without a step.
//! Spine's `AnimationState` fires events the same way (`lastTime` to `time`, per loop).

/// The most event keys one step fires: a step of hours over a short clip is cut here (the
/// player logs it) rather than filling memory.
pub const MAX_EVENTS_PER_STEP: usize = 10_000;

/// Where a clip's playhead is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playhead {
    /// Frames since the clip started, unwrapped.
    pub time: f64,
    /// The clip's length in frames (at least 1).
    pub length: u32,
    /// Whether it loops.
    pub looping: bool,
    /// Whether no step was taken since the start or a seek: the next step also fires the keys
    /// at its start.
    pub fresh: bool,
}

impl Playhead {
    /// At frame 0 of a clip of `length` frames.
    pub fn start(length: u32, looping: bool) -> Self {
        Playhead {
            time: 0.0,
            length: length.max(1),
            looping,
            fresh: true,
        }
    }

    /// The frame to show: wrapped into the clip when it loops, else clamped to it.
    pub fn frame(&self) -> f64 {
        let length = f64::from(self.length);
        if self.looping {
            self.time.rem_euclid(length)
        } else {
            self.time.clamp(0.0, length - 1.0)
        }
    }

    /// Whether a clip that plays once has played to its end (forwards past its length, or
    /// backwards below 0); a looping clip never ends.
    pub fn ended(&self) -> bool {
        !self.looping && (self.time >= f64::from(self.length) || self.time < 0.0)
    }

    /// Moves to `time` without firing anything (a scrub or a seek); the next step fires the
    /// keys at its start.
    pub fn seek(&mut self, time: f64) {
        if time.is_finite() {
            self.time = time;
            self.fresh = true;
        }
    }

    /// Moves by `frames` (negative: backwards) and appends the indices of the keys of `events`
    /// (their frames, in the clip's order) it crosses to `out`, in the order met. A non-finite
    /// step is no step. Returns whether it stopped at [`MAX_EVENTS_PER_STEP`].
    pub fn step(&mut self, frames: f64, events: &[u32], out: &mut Vec<usize>) -> bool {
        if !frames.is_finite() {
            return false;
        }
        let from = self.time;
        let to = from + frames;
        let cut = crossed(self, from, to, events, out);
        self.time = to;
        self.fresh = false;
        cut
    }
}

/// The keys crossed going from `from` to `to` (see the module docs), appended to `out`.
fn crossed(head: &Playhead, from: f64, to: f64, events: &[u32], out: &mut Vec<usize>) -> bool {
    if events.is_empty() || (from == to && !head.fresh) {
        return false;
    }
    let forwards = to >= from;
    let length = f64::from(head.length);
    let (lo, hi) = if forwards { (from, to) } else { (to, from) };
    // Each key's times in `lo..=hi`, with the ends taken as the direction says.
    let inside = |t: f64| {
        let after_lo = if forwards && !head.fresh {
            t > lo
        } else {
            t >= lo
        };
        let before_hi = if !forwards && !head.fresh {
            t < hi
        } else {
            t <= hi
        };
        after_lo && before_hi
    };
    let mut hits: Vec<(f64, usize)> = Vec::new();
    for (i, &e) in events.iter().enumerate() {
        let e = f64::from(e);
        if !head.looping {
            if e < length && inside(e) {
                hits.push((e, i));
            }
            continue;
        }
        if e >= length {
            continue;
        }
        // Loops k with e + k L in [lo, hi].
        let first = ((lo - e) / length).ceil();
        let last = ((hi - e) / length).floor();
        let mut k = first;
        while k <= last {
            let t = e + k * length;
            if inside(t) {
                hits.push((t, i));
            }
            if hits.len() > MAX_EVENTS_PER_STEP {
                break;
            }
            k += 1.0;
        }
    }
    // In the order met: by time in the direction of travel, keys of one frame in list order.
    if forwards {
        hits.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    } else {
        hits.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    }
    let cut = hits.len() > MAX_EVENTS_PER_STEP;
    out.extend(hits.into_iter().take(MAX_EVENTS_PER_STEP).map(|(_, i)| i));
    cut
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keys on frames 0, 6, 6, 18 and the last frame (23) of a 24-frame clip.
    const EVENTS: [u32; 5] = [0, 6, 6, 18, 23];

    /// Plays `seconds` of a clip at `fps` frames a second with display steps of `dt` (and one
    /// step of `hitch` seconds in the middle when given), at `speed`; the keys fired.
    fn play(looping: bool, clip_fps: f64, dt: f64, seconds: f64, speed: f64) -> Vec<usize> {
        let mut head = Playhead::start(24, looping);
        let mut out = Vec::new();
        let steps = (seconds / dt).round() as usize;
        for _ in 0..steps {
            head.step(dt * clip_fps * speed, &EVENTS, &mut out);
        }
        out
    }

    fn expected(loops: usize, partial: &[usize]) -> Vec<usize> {
        let mut all = Vec::new();
        for _ in 0..loops {
            all.extend([0, 1, 2, 3, 4]);
        }
        all.extend_from_slice(partial);
        all
    }

    #[test]
    fn each_key_fires_once_per_crossing_at_any_display_rate() {
        // 3.5 loops of a 1 s clip: three whole loops, then frames 0..12 (keys 0, 6, 6).
        for display in [24.0, 60.0, 144.0] {
            let fired = play(true, 24.0, 1.0 / display, 3.5, 1.0);
            assert_eq!(fired, expected(3, &[0, 1, 2]), "at {display} fps");
        }
    }

    #[test]
    fn a_hitch_fires_everything_it_jumps_over_in_order() {
        let mut head = Playhead::start(24, true);
        let mut out = Vec::new();
        head.step(0.25 * 24.0, &EVENTS, &mut out); // to frame 6: keys 0, 6, 6
        assert_eq!(out, [0, 1, 2]);
        out.clear();
        head.step(1.0 * 24.0 + 0.5, &EVENTS, &mut out); // a 1 s hitch: to 30.5
        assert_eq!(out, [3, 4, 0, 1, 2]);
        out.clear();
        head.step(3.0 * 24.0, &EVENTS, &mut out); // three loops in one step
        assert_eq!(out, [3, 4, 0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 0, 1, 2]);
    }

    #[test]
    fn backwards_fires_in_reverse_and_wraps_to_the_end() {
        for display in [24.0, 60.0, 144.0] {
            // Starting at 0 going back: key 0 at the start, then 23, 18, 6, 6, 0 each loop.
            let fired = play(true, 24.0, 1.0 / display, 2.5, -1.0);
            let mut want = vec![0];
            for _ in 0..2 {
                want.extend([4, 3, 1, 2, 0]);
            }
            // Half a loop more back from 0 (frames 23.x down to 12): 23 and 18.
            want.extend([4, 3]);
            assert_eq!(fired, want, "at {display} fps");
        }
    }

    #[test]
    fn a_clip_that_plays_once_fires_once_and_ends() {
        let fired = play(false, 24.0, 1.0 / 60.0, 3.0, 1.0);
        assert_eq!(fired, [0, 1, 2, 3, 4]);
        let mut head = Playhead::start(24, false);
        head.step(30.0, &EVENTS, &mut Vec::new());
        assert!(head.ended());
        assert_eq!(head.frame(), 23.0);
    }

    #[test]
    fn a_seek_fires_nothing_and_the_next_step_starts_there() {
        let mut head = Playhead::start(24, true);
        let mut out = Vec::new();
        head.step(1.0, &EVENTS, &mut out);
        out.clear();
        head.seek(17.5);
        assert!(out.is_empty());
        head.step(1.0, &EVENTS, &mut out); // 17.5 to 18.5 crosses 18
        assert_eq!(out, [3]);
        out.clear();
        head.seek(18.0);
        head.step(0.5, &EVENTS, &mut out); // a step from a seek onto a key fires it
        assert_eq!(out, [3]);
    }

    #[test]
    fn non_finite_and_empty_steps_fire_nothing() {
        let mut head = Playhead::start(24, true);
        let mut out = Vec::new();
        head.step(f64::NAN, &EVENTS, &mut out);
        head.step(f64::INFINITY, &EVENTS, &mut out);
        assert!(out.is_empty());
        assert_eq!(head.time, 0.0);
        head.step(0.5, &EVENTS, &mut out);
        out.clear();
        head.step(0.0, &EVENTS, &mut out);
        assert!(out.is_empty());
        // An hours-long step over a short clip stops at the cap.
        assert!(head.step(1e9, &EVENTS, &mut out));
        assert_eq!(out.len(), MAX_EVENTS_PER_STEP);
    }
}
