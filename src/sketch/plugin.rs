//! The Bevy side of sketching, usable in a game without the studio: pointer input inside
//! configurable screen areas becomes [`Stroke`]s, each finished stroke is a [`StrokeFinished`]
//! message, and a system recognizes it against the [`ActiveSketchProfile`] and writes the
//! region's recognized weights into the [`SketchLayer`] of every entity marked [`SketchTarget`]
//! (the layer composes over the character's base pose and cutscene, see
//! [`crate::runtime::layers`]).
//!
//! Input is Bevy's own, read as the ordered [`WindowEvent`] messages: every cursor move and left
//! mouse button change, and every [`TouchInput`] phase, one stroke per finger, so several fingers
//! can draw at once. Reading every event (not the cursor's position once a frame) keeps a quick
//! stroke whole at any frame rate: a smile drawn in 0.15 s at 10 frames per second is still a
//! smile. A pen arrives as a touch where the platform reports it so (Windows pointer input, iOS
//! Pencil) and as the mouse elsewhere (X11 and macOS tablets); both paths draw strokes. Bevy's
//! `touch` feature (its `Touches` resource) is not needed. Positions are the window's logical
//! coordinates (origin top-left, y down), which is the [`Stroke`] convention. Platforms give no
//! time per event, so the events of one frame get times spread evenly over that frame.
//!
//! Systems run in `Update`, in [`SketchSystems::Input`] then [`SketchSystems::Recognize`]; the
//! face runtime applies the pose later, in `PostUpdate`. Strokes grow in a buffer kept between
//! frames, so the input system does not allocate per frame.

use bevy::input::ButtonState;
use bevy::input::touch::{TouchInput, TouchPhase};
use bevy::prelude::*;
use bevy::window::WindowEvent;

use super::matcher::RecognitionMode;
use super::profile::{ProfileError, SketchProfile};
use super::recognize::{Recognition, SketchRecognizer};
use super::stroke::{Stroke, StrokePoint};
use crate::face::FaceRegion;
use crate::runtime::SketchLayer;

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

/// Marks an entity whose face follows the sketched strokes (through its [`SketchLayer`]).
#[derive(Component, Clone, Copy, Debug, Default)]
#[require(SketchLayer)]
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
    /// [`StrokeFinished`] to [`SketchLayer`] and [`StrokeRecognized`].
    Recognize,
}

/// Which pointer draws a stroke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pointer {
    Mouse,
    Touch(u64),
}

/// One stroke being drawn.
#[derive(Debug)]
struct StrokeInProgress {
    pointer: Pointer,
    region: FaceRegion,
    stroke: Stroke,
    length: f32,
}

impl StrokeInProgress {
    fn new(pointer: Pointer, region: FaceRegion, position: Vec2, t: f32) -> Self {
        let mut stroke = Stroke::default();
        stroke.points.push(StrokePoint::new(position.x, position.y, t));
        StrokeInProgress { pointer, region, stroke, length: 0.0 }
    }

    #[expect(clippy::neg_cmp_op_on_partial_ord, reason = "a NaN step must fail the test")]
    fn extend(&mut self, position: Vec2, t: f32, min_step: f32) {
        if let Some(last) = self.stroke.points.last() {
            let step = position.distance(Vec2::new(last.x, last.y));
            // Also rejects NaN positions: the comparison is false and the point is skipped.
            if !(step >= min_step) || self.stroke.points.len() >= Stroke::MAX_POINTS {
                return;
            }
            self.length += step;
        }
        self.stroke.points.push(StrokePoint::new(position.x, position.y, t));
    }

    fn finish(self, settings: &SketchInputSettings) -> Option<StrokeFinished> {
        (self.length >= settings.min_length).then_some(StrokeFinished { region: self.region, stroke: self.stroke })
    }
}

/// The strokes being drawn, kept between frames: at most one by the mouse and one per finger
/// or pen, so two fingers can draw both eyes at once.
#[derive(Resource, Debug, Default)]
pub struct SketchInputState {
    active: Vec<StrokeInProgress>,
    /// The mouse cursor's last position and window (from the last cursor move).
    cursor: Option<(Entity, Vec2)>,
    /// The time of the previous input frame (the events of a frame are spread from it to now).
    last_time: Option<f32>,
    /// This frame's pointer events, kept to reuse the allocation.
    frame_events: Vec<WindowEvent>,
}

impl SketchInputState {
    /// The region and points of the first stroke being drawn, if any (for drawing it on screen).
    pub fn current(&self) -> Option<(FaceRegion, &Stroke)> {
        self.in_progress().next()
    }

