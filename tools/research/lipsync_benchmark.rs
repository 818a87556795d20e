//! Lip-sync benchmark: analyses every file of a manifest, writes one Rhubarb-style cue file per
//! id (`OUT/ID.tsv`, 30 fps decisions), prints the five pooled scores of the shared benchmark protocol (README, Benchmarks), section 2
//! (the same numbers as `score_set.py MANIFEST OUT .tsv`), block-bootstrap intervals of each
//! score (how much of it is the sample), and the speed as a multiple of real time (one thread:
//! decoding, resampling, analysis, alignment and cues).
//!
//! With `--transcripts FILE` (`id<TAB>text` lines) each file is analysed twice, without and with
//! its script: both rows are printed, and the cues written are the scripted ones. `--script-from
//! N` takes each file's script from the file N places later in the manifest (a wrong script),
//! `--script-edit drop` drops its last sentence (half its words when it has one sentence) and
//! `--script-edit add` appends the next file's script: the robustness runs of the issue.
//! `--boundaries` prints the share of aligned phones starting within 20 ms of the reference;
//! `--closures` where the reference's P/B/M frames are missed with and without the script;
//! `--aligned FILE` writes the aligned phones, `--stretches FILE` the stretches and their sources,
//! `--per-file` each file's scores and share of speech time from the script. A transcripts file
//! may give each line's language (`id<TAB>language<TAB>text`, as the shared multilingual set's);
//! the scores are then printed per language too (a language this build cannot read yet has its
//! scripts read as English). With a script, the paired block-bootstrap intervals of each score's
//! difference (with minus without) are printed too.
//!
//! `cargo run --release --no-default-features --features training --example lipsync_benchmark --
//! --manifest FILE --out DIR [--transcripts FILE]`

use std::path::PathBuf;
use std::time::Instant;

use bevy_sketch_face::io::RonDocument;
use bevy_sketch_face::lipsync::ModelParams;
use bevy_sketch_face::face::MouthShape;
use bevy_sketch_face::lipsync::{phone_openness, shape_openness};
use bevy_sketch_face::lipsync::{parse_phones, phone_at};
use bevy_sketch_face::lipsync::score::{ScoreAccumulator, boundary_agreement, pearson};
use bevy_sketch_face::lipsync::{AlignParams, StretchSource, Transcript};
use bevy_sketch_face::lipsync::train::read_manifest;
use bevy_sketch_face::lipsync::{Language, LanguageError, LipSync, SpeakerCalibration};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Score the lip-sync analysis on a manifest of speech files with phone alignments")]
struct Args {
    /// Manifest of `id<TAB>phones.tsv<TAB>audio.wav` lines (paths relative to it).
    #[arg(long)]
    manifest: PathBuf,
    /// Folder for the cue files.
    #[arg(long)]
    out: PathBuf,
    /// A model file instead of the built-in one.
    #[arg(long)]
    model: Option<PathBuf>,
    /// A speaker calibration (RON) to apply.
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Cue frame rate.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Analyse each file this many times for the timing (the cues come from the first run).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Print each file's scores too.
    #[arg(long)]
    per_file: bool,
    /// Scripts, `id<TAB>text` lines (`#` lines are comments): analyse with them too.
    #[arg(long)]
    transcripts: Option<PathBuf>,
    /// Take each file's script from the file this many places later in the manifest (robustness).
    #[arg(long, default_value_t = 0)]
    script_from: usize,
    /// Edit each script: `drop` its last sentence, or `add` the next file's script (robustness).
    #[arg(long)]
    script_edit: Option<String>,
    /// Print the share of aligned phones within 20 ms of the reference alignment's starts.
    #[arg(long)]
    boundaries: bool,
    /// Write every aligned word's fit (`id<TAB>start<TAB>end<TAB>fit`) to this file.
    #[arg(long)]
    fits: Option<PathBuf>,
    /// Write every aligned phone (`id<TAB>start<TAB>end<TAB>phone<TAB>word`) to this file.
    #[arg(long)]
    aligned: Option<PathBuf>,
    /// Write every stretch (`id<TAB>start<TAB>end<TAB>source`: Script or the fallback reason).
    #[arg(long)]
    stretches: Option<PathBuf>,
    /// Print where the reference's P/B/M frames are shown closed without and with the script:
    /// hits gained and lost, and each miss with the script by where it lies (a fallback stretch,
    /// an aligned P/B/M within one output frame but not shown, one two or three frames away,
    /// none nearer), and vowel frames shown closed by each.
    #[arg(long)]
    closures: bool,
    /// Alignment constants as `name=value` (tuning on synthetic speech; see AlignParams).
    #[arg(long = "align")]
    align: Vec<String>,
}

