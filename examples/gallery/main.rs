//! A labelled contact sheet of the bundled character, rendered headless by Bevy itself:
//!
//! ```text
//! cargo run --example gallery -- --out gallery.png [--cell 320] [--character characters/kiko.glb]
//! ```
//!
//! Neutral, the six expressions, a mixed face (left eye happy, right eye angry, mouth sad) and
//! the eight speech shapes A-H, each posed through the crate's rig (`FacePose` on a
//! `FaceCharacter`). Needs a Vulkan adapter; without a GPU, Mesa's CPU driver works
//! (`apt-get install mesa-vulkan-drivers libvulkan1`). `docs/gallery.png` is made with it.

mod sheet;

use std::path::PathBuf;
use std::process::ExitCode;

use bevy_sketch_face::prelude::*;
use sheet::{Cell, Layout};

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
    let mut cells = vec![Cell { label: "NEUTRAL".into(), pose: FacePose::NEUTRAL }];
    for expression in Expression::ALL.into_iter().skip(1) {
        cells.push(Cell { label: expression.name().to_uppercase(), pose: FacePose::uniform(expression) });
    }
    cells.push(Cell {
        label: "MIXED: L EYE HAPPY\nR EYE ANGRY, MOUTH SAD".into(),
        pose: FacePose::mixed(Expression::Happy, Expression::Angry, Expression::Sad),
    });
    for shape in MouthShape::ALL.into_iter().filter(|s| *s != MouthShape::X) {
        let mut pose = FacePose::NEUTRAL;
        pose.set_mouth_shape(shape);
        cells.push(Cell { label: format!("{}\n{}", shape.letter(), shape_caption(shape)), pose });
    }
    cells
}

fn main() -> ExitCode {
    let mut out = PathBuf::from("gallery.png");
    let mut cell = 320u32;
    let mut character = "characters/kiko.glb".to_string();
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
                Some(v) => character = v,
                None => return usage("--character needs an asset path"),
            },
            other => return usage(&format!("unknown argument {other:?}")),
        }
    }
    let cells = cells();
    let layout = Layout { columns: 4, cell, caption: (cell / 6).max(24) };
    let started = std::time::Instant::now();
    let result = sheet::render(&character, &cells, layout).and_then(|s| sheet::save_png(&s, &out).map(|_| s));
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

fn usage(problem: &str) -> ExitCode {
    eprintln!("{problem}\nusage: gallery [--out PATH.png] [--cell PIXELS] [--character ASSET_PATH]");
    ExitCode::from(2)
}
