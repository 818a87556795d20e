//! Headless contact sheets rendered by Bevy itself: one scene with a copy of the character per
//! cell, each posed with a [`FacePose`] through [`SketchFacePlugin`], each seen by its own camera
//! drawing into its own viewport of one image (no window: render-to-image, which works on Mesa's
//! CPU Vulkan driver). The app is pumped by hand, like Bevy's
//! `externally_driven_headless_renderer` example, until every character is bound and posed,
//! then one screenshot of the image is read back and labelled with the bitmap font.
//!
//! Used by `examples/gallery` and by `tests/render.rs`.

use std::panic::AssertUnwindSafe;
use std::path::Path;
use std::sync::{Arc, Mutex};

use bevy::app::SubApps;
use bevy::asset::RenderAssetUsages;
use bevy::camera::{RenderTarget, Viewport};
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::render_resource::{Extent3d, PollType, TextureDimension, TextureFormat, TextureUsages};
use bevy::render::renderer::RenderDevice;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_sketch_face::prelude::*;

#[path = "font.rs"]
pub mod font;

/// One picture of the sheet.
#[derive(Clone, Debug)]
pub struct Cell {
    /// Caption under the picture; `\n` starts another line.
    pub label: String,
    pub pose: FacePose,
    /// A look-at cell: `[yaw, pitch]` degrees (yaw > 0 the character's right, pitch > 0 down)
    /// of a point 2 m from its head that an `AutoGaze` looks at, turning the head joints where
    /// the character has them.
    pub look: Option<[f32; 2]>,
}

/// Sheet geometry in pixels.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub columns: u32,
    /// Side of each (square) picture.
    pub cell: u32,
    /// Height of the caption strip under each picture.
    pub caption: u32,
}

impl Layout {
    /// Rows needed for `cells` pictures.
    pub fn rows(&self, cells: usize) -> u32 {
        (cells as u32).div_ceil(self.columns)
    }
    /// Size of the whole sheet.
    pub fn size(&self, cells: usize) -> (u32, u32) {
        (self.columns * self.cell, self.rows(cells) * (self.cell + self.caption))
    }
    /// Top-left pixel of picture `i`.
    pub fn origin(&self, i: usize) -> (u32, u32) {
        let (c, r) = (i as u32 % self.columns, i as u32 / self.columns);
        (c * self.cell, r * (self.cell + self.caption))
    }
}

/// An RGBA8 (sRGB) image.
#[derive(Clone, Debug)]
pub struct Sheet {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// Why a sheet could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SheetError {
    #[error(
        "no GPU adapter: Bevy could not start its renderer ({0}); on Linux without a GPU install \
         Mesa's CPU Vulkan driver: apt-get install mesa-vulkan-drivers libvulkan1"
    )]
    NoGpu(String),
    #[error("the character {0} did not load and bind within {1} frames (is the path under assets/?)")]
    NotReady(String, u32),
    #[error("the screenshot was not captured within {0} frames")]
    NoCapture(u32),
    #[error("the captured image has no pixel data")]
    EmptyCapture,
    #[error("could not write {path}: {source}")]
    Write { path: String, source: std::io::Error },
    #[error("could not encode the PNG: {0}")]
    Encode(String),
}

/// Kiko's face as the cameras frame it: the point looked at, and the camera's distance and
/// vertical field of view. The face (brows to chin) and the hair fill the picture.
pub const LOOK_AT: Vec3 = Vec3::new(0.0, 0.207, 0.03);
pub const CAMERA_DISTANCE: f32 = 0.84;
pub const FOV_Y_DEGREES: f32 = 18.5;
/// Characters stand this far apart, so no camera sees a neighbour (Kiko, with the fixed camera).
const SPACING: f32 = 2.0;
/// The same for characters of any size framed by `FrameFace` (a 5 m robot, a body in cm).
const FAR_SPACING: f32 = 2000.0;
/// Background of the pictures and captions (sRGB).
pub const BACKGROUND: [u8; 3] = [226, 231, 238];
const CAPTION_COLOR: [u8; 3] = [40, 44, 52];

/// World offset of the character in cell `i`.
fn cell_offset(i: usize, columns: u32, spacing: f32) -> Vec3 {
    Vec3::new((i as u32 % columns) as f32 * spacing, -((i as u32 / columns) as f32) * spacing, 0.0)
}

