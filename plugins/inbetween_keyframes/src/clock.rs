//! The playback clock: frame rate, playhead time, play/pause, loop mode and frame range.
//!
//! The playhead is a time in seconds (`f64`), always inside the range `[start / fps, end / fps]` (plus, in
//! [`LoopMode::Loop`], the last frame's own duration: `end` is shown for one frame before wrapping to `start`).
//! Frame `n` is at time `n / fps`. [`KeyframeClock::advance`] moves the playhead by a real-time delta, so a slow
//! update skips frames instead of slowing the animation, and a long delta wraps as many times as it needs.
//!
//! **Determinism.** What gets sampled depends only on the playhead time ([`KeyframeClock::sample_frame`]), never on
//! how it got there: seeking, stepping, playing and looping to the same time sample the same values. (Ping-pong's
//! direction is playback state that decides where the playhead goes next, not what a time samples.)

use bevy::prelude::{
    Reflect, ReflectDefault, ReflectDeserialize, ReflectResource, ReflectSerialize, Resource,
};
use serde::{Deserialize, Serialize};

use crate::error::KeyframeError;

/// Frame rates the clock accepts.
pub const FPS_RANGE: core::ops::RangeInclusive<u32> = 1..=240;

/// Tolerance (in frames) when turning a time into a whole frame, so `seek_frame(n)` reads back as frame `n`
/// despite `n / fps * fps` rounding just below `n`.
const FRAME_EPSILON: f64 = 1e-6;

/// What happens at the end of the range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum LoopMode {
    /// Stop (pause) on the last frame.
    Once,
    /// Wrap to the first frame after the last one has been shown.
    #[default]
    Loop,
    /// Play forwards, then backwards, bouncing at the first and last frames.
    PingPong,
}

/// An inclusive range of frames to play.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameRange {
    /// First frame.
    pub start: u32,
    /// Last frame (inclusive).
    pub end: u32,
}

impl FrameRange {
    /// A range; errors when `start > end`.
    pub fn new(start: u32, end: u32) -> Result<Self, KeyframeError> {
        if start > end {
            return Err(KeyframeError::InvalidRange { start, end });
        }
        Ok(Self { start, end })
    }
}

/// Validates a frame rate read from a file or a text field: a whole number in `1..=240`.
pub fn fps_from_f64(fps: f64) -> Result<u32, KeyframeError> {
    if fps.is_finite() && fps.fract() == 0.0 && (1.0..=240.0).contains(&fps) {
        Ok(fps as u32)
    } else {
        Err(KeyframeError::InvalidFps { fps })
    }
}

/// The playback clock resource (see the module docs). Defaults: 24 fps, frames 0..=239, looping, playing.
///
/// Serialises its settings and playhead; deserialising validates them like the setters do.
#[derive(Resource, Debug, Clone, PartialEq, Serialize, Deserialize, Reflect)]
#[reflect(opaque)]
#[reflect(Resource, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(try_from = "KeyframeClockData", into = "KeyframeClockData")]
pub struct KeyframeClock {
    fps: u32,
    time: f64,
    playing: bool,
    loop_mode: LoopMode,
    range: FrameRange,
    /// Ping-pong direction: true while playing backwards.
    reversed: bool,
    /// Bumped by [`KeyframeClock::request_resample`].
    resample: u64,
}

/// The serialised form of a [`KeyframeClock`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyframeClockData {
    /// Frames per second, `1..=240`.
    pub fps: u32,
    /// Playhead in seconds.
    pub time: f64,
    /// Playing or paused.
    pub playing: bool,
    /// Loop mode.
    pub loop_mode: LoopMode,
    /// Frame range.
    pub range: FrameRange,
}

impl TryFrom<KeyframeClockData> for KeyframeClock {
    type Error = KeyframeError;
    fn try_from(d: KeyframeClockData) -> Result<Self, Self::Error> {
        let mut c = KeyframeClock::new(
            d.fps,
            FrameRange::new(d.range.start, d.range.end)?,
            d.loop_mode,
        )?;
        c.seek_time(d.time)?;
        c.playing = d.playing;
        Ok(c)
    }
}

impl From<KeyframeClock> for KeyframeClockData {
    fn from(c: KeyframeClock) -> Self {
        Self {
            fps: c.fps,
            time: c.time,
            playing: c.playing,
            loop_mode: c.loop_mode,
            range: c.range,
        }
    }
}

