//! The studio's 3D view: its cameras, the orbit controls, and fitting the 3D camera into the free
//! rectangle between the panels.
//!
//! Two cameras of the studio's own, so a game's cameras are never touched: a UI camera (drawing
//! nothing but egui, over the whole window, last) that holds the primary egui context, and the
//! 3D camera, marked [`StudioCamera`], whose viewport is the central rectangle, so the face is
//! large in the area the panels leave free (as bevy_egui's side-panel example does; the egui
//! context must not live on that camera, or the panels would shrink with its viewport). An app
//! may spawn its own `StudioCamera` (the studio example does, with its light); otherwise the
//! studio spawns one while it is open and removes it when it closes.
//!
//! Alt+click in the 3D view makes the eyes look there from the playhead (a gaze key at a point
//! halfway between the face and the camera, under the pointer; see [`click_to_look`]).
//!
//! The orbit camera turns around the face with a left or right drag and zooms with the wheel,
//! only while the pointer is over the 3D view: not over a panel (the panels' rectangle is known
//! from the layout) and not while egui wants the pointer (a window, a popup, a widget drag).

use bevy::camera::{CameraOutputMode, Viewport, visibility::RenderLayers};
use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll, MouseScrollUnit};
use bevy::prelude::*;
use bevy::render::render_resource::BlendState;
use bevy::window::PrimaryWindow;
use bevy_egui::PrimaryEguiContext;

use crate::runtime::{FaceBinding, FrameFace, face_bounds, face_focus};

use super::resources::{StudioOpen, StudioSettings, StudioStage};
use super::state::StudioState;

/// The studio's 3D camera (the studio sets its viewport, frames the face and orbits it).
#[derive(Component, Clone, Copy, Debug, Default, Reflect)]
#[reflect(Component, Default)]
pub struct StudioCamera;

/// A `StudioCamera` the studio spawned itself (removed when it closes).
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct StudioOwnedCamera;

/// The camera that draws the studio's egui over everything.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct StudioUiCamera;

/// Orbit state of a `StudioCamera`: it looks at `focus` from `distance` away, at `yaw` around the
/// vertical and `pitch` above the horizontal (radians; yaw 0 looks from +Z, the way glTF faces).
#[derive(Component, Clone, Copy, Debug, Reflect)]
#[reflect(Component)]
pub struct OrbitCamera {
    /// The point looked at.
    pub focus: Vec3,
    /// Distance from it.
    pub distance: f32,
    /// Turn around the vertical.
    pub yaw: f32,
    /// Angle above the horizontal.
    pub pitch: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera { focus: Vec3::ZERO, distance: 2.0, yaw: 0.0, pitch: 0.0 }
    }
}

impl OrbitCamera {
    /// The camera's transform for this orbit.
    pub fn transform(&self) -> Transform {
        let offset = Vec3::new(self.pitch.cos() * self.yaw.sin(), self.pitch.sin(), self.pitch.cos() * self.yaw.cos()) * self.distance;
        Transform::from_translation(self.focus + offset).looking_at(self.focus, Vec3::Y)
    }

    /// The orbit that gives a camera at `eye` looking at `focus`.
    pub fn looking(eye: Vec3, focus: Vec3) -> OrbitCamera {
        let d = eye - focus;
        let distance = d.length().max(1e-4);
        OrbitCamera { focus, distance, yaw: d.x.atan2(d.z), pitch: (d.y / distance).clamp(-1.0, 1.0).asin() }
    }
}

/// Spawns the UI camera unless an app made its own primary egui context.
pub fn spawn_ui_camera(mut commands: Commands, existing: Query<(), With<PrimaryEguiContext>>) {
    if !existing.is_empty() {
        return;
    }
    commands.spawn((
        Name::new("studio UI camera"),
        StudioUiCamera,
        PrimaryEguiContext,
        Camera2d,
        // draws nothing of the world: only egui
        RenderLayers::none(),
        Camera {
            order: 100,
            output_mode: CameraOutputMode::Write { blend_state: Some(BlendState::ALPHA_BLENDING), clear_color: ClearColorConfig::None },
            clear_color: ClearColorConfig::Custom(Color::NONE),
            ..default()
        },
    ));
}