/// The script with its last sentence dropped (the second half of its words when it has only
/// one sentence).
fn drop_sentence(text: &str) -> String {
    let trimmed = text.trim_end().trim_end_matches(['.', '!', '?']);
    match trimmed.rfind(['.', '!', '?']) {
        Some(i) => text[..=i].to_string(),
        None => {
            let words: Vec<&str> = text.split_whitespace().collect();
            words[..words.len().div_ceil(2)].join(" ")
        }
    }
}

fn set_param(p: &mut AlignParams, spec: &str) {
    let (name, value) = spec.split_once('=').unwrap_or_else(|| fail(format!("--align {spec}: expected name=value")));
    let v: f32 = value.parse().unwrap_or_else(|e| fail(format!("--align {spec}: {e}")));
    match name {
        "prior_weight" => p.prior_weight = v,
        "jaw_weight" => p.jaw_weight = v,
        "min_vowel" => p.min_frames.0 = v as u16,
        "min_consonant" => p.min_frames.1 = v as u16,
        "max_vowel" => p.max_frames.0 = v as u16,
        "max_consonant" => p.max_frames.1 = v as u16,
        "closure_cost" => p.closure_cost = v,
        "stop_closure_cost" => p.stop_closure_cost = v,
        "pause_closure_cost" => p.pause_closure_cost = v,
        "nasal_cost" => p.nasal_cost = v,
        "max_disfluency_frames" => p.max_disfluency_frames = v as u16,
        "pause_none" => p.pause_cost[0] = v,
        "pause_weak" => p.pause_cost[1] = v,
        "pause_strong" => p.pause_cost[2] = v,
        "unscripted_cost" => p.unscripted_cost = v,
        "poor_fit" => p.poor_fit = v,
        "unscripted_frames" => p.unscripted_frames = v as usize,
        "fit_context" => p.fit_context = v as usize,
        "silent_word_tenths" => p.silent_word_tenths = v as usize,
        "reference_min_frames" => p.reference_min_frames = v as usize,
        "whole_fallback_share" => p.whole_fallback_share = v,
        "closure_trim" => p.closure_trim = (v as usize, v as usize),
        "closure_trim_before" => p.closure_trim.0 = v as usize,
        "closure_trim_after" => p.closure_trim.1 = v as usize,
        "pause_trim" => p.pause_trim = v as usize,
        "quiet_end_frames" => p.quiet_end_frames = v as usize,
        "quiet_level" => p.quiet_level = v,
        "closed_bonus" => p.closed_bonus = v,
        "bilabial_bonus" => p.bilabial_bonus = v,
        "shape_jaw_weight" => p.shape_jaw_weight = v,
        "blend_radius" => p.blend_radius = v as usize,
        "heard_closure_reach" => p.heard_closure_reach = v as usize,
        "snap_closures" => p.snap_closures = v != 0.0,
        "min_closure_frames" => p.min_closure_frames = v as usize,
        "filled_pause_nasal_share" => p.filled_pause_nasal_share = v,
        "filler_cost" => p.filler_cost = v,
        "repeat_cost" => p.repeat_cost = v,
        "inserted_fit" => p.inserted_fit = v,
        "language_allowance" => p.language_allowance = v,
        "clarity_pivot" => p.clarity_pivot = v,
        "clarity_slope" => p.clarity_slope = v,
        "clarity_allowance_max" => p.clarity_allowance_max = v,
        "min_filler_vowel_frames" => p.min_filler_vowel_frames = v as u16,
        "edge_frames" => p.edge_frames = v as usize,
        "edge_mix" => p.edge_mix = v,
        "closure_edge_frames" => p.closure_edge_frames = v as usize,
        "closure_edge_mix" => p.closure_edge_mix = v,
        "filled_pauses_from_audio" => p.filled_pauses_from_audio = v != 0.0,
        other => fail(format!("--align: unknown constant {other:?}")),
    }
}

