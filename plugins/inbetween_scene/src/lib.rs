//! inbetween_scene (work in progress).