/// The camera transform used for every cell (relative to the character).
pub fn camera_transform() -> Transform {
    Transform::from_translation(LOOK_AT + Vec3::new(0.0, 0.012, CAMERA_DISTANCE)).looking_at(LOOK_AT, Vec3::Y)
}

/// Where a point of the (unposed) character appears in a square picture of `cell` pixels:
/// pixel coordinates from the picture's top-left corner.
#[allow(dead_code)] // used by tests/render.rs
pub fn project(point: Vec3, cell: u32) -> Vec2 {
    let view = camera_transform().to_matrix().inverse();
    let p = view.transform_point3(point);
    let f = 1.0 / (FOV_Y_DEGREES.to_radians() / 2.0).tan();
    let ndc = Vec2::new(p.x / -p.z * f, p.y / -p.z * f);
    Vec2::new((ndc.x * 0.5 + 0.5) * cell as f32, (0.5 - ndc.y * 0.5) * cell as f32)
}

struct Headless(SubApps);

impl Headless {
    fn update(&mut self) {
        self.0.update();
        // Wait for the GPU (lavapipe runs on the CPU) before the next frame.
        let _ = self
            .0
            .main
            .world()
            .resource::<RenderDevice>()
            .wgpu_device()
            .poll(PollType::Wait { submission_index: None, timeout: None });
    }
}

/// What a sheet shows: a character, how it is found and framed.
#[derive(Clone, Debug)]
pub struct Subject {
    /// The character: an asset path under `assets/`, or a file anywhere on disk.
    pub character: String,
    /// A rig file for it (characters no preset describes).
    pub rig: Option<bevy_sketch_face::rig::FaceRigFile>,
    /// Frame each face with [`FrameFace`] (from its own bounds and front) instead of the fixed
    /// camera tuned for Kiko.
    pub frame_face: bool,
}

impl Subject {
    /// The bundled character with the fixed camera the sheet was tuned with.
    pub fn kiko() -> Subject {
        Subject { character: "characters/kiko.glb".into(), rig: None, frame_face: false }
    }
}

/// Renders `cells` of the character at `character` (an asset path under `assets/`) with the
/// fixed camera tuned for Kiko.
#[allow(dead_code)] // used by tests/render.rs
pub fn render(character: &str, cells: &[Cell], layout: Layout) -> Result<Sheet, SheetError> {
    render_subject(&Subject { character: character.to_string(), ..Subject::kiko() }, cells, layout).map(|(sheet, _)| sheet)
}

