//! The Bevy side of sketching, usable in a game without the studio: pointer input inside
//! configurable screen areas becomes [`Stroke`]s, each finished stroke is a [`StrokeFinished`]
//! message, and a system recognizes it against the [`ActiveSketchProfile`] and updates the
//! [`FacePose`] of every entity marked [`SketchTarget`].
//!
//! Input is Bevy's own: the left mouse button with the primary window's cursor position, and
//! [`Touches`] (a pen arrives as a touch where winit reports it so). `Touches` is only filled when
//! Bevy's `touch` feature is on; without it the touch path is simply idle. Positions are the
//! window's logical coordinates (origin top-left, y down), which is the [`Stroke`] convention.
//!
//! Systems run in `Update`, in [`SketchSystems::Input`] then [`SketchSystems::Recognize`]; the
//! face runtime applies the pose later, in `PostUpdate`. Strokes grow in a buffer kept between
//! frames, so the input system does not allocate per frame.

use bevy::input::touch::Touches;
use bevy::prelude::*;
use bevy::window::PrimaryWindow;

use super::matcher::RecognitionMode;
use super::profile::{ProfileError, SketchProfile};
use super::recognize::{Recognition, SketchRecognizer};
use super::stroke::{Stroke, StrokePoint};
use crate::face::{FacePose, FaceRegion};

/// Where each region's stroke may start, as rectangles in normalised window coordinates
/// (0..1 both ways, origin top-left, y down), and when a stroke counts.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct SketchInputSettings {
    /// `areas[region.index()]`: a stroke that starts inside belongs to that region (the first
    /// area that contains the start wins). It may leave the area while drawing.
    pub areas: [Rect; FaceRegion::COUNT],
    /// Shortest path, in logical pixels, of a stroke that is sent; shorter ones are taps.
    pub min_length: f32,
    /// Least distance, in logical pixels, between two recorded points.
    pub min_step: f32,
}

impl Default for SketchInputSettings {
    /// The character faces the viewer: its left eye is on the viewer's right. Upper half: right
    /// eye on the left, left eye on the right; lower half: mouth.
    fn default() -> Self {
        SketchInputSettings {
            areas: [
                Rect::new(0.5, 0.0, 1.0, 0.5),
                Rect::new(0.0, 0.0, 0.5, 0.5),
                Rect::new(0.0, 0.5, 1.0, 1.0),
            ],
            min_length: 8.0,
            min_step: 1.0,
        }
    }
}

impl SketchInputSettings {
    /// The region whose area contains `position` (logical pixels) in a window of `size`.
    pub fn region_at(&self, position: Vec2, size: Vec2) -> Option<FaceRegion> {
        if size.x <= 0.0 || size.y <= 0.0 {
            return None;
        }
        let normalised = position / size;
        FaceRegion::ALL
            .into_iter()
            .find(|r| self.areas[r.index()].contains(normalised))
    }
}

/// A stroke finished inside a region's area.
#[derive(Message, Clone, Debug, PartialEq)]
pub struct StrokeFinished {
    /// The region the stroke was drawn for.
    pub region: FaceRegion,
    /// The stroke, in window logical pixels (y down), `t` in seconds of `Time` (app time).
    pub stroke: Stroke,
}

/// A finished stroke was recognized (for UIs that show the ranking).
#[derive(Message, Clone, Debug, PartialEq)]
pub struct StrokeRecognized {
    /// The ranking of every expression of the region.
    pub recognition: Recognition,
}

/// Marks an entity whose [`FacePose`] follows the sketched strokes.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct SketchTarget;

/// The profile in use and its recognizer (templates described once).
#[derive(Resource, Clone, Debug)]
pub struct ActiveSketchProfile {
    profile: SketchProfile,
    recognizer: SketchRecognizer,
}

impl ActiveSketchProfile {
    /// Uses `profile` in `mode`.
    pub fn new(profile: SketchProfile, mode: RecognitionMode) -> Result<Self, ProfileError> {
        let recognizer = SketchRecognizer::new(&profile, mode)?;
        Ok(ActiveSketchProfile { profile, recognizer })
    }

    /// The profile.
    pub fn profile(&self) -> &SketchProfile {
        &self.profile
    }

    /// The recognizer built from it.
    pub fn recognizer(&self) -> &SketchRecognizer {
        &self.recognizer
    }
}

impl Default for ActiveSketchProfile {
    /// The default profile in best mode.
    fn default() -> Self {
        ActiveSketchProfile::new(SketchProfile::default_profile(), RecognitionMode::Best)
            .expect("the default profile's strokes are valid")
    }
}