/// Counts behind `--closures` (output frames at the cue rate).
#[derive(Default)]
struct ClosureCounts {
    pbm: usize,
    plain_hit: usize,
    script_hit: usize,
    gained: usize,
    lost: usize,
    /// Misses with the script: in a fallback stretch, aligned P/B/M within 1 output frame, within
    /// 2, within 3, farther or none.
    miss: [usize; 5],
    /// Of the misses, how many the no-script analysis had.
    miss_plain_hit: [usize; 5],
    vowel: usize,
    vowel_closed_plain: usize,
    vowel_closed_script: usize,
}

impl ClosureCounts {
    fn add(&mut self, fps: f64, phones: &[bevy_sketch_face::lipsync::PhoneInterval], plain: &[MouthShape], script: &[MouthShape], report: &bevy_sketch_face::lipsync::AlignmentReport) {
        use bevy_sketch_face::lipsync::{is_closed, is_vowel};
        let n = plain.len().min(script.len());
        let closed_near = |shown: &[MouthShape], f: usize| shown[f.saturating_sub(1)..(f + 2).min(n)].iter().any(|&s| is_closed(s));
        for f in 0..n {
            let t = (f as f64 + 0.5) / fps;
            let phone = phone_at(phones, t);
            if is_vowel(phone) {
                self.vowel += 1;
                self.vowel_closed_plain += is_closed(plain[f]) as usize;
                self.vowel_closed_script += is_closed(script[f]) as usize;
            }
            if !matches!(phone, "P" | "B" | "M") {
                continue;
            }
            self.pbm += 1;
            let (p, s) = (closed_near(plain, f), closed_near(script, f));
            self.plain_hit += p as usize;
            self.script_hit += s as usize;
            self.gained += (s && !p) as usize;
            self.lost += (p && !s) as usize;
            if s {
                continue;
            }
            let fallback = report.stretches.iter().any(|st| st.source != StretchSource::Script && st.start <= t && t < st.end);
            let distance = report
                .phones
                .iter()
                .filter(|a| matches!(a.phone.name(), "P" | "B" | "M"))
                .map(|a| if t < a.start { a.start - t } else if t >= a.end { t - a.end } else { 0.0 })
                .fold(f64::INFINITY, f64::min)
                * fps;
            let class = if fallback {
                0
            } else if distance <= 1.0 {
                1
            } else if distance <= 2.0 {
                2
            } else if distance <= 3.0 {
                3
            } else {
                4
            };
            self.miss[class] += 1;
            self.miss_plain_hit[class] += p as usize;
        }
    }

    fn print(&self) {
        println!(
            "closures: {} P/B/M frames; closed within 1 frame: {} without the script, {} with it ({} gained, {} lost)",
            self.pbm, self.plain_hit, self.script_hit, self.gained, self.lost
        );
        let names = ["in a fallback stretch", "aligned P/B/M within 1 frame", "within 2 frames", "within 3 frames", "farther or none"];
        let parts: Vec<String> = names.iter().enumerate().map(|(i, n)| format!("{n} {} ({} hit without)", self.miss[i], self.miss_plain_hit[i])).collect();
        println!("closures missed with the script: {}", parts.join(", "));
        println!("vowel frames shown closed: {} without the script, {} with it, of {}", self.vowel_closed_plain, self.vowel_closed_script, self.vowel);
    }
}

fn fail(message: String) -> ! {
    eprintln!("error: {message}");
    std::process::exit(1);
}

