//! A labelled contact sheet of the bundled character, rendered headless by Bevy itself:
//!
//! ```text
//! cargo run --example gallery -- --out gallery.png [--cell 320]
//! cargo run --example gallery -- --out gaze.png --gaze      # the gaze channel instead
//! cargo run --example gallery -- --out look.png --look --character RobotExpressive.glb --rig assets/rigs/robot_expressive.facerig.ron
//!                                                           # look-at targets (head joints turn)
//! cargo run --example gallery -- --out robot.png --character RobotExpressive.glb --rig assets/rigs/robot_expressive.facerig.ron
//! ```
//!
//! Neutral, the six expressions, a mixed face (left eye happy, right eye angry, mouth sad) and
//! the eight speech shapes A-H, each posed through the crate's rig (`FacePose` on a
//! `FaceCharacter`). The bundled character is seen by the camera the sheet was tuned with; any
//! other (`--character`, an asset path or a file anywhere) is framed by `FrameFace`, from its own
//! face and front, and a caption says when its rig cannot show a cell. Needs a Vulkan adapter;
//! without a GPU, Mesa's CPU driver works (`apt-get install mesa-vulkan-drivers libvulkan1`).
//! `docs/gallery.png` is made with it.

mod sheet;

use std::path::PathBuf;
use std::process::ExitCode;

use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::Realizable;
use sheet::{Cell, Layout, Subject};

/// What each speech shape stands for (Rhubarb Lip Sync's descriptions).
fn shape_caption(shape: MouthShape) -> &'static str {
    match shape {
        MouthShape::A => "M B P",
        MouthShape::B => "K S T EE",
        MouthShape::C => "EH AE",
        MouthShape::D => "AA",
        MouthShape::E => "AO ER",
        MouthShape::F => "UW OW W",
        MouthShape::G => "F V",
        MouthShape::H => "L",
        MouthShape::X => "REST",
    }
}

/// The sheet: neutral, six expressions, one mixed face, eight speech shapes.
fn cells() -> Vec<Cell> {
    let mut cells = vec![Cell { label: "NEUTRAL".into(), pose: FacePose::NEUTRAL, look: None }];
    for expression in Expression::ALL.into_iter().skip(1) {
        cells.push(Cell { label: expression.name().to_uppercase(), pose: FacePose::uniform(expression), look: None });
    }
    cells.push(Cell {
        label: "MIXED: L EYE HAPPY\nR EYE ANGRY, MOUTH SAD".into(),
        pose: FacePose::mixed(Expression::Happy, Expression::Angry, Expression::Sad),
        look: None,
    });
    for shape in MouthShape::ALL.into_iter().filter(|s| *s != MouthShape::X) {
        let mut pose = FacePose::NEUTRAL;
        pose.set_mouth_shape(shape);
        cells.push(Cell { label: format!("{}\n{}", shape.letter(), shape_caption(shape)), pose, look: None });
    }
    cells
}

/// `--gaze`: the gaze channel on a neutral face (yaw > 0 is the character's own right).
fn gaze_cells() -> Vec<Cell> {
    let look = |label: &str, left: [f32; 2], right: [f32; 2]| {
        let mut pose = FacePose::NEUTRAL;
        pose.gaze = EyeGaze { left, right };
        Cell { label: label.into(), pose, look: None }
    };
    vec![
        look("AHEAD", [0.0, 0.0], [0.0, 0.0]),
        look("HER RIGHT", [0.35, 0.0], [0.35, 0.0]),
        look("HER LEFT", [-0.35, 0.0], [-0.35, 0.0]),
        look("UP", [0.0, -0.3], [0.0, -0.3]),
        look("DOWN", [0.0, 0.3], [0.0, 0.3]),
        look("UP, HER RIGHT", [0.3, -0.25], [0.3, -0.25]),
        look("DOWN, HER LEFT", [-0.3, 0.25], [-0.3, 0.25]),
        look("NEAR: BOTH EYES IN", [0.25, 0.0], [-0.25, 0.0]),
    ]
}

/// `--look`: `LookAt` targets 2 m from the head; past the eyes' reach the head joints turn.
fn look_cells() -> Vec<Cell> {
    let look = |label: &str, yaw: f32, pitch: f32| Cell { label: label.into(), pose: FacePose::NEUTRAL, look: Some([yaw, pitch]) };
    vec![
        look("LOOK AT: AHEAD", 0.0, 0.0),
        look("LOOK AT: 60 DEG\nITS RIGHT", 60.0, 0.0),
        look("LOOK AT: 60 DEG\nITS LEFT", -60.0, 0.0),
        look("LOOK AT: UP 30 DEG\nITS LEFT 30 DEG", -30.0, -30.0),
    ]
}