/// Renders `cells` of `subject`; also returns the character's rig report, to caption what the
/// rig cannot show.
pub fn render_subject(subject: &Subject, cells: &[Cell], layout: Layout) -> Result<(Sheet, RigReport), SheetError> {
    let character = subject.character.as_str();
    let (width, height) = layout.size(cells.len());
    // A file outside `assets/` is read through an asset source of its own folder.
    let on_disk = std::path::Path::new(character).is_file().then(|| std::path::PathBuf::from(character));
    // Bevy panics when it finds no adapter: report that as an error instead.
    let built = std::panic::catch_unwind(AssertUnwindSafe(|| build_app(on_disk.as_deref())));
    let mut app = match built {
        Ok(app) => app,
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            return Err(SheetError::NoGpu(msg));
        }
    };

    let world = app.0.main.world_mut();
    let mut target = Image::new_uninit(
        Extent3d { width, height, depth_or_array_layers: 1 },
        TextureDimension::D2,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    );
    target.texture_descriptor.usage |= TextureUsages::RENDER_ATTACHMENT;
    let handle = world.resource_mut::<Assets<Image>>().add(target);
    let asset_path = match &on_disk {
        Some(path) => format!("character://{}", path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()),
        None => character.to_string(),
    };
    let rig = subject.rig.clone().map(|file| world.resource_mut::<Assets<bevy_sketch_face::rig::FaceRigFile>>().add(file));
    let scene = world.resource::<AssetServer>().load(GltfAssetLabel::Scene(0).from_asset(asset_path));
    let bg = Color::srgb_u8(BACKGROUND[0], BACKGROUND[1], BACKGROUND[2]);
    world.insert_resource(ClearColor(bg));
    world.insert_resource(GlobalAmbientLight { color: Color::srgb(0.85, 0.9, 1.0), brightness: 280.0, ..default() });
    // Key light from the upper left, a softer fill from the right, a rim from behind.
    world.spawn((
        DirectionalLight { illuminance: 8500.0, shadow_maps_enabled: true, color: Color::srgb(1.0, 0.97, 0.92), ..default() },
        Transform::from_xyz(-0.9, 1.2, 1.6).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    world.spawn((
        DirectionalLight { illuminance: 1600.0, shadow_maps_enabled: false, color: Color::srgb(0.9, 0.95, 1.0), ..default() },
        Transform::from_xyz(1.4, 0.3, 1.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    world.spawn((
        DirectionalLight { illuminance: 2000.0, shadow_maps_enabled: false, ..default() },
        Transform::from_xyz(0.3, 0.8, -1.5).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let mut characters = Vec::new();
    for (i, cell) in cells.iter().enumerate() {
        let offset = cell_offset(i, layout.columns, if subject.frame_face { FAR_SPACING } else { SPACING });
        let face = match &rig {
            Some(rig) => FaceCharacter::with_rig_file(rig.clone()),
            None => FaceCharacter::default(),
        };
        let character = world.spawn((WorldAssetRoot(scene.clone()), face, cell.pose.clone(), Transform::from_translation(offset))).id();
        if cell.look.is_some() {
            world.entity_mut(character).insert((AutoGaze::new(i as u64), LookAt::Idle));
        }
        characters.push(character);
        let (x, y) = layout.origin(i);
        let mut camera = world.spawn((
            Camera3d::default(),
            Camera {
                order: i as isize,
                viewport: Some(Viewport {
                    physical_position: UVec2::new(x, y),
                    physical_size: UVec2::new(layout.cell, layout.cell),
                    ..default()
                }),
                ..default()
            },
            Projection::Perspective(PerspectiveProjection {
                fov: FOV_Y_DEGREES.to_radians(),
                aspect_ratio: 1.0,
                near: 0.05,
                ..default()
            }),
            RenderTarget::Image(handle.clone().into()),
            Transform::from_translation(offset) * camera_transform(),
        ));
        if subject.frame_face {
            camera.insert(FrameFace::new(character));
        }
    }

    // Pump frames until every character is bound (its scene loaded, its rig built).
    const MAX_FRAMES: u32 = 2000;
    let mut frames = 0;
    loop {
        app.update();
        frames += 1;
        let world = app.0.main.world_mut();
        let bound = characters.iter().filter(|&&c| world.get::<FaceBinding>(c).is_some()).count();
        let framed = !subject.frame_face
            || world.query::<&FrameFace>().iter(world).all(|f| f.framed);
        if bound == characters.len() && framed {
            break;
        }
        if frames >= MAX_FRAMES {
            return Err(SheetError::NotReady(character.to_string(), MAX_FRAMES));
        }
    }
    // The light rig was set up for a face looking along +Z: turn it to the face's own front.
    if subject.frame_face {
        let world = app.0.main.world_mut();
        let front = world.query::<&FrameFace>().iter(world).next().map_or(Vec3::Z, |f| f.front);
        let turn = Quat::from_rotation_arc(Vec3::Z, front);
        for mut light in world.query_filtered::<&mut Transform, With<DirectionalLight>>().iter_mut(world) {
            light.rotation = turn * light.rotation;
        }
    }
    // Look-at cells: the target 2 m from the head (its joint, or the eyes' centre), then time
    // for the eyes to saccade and the head to turn (its speed is limited).
    let mut looking = false;
    for (cell, &character) in cells.iter().zip(&characters) {
        let Some([yaw, pitch]) = cell.look else { continue };
        let world = app.0.main.world_mut();
        let place = world.get::<GlobalTransform>(character).copied().unwrap_or_default();
        let head = world.get::<GazeJoints>(character).and_then(|j| j.head).and_then(|h| world.get::<GlobalTransform>(h)).map(|g| g.translation());
        let eyes = world.get::<AutoGaze>(character).map_or(Vec3::ZERO, |g| g.eyes_center);
        let from = head.unwrap_or_else(|| place.transform_point(eyes));
        let d = bevy_sketch_face::gaze::dir_from_yaw_pitch([yaw.to_radians(), pitch.to_radians()]);
        let target = from + place.rotation() * Vec3::from_array(d) * 2.0;
        world.entity_mut(character).insert(LookAt::Point(target));
        looking = true;
    }
    if looking {
        for _ in 0..12 {
            app.update();
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
    }
    // A few frames for the poses to reach the morph weights and the GPU.
    for _ in 0..4 {
        app.update();
    }
    let captured: Arc<Mutex<Option<Image>>> = Arc::default();
    let slot = captured.clone();
    app.0.main.world_mut().spawn(Screenshot::image(handle)).observe(move |shot: On<ScreenshotCaptured>| {
        *slot.lock().expect("capture slot") = Some(shot.image.clone());
    });
    for _ in 0..60 {
        app.update();
        if captured.lock().expect("capture slot").is_some() {
            break;
        }
    }
    let image = captured.lock().expect("capture slot").take().ok_or(SheetError::NoCapture(60))?;
    let mut rgba = image.data.ok_or(SheetError::EmptyCapture)?;
    rgba.truncate((width * height * 4) as usize);
    let mut sheet = Sheet { width, height, rgba };
    caption(&mut sheet, cells, layout);
    let report = app.0.main.world().get::<FaceBinding>(characters[0]).map(|b| (*b.report).clone()).ok_or_else(|| SheetError::NotReady(character.to_string(), MAX_FRAMES))?;
    Ok((sheet, report))
}

fn build_app(character_file: Option<&std::path::Path>) -> Headless {
    let mut app = App::new();
    if let Some(file) = character_file {
        bevy_sketch_face::runtime::register_character_source(&mut app, file);
    }
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin { primary_window: None, exit_condition: ExitCondition::DontExit, ..default() })
            .set(RenderPlugin { synchronous_pipeline_compilation: true, ..default() })
            .set(AssetPlugin { file_path: format!("{}/assets", env!("CARGO_MANIFEST_DIR")), ..default() })
            .disable::<WinitPlugin>(),
    )
    .add_plugins(SketchFacePlugin {
        runtime: bevy_sketch_face::runtime::FaceRuntimeSettings { log_reports: false, ..Default::default() },
        ..default()
    });
    app.finish();
    app.cleanup();
    Headless(std::mem::take(app.sub_apps_mut()))
}

/// Writes the captions under the pictures.
fn caption(sheet: &mut Sheet, cells: &[Cell], layout: Layout) {
    // Make the alpha opaque (the clear colour's alpha may be anything after tonemapping).
    for px in sheet.rgba.chunks_mut(4) {
        px[3] = 255;
    }
    let big = (layout.cell / 150).max(1);
    // The largest scale (at most `big`) at which a line fits the picture's width.
    let fit = |text: &str, scale: u32| {
        (1..=scale).rev().find(|&s| font::text_width(text, s) + 8 <= layout.cell).unwrap_or(1)
    };
    for (i, cell) in cells.iter().enumerate() {
        let (x0, y0) = layout.origin(i);
        let lines: Vec<(&str, u32)> = cell
            .label
            .lines()
            .map(|text| (text, fit(text, big)))
            .collect();
        let total: u32 = lines.iter().map(|&(_, s)| font::line_height(s) + 3 * s).sum();
        let mut y = y0 + layout.cell + layout.caption.saturating_sub(total) / 2;
        for (text, scale) in lines {
            let w = font::text_width(text, scale);
            let x = x0 as i64 + (layout.cell as i64 - w as i64) / 2;
            font::draw_text(&mut sheet.rgba, sheet.width, x, y as i64, text, scale, CAPTION_COLOR);
            y += font::line_height(scale) + scale * 3;
        }
    }
}

/// Saves the sheet as a PNG, atomically (temporary file in the same folder, then rename).
pub fn save_png(sheet: &Sheet, path: &Path) -> Result<(), SheetError> {
    let err = |e: std::io::Error| SheetError::Write { path: path.display().to_string(), source: e };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    let image = Image::new(
        Extent3d { width: sheet.width, height: sheet.height, depth_or_array_layers: 1 },
        TextureDimension::D2,
        sheet.rgba.clone(),
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::MAIN_WORLD,
    );
    let dynamic = image.try_into_dynamic().map_err(|e| SheetError::Encode(e.to_string()))?;
    let tmp = path.with_extension("tmp.png");
    dynamic.to_rgb8().save(&tmp).map_err(|e| SheetError::Encode(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(err)
}