/// System sets of sketching, in `Update`.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SketchSystems {
    /// Pointer input to [`StrokeFinished`].
    Input,
    /// [`StrokeFinished`] to [`FacePose`] and [`StrokeRecognized`].
    Recognize,
}

/// Which pointer draws the current stroke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pointer {
    Mouse,
    Touch(u64),
}

/// The stroke being drawn, kept between frames.
#[derive(Resource, Debug, Default)]
pub struct SketchInputState {
    drawing: Option<(Pointer, FaceRegion)>,
    stroke: Stroke,
    length: f32,
}

impl SketchInputState {
    /// The region and points of the stroke being drawn, if any (for drawing it on screen).
    pub fn current(&self) -> Option<(FaceRegion, &Stroke)> {
        self.drawing.map(|(_, region)| (region, &self.stroke))
    }

    fn start(&mut self, pointer: Pointer, region: FaceRegion, position: Vec2, t: f32) {
        self.drawing = Some((pointer, region));
        self.stroke.points.clear();
        self.stroke
            .points
            .push(StrokePoint::new(position.x, position.y, t));
        self.length = 0.0;
    }

    fn extend(&mut self, position: Vec2, t: f32, min_step: f32) {
        if let Some(last) = self.stroke.points.last() {
            let step = position.distance(Vec2::new(last.x, last.y));
            if step < min_step || self.stroke.points.len() >= Stroke::MAX_POINTS {
                return;
            }
            self.length += step;
        }
        self.stroke
            .points
            .push(StrokePoint::new(position.x, position.y, t));
    }

    fn finish(&mut self, settings: &SketchInputSettings) -> Option<StrokeFinished> {
        let (_, region) = self.drawing.take()?;
        if self.length < settings.min_length {
            self.stroke.points.clear();
            return None;
        }
        // The message owns the points; the buffer starts again (one allocation per stroke).
        Some(StrokeFinished {
            region,
            stroke: std::mem::take(&mut self.stroke),
        })
    }
}

/// Adds sketch input and recognition. Insert your own [`ActiveSketchProfile`] to use a user's
/// profile (the default profile in best mode is used otherwise).
#[derive(Default)]
pub struct SketchInputPlugin {
    /// Initial input settings (also a resource, changeable at run time).
    pub settings: SketchInputSettings,
}

impl Plugin for SketchInputPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(self.settings.clone())
            .init_resource::<SketchInputState>()
            .init_resource::<ActiveSketchProfile>()
            .add_message::<StrokeFinished>()
            .add_message::<StrokeRecognized>()
            .configure_sets(Update, (SketchSystems::Input, SketchSystems::Recognize).chain())
            .add_systems(Update, collect_strokes.in_set(SketchSystems::Input))
            .add_systems(Update, recognize_strokes.in_set(SketchSystems::Recognize));
    }
}

/// Turns the left mouse button and touches into strokes inside the configured areas.
pub fn collect_strokes(
    settings: Res<SketchInputSettings>,
    mut state: ResMut<SketchInputState>,
    mouse: Option<Res<ButtonInput<MouseButton>>>,
    touches: Option<Res<Touches>>,
    windows: Query<&Window, With<PrimaryWindow>>,
    time: Res<Time>,
    mut finished: MessageWriter<StrokeFinished>,
) {
    let t = time.elapsed_secs();
    let window = windows.single().ok();
    let size = window.map_or(Vec2::ZERO, |w| w.size());
    let cursor = window.and_then(|w| w.cursor_position());

    match state.drawing {
        None => {
            if let (Some(mouse), Some(position)) = (&mouse, cursor)
                && mouse.just_pressed(MouseButton::Left)
                && let Some(region) = settings.region_at(position, size)
            {
                state.start(Pointer::Mouse, region, position, t);
            } else if let Some(touches) = &touches {
                for touch in touches.iter_just_pressed() {
                    if let Some(region) = settings.region_at(touch.position(), size) {
                        state.start(Pointer::Touch(touch.id()), region, touch.position(), t);
                        break;
                    }
                }
            }
        }
        Some((Pointer::Mouse, _)) => {
            if let Some(position) = cursor {
                state.extend(position, t, settings.min_step);
            }
            let released = mouse.as_ref().is_none_or(|m| !m.pressed(MouseButton::Left));
            if released && let Some(message) = state.finish(&settings) {
                finished.write(message);
            }
        }
        Some((Pointer::Touch(id), _)) => {
            let Some(touches) = &touches else {
                state.drawing = None;
                return;
            };
            if let Some(touch) = touches.get_pressed(id) {
                state.extend(touch.position(), t, settings.min_step);
            } else if touches.just_canceled(id) {
                state.drawing = None;
            } else if let Some(message) = state.finish(&settings) {
                finished.write(message);
            }
        }
    }
}

