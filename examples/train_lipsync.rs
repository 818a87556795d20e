//! Trains the lip-sync model shipped in `assets/lipsync/lipsync_model.bin`.
//!
//! 1. Make a labelled corpus with espeak-ng (Debian package `espeak-ng`):
//!    `python3 tools/gen_espeak_corpus.py /tmp/espeak_corpus --count 1500 --seed 1`
//! 2. Fit: `cargo run --release --example train_lipsync -- --manifest /tmp/espeak_corpus/train.manifest --out assets/lipsync/lipsync_model.bin`
//!
//! Deterministic for a given corpus, seed and settings (single-threaded, seeded augmentation
//! and initialisation). Prints per-epoch validation accuracy on held-out corpus utterances and
//! the scores the chosen decision constants reach there.

use std::path::PathBuf;

use bevy_sketch_face::lipsync::cues::write_atomic;
use bevy_sketch_face::lipsync::train::{TrainConfig, fit, load_corpus};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Fit the lip-sync model on a labelled manifest (e.g. the espeak-ng corpus)")]
struct Args {
    /// Manifest of `id<TAB>phones.tsv<TAB>audio.wav` lines.
    #[arg(long)]
    manifest: PathBuf,
    /// Where to write the model file.
    #[arg(long)]
    out: PathBuf,
    /// Hidden units.
    #[arg(long, default_value_t = 64)]
    hidden: usize,
    /// Training epochs.
    #[arg(long, default_value_t = 6)]
    epochs: usize,
    /// Augmented copies per utterance.
    #[arg(long, default_value_t = 2)]
    copies: usize,
    /// Share of inputs dropped at random while training.
    #[arg(long, default_value_t = 0.0)]
    input_dropout: f32,
    /// Smallest and largest filter-bank warp (vocal-tract length perturbation).
    #[arg(long, num_args = 2, default_values_t = [0.85, 1.18])]
    warp: Vec<f32>,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn main() {
    let args = Args::parse();
    let corpus = match load_corpus(&args.manifest) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let seconds: f64 = corpus.iter().map(|u| u.samples.len() as f64 / 16000.0).sum();
    println!("corpus: {} utterances, {:.0} s of audio", corpus.len(), seconds);
    let config = TrainConfig { hidden: args.hidden, epochs: args.epochs, copies: args.copies,
        seed: args.seed,
        input_dropout: args.input_dropout,
        warp_range: (args.warp[0], args.warp[1]),
        ..TrainConfig::default()
    };
    let started = std::time::Instant::now();
    match fit(&corpus, &config, |line| println!("{line}")) {
        Ok((model, report)) => {
            let bytes = model.to_bytes();
            if let Err(e) = write_atomic(&args.out, &bytes) {
                eprintln!("error: writing {}: {e}", args.out.display());
                std::process::exit(1);
            }
            println!(
                "wrote {} ({} bytes) after {:.0} s; {} training frames; held-out synthetic: {}",
                args.out.display(),
                bytes.len(),
                started.elapsed().as_secs_f64(),
                report.train_frames,
                report.validation_scores
            );
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
