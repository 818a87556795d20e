//! The bundled character in Bevy itself.
//!
//! - `kiko_loads_in_bevy_and_its_arkit_rig_is_complete` (no GPU needed): Bevy's glTF loader
//!   reads `assets/characters/kiko.glb`, the runtime binds every morph node, the ARKit preset
//!   detects it, and every expression and speech shape is fully realizable.
//! - `happy_changes_the_mouth_and_the_eyes_and_nothing_far_from_the_face`: renders neutral and
//!   happy headless (render-to-image; Mesa's CPU Vulkan driver in CI) and compares the pixels.
//!   With no Vulkan adapter and `SKETCH_FACE_DATA` unset it prints why it skipped; in CI
//!   (`SKETCH_FACE_DATA` set) a missing adapter fails it.

use std::path::Path;

use bevy::prelude::*;
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::PresetSource;

mod common;
use common::{headless_app, update_until};

#[allow(dead_code)]
#[path = "../examples/gallery/sheet.rs"]
mod sheet;

const KIKO: &str = "characters/kiko.glb";

#[test]
fn kiko_loads_in_bevy_and_its_arkit_rig_is_complete() {
    let mut app = headless_app(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"));
    let scene = app.world().resource::<AssetServer>().load(GltfAssetLabel::Scene(0).from_asset(KIKO));
    let kiko = app.world_mut().spawn((WorldAssetRoot(scene), FaceCharacter::default())).id();
    update_until(&mut app, "kiko.glb to load and bind in Bevy", |world| world.get::<FaceBinding>(kiko).is_some());
    let binding = app.world().get::<FaceBinding>(kiko).expect("bound");
    // One morph node per moving part: head skin, two eyeballs, lower teeth, tongue, brows.
    assert_eq!(binding.nodes.len(), 6, "morph nodes bound");
    let report = &binding.report;
    assert_eq!(report.target_count, 52, "52 distinct targets over all nodes");
    assert!(matches!(report.detection.expressions, Some(PresetSource::Arkit(_))), "ARKit detected: {report}");
    assert!(report.is_complete(), "every expression and speech shape is fully realizable: {report}");
    assert!(report.missing_targets.is_empty(), "missing: {:?}", report.missing_targets);
}

/// Largest channel difference of each pixel between two pictures of the sheet.
fn diff(sheet: &sheet::Sheet, layout: sheet::Layout, a: usize, b: usize) -> Vec<u8> {
    let (ax, ay) = layout.origin(a);
    let (bx, by) = layout.origin(b);
    let n = layout.cell;
    let mut out = vec![0u8; (n * n) as usize];
    for y in 0..n {
        for x in 0..n {
            let ka = (((ay + y) * sheet.width + ax + x) * 4) as usize;
            let kb = (((by + y) * sheet.width + bx + x) * 4) as usize;
            let d = (0..3).map(|c| sheet.rgba[ka + c].abs_diff(sheet.rgba[kb + c])).max().unwrap_or(0);
            out[(y * n + x) as usize] = d;
        }
    }
    out
}

/// Share of pixels in the square of half-size `half` (pixels) around `center` that changed by
/// more than `threshold`.
fn changed_share(d: &[u8], n: u32, center: Vec2, half: f32, threshold: u8) -> f32 {
    let (mut changed, mut total) = (0, 0);
    for y in (center.y - half).max(0.0) as u32..((center.y + half) as u32).min(n) {
        for x in (center.x - half).max(0.0) as u32..((center.x + half) as u32).min(n) {
            total += 1;
            if d[(y * n + x) as usize] > threshold {
                changed += 1;
            }
        }
    }
    changed as f32 / total.max(1) as f32
}

#[test]
fn happy_changes_the_mouth_and_the_eyes_and_nothing_far_from_the_face() {
    let cells = [
        sheet::Cell { label: String::new(), pose: FacePose::NEUTRAL, look: None },
        sheet::Cell { label: String::new(), pose: FacePose::uniform(Expression::Happy), look: None },
    ];
    let layout = sheet::Layout { columns: 2, cell: 256, caption: 0 };
    let shot = match sheet::render(KIKO, &cells, layout) {
        Ok(s) => s,
        Err(e @ sheet::SheetError::NoGpu(_)) if std::env::var_os("SKETCH_FACE_DATA").is_none() => {
            eprintln!("skipped: {e} (and SKETCH_FACE_DATA is not set, so this is not CI)");
            return;
        }
        Err(e) => panic!("rendering failed: {e}"),
    };
    let n = layout.cell;
    let d = diff(&shot, layout, 0, 1);
    let px_per_m = {
        let a = sheet::project(Vec3::new(0.0, 0.15, 0.09), n);
        let b = sheet::project(Vec3::new(0.1, 0.15, 0.09), n);
        (b.x - a.x) / 0.1
    };
    // The character is there: the middle of the face is not background.
    let face = sheet::project(Vec3::new(0.0, 0.17, 0.1), n);
    let k = ((face.y as u32 * shot.width + face.x as u32) * 4) as usize;
    let bg = sheet::BACKGROUND;
    assert!((0..3).any(|c| shot.rgba[k + c].abs_diff(bg[c]) > 20), "the face is rendered");
    // The smile changes the mouth; the squint the eyes (both of them).
    let mouth = sheet::project(Vec3::new(0.0, 0.128, 0.1), n);
    let mouth_share = changed_share(&d, n, mouth, 0.03 * px_per_m, 8);
    eprintln!("mouth area: {:.1}% of pixels changed", mouth_share * 100.0);
    assert!(mouth_share > 0.05, "the mouth area changes ({:.1}% of its pixels)", mouth_share * 100.0);
    for x in [0.037, -0.037] {
        let eye = sheet::project(Vec3::new(x, 0.196, 0.095), n);
        let share = changed_share(&d, n, eye, 0.022 * px_per_m, 8);
        eprintln!("eye at x = {x}: {:.1}% of pixels changed", share * 100.0);
        assert!(share > 0.03, "the eye at x = {x} changes ({:.1}% of its pixels)", share * 100.0);
    }
    // Nothing changes far from the face: outside a 10 cm circle around its middle (hair,
    // ears, neck, background) the two pictures are the same.
    let center = sheet::project(Vec3::new(0.0, 0.165, 0.09), n);
    let radius = 0.1 * px_per_m;
    let mut far_changed = 0;
    let mut far_total = 0;
    for y in 0..n {
        for x in 0..n {
            if Vec2::new(x as f32, y as f32).distance(center) > radius {
                far_total += 1;
                if d[(y * n + x) as usize] > 3 {
                    far_changed += 1;
                }
            }
        }
    }
    eprintln!("far from the face: {far_changed} of {far_total} pixels changed");
    assert!(far_total > 1000);
    assert_eq!(far_changed, 0, "{far_changed} pixels far from the face changed");
}