/// Recognizes each finished stroke and writes the region's weights into every target's pose.
pub fn recognize_strokes(
    mut finished: MessageReader<StrokeFinished>,
    profile: Res<ActiveSketchProfile>,
    mut targets: Query<&mut FacePose, With<SketchTarget>>,
    mut recognized: MessageWriter<StrokeRecognized>,
) {
    for message in finished.read() {
        match profile.recognizer.recognize(message.region, &message.stroke) {
            Ok(recognition) => {
                for mut pose in &mut targets {
                    SketchRecognizer::apply(&recognition, &mut pose);
                }
                recognized.write(StrokeRecognized { recognition });
            }
            Err(error) => warn!("sketch stroke ignored: {error}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::Expression;
    use bevy::window::WindowResolution;

    fn app() -> App {
        let mut app = App::new();
        app.add_plugins(MinimalPlugins)
            .init_resource::<ButtonInput<MouseButton>>()
            .add_plugins(SketchInputPlugin::default());
        app.world_mut().spawn((
            Window {
                resolution: WindowResolution::new(800, 600),
                ..default()
            },
            PrimaryWindow,
        ));
        app
    }

    fn set_cursor(app: &mut App, position: Vec2) {
        let mut windows = app
            .world_mut()
            .query_filtered::<&mut Window, With<PrimaryWindow>>();
        windows
            .single_mut(app.world_mut())
            .unwrap()
            .set_cursor_position(Some(position));
    }

    fn mouse(app: &mut App, f: impl FnOnce(&mut ButtonInput<MouseButton>)) {
        let mut input = app.world_mut().resource_mut::<ButtonInput<MouseButton>>();
        input.clear();
        f(&mut input);
    }

    #[test]
    fn a_mouse_smile_in_the_mouth_area_makes_the_target_happy() {
        let mut app = app();
        let target = app.world_mut().spawn((FacePose::default(), SketchTarget)).id();
        // A smile (bowed downward on screen) in the lower half: 800 x 600 window.
        let smile = |s: f32| Vec2::new(250.0 + 300.0 * s, 400.0 + 80.0 * (std::f32::consts::PI * s).sin());
        set_cursor(&mut app, smile(0.0));
        mouse(&mut app, |m| m.press(MouseButton::Left));
        app.update();
        for i in 1..=40 {
            set_cursor(&mut app, smile(i as f32 / 40.0));
            mouse(&mut app, |_| {});
            app.update();
        }
        mouse(&mut app, |m| m.release(MouseButton::Left));
        app.update();
        let pose = app.world().get::<FacePose>(target).unwrap();
        assert_eq!(
            pose.dominant_expression(FaceRegion::Mouth),
            Expression::Happy,
            "{:?}",
            pose.expressions
        );
        assert_eq!(
            pose.dominant_expression(FaceRegion::LeftEye),
            Expression::Neutral,
            "other regions untouched"
        );
    }

    #[test]
    fn taps_and_strokes_outside_the_areas_are_ignored() {
        let mut app = app();
        app.world_mut().resource_mut::<SketchInputSettings>().areas[FaceRegion::Mouth.index()] =
            Rect::new(0.0, 0.9, 0.1, 1.0);
        let target = app.world_mut().spawn((FacePose::default(), SketchTarget)).id();
        // Starts in the top-left (right eye area) but is a tap: too short to send.
        set_cursor(&mut app, Vec2::new(100.0, 100.0));
        mouse(&mut app, |m| m.press(MouseButton::Left));
        app.update();
        set_cursor(&mut app, Vec2::new(102.0, 100.0));
        mouse(&mut app, |m| m.release(MouseButton::Left));
        app.update();
        assert_eq!(*app.world().get::<FacePose>(target).unwrap(), FacePose::default());
        let settings = SketchInputSettings::default();
        assert_eq!(
            settings.region_at(Vec2::new(700.0, 100.0), Vec2::new(800.0, 600.0)),
            Some(FaceRegion::LeftEye)
        );
        assert_eq!(
            settings.region_at(Vec2::new(100.0, 100.0), Vec2::new(800.0, 600.0)),
            Some(FaceRegion::RightEye)
        );
        assert_eq!(settings.region_at(Vec2::new(100.0, 500.0), Vec2::ZERO), None);
    }
}
