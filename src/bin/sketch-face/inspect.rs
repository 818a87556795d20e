//! `sketch-face inspect`: the rig report of a character (`rig::inspect_gltf`, `FaceRig::build`).
//! A file Bevy cannot load because of an extension `decompress` decodes is decompressed in
//! memory to report its targets anyway, and the command that fixes the file is printed.

use std::path::Path;
use std::process::ExitCode;

use bevy_sketch_face::gltf_tools::{DECODED_EXTENSIONS, decompress_gltf};
use bevy_sketch_face::io::RonDocument;
use bevy_sketch_face::rig::{FaceRig, FaceRigFile, GltfInspectError, GltfTargets, inspect_gltf, inspect_gltf_bytes};
use serde_json::{Value, json};

use crate::output::{Output, exit};

/// Where `decompress` would write by default: `NAME.decompressed.glb` beside the input.
fn decompressed_name(character: &Path) -> String {
    let stem = character.file_stem().map_or("character".into(), |s| s.to_string_lossy().into_owned());
    character.with_file_name(format!("{stem}.decompressed.glb")).display().to_string()
}

/// Quotes a path for a shell when it needs it.
fn shell_quote(text: &str) -> String {
    if text.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+".contains(c)) {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

pub fn run(character: &Path, rig: Option<&Path>, out: &Output) -> ExitCode {
    let rig_file = match rig.map(FaceRigFile::load).transpose() {
        Ok(file) => file,
        Err(e) => {
            out.error(format!("{}: {e}", rig.map_or(String::new(), |p| p.display().to_string())));
            out.document(&json!({"character": character, "error": e.to_string()}));
            return exit(false);
        }
    };
    let mut needs = None;
    let targets: Result<GltfTargets, String> = match inspect_gltf(character) {
        Ok(targets) => Ok(targets),
        Err(GltfInspectError::UnsupportedExtension { extension, .. }) if DECODED_EXTENSIONS.contains(&extension.as_str()) => {
            let fix = format!(
                "sketch-face decompress {} {}",
                shell_quote(&character.display().to_string()),
                shell_quote(&decompressed_name(character))
            );
            needs = Some((extension.clone(), fix));
            // Report the targets of what decompression would give.
            std::fs::read(character)
                .map_err(|e| e.to_string())
                .and_then(|bytes| decompress_gltf(&bytes, character.parent()).map_err(|e| e.to_string()))
                .and_then(|d| inspect_gltf_bytes(&d.glb).map_err(|e| e.to_string()))
        }
        Err(e) => Err(e.to_string()),
    };
    let targets = match targets {
        Ok(t) => t,
        Err(e) => {
            out.error(format!("{}: {e}", character.display()));
            out.document(&json!({"character": character, "error": e}));
            return exit(false);
        }
    };
    let (_, report) = FaceRig::build(&targets.all_names(), rig_file.as_ref());
    if let Some((extension, fix)) = &needs {
        out.warn(format!(
            "Bevy's glTF loader cannot load {} as it is: it requires {extension}. Fix it with:\n  {fix}",
            character.display()
        ));
    }
    for mesh in &targets.meshes {
        out.say(format!(
            "mesh {} {:?}: {} targets{}",
            mesh.mesh_index,
            mesh.mesh_name.as_deref().unwrap_or("(unnamed)"),
            mesh.target_count,
            if mesh.named_in_file { "" } else { " (unnamed in the file: target_<i>)" }
        ));
    }
    out.say(report.to_string().trim_end());
    // the joints the gaze turns (look targets are in the report above)
    let joints: Vec<String> = targets.gaze_joints.iter().map(|(role, name)| format!("{role:?} {name:?}")).collect();
    out.say(if joints.is_empty() {
        "  gaze joints none (no eye, head or neck joints by a known name)".to_string()
    } else {
        format!("  gaze joints {}", joints.join(", "))
    });
    if let Some((_, fix)) = &needs {
        out.say(format!("needs decompression: {fix}"));
    }
    let meshes: Vec<Value> = targets
        .meshes
        .iter()
        .map(|m| json!({"mesh": m.mesh_index, "name": m.mesh_name, "target_count": m.target_count, "targets": m.names, "named_in_file": m.named_in_file}))
        .collect();
    out.document(&json!({
        "character": character,
        "loadable": needs.is_none(),
        "requires": needs.as_ref().map(|(e, _)| e),
        "fix": needs.as_ref().map(|(_, f)| f),
        "meshes": meshes,
        "report": report,
        "gaze_joints": targets.gaze_joints.iter().map(|(role, name)| json!({"role": format!("{role:?}"), "node": name})).collect::<Vec<_>>(),
    }));
    exit(needs.is_none())
}
