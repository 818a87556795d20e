//! Widget state kept between frames in egui's memory, as egui's own widgets keep theirs: each
//! panel owns what it remembers (a stroke being drawn, a gesture on the timeline, a draft script,
//! cached curves), so [`StudioState`](super::StudioState) holds the document and the studio's
//! flow, not the widgets' caches. Imports nothing of the studio.

use bevy_egui::egui;

/// Takes the value stored under `id` out of egui's memory (the default if there is none),
/// leaving the default in its place; [`put`] puts it back without allocating.
pub fn take<T: Clone + Default + Send + Sync + 'static>(ctx: &egui::Context, id: egui::Id) -> T {
    ctx.data_mut(|d| std::mem::take(d.get_temp_mut_or_default::<T>(id)))
}

/// Stores `value` under `id` (into the slot [`take`] left, so no new allocation once it exists).
pub fn put<T: Clone + Default + Send + Sync + 'static>(ctx: &egui::Context, id: egui::Id, value: T) {
    ctx.data_mut(|d| *d.get_temp_mut_or_default::<T>(id) = value);
}

/// What `f` makes of the value stored under `id` (the default if there is none), read in place:
/// nothing is copied. `f` must not call into egui (its memory is locked meanwhile).
pub fn peek<T: Clone + Default + Send + Sync + 'static, R>(ctx: &egui::Context, id: egui::Id, f: impl FnOnce(&T) -> R) -> R {
    ctx.data_mut(|d| f(d.get_temp_mut_or_default::<T>(id)))
}

/// A copy of the value stored under `id`, if any.
pub fn get<T: Clone + Send + Sync + 'static>(ctx: &egui::Context, id: egui::Id) -> Option<T> {
    ctx.data(|d| d.get_temp(id))
}
