//! `sketch-face`: the crate's command-line tool for build pipelines, thin over the library (no
//! Bevy). Each subcommand lives in its own module and calls library functions; this file owns the
//! argument types, the output mode (`--quiet`, `--json`) and the exit codes.
//!
//! Build: `cargo build --release --no-default-features --features cli`.

mod bake;
mod decompress;
mod inspect;
mod lipsync;
mod output;
mod transitions;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use output::Output;

const EXIT_CODES: &str = "\
Exit codes:
  0  everything succeeded
  1  an input failed (batch commands finish the other inputs first), or `inspect` found a
     file Bevy cannot load as it is
  2  usage error (unknown option, missing argument)";

/// Lip-sync, cutscene baking, face-rig inspection and glTF repair for build pipelines.
#[derive(Parser)]
#[command(name = "sketch-face", version, after_help = EXIT_CODES)]
struct Cli {
    /// Print nothing but errors (no progress bars, no summary).
    #[arg(long, global = true)]
    quiet: bool,
    /// Print one machine-readable JSON document on stdout instead of text.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// What the face rig can do on a character: targets per morph node, the detected preset,
    /// each expression and speech shape, missing and unused targets.
    #[command(after_help = EXIT_CODES)]
    Inspect {
        /// The character (.glb or .gltf).
        character: PathBuf,
        /// A rig file (`*.facerig.ron`) describing or overriding the character's poses.
        #[arg(long)]
        rig: Option<PathBuf>,
    },
    /// Mouth cues for voice lines (WAV, Ogg Vorbis, FLAC, MP3; the format is read from the
    /// content). Folders are searched recursively for files with those extensions.
    #[command(after_help = lipsync::AFTER_HELP)]
    Lipsync(lipsync::LipsyncArgs),
    /// Rebuilds a transition library (RON) from Live Link Face CSV takes, as the shipped
    /// `assets/transitions/default.transitions.ron` was built.
    #[command(after_help = EXIT_CODES)]
    Transitions(transitions::TransitionsArgs),
    /// Makes a glTF that Bevy's loader rejects loadable: decodes EXT_meshopt_compression,
    /// turns KHR_mesh_quantization attributes into float32, converts EXT_texture_webp textures
    /// to PNG, and writes one self-contained GLB.
    #[command(after_help = EXIT_CODES)]
    Decompress {
        /// The compressed file (.glb or .gltf).
        input: PathBuf,
        /// The GLB to write (replaced atomically).
        output: PathBuf,
    },
    /// Bakes a cutscene into its character's glTF as one more animation (morph weights at the
    /// cutscene's frame rate), and optionally its weights as Live Link Face CSV and its mouth
    /// cues (Rhubarb TSV / JSON / XML).
    #[command(after_help = EXIT_CODES)]
    Bake(bake::BakeArgs),
}

/// Cue file formats `lipsync` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CueFormat {
    /// Rhubarb's TSV (`seconds<TAB>shape`).
    Tsv,
    /// Rhubarb's JSON.
    Json,
    /// Rhubarb's XML.
    Xml,
    /// `start,end,shape` with a header line.
    Csv,
}

impl CueFormat {
    /// The file extension of the format.
    pub fn extension(self) -> &'static str {
        match self {
            CueFormat::Tsv => "tsv",
            CueFormat::Json => "json",
            CueFormat::Xml => "xml",
            CueFormat::Csv => "csv",
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let out = Output::new(cli.quiet, cli.json);
    match &cli.command {
        Command::Inspect { character, rig } => inspect::run(character, rig.as_deref(), &out),
        Command::Lipsync(args) => lipsync::run(args, &out),
        Command::Transitions(args) => transitions::run(args, &out),
        Command::Decompress { input, output } => decompress::run(input, output, &out),
        Command::Bake(args) => bake::run(args, &out),
    }
}