impl Default for KeyframeClock {
    fn default() -> Self {
        Self {
            fps: 24,
            time: 0.0,
            playing: true,
            loop_mode: LoopMode::Loop,
            range: FrameRange { start: 0, end: 239 },
            reversed: false,
            resample: 0,
        }
    }
}

impl KeyframeClock {
    /// A paused clock at frame `range.start`. Errors: fps outside `1..=240`.
    pub fn new(fps: u32, range: FrameRange, loop_mode: LoopMode) -> Result<Self, KeyframeError> {
        let mut c = Self {
            range,
            loop_mode,
            playing: false,
            ..Default::default()
        };
        c.set_fps(fps)?;
        c.time = c.start_time();
        Ok(c)
    }

    /// Frames per second.
    pub fn fps(&self) -> u32 {
        self.fps
    }

    /// Sets the frame rate, keeping the playhead on the same (possibly fractional) frame. Errors: outside
    /// `1..=240` (the clock is unchanged).
    pub fn set_fps(&mut self, fps: u32) -> Result<(), KeyframeError> {
        if !FPS_RANGE.contains(&fps) {
            return Err(KeyframeError::InvalidFps { fps: fps as f64 });
        }
        let frame = self.frame_f64();
        self.fps = fps;
        self.time = frame / fps as f64;
        self.clamp_to_range();
        Ok(())
    }

    /// The playhead in seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The playhead in (fractional) frames: `time * fps`.
    pub fn frame_f64(&self) -> f64 {
        self.time * self.fps as f64
    }

    /// The whole frame the playhead is on (`floor`, with a tiny tolerance).
    pub fn frame(&self) -> u32 {
        (self.frame_f64() + FRAME_EPSILON).floor().max(0.0) as u32
    }

    /// The frame tracks are sampled at: the whole [`frame`](Self::frame), or with `subframe` the exact
    /// fractional frame (smooth in-betweens at the display rate).
    pub fn sample_frame(&self, subframe: bool) -> f32 {
        if subframe {
            self.frame_f64() as f32
        } else {
            self.frame() as f32
        }
    }

    /// True while playing.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Starts playing. In [`LoopMode::Once`], playing from the last frame restarts from the first.
    pub fn play(&mut self) {
        if self.loop_mode == LoopMode::Once && self.time >= self.end_time() {
            self.time = self.start_time();
        }
        self.playing = true;
    }

    /// Pauses (the playhead stays).
    pub fn pause(&mut self) {
        self.playing = false;
    }

    /// Play if paused, pause if playing.
    pub fn toggle(&mut self) {
        if self.playing {
            self.pause()
        } else {
            self.play()
        }
    }

    /// The loop mode.
    pub fn loop_mode(&self) -> LoopMode {
        self.loop_mode
    }

    /// Sets the loop mode (ping-pong starts forwards).
    pub fn set_loop_mode(&mut self, mode: LoopMode) {
        self.loop_mode = mode;
        self.reversed = false;
        self.clamp_to_range();
    }

    /// True while a ping-pong is playing backwards.
    pub fn is_reversed(&self) -> bool {
        self.reversed
    }

    /// The frame range.
    pub fn range(&self) -> FrameRange {
        self.range
    }

    /// Sets the clock up for a document of `frames` frames at `fps`, the one set-up the editor and
    /// games share: `frames` is a count, so playback covers `0..=frames-1` and a loop wraps from
    /// `frames - 1` to `0` (a document of 0 frames plays frame 0). The loop mode and whether the
    /// clock plays are left as they are. Errors: fps outside `1..=240` (the clock is unchanged).
    pub fn set_document_timing(&mut self, fps: u32, frames: u32) -> Result<(), KeyframeError> {
        if !FPS_RANGE.contains(&fps) {
            return Err(KeyframeError::InvalidFps { fps: fps as f64 });
        }
        let last = frames.saturating_sub(1);
        if self.fps != fps {
            self.set_fps(fps)?;
        }
        if self.range
            != (FrameRange {
                start: 0,
                end: last,
            })
        {
            self.set_range(0, last)?;
        }
        Ok(())
    }

    /// Sets the frame range (the playhead is clamped into it). Errors: `start > end`.
    pub fn set_range(&mut self, start: u32, end: u32) -> Result<(), KeyframeError> {
        self.range = FrameRange::new(start, end)?;
        self.clamp_to_range();
        Ok(())
    }