    /// Every stroke being drawn, oldest first.
    pub fn in_progress(&self) -> impl Iterator<Item = (FaceRegion, &Stroke)> {
        self.active.iter().map(|s| (s.region, &s.stroke))
    }

    fn position_of(&self, pointer: Pointer) -> Option<usize> {
        self.active.iter().position(|s| s.pointer == pointer)
    }

    fn start(&mut self, pointer: Pointer, region: FaceRegion, position: Vec2, t: f32) {
        if let Some(i) = self.position_of(pointer) {
            // A lost release (focus change mid-stroke): the new press starts over.
            self.active.swap_remove(i);
        }
        self.active.push(StrokeInProgress::new(pointer, region, position, t));
    }

    fn extend(&mut self, pointer: Pointer, position: Vec2, t: f32, min_step: f32) {
        if let Some(i) = self.position_of(pointer) {
            self.active[i].extend(position, t, min_step);
        }
    }

    fn finish(&mut self, pointer: Pointer, settings: &SketchInputSettings) -> Option<StrokeFinished> {
        let i = self.position_of(pointer)?;
        // `remove`, not `swap_remove`: keeps the oldest-first order of `in_progress`.
        self.active.remove(i).finish(settings)
    }

    fn cancel(&mut self, pointer: Pointer) {
        self.active.retain(|s| s.pointer != pointer);
    }

    fn touching(&self) -> bool {
        self.active.iter().any(|s| matches!(s.pointer, Pointer::Touch(_)))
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
            // Bevy's winit backend writes `TouchInput` whether or not its `touch` feature
            // (which only adds the `Touches` resource) is on; registering the messages here makes
            // sure they are kept. `add_message` is a no-op if it is registered already.
            .add_message::<TouchInput>()
            .add_message::<WindowEvent>()
            .configure_sets(Update, (SketchSystems::Input, SketchSystems::Recognize).chain())
            .add_systems(Update, collect_strokes.in_set(SketchSystems::Input))
            .add_systems(Update, recognize_strokes.in_set(SketchSystems::Recognize));
    }
}

/// Turns the left mouse button, touches and pens into strokes inside the configured areas, from
/// every [`WindowEvent`] in order (see the module docs).
pub fn collect_strokes(
    settings: Res<SketchInputSettings>,
    mut state: ResMut<SketchInputState>,
    mut events: MessageReader<WindowEvent>,
    windows: Query<&Window>,
    time: Res<Time>,
    mut finished: MessageWriter<StrokeFinished>,
) {
    let state = &mut *state;
    let now = time.elapsed_secs();
    let before = state.last_time.replace(now).unwrap_or(now);
    let mut frame = std::mem::take(&mut state.frame_events);
    frame.clear();
    frame.extend(events.read().filter(|e| {
        matches!(e, WindowEvent::CursorMoved(_) | WindowEvent::TouchInput(_))
            || matches!(e, WindowEvent::MouseButtonInput(b) if b.button == MouseButton::Left)
    }).cloned());
    let count = frame.len().max(1) as f32;
    let size_of = |window: Entity| windows.get(window).map_or(Vec2::ZERO, |w| w.size());
    for (i, event) in frame.iter().enumerate() {
        let t = before + (now - before) * (i + 1) as f32 / count;
        match event {
            WindowEvent::TouchInput(touch) => {
                let pointer = Pointer::Touch(touch.id);
                match touch.phase {
                    TouchPhase::Started => {
                        if let Some(region) = settings.region_at(touch.position, size_of(touch.window)) {
                            state.start(pointer, region, touch.position, t);
                        }
                    }
                    TouchPhase::Moved => state.extend(pointer, touch.position, t, settings.min_step),
                    TouchPhase::Ended => {
                        state.extend(pointer, touch.position, t, settings.min_step);
                        if let Some(message) = state.finish(pointer, &settings) {
                            finished.write(message);
                        }
                    }
                    TouchPhase::Canceled => state.cancel(pointer),
                }
            }
            // The mouse (and pens that the platform reports as a mouse, as X11 and macOS do).
            WindowEvent::CursorMoved(moved) => {
                state.cursor = Some((moved.window, moved.position));
                state.extend(Pointer::Mouse, moved.position, t, settings.min_step);
            }
            WindowEvent::MouseButtonInput(button) => match button.state {
                ButtonState::Pressed => {
                    // Platforms that emulate the mouse from touches would draw each stroke twice.
                    if state.touching() {
                        continue;
                    }
                    let position = match state.cursor {
                        Some((window, p)) if window == button.window => Some(p),
                        _ => windows.get(button.window).ok().and_then(|w| w.cursor_position()),
                    };
                    if let Some(position) = position
                        && let Some(region) = settings.region_at(position, size_of(button.window))
                    {
                        state.start(Pointer::Mouse, region, position, t);
                    }
                }
                ButtonState::Released => {
                    if let Some(message) = state.finish(Pointer::Mouse, &settings) {
                        finished.write(message);
                    }
                }
            },
            _ => {}
        }
    }
    state.frame_events = frame;
}

