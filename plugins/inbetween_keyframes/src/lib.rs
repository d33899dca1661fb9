//! inbetween_keyframes (work in progress).