    fn start_time(&self) -> f64 {
        self.range.start as f64 / self.fps as f64
    }

    fn end_time(&self) -> f64 {
        self.range.end as f64 / self.fps as f64
    }

    /// Latest playhead time: the last frame's start, or in `Loop` the end of the last frame's duration (exclusive).
    fn max_time(&self) -> f64 {
        match self.loop_mode {
            LoopMode::Loop => {
                let end = (self.range.end as f64 + 1.0) / self.fps as f64;
                // Largest time still below `end` (so it does not read as frame end + 1).
                end - (FRAME_EPSILON * 2.0) / self.fps as f64
            }
            _ => self.end_time(),
        }
    }

    fn clamp_to_range(&mut self) {
        let (lo, hi) = (self.start_time(), self.max_time().max(self.start_time()));
        self.time = self.time.clamp(lo, hi);
    }

    /// Moves the playhead to `seconds` (clamped into the range). Errors: NaN, infinite or negative.
    pub fn seek_time(&mut self, seconds: f64) -> Result<(), KeyframeError> {
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(KeyframeError::InvalidTime { time: seconds });
        }
        self.time = seconds;
        self.clamp_to_range();
        Ok(())
    }

    /// Moves the playhead to the start of `frame` (clamped into the range).
    pub fn seek_frame(&mut self, frame: u32) {
        self.time = frame as f64 / self.fps as f64;
        self.clamp_to_range();
    }

    /// Moves the playhead to a fractional frame (clamped into the range). Errors: NaN, infinite or negative.
    pub fn seek_frame_f64(&mut self, frame: f64) -> Result<(), KeyframeError> {
        if !(frame.is_finite() && frame >= 0.0) {
            return Err(KeyframeError::InvalidTime { time: frame });
        }
        self.time = frame / self.fps as f64;
        self.clamp_to_range();
        Ok(())
    }

    /// Steps `frames` whole frames from the current one (negative steps back), clamped to the range; the playhead
    /// lands on the start of a frame. Does not change play/pause.
    pub fn step(&mut self, frames: i64) {
        let target = (self.frame() as i64).saturating_add(frames);
        let target = target.clamp(self.range.start as i64, self.range.end as i64);
        self.seek_frame(target as u32);
    }

    /// Advances the playhead by `dt` seconds of real time if playing, following the loop mode. A non-finite or
    /// negative `dt` is ignored.
    pub fn advance(&mut self, dt: f64) {
        if !(self.playing && dt.is_finite() && dt > 0.0) {
            return;
        }
        let start = self.start_time();
        match self.loop_mode {
            LoopMode::Once => {
                let end = self.end_time();
                self.time += dt;
                if self.time >= end {
                    self.time = end;
                    self.playing = false;
                }
            }
            LoopMode::Loop => {
                // Period includes the last frame's duration.
                let period = (self.range.end - self.range.start) as f64 / self.fps as f64
                    + 1.0 / self.fps as f64;
                let mut u = (self.time - start + dt).rem_euclid(period);
                // A sum of frame durations that rounds to just below the period is the wrap, not
                // the last frame again (stepping one frame at a time must reach frame `start`).
                if period - u <= FRAME_EPSILON / self.fps as f64 {
                    u = 0.0;
                }
                self.time = start + u;
                self.clamp_to_range();
            }
            LoopMode::PingPong => {
                let len = self.end_time() - start;
                if len <= 0.0 {
                    self.time = start;
                    return;
                }
                // Unfold the bounce onto [0, 2 len): forwards on [0, len], backwards on (len, 2 len).
                let here = self.time - start;
                let u = if self.reversed {
                    2.0 * len - here
                } else {
                    here
                };
                let u = (u + dt).rem_euclid(2.0 * len);
                if u <= len {
                    self.time = start + u;
                    self.reversed = false;
                } else {
                    self.time = start + 2.0 * len - u;
                    self.reversed = true;
                }
                self.clamp_to_range();
            }
        }
    }

    /// Asks the sampling systems to write every track again this update, even if the frame did not change (e.g.
    /// after the editor reverted a hand edit of a `Transform`).
    pub fn request_resample(&mut self) {
        self.resample = self.resample.wrapping_add(1);
    }

    /// Counter bumped by [`request_resample`](Self::request_resample).
    pub fn resample_generation(&self) -> u64 {
        self.resample
    }
}
