//! Trains the lip-sync models shipped in `assets/lipsync/` (`lipsync_model.bin`, `lipsync_model_multilingual.bin`).
//!
//! 1. Make labelled corpora with espeak-ng (Debian package `espeak-ng`) and with Flite and
//!    Festival (Debian packages `flite festival festvox-kallpc16k festvox-kdlpc16k festlex-cmu`):
//!    `python3 tools/gen_espeak_corpus.py /tmp/espeak_corpus --count 1500 --seed 1`
//!    `python3 tools/gen_festival_corpus.py /tmp/festival_corpus --count 1500 --seed 1`
//! 2. Fit (about 6 minutes on one core):
//!    `cargo run --release --no-default-features --features training --example train_lipsync --
//!    --manifest /tmp/espeak_corpus/train.manifest
//!    --manifest /tmp/festival_corpus/train.manifest --hidden 128 --epochs 8 --input-dropout 0.2
//!    --hold-out flite:rms --hold-out festival:ked_diphone --out assets/lipsync/lipsync_model.bin`
//!
//! 3. The multilingual model, `assets/lipsync/lipsync_model_multilingual.bin` (the other
//!    languages' lines), adds espeak-ng speech in French, Spanish, German, Italian and
//!    Portuguese (about 10 minutes):
//!    `python3 tools/gen_espeak_multilingual.py /tmp/ml_train --count 750 --seed 801`, then step 2
//!    with `--manifest /tmp/ml_train/all.manifest` added and
//!    `--out assets/lipsync/lipsync_model_multilingual.bin`.
//!
//! The two held-out voices (besides five automatically held-out espeak-ng voices) never train the
//! classifier; the decision constants are chosen on them, so they are chosen where the classifier
//! meets an unseen kind of voice. Input dropout makes the classifier rely on no single feature,
//! which carries over better to voices it has not heard.
//!
//! Deterministic for a given corpus, seed and settings (single-threaded, seeded augmentation
//! and initialisation). Prints per-epoch validation accuracy on held-out corpus utterances and
//! the scores the chosen decision constants reach there.

use std::path::PathBuf;

use bevy_sketch_face::lipsync::write_atomic;
use bevy_sketch_face::lipsync::train::{TrainConfig, fit, load_corpus};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Fit the lip-sync model on a labelled manifest (e.g. the espeak-ng corpus)")]
struct Args {
    /// Manifest of `id<TAB>phones.tsv<TAB>audio.wav[<TAB>voice]` lines; repeat the option to
    /// train on several corpora (read in the order given).
    #[arg(long, required = true)]
    manifest: Vec<PathBuf>,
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
    /// Probability that a training copy's pause of 0.3 s or more gets a breath, a cough or lip
    /// smacks, labelled silence (0: none, as the shipped models).
    #[arg(long, default_value_t = 0.0)]
    pause_sounds: f32,
    /// A voice (manifest fourth column) to hold out for validation and the decision constants,
    /// besides the automatic choice; repeatable.
    #[arg(long = "hold-out")]
    hold_out: Vec<String>,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn main() {
    let args = Args::parse();
    let mut corpus = Vec::new();
    for manifest in &args.manifest {
        match load_corpus(manifest) {
            Ok(c) => corpus.extend(c),
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
    }
    let seconds: f64 = corpus.iter().map(|u| u.samples.len() as f64 / 16000.0).sum();
    println!("corpus: {} utterances, {:.0} s of audio", corpus.len(), seconds);
    let config = TrainConfig { hidden: args.hidden, epochs: args.epochs, copies: args.copies,
        seed: args.seed,
        input_dropout: args.input_dropout,
        pause_sounds: args.pause_sounds,
        warp_range: (args.warp[0], args.warp[1]),
        hold_out: args.hold_out.clone(),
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