fn main() {
    let args = Args::parse();
    // without --model each line gets the shipped model for its language
    let model: Option<std::sync::Arc<ModelParams>> = args.model.as_ref().map(|path| {
        let bytes = std::fs::read(path).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
        std::sync::Arc::new(ModelParams::from_bytes(&bytes).unwrap_or_else(|e| fail(format!("{}: {e}", path.display()))))
    });
    let mut options = LipSync::new();
    if let Some(model) = &model {
        options = options.with_model(model.clone());
    }
    if let Some(path) = &args.calibration {
        let calibration = SpeakerCalibration::load(path).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
        options = options.with_calibration(calibration);
    }
    let entries = read_manifest(&args.manifest).unwrap_or_else(|e| fail(e.to_string()));
    std::fs::create_dir_all(&args.out).unwrap_or_else(|e| fail(format!("{}: {e}", args.out.display())));
    // each id's language, from an optional middle column (`id<TAB>language<TAB>text`)
    let mut languages: std::collections::HashMap<String, String> = std::collections::HashMap::new();
    let scripts: Option<Vec<String>> = args.transcripts.as_ref().map(|path| {
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
        let table: Vec<(&str, &str)> = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .filter_map(|l| l.split_once('\t'))
            .map(|(id, rest)| match rest.split_once('\t') {
                // a tag this build does not read is still a tag (only a malformed one is text)
                Some((tag, text)) if !matches!(Language::from_tag(tag), Err(LanguageError::Malformed { .. })) => {
                    languages.insert(id.to_string(), tag.to_string());
                    (id, text)
                }
                _ => (id, rest),
            })
            .collect();
        let of = |id: &str| {
            table.iter().find(|(i, _)| *i == id).map(|(_, t)| t.trim().to_string()).unwrap_or_else(|| fail(format!("{}: no script for {id}", path.display())))
        };
        (0..entries.len())
            .map(|i| {
                let n = entries.len();
                let mut script = of(&entries[(i + args.script_from) % n].id);
                match args.script_edit.as_deref() {
                    None => {}
                    Some("drop") => script = drop_sentence(&script),
                    Some("add") => script = format!("{script} {}", of(&entries[(i + args.script_from + 1) % n].id)),
                    Some(other) => fail(format!("--script-edit {other}: expected drop or add")),
                }
                script
            })
            .collect()
    });
    // each line's language's defaults, with the --align changes on top
    let params_for = |language: Language| {
        let mut params = AlignParams::for_language(language);
        for spec in &args.align {
            set_param(&mut params, spec);
        }
        params
    };
    println!("alignment constants (English; other languages: AlignParams::for_language): {:?}", params_for(Language::English));
    let mut pooled = ScoreAccumulator::new(args.fps, 1);
    let mut plain = ScoreAccumulator::new(args.fps, 1);
    let (mut audio_seconds, mut busy, mut plain_busy) = (0.0, 0.0, 0.0);
    let (mut spoken, mut jaw, mut blended) = (Vec::new(), Vec::new(), Vec::new());
    let (mut boundary_pairs, mut boundary_within) = (0usize, 0usize);
    let mut fallback_seconds = 0.0;
    // speech time (the reference's non-silent phones) and how much of it fell back, by reason
    let (mut speech_seconds, mut speech_fallback) = (0.0f64, std::collections::BTreeMap::<String, f64>::new());
    // speech time shown from disfluencies the script omits that the alignment placed, by kind
    let mut speech_inserted = std::collections::BTreeMap::<String, f64>::new();
    let mut fit_lines = String::new();
    let mut aligned_lines = String::new();
    let mut stretch_lines = String::new();
    let mut closure_counts = ClosureCounts::default();
    // per language (when the transcripts name any): no-script and scripted scores, speech seconds
    // and how much of it fell back
    let mut by_language: std::collections::BTreeMap<String, (ScoreAccumulator, ScoreAccumulator, f64, f64)> = std::collections::BTreeMap::new();
    for tag in languages.values() {
        if let Err(e) = Language::from_tag(tag)
            && !by_language.contains_key(tag)
        {
            println!("{tag}: {e}; its scripts are read as English here");
        }
        by_language.entry(tag.clone()).or_insert_with(|| (ScoreAccumulator::new(args.fps, 1), ScoreAccumulator::new(args.fps, 1), 0.0, 0.0));
    }
    for (index, entry) in entries.iter().enumerate() {
        let text = std::fs::read_to_string(&entry.phones).unwrap_or_else(|e| fail(format!("{}: {e}", entry.phones.display())));
        let phones = parse_phones(&text).unwrap_or_else(|e| fail(format!("{}: {e}", entry.phones.display())));
        let language = languages.get(&entry.id).and_then(|tag| Language::from_tag(tag).ok()).unwrap_or_default();
        let transcript = scripts.as_ref().map(|s| {
            Transcript::parse_in(&s[index], language).unwrap_or_else(|e| fail(format!("{}: script {:?}: {e}", entry.id, s[index])))
        });
        let params = params_for(language);
        let options = options.clone().with_language(language.tag()).unwrap_or_else(|e| fail(format!("{}: {e}", entry.id)));
        let mut result = None;
        for _ in 0..args.repeat.max(1) {
            let started = Instant::now();
            // the script is aligned apart below, so the two costs are timed apart
            let t = options.analyze(&entry.audio).unwrap_or_else(|e| fail(format!("{}: {e}", entry.audio.display()))).output;
            let plain_cues = t.to_cues(args.fps);
            plain_busy += started.elapsed().as_secs_f64();
            let started = Instant::now();
            let mut t = t;
            let report = transcript.as_ref().map(|script| t.apply_transcript(script, &params));
            let cues = t.to_cues(args.fps);
            let scripted = started.elapsed().as_secs_f64();
            busy += scripted;
            audio_seconds += t.duration;
            result.get_or_insert((t, cues, plain_cues, report));
        }
        let (track, cues, plain_cues, report) = result.expect("analysed at least once");
        let out = args.out.join(format!("{}.tsv", entry.id));
        cues.save(&out).unwrap_or_else(|e| fail(format!("{}: {e}", out.display())));
        // score the file as written (two-decimal times), like score_set.py does
        let written = bevy_sketch_face::lipsync::CueTrack::load(&out).unwrap_or_else(|e| fail(e.to_string()));
        pooled.add(&phones, &written.cues);
        let plain_path = args.out.join(format!("{}.plain.tsv", entry.id));
        plain_cues.save(&plain_path).unwrap_or_else(|e| fail(format!("{}: {e}", plain_path.display())));
        let plain_written = bevy_sketch_face::lipsync::CueTrack::load(&plain_path).unwrap_or_else(|e| fail(e.to_string()));
        plain.add(&phones, &plain_written.cues);
        if let Some((p, w, _, _)) = languages.get(&entry.id).and_then(|tag| by_language.get_mut(tag)) {
            p.add(&phones, &plain_written.cues);
            w.add(&phones, &written.cues);
        }
        // The weights' own quality (the shared protocol: report it apart from the argmax scores): the jaw
        // channel, and the openness of the blended shapes, against the spoken phone's openness.
        for k in 0..track.frame_count(args.fps) {
            let t = (k as f64 + 0.5) / args.fps;
            let w = track.weights_at(t);
            spoken.push(phone_openness(phone_at(&phones, t)) as f64);
            jaw.push(w.jaw as f64);
            blended.push(MouthShape::ALL.iter().map(|s| w.shapes[s.index()] * shape_openness(*s)).sum::<f32>() as f64);
        }
        if let Some(report) = &report {
            if args.closures {
                let shown = |c: &bevy_sketch_face::lipsync::CueTrack| -> Vec<MouthShape> {
                    let n = (c.duration.max(phones.last().map_or(0.0, |p| p.end)) * args.fps) as usize;
                    (0..n).map(|f| c.shape_at((f as f64 + 0.5) / args.fps)).collect()
                };
                closure_counts.add(args.fps, &phones, &shown(&plain_written), &shown(&written), report);
            }
            fallback_seconds += report.fallback_seconds();
            let (mut file_speech, mut file_fallback) = (0.0f64, std::collections::BTreeMap::<String, f64>::new());
            for ph in phones.iter().filter(|p| p.phone != "sil") {
                file_speech += ph.end - ph.start;
                for st in &report.stretches {
                    if let StretchSource::Fallback(reason) = st.source {
                        let overlap = (st.end.min(ph.end) - st.start.max(ph.start)).max(0.0);
                        *file_fallback.entry(format!("{reason:?}")).or_default() += overlap;
                    }
                }
                for w in report.words.iter().filter(|w| !w.fell_back) {
                    if let Some(kind) = w.inserted {
                        let overlap = (w.end.min(ph.end) - w.start.max(ph.start)).max(0.0);
                        *speech_inserted.entry(format!("{kind:?}")).or_default() += overlap;
                    }
                }
            }
            if args.per_file {
                let fell: f64 = file_fallback.values().sum();
                let reasons: Vec<String> = file_fallback.iter().map(|(r, t)| format!("{r} {t:.2} s")).collect();
                println!(
                    "{}: speech time from the script {:.1} % of {:.2} s{}{}",
                    entry.id,
                    100.0 * (1.0 - fell / file_speech.max(1e-9)),
                    file_speech,
                    if reasons.is_empty() { "" } else { "; fallback " },
                    reasons.join(", ")
                );
            }
            speech_seconds += file_speech;
            if let Some(language) = languages.get(&entry.id).and_then(|tag| by_language.get_mut(tag)) {
                language.2 += file_speech;
                language.3 += file_fallback.values().sum::<f64>();
            }
            for (reason, t) in file_fallback {
                *speech_fallback.entry(reason).or_default() += t;
            }
            if let Some(script) = &transcript {
                for a in &report.phones {
                    let word = script.words.get(a.word).map_or("", |w| w.text.as_str());
                    let word = match a.inserted {
                        None => word.to_string(),
                        Some(kind) => format!("({kind:?} before {word})"),
                    };
                    aligned_lines.push_str(&format!("{}\t{:.2}\t{:.2}\t{}\t{word}\n", entry.id, a.start, a.end, a.phone.name()));
                }
            }
            for st in &report.stretches {
                let source = match st.source {
                    StretchSource::Script => "Script".to_string(),
                    StretchSource::Fallback(reason) => format!("{reason:?}"),
                };
                stretch_lines.push_str(&format!("{}\t{:.2}\t{:.2}\t{source}\n", entry.id, st.start, st.end));
            }
            for w in &report.words {
                fit_lines.push_str(&format!("{}\t{:.2}\t{:.2}\t{:.3}\n", entry.id, w.start, w.end, w.fit));
            }
            if args.boundaries {
                let aligned: Vec<(f64, &str)> = report.phones.iter().map(|p| (p.start, p.phone.name())).collect();
                let (pairs, within) = boundary_agreement(&aligned, &phones, 0.02);
                boundary_pairs += pairs;
                boundary_within += within;
                if args.per_file {
                    println!("{} boundaries: {within} of {pairs} matched phones within 20 ms", entry.id);
                }
            }
        }
        if args.per_file {
            let mut single = ScoreAccumulator::new(args.fps, 1);
            single.add(&phones, &written.cues);
            let summary = report.as_ref().map(|r| format!(" | {}", r.summary())).unwrap_or_default();
            println!("{} {}{summary}", entry.id, single.scores());
        }
    }
    if let Some(path) = &args.aligned {
        std::fs::write(path, &aligned_lines).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
    }
    if let Some(path) = &args.stretches {
        std::fs::write(path, &stretch_lines).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
    }
    if let Some(path) = &args.fits {
        std::fs::write(path, &fit_lines).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
    }
    for (tag, (p, w, speech, fell)) in &by_language {
        println!("{tag}: no transcript {}", p.scores());
        if scripts.is_some() {
            println!("{tag}: with transcript {}; speech time from the script {:.1} %", w.scores(), 100.0 * (1.0 - fell / speech.max(1e-9)));
        }
    }
    let block = args.fps.round().max(1.0) as usize;
    let print_intervals = |label: &str, acc: &ScoreAccumulator| {
        if let Some(i) = acc.score_intervals(block, 2000, bevy_sketch_face::lipsync::train::GOAL, 1) {
            let names = ["set_acc", "closed_f1", "pbm_rec", "vow_closed", "open_r"];
            let parts: Vec<String> = names.iter().zip(i).map(|(n, i)| format!("{n} [{:.3}, {:.3}]", i.low, i.high)).collect();
            println!("{label} 95 % intervals ({block}-frame block bootstrap, 2000 resamples): {}", parts.join(" "));
        }
    };
    if scripts.is_some() {
        println!("no transcript: {}", plain.scores());
        print_intervals("no transcript", &plain);
        println!(
            "speed without transcript: {:.0} x real time ({:.1} s of audio in {:.3} s)",
            audio_seconds / plain_busy.max(1e-9),
            audio_seconds,
            plain_busy
        );
        busy += plain_busy;
        println!(
            "with transcript: {} ({:.1} of {:.1} s fell back to the no-transcript analysis)",
            pooled.scores(),
            fallback_seconds,
            audio_seconds / args.repeat.max(1) as f64
        );
        print_intervals("with transcript", &pooled);
        let fell: f64 = speech_fallback.values().sum();
        let reasons: Vec<String> = speech_fallback.iter().map(|(r, t)| format!("{r} {t:.1} s")).collect();
        println!(
            "speech time from the script: {:.1} % ({:.1} of {:.1} s of reference speech; fallback {})",
            100.0 * (1.0 - fell / speech_seconds.max(1e-9)),
            speech_seconds - fell,
            speech_seconds,
            if reasons.is_empty() { "none".to_string() } else { reasons.join(", ") }
        );
        let placed: f64 = speech_inserted.values().sum::<f64>().max(0.0);
        let kinds: Vec<String> = speech_inserted.iter().map(|(k, t)| format!("{k} {t:.1} s")).collect();
        println!(
            "  of it from disfluencies the script omits, placed by the alignment: {:.1} % ({:.1} s{}{})",
            100.0 * placed / speech_seconds.max(1e-9),
            placed,
            if kinds.is_empty() { "" } else { ": " },
            kinds.join(", ")
        );
        match pooled.paired_difference_intervals(&plain, block, 2000, 1) {
            Some(d) => {
                let names = ["set_acc", "closed_f1", "pbm_rec", "vow_closed", "open_r"];
                let parts: Vec<String> =
                    names.iter().zip(d).map(|(n, i)| format!("{n} [{:+.3}, {:+.3}] better in {:.3}", i.low, i.high, i.share_at_least)).collect();
                println!("with minus without transcript, paired 95 % intervals ({block}-frame blocks, 2000 resamples; share of resamples where the script is better, ties half): {}", parts.join(" "));
            }
            None => println!("with minus without transcript: the two scored different frames; no paired interval"),
        }
        if args.closures {
            closure_counts.print();
        }
        if args.boundaries {
            println!(
                "boundaries: {boundary_within} of {boundary_pairs} matched phones start within 20 ms of the reference ({:.3})",
                boundary_within as f64 / boundary_pairs.max(1) as f64
            );
        }
    } else {
        busy = plain_busy;
        println!("{}", pooled.scores());
        print_intervals("all scores:", &pooled);
    }
    // How much of that is the sample: 1 s blocks, because neighbouring frames are not independent.
    let goal = bevy_sketch_face::lipsync::train::GOAL[4];
    match pooled.open_r_interval(block, 2000, goal, 1) {
        Some(i) => println!(
            "open_r 95 % interval (block bootstrap, {block}-frame blocks, 2000 resamples): [{:.3}, {:.3}]; share of resamples >= {goal}: {:.3}",
            i.low, i.high, i.share_at_least
        ),
        None => println!("open_r interval: too few frames to resample"),
    }
    println!(
        "weights: jaw channel r = {:.3}, openness of the blended shapes r = {:.3} (against the phone's jaw openness, {} frames)",
        pearson(&jaw, &spoken),
        pearson(&blended, &spoken),
        spoken.len()
    );
    println!(
        "speed{}: {:.0} x real time ({:.1} s of audio in {:.3} s, one thread, decode + resample + analysis + {}cues)",
        if scripts.is_some() { " with transcript" } else { "" },
        audio_seconds / busy.max(1e-9),
        audio_seconds,
        busy,
        if scripts.is_some() { "alignment + " } else { "" }
    );
}
