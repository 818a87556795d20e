//! `sketch-face decompress IN OUT`: `gltf_tools::decompress_gltf_file` with a report.

use std::path::Path;
use std::process::ExitCode;

use bevy_sketch_face::gltf_tools::decompress_gltf_file;
use serde_json::json;

use crate::output::{Output, exit};

pub fn run(input: &Path, output: &Path, out: &Output) -> ExitCode {
    let spinner = out.spinner(&format!("decompressing {}", input.display()));
    let result = decompress_gltf_file(input, output);
    spinner.finish_and_clear();
    match result {
        Ok(report) => {
            let modes: Vec<String> = report.meshopt_modes.iter().map(|(m, n)| format!("{n} {m}")).collect();
            let filters: Vec<String> =
                report.meshopt_filters.iter().filter(|(f, _)| f.as_str() != "NONE").map(|(f, n)| format!("{n} {f}")).collect();
            out.say(format!(
                "wrote {} ({} bytes from {}): {} meshopt buffer views decoded ({}{}), {} quantized accessors to float32, \
                 {} WebP images to PNG, {} images embedded; removed {}",
                output.display(),
                report.output_bytes,
                report.input_bytes,
                report.meshopt_views,
                if modes.is_empty() { "none".to_string() } else { modes.join(", ") },
                if filters.is_empty() { String::new() } else { format!("; filters {}", filters.join(", ")) },
                report.dequantized_accessors,
                report.webp_images,
                report.embedded_images,
                if report.removed_extensions.is_empty() { "no extension".to_string() } else { report.removed_extensions.join(", ") },
            ));
            if !report.still_required.is_empty() {
                out.warn(format!(
                    "the output still requires {} (not decoded by this tool); Bevy may not load it",
                    report.still_required.join(", ")
                ));
            }
            out.document(&json!({"input": input, "output": output, "report": report}));
            exit(true)
        }
        Err(e) => {
            out.error(format!("{}: {e}", input.display()));
            out.document(&json!({"input": input, "output": output, "error": e.to_string()}));
            exit(false)
        }
    }
}
