//! Tells what the face rig can do on any glTF character, without opening a window.
//!
//! ```text
//! cargo run --example rig_report -- character.glb [rig.facerig.ron]
//! ```
//!
//! Prints every morph mesh with its target count, the detected presets, which expressions and
//! speech shapes are fully, partly or not realizable, and the missing and unused targets. A
//! file Bevy cannot load gets the reason and the fix instead.

use std::process::ExitCode;

use bevy_sketch_face::rig::{FaceRig, FaceRigFile, inspect_gltf};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: rig_report <character.glb|.gltf> [rig.facerig.ron]");
        return ExitCode::from(2);
    };
    let targets = match inspect_gltf(path) {
        Ok(t) => t,
        Err(err) => {
            eprintln!("error: {path}: {err}");
            return ExitCode::FAILURE;
        }
    };
    let rig_file = match args.get(1).map(FaceRigFile::load).transpose() {
        Ok(f) => f,
        Err(err) => {
            eprintln!("error: {err}");
            return ExitCode::FAILURE;
        }
    };
    for mesh in &targets.meshes {
        println!(
            "mesh {} {:?}: {} targets{}",
            mesh.mesh_index,
            mesh.mesh_name.as_deref().unwrap_or("(unnamed)"),
            mesh.target_count,
            if mesh.named_in_file { "" } else { " (unnamed in the file: target_<i>)" }
        );
    }
    let names = targets.all_names();
    let (_, report) = FaceRig::build(&names, rig_file.as_ref());
    print!("{report}");
    ExitCode::SUCCESS
}