/// While the studio is open, a `StudioCamera` exists (the app's, or one of its own); when it
/// closes, its own is removed.
pub fn ensure_studio_camera(
    open: Res<StudioOpen>,
    settings: Res<StudioSettings>,
    cameras: Query<Entity, With<StudioCamera>>,
    owned: Query<Entity, With<StudioOwnedCamera>>,
    mut stage: ResMut<StudioStage>,
    mut commands: Commands,
) {
    if open.0 && cameras.is_empty() {
        commands.spawn((
            Name::new("studio camera"),
            StudioCamera,
            StudioOwnedCamera,
            Camera3d::default(),
            Camera { order: 50, clear_color: ClearColorConfig::Custom(settings.background), ..default() },
            Transform::from_xyz(0.0, 0.0, 2.0),
        ));
        stage.frame_pending = true;
        stage.viewport_frames = 0;
    }
    if !open.0 {
        for camera in &owned {
            commands.entity(camera).despawn();
        }
    }
}

/// Fits every `StudioCamera` into the free rectangle between the panels.
pub fn apply_viewport(
    open: Res<StudioOpen>,
    state: Res<StudioState>,
    windows: Query<&Window, With<PrimaryWindow>>,
    mut cameras: Query<&mut Camera, With<StudioCamera>>,
    mut stage: ResMut<StudioStage>,
) {
    let Ok(window) = windows.single() else { return };
    let viewport = match (open.0, state.ui.viewport_rect) {
        (true, Some(rect)) if rect.width() >= 2.0 && rect.height() >= 2.0 => {
            let scale = window.scale_factor();
            let (w, h) = (window.physical_width(), window.physical_height());
            let x = ((rect.left() * scale).round().max(0.0) as u32).min(w.saturating_sub(1));
            let y = ((rect.top() * scale).round().max(0.0) as u32).min(h.saturating_sub(1));
            let size = UVec2::new(
                ((rect.width() * scale).round() as u32).clamp(1, w - x),
                ((rect.height() * scale).round() as u32).clamp(1, h - y),
            );
            Some(Viewport { physical_position: UVec2::new(x, y), physical_size: size, ..default() })
        }
        _ => None,
    };
    let mut any = false;
    for mut camera in &mut cameras {
        any = true;
        let same = match (&camera.viewport, &viewport) {
            (Some(a), Some(b)) => a.physical_position == b.physical_position && a.physical_size == b.physical_size,
            (None, None) => true,
            _ => false,
        };
        if !same {
            camera.viewport = viewport.clone();
        }
    }
    if any && viewport.is_some() {
        stage.viewport_frames = stage.viewport_frames.saturating_add(1);
    }
}

/// Room around the face when framed: the face is what the studio is about.
pub const FACE_MARGIN: f32 = 1.12;

/// Frames the face once the viewport has its size (the framing reads the camera's aspect).
pub fn frame_when_ready(
    mut stage: ResMut<StudioStage>,
    cameras: Query<Entity, With<StudioCamera>>,
    mut frames: Query<&mut FrameFace>,
    mut commands: Commands,
) {
    let Some(character) = stage.character else { return };
    if !stage.frame_pending || stage.viewport_frames < 3 {
        return;
    }
    for camera in &cameras {
        match frames.get_mut(camera) {
            Ok(mut frame) => {
                frame.character = character;
                frame.framed = false;
            }
            Err(_) => {
                commands.entity(camera).insert((FrameFace { margin: FACE_MARGIN, ..FrameFace::new(character) }, OrbitCamera::default()));
            }
        }
    }
    stage.frame_pending = false;
}