fn main() -> ExitCode {
    let mut out = PathBuf::from("gallery.png");
    let mut cell = 320u32;
    let mut subject = Subject::kiko();
    let mut gaze = false;
    let mut look = false;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let value = |args: &mut dyn Iterator<Item = String>| args.next();
        match arg.as_str() {
            "--out" => match value(&mut args) {
                Some(v) => out = PathBuf::from(v),
                None => return usage("--out needs a path"),
            },
            "--cell" => match value(&mut args).and_then(|v| v.parse().ok()) {
                Some(v) if (64..=2048).contains(&v) => cell = v,
                _ => return usage("--cell needs a size in pixels (64-2048)"),
            },
            "--character" => match value(&mut args) {
                Some(v) => {
                    subject.frame_face = v != "characters/kiko.glb";
                    subject.character = v;
                }
                None => return usage("--character needs an asset path or a file"),
            },
            "--rig" => match value(&mut args).map(|v| bevy_sketch_face::rig::FaceRigFile::load(&v).map_err(|e| format!("{v}: {e}"))) {
                Some(Ok(rig)) => subject.rig = Some(rig),
                Some(Err(e)) => return usage(&e),
                None => return usage("--rig needs a rig file (*.facerig.ron)"),
            },
            "--gaze" => gaze = true,
            "--look" => look = true,
            other => return usage(&format!("unknown argument {other:?}")),
        }
    }
    let mut cells = if look {
        look_cells()
    } else if gaze {
        gaze_cells()
    } else {
        cells()
    };
    let layout = Layout { columns: 4, cell, caption: (cell / 6).max(24) };
    let started = std::time::Instant::now();
    // Caption what this character's rig cannot show, from the rig as it will be bound.
    if let Ok(targets) = bevy_sketch_face::rig::inspect_gltf(
        if std::path::Path::new(&subject.character).is_file() {
            std::path::PathBuf::from(&subject.character)
        } else {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets").join(&subject.character)
        },
    ) {
        let names = targets.all_names();
        let (rig, report) = bevy_sketch_face::rig::FaceRig::build(&names, subject.rig.as_ref());
        for cell in &mut cells {
            if shows_nothing(&cell.pose, &rig, &report) {
                cell.label.push_str("\n(NOT IN THIS RIG)");
            }
        }
    }
    let result = sheet::render_subject(&subject, &cells, layout).and_then(|(s, _)| sheet::save_png(&s, &out).map(|_| s));
    match result {
        Ok(s) => {
            println!(
                "wrote {} ({} x {}, {} pictures) in {:.1} s",
                out.display(),
                s.width,
                s.height,
                cells.len(),
                started.elapsed().as_secs_f32()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Whether every expression and shape a cell asks for is missing from the rig: no target of
/// it exists on the character, or the rig (a rig file) gives it no pose at all.
fn shows_nothing(pose: &FacePose, rig: &bevy_sketch_face::rig::FaceRig, report: &bevy_sketch_face::rig::RigReport) -> bool {
    let mut asked = false;
    for region in FaceRegion::ALL {
        for e in Expression::ALL.into_iter().skip(1) {
            if pose.expression_weight(region, e) > 0.0 {
                asked = true;
                let r = region.index();
                if report.expressions[r][e.index()] != Realizable::Not && !rig.regions[r][e.index()].is_empty() {
                    return false;
                }
            }
        }
    }
    if pose.gaze != EyeGaze::AHEAD {
        asked = true;
        if report.gaze != bevy_sketch_face::rig::GazeDrive::None {
            return false;
        }
    }
    for shape in MouthShape::ALL {
        if pose.mouth_shapes[shape.index()] > 0.0 {
            asked = true;
            if report.mouth_shapes[shape.index()] != Realizable::Not && !rig.mouth_shapes[shape.index()].is_empty() {
                return false;
            }
        }
    }
    asked
}

fn usage(problem: &str) -> ExitCode {
    eprintln!("{problem}\nusage: gallery [--out PATH.png] [--cell PIXELS] [--character ASSET_PATH_OR_FILE] [--rig FILE.facerig.ron] [--gaze | --look]");
    ExitCode::from(2)
}
