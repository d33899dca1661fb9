//! # inbetween_curves
//!
//! The maths that turns keyframes into in-between frames, as plain functions and types over glam `Vec2`/`f32`
//! (f64 inside the arc-length code). No ECS, no renderer: a game can use it alone.
//!
//! * [`timing`]: [`Timing`] reshapes `t` in `[0, 1]` between two keys (step, linear, sine blend, cubic, bevy_math's
//!   ease family, CSS cubic-Bezier).
//! * [`bezier`]: [`LineBez`], [`QuadBez`], [`CubicBez`] (Bernstein and De Casteljau evaluation, derivatives,
//!   splitting, bounds, nearest point), [`de_casteljau`] for any degree, [`CubicPoly`] for fast repeated sampling.
//! * [`hermite`]: [`Hermite`] segments. [`spline`]: cardinal and Catmull-Rom (uniform, centripetal, chordal).
//! * [`path`]: [`Path2`] built from keys with a [`PathKind`], evaluated by segment index and local `t`;
//!   [`BezierPath`] with a [`Continuity`] mode per knot for editing.
//! * [`arclen`]: arc length to a relative accuracy, its inverse, [`ArcLengthTable`] and [`ConstantSpeed`].
//! * [`speed`]: [`SpeedProfile`] (speed-time graph), key times from speeds, speeds from key times.
//! * [`graph_curve`]: the graph editor's per-component Bezier segments in (frame, value), with Blender's
//!   handle kinds ([`HandleKind`]) and Fritsch-Carlson clamping for the automatic ones.
//! * [`value`]: the same interpolation for scalars, vectors and colours (Oklab).
//!
//! ## Totality
//! Evaluation never panics: parameters are clamped to their domain (NaN counts as the start), empty or non-finite
//! input to a constructor is a [`CurveError`], coincident control points and zero-length segments give defined
//! results (documented per function). With finite input every output is finite.
//!
//! ## What comes from bevy_math and what is written here
//! Taken: `Vec2`/`DVec2`/`Rect` and the `EaseFunction` family (its formulas are standard and it already serialises),
//! wrapped by [`Timing::Ease`]. Written here: the CSS cubic-Bezier timing solver (bevy_math's
//! `CubicSegment::ease` is Newton-only, with a fixed iteration count and no bracket), the Bezier utilities (bevy's
//! `CubicSegment` has no splitting, bounds or nearest point), arc length and its inverse (bevy_math has none),
//! Catmull-Rom with centripetal spacing and reflected end conditions (bevy's `CubicCardinalSpline` is uniform and
//! drops the end segments), speed profiles and the Oklab conversion (bevy_math has no colour).
//!
//! ## Example
//! ```
//! use inbetween_curves::prelude::*;
//! use bevy_math::Vec2;
//!
//! // A key leaving with an ease: the value a third of the way to the next key.
//! let timing = Timing::CubicBezier(CubicBezierTiming::EASE_IN_OUT);
//! let x = interpolate(&timing, 10.0_f32, 20.0, 1.0 / 3.0);
//! assert!(x > 10.0 && x < 20.0 / 1.5);
//!
//! // A translation path through three keys, centripetal Catmull-Rom.
//! let keys = [Vec2::ZERO, Vec2::new(1.0, 1.0), Vec2::new(2.0, 0.0)];
//! let path = Path2::from_points(PathKind::CatmullRom(CatmullRomParam::Centripetal), &keys)?;
//! assert_eq!(path.eval(1, 0.0), keys[1]); // passes through its keys
//!
//! // Constant speed: halfway along the length.
//! let even = ConstantSpeed::new(path, 1e-6);
//! let mid = even.sample(even.length() / 2.0);
//! assert!((mid.x - 1.0).abs() < 1e-3);
//!
//! // A speed-time graph: accelerate from rest to 2 units/s over 1 s.
//! let profile = SpeedProfile::new(vec![SpeedKey { time: 0.0, speed: 0.0 }, SpeedKey { time: 1.0, speed: 2.0 }])?;
//! assert!((profile.distance_at(1.0) - 1.0).abs() < 1e-9);
//! # Ok::<(), CurveError>(())
//! ```

// `!(x > 0.0)` is used on purpose throughout: it is true for NaN, which is how NaN input is routed to the
// documented result.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod arclen;
pub mod bezier;
pub mod channel;
pub mod error;
pub mod graph_curve;
pub mod hermite;
pub mod path;
pub mod speed;
pub mod spline;
pub mod timing;
mod util;
pub mod value;

pub use arclen::{ArcLengthTable, ConstantSpeed, PathParam};
pub use bezier::{CubicBez, CubicPoly, LineBez, Nearest, ParamCurve, QuadBez, de_casteljau};
pub use channel::{Blend, Channel, ChannelClash, ChannelInfo, ChannelSpec, ValueKind};
pub use error::CurveError;
pub use graph_curve::{Handle, HandleKind, KeySides, Side};
pub use hermite::Hermite;
pub use path::{BezierKnot, BezierPath, Continuity, Path2, PathKey, PathKind};
pub use speed::{SpeedKey, SpeedProfile};
pub use spline::CatmullRomParam;
pub use timing::{CubicBezierTiming, MAX_EASE_STEPS, Timing, TimingError};
pub use value::{Interpolate, Oklab, Srgba, interpolate};

/// The commonly used types and functions: `use inbetween_curves::prelude::*;`.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::arclen::{ArcLengthTable, ConstantSpeed, PathParam, arclen, inv_arclen};
    #[doc(hidden)]
    pub use crate::bezier::{
        CubicBez, CubicPoly, LineBez, Nearest, ParamCurve, QuadBez, de_casteljau,
    };
    #[doc(hidden)]
    pub use crate::error::CurveError;
    #[doc(hidden)]
    pub use crate::graph_curve::{Handle, HandleKind, KeySides, Side};
    #[doc(hidden)]
    pub use crate::hermite::Hermite;
    #[doc(hidden)]
    pub use crate::path::{BezierKnot, BezierPath, Continuity, Path2, PathKey, PathKind};
    #[doc(hidden)]
    pub use crate::speed::{
        SpeedKey, SpeedProfile, key_time_speed, key_times_from_speeds, mean_speeds,
    };
    #[doc(hidden)]
    pub use crate::spline::CatmullRomParam;
    #[doc(hidden)]
    pub use crate::timing::{CubicBezierTiming, Timing, TimingError};
    #[doc(hidden)]
    pub use crate::value::{Interpolate, Oklab, Srgba, interpolate};
    #[doc(hidden)]
    pub use bevy_math::curve::EaseFunction;
}