/// After `FrameFace` placed a camera, the orbit starts from there, around the face's centre.
#[allow(clippy::type_complexity)]
pub fn orbit_from_framing(
    mut cameras: Query<(&FrameFace, &Transform, &mut OrbitCamera), (With<StudioCamera>, Changed<FrameFace>)>,
    bindings: Query<&FaceBinding>,
    children: Query<&Children>,
    meshes: Query<(&bevy::camera::primitives::Aabb, &GlobalTransform)>,
) {
    for (frame, transform, mut orbit) in &mut cameras {
        if !frame.framed {
            continue;
        }
        if let Some((min, max)) = face_bounds(frame.character, &bindings, &children, &meshes) {
            let (center, _) = face_focus(min, max);
            *orbit = OrbitCamera::looking(transform.translation, center);
        }
    }
}

/// Left or right drag turns around the face, the wheel zooms (see the module docs).
#[allow(clippy::too_many_arguments)]
pub fn orbit_camera(
    open: Res<StudioOpen>,
    state: Res<StudioState>,
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    windows: Query<&Window, With<PrimaryWindow>>,
    mut cameras: Query<(&mut OrbitCamera, &mut Transform, &FrameFace), With<StudioCamera>>,
    mut dragging: Local<bool>,
) {
    if !open.0 {
        return;
    }
    let Ok(window) = windows.single() else { return };
    let inside = match (window.cursor_position(), state.ui.viewport_rect) {
        (Some(p), Some(rect)) => rect.contains(bevy_egui::egui::pos2(p.x, p.y)),
        _ => false,
    };
    let pressed = buttons.just_pressed(MouseButton::Left) || buttons.just_pressed(MouseButton::Right);
    if pressed {
        *dragging = inside;
    }
    if !(buttons.pressed(MouseButton::Left) || buttons.pressed(MouseButton::Right)) {
        *dragging = false;
    }
    let zoom = if inside {
        match scroll.unit {
            MouseScrollUnit::Line => scroll.delta.y,
            MouseScrollUnit::Pixel => scroll.delta.y / 40.0,
        }
    } else {
        0.0
    };
    let turn = if *dragging { motion.delta } else { Vec2::ZERO };
    if turn == Vec2::ZERO && zoom == 0.0 {
        return;
    }
    for (mut orbit, mut transform, frame) in &mut cameras {
        if !frame.framed {
            continue;
        }
        orbit.yaw -= turn.x * 0.008;
        orbit.pitch = (orbit.pitch + turn.y * 0.008).clamp(-1.4, 1.4);
        orbit.distance = (orbit.distance * (1.0 - 0.1 * zoom).clamp(0.5, 1.5)).max(1e-3);
        *transform = orbit.transform();
    }
}

/// The point an Alt+click at `cursor` (window, logical pixels) asks the eyes to look at, in the
/// character's head frame (its own axes, from the point between its eyes): on the ray under the
/// pointer, where it crosses the plane across the view halfway from the camera to the eyes, so a
/// click beside the face looks aside at about the viewer's distance.
pub fn look_point(camera: &Camera, camera_place: &GlobalTransform, cursor: Vec2, eyes: Vec3, character: &GlobalTransform) -> Option<[f32; 3]> {
    let ray = camera.viewport_to_world(camera_place, cursor).ok()?;
    let forward = camera_place.forward().as_vec3();
    let depth = 0.5 * (eyes - camera_place.translation()).dot(forward);
    let along = ray.direction.dot(forward);
    if depth <= 0.0 || along <= 1e-6 {
        return None; // the face is behind the camera
    }
    // the ray starts on the near plane, not at the camera
    let from_origin = depth - (ray.origin - camera_place.translation()).dot(forward);
    let world = ray.origin + ray.direction * (from_origin / along);
    let to_character = character.affine().inverse();
    let local = to_character.transform_point3(world) - to_character.transform_point3(eyes);
    Some(local.to_array())
}