/// Recognizes each finished stroke and writes the region's weights into every target's
/// [`SketchLayer`], which then claims that region.
pub fn recognize_strokes(
    mut finished: MessageReader<StrokeFinished>,
    profile: Res<ActiveSketchProfile>,
    mut targets: Query<&mut SketchLayer, With<SketchTarget>>,
    mut recognized: MessageWriter<StrokeRecognized>,
) {
    for message in finished.read() {
        match profile.recognizer.recognize(message.region, &message.stroke) {
            Ok(recognition) => {
                for mut layer in &mut targets {
                    layer.set_region(recognition.region, recognition.weights());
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
    use bevy::input::mouse::MouseButtonInput;
    use bevy::window::{PrimaryWindow, WindowResolution};

    fn app() -> App {
        let mut app = App::new();
        app.add_plugins(MinimalPlugins).add_plugins(SketchInputPlugin::default());
        app.world_mut().spawn((
            Window {
                resolution: WindowResolution::new(800, 600),
                ..default()
            },
            PrimaryWindow,
        ));
        app
    }

    fn window(app: &mut App) -> Entity {
        app.world_mut().query_filtered::<Entity, With<PrimaryWindow>>().single(app.world()).unwrap()
    }

    /// The cursor moves, as winit reports it.
    fn set_cursor(app: &mut App, position: Vec2) {
        let window = window(app);
        app.world_mut().write_message(WindowEvent::CursorMoved(bevy::window::CursorMoved { window, position, delta: None }));
    }

    /// The left button goes down or up.
    fn button(app: &mut App, state: ButtonState) {
        let window = window(app);
        app.world_mut().write_message(WindowEvent::MouseButtonInput(MouseButtonInput { button: MouseButton::Left, state, window }));
    }

    #[test]
    fn a_mouse_smile_in_the_mouth_area_makes_the_target_happy() {
        let mut app = app();
        let target = app.world_mut().spawn(SketchTarget).id();
        // A smile (bowed downward on screen) in the lower half: 800 x 600 window.
        let smile = |s: f32| Vec2::new(250.0 + 300.0 * s, 400.0 + 80.0 * (std::f32::consts::PI * s).sin());
        set_cursor(&mut app, smile(0.0));
        button(&mut app, ButtonState::Pressed);
        app.update();
        for i in 1..=40 {
            set_cursor(&mut app, smile(i as f32 / 40.0));
            app.update();
        }
        button(&mut app, ButtonState::Released);
        app.update();
        let pose = &app.world().get::<SketchLayer>(target).unwrap().pose;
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

    fn touch(app: &mut App, id: u64, phase: TouchPhase, position: Vec2) {
        let window = window(app);
        app.world_mut().write_message(WindowEvent::TouchInput(TouchInput { phase, position, window, force: None, id }));
    }

    #[test]
    fn a_whole_stroke_within_one_frame_keeps_every_event() {
        // A quick smile at a low frame rate: press, 40 moves and release all arrive in one frame.
        let mut app = app();
        let target = app.world_mut().spawn(SketchTarget).id();
        app.update();
        let smile = |s: f32| Vec2::new(250.0 + 300.0 * s, 400.0 + 80.0 * (std::f32::consts::PI * s).sin());
        set_cursor(&mut app, smile(0.0));
        button(&mut app, ButtonState::Pressed);
        for i in 1..=40 {
            set_cursor(&mut app, smile(i as f32 / 40.0));
        }
        button(&mut app, ButtonState::Released);
        app.update();
        let sent = finished_strokes(&mut app);
        assert_eq!(sent.len(), 1);
        assert_eq!(sent[0].stroke.points.len(), 41, "every cursor event is a point");
        let times: Vec<f32> = sent[0].stroke.points.iter().map(|p| p.t).collect();
        assert!(times.windows(2).all(|w| w[1] > w[0]), "times spread over the frame: {times:?}");
        let pose = &app.world().get::<SketchLayer>(target).unwrap().pose;
        assert_eq!(pose.dominant_expression(FaceRegion::Mouth), Expression::Happy, "{:?}", pose.expressions);
    }

    fn finished_strokes(app: &mut App) -> Vec<StrokeFinished> {
        let messages = app.world().resource::<Messages<StrokeFinished>>();
        messages.iter_current_update_messages().cloned().collect()
    }

    #[test]
    fn two_fingers_draw_both_eyes_at_once_and_a_canceled_touch_draws_nothing() {
        let mut app = app();
        let target = app.world_mut().spawn(SketchTarget).id();
        // Finger 1 in the viewer's right half (the character's left eye), finger 2 in the
        // left half; both draw a raised arc (a happy eye, y down on screen) in the same frames.
        let arc = |x0: f32, s: f32| Vec2::new(x0 + 160.0 * s, 200.0 - 50.0 * (std::f32::consts::PI * s).sin());
        touch(&mut app, 1, TouchPhase::Started, arc(520.0, 0.0));
        touch(&mut app, 2, TouchPhase::Started, arc(120.0, 0.0));
        touch(&mut app, 3, TouchPhase::Started, Vec2::new(400.0, 500.0));
        app.update();
        assert_eq!(app.world().resource::<SketchInputState>().in_progress().count(), 3);
        let mut sent = Vec::new();
        for i in 1..=30 {
            let s = i as f32 / 30.0;
            touch(&mut app, 1, TouchPhase::Moved, arc(520.0, s));
            touch(&mut app, 2, TouchPhase::Moved, arc(120.0, s));
            touch(&mut app, 3, TouchPhase::Moved, Vec2::new(400.0 + 5.0 * i as f32, 500.0));
            app.update();
            sent.extend(finished_strokes(&mut app));
        }
        touch(&mut app, 1, TouchPhase::Ended, arc(520.0, 1.0));
        touch(&mut app, 2, TouchPhase::Ended, arc(120.0, 1.0));
        touch(&mut app, 3, TouchPhase::Canceled, Vec2::new(550.0, 500.0));
        app.update();
        sent.extend(finished_strokes(&mut app));
        let regions: Vec<FaceRegion> = sent.iter().map(|m| m.region).collect();
        assert_eq!(regions, vec![FaceRegion::LeftEye, FaceRegion::RightEye], "the canceled touch sends nothing");
        assert!(sent.iter().all(|m| m.stroke.points.len() == 31), "every touch point is kept");
        assert_eq!(app.world().resource::<SketchInputState>().in_progress().count(), 0);
        let pose = &app.world().get::<SketchLayer>(target).unwrap().pose;
        assert_eq!(pose.dominant_expression(FaceRegion::LeftEye), Expression::Happy, "{:?}", pose.expressions);
        assert_eq!(pose.dominant_expression(FaceRegion::RightEye), Expression::Happy, "{:?}", pose.expressions);
        assert_eq!(pose.dominant_expression(FaceRegion::Mouth), Expression::Neutral, "the canceled mouth stroke changes nothing");
    }

    #[test]
    fn a_mouse_press_while_a_finger_draws_is_taken_as_touch_emulation_and_ignored() {
        let mut app = app();
        touch(&mut app, 7, TouchPhase::Started, Vec2::new(300.0, 450.0));
        set_cursor(&mut app, Vec2::new(300.0, 450.0));
        button(&mut app, ButtonState::Pressed);
        app.update();
        assert_eq!(app.world().resource::<SketchInputState>().in_progress().count(), 1);
        // NaN positions from a broken driver are skipped, not recorded.
        touch(&mut app, 7, TouchPhase::Moved, Vec2::new(f32::NAN, 450.0));
        touch(&mut app, 7, TouchPhase::Moved, Vec2::new(400.0, 450.0));
        touch(&mut app, 7, TouchPhase::Ended, Vec2::new(500.0, 450.0));
        button(&mut app, ButtonState::Released);
        app.update();
        let sent = finished_strokes(&mut app);
        assert_eq!(sent.len(), 1);
        assert_eq!(sent[0].region, FaceRegion::Mouth);
        assert!(sent[0].stroke.points.iter().all(|p| p.x.is_finite()));
        assert_eq!(sent[0].stroke.points.len(), 3);
    }

    #[test]
    fn taps_and_strokes_outside_the_areas_are_ignored() {
        let mut app = app();
        app.world_mut().resource_mut::<SketchInputSettings>().areas[FaceRegion::Mouth.index()] =
            Rect::new(0.0, 0.9, 0.1, 1.0);
        let target = app.world_mut().spawn(SketchTarget).id();
        // Starts in the top-left (right eye area) but is a tap: too short to send.
        set_cursor(&mut app, Vec2::new(100.0, 100.0));
        button(&mut app, ButtonState::Pressed);
        app.update();
        set_cursor(&mut app, Vec2::new(102.0, 100.0));
        button(&mut app, ButtonState::Released);
        app.update();
        assert_eq!(*app.world().get::<SketchLayer>(target).unwrap(), SketchLayer::default());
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
