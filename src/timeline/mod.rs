//! Timeline: what happens between keys.
//!
//! This module owns the pure (ECS-free) parts of animating a face between key poses:
//! [`interpolate`] computes the progress from one key pose to the next with a method chosen per key
//! (linear, smoothstep, the paper's data-driven curve, or the learned expected progress), and
//! [`blink`] is a procedural blink layer whose timing is learned from capture. Keys, tracks and
//! playback systems build on these.

pub mod blink;
pub mod interpolate;