/// Alt+click in the 3D view: a gaze key at the playhead looking at the clicked point
/// ([`look_point`]).
#[allow(clippy::too_many_arguments)]
pub fn click_to_look(
    open: Res<StudioOpen>,
    stage: Res<StudioStage>,
    mut state: ResMut<StudioState>,
    buttons: Res<ButtonInput<MouseButton>>,
    keys: Res<ButtonInput<KeyCode>>,
    windows: Query<&Window, With<PrimaryWindow>>,
    cameras: Query<(&Camera, &GlobalTransform), With<StudioCamera>>,
    places: Query<&GlobalTransform>,
    bindings: Query<&FaceBinding>,
    children: Query<&Children>,
    meshes: Query<(&bevy::camera::primitives::Aabb, &GlobalTransform)>,
) {
    if !open.0 || !buttons.just_pressed(MouseButton::Left) || !keys.any_pressed([KeyCode::AltLeft, KeyCode::AltRight]) {
        return;
    }
    let (Ok(window), Some(character)) = (windows.single(), stage.character) else { return };
    let Some(cursor) = window.cursor_position() else { return };
    if !state.ui.viewport_rect.is_some_and(|r| r.contains(bevy_egui::egui::pos2(cursor.x, cursor.y))) {
        return;
    }
    let (Ok((camera, camera_place)), Ok(place)) = (cameras.single(), places.get(character)) else { return };
    let Some((min, max)) = face_bounds(character, &bindings, &children, &meshes) else { return };
    let eyes = crate::runtime::estimated_eyes_center(min, max);
    if let Some(point) = look_point(camera, camera_place, cursor, eyes, place) {
        state.look_at_point(point);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_orbit_reproduces_the_camera_it_starts_from() {
        let eye = Vec3::new(0.3, 1.8, 1.2);
        let focus = Vec3::new(0.0, 1.6, 0.05);
        let orbit = OrbitCamera::looking(eye, focus);
        let t = orbit.transform();
        assert!((t.translation - eye).length() < 1e-4, "{:?}", t.translation);
        assert!(t.forward().dot((focus - eye).normalize()) > 0.9999);
        let front = OrbitCamera { focus, distance: 1.0, yaw: 0.0, pitch: 0.0 }.transform();
        assert!((front.translation - (focus + Vec3::Z)).length() < 1e-5, "yaw 0 looks from +Z");
    }

    #[test]
    fn a_click_beside_the_face_looks_aside_halfway_to_the_viewer() {
        let mut camera = Camera::default();
        camera.computed.clip_from_view = Mat4::perspective_infinite_reverse_rh(30f32.to_radians(), 1280.0 / 720.0, 0.05);
        camera.computed.target_info = Some(bevy::camera::RenderTargetInfo { physical_size: UVec2::new(1280, 720), scale_factor: 1.0 });
        let eyes = Vec3::new(0.0, 0.2, 0.06);
        let place = GlobalTransform::from(Transform::from_translation(eyes + Vec3::Z).looking_at(eyes, Vec3::Y));
        let character = GlobalTransform::from(Transform::from_xyz(0.0, 0.0, 0.0));
        // the middle of the view: straight at the viewer, halfway
        let p = look_point(&camera, &place, Vec2::new(640.0, 360.0), eyes, &character).unwrap();
        assert!(p[0].abs() < 1e-4 && p[1].abs() < 1e-4 && (p[2] - 0.5).abs() < 1e-3, "{p:?}");
        // the viewer's left is the character's right (-X): a positive yaw; the top is up
        let p = look_point(&camera, &place, Vec2::new(200.0, 150.0), eyes, &character).unwrap();
        let [yaw, pitch] = crate::gaze::look_at::yaw_pitch_from_dir(p).unwrap();
        assert!(yaw > 0.2 && pitch < -0.1, "yaw {yaw} pitch {pitch} from {p:?}");
        // a character turned to face +X: the same click is in its own frame
        let turned = GlobalTransform::from(Transform::from_rotation(Quat::from_rotation_y(std::f32::consts::FRAC_PI_2)));
        let q = look_point(&camera, &place, Vec2::new(640.0, 360.0), eyes, &turned).unwrap();
        assert!((q[0] + 0.5).abs() < 1e-3, "the viewer is on the turned character's right (-X): {q:?}");
    }
}
