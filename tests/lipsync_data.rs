//! Data-driven lip-sync tests on the shared speech set (`$SKETCH_FACE_DATA/speech`).
//!
//! Without `SKETCH_FACE_DATA` every test prints "skipped: SKETCH_FACE_DATA not set" and returns;
//! with it set, a missing file is a failure.

use std::path::{Path, PathBuf};

use bevy_sketch_face::lipsync::{is_vowel, parse_phones};
use bevy_sketch_face::lipsync::score::{ScoreAccumulator, Scores};
use bevy_sketch_face::lipsync::train::read_manifest;
use bevy_sketch_face::lipsync::{CueTrack, LipSync, LipSyncTrack};

fn speech_dir() -> Option<PathBuf> {
    match std::env::var_os("SKETCH_FACE_DATA") {
        Some(root) => {
            let dir = PathBuf::from(root).join("speech");
            assert!(dir.is_dir(), "SKETCH_FACE_DATA is set but {} is missing", dir.display());
            Some(dir)
        }
        None => {
            println!("skipped: SKETCH_FACE_DATA not set");
            None
        }
    }
}

/// Pooled scores of cue files `DIR/ID{suffix}` against a manifest's alignments.
fn score_cue_files(manifest: &Path, cue_dir: &Path, suffix: &str) -> Scores {
    let mut acc = ScoreAccumulator::new(30.0, 1);
    for entry in read_manifest(manifest).expect("manifest readable") {
        let phones = parse_phones(&std::fs::read_to_string(&entry.phones).expect("alignment readable")).expect("alignment parses");
        let path = cue_dir.join(format!("{}{suffix}", entry.id));
        let cues = CueTrack::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        acc.add(&phones, &cues.cues);
    }
    acc.scores()
}

fn assert_scores(s: &Scores, expected: [f64; 5]) {
    let got = [s.set_acc, s.closed_f1, s.pbm_rec, s.vow_closed, s.open_r];
    for (g, e) in got.iter().zip(expected) {
        assert!((g - e).abs() < 0.0005 + 1e-9, "scores {got:?}, expected {expected:?}");
    }
}

/// The Rust metrics reproduce the numbers `score_set.py` gives for Rhubarb's cues (the table in
/// the speech README), on both manifests.
#[test]
fn rust_metrics_reproduce_the_reference_scores_of_rhubarb() {
    let Some(dir) = speech_dir() else { return };
    let reference = dir.join("rhubarb-reference");
    let dev = score_cue_files(&dir.join("dev.manifest"), &reference, ".ps.tsv");
    assert_scores(&dev, [0.850, 0.752, 0.306, 0.072, 0.504]);
    let with_transcript = score_cue_files(&dir.join("dev.manifest"), &reference, ".ps_dialog.tsv");
    assert_scores(&with_transcript, [0.867, 0.775, 0.458, 0.078, 0.531]);
    let espeak = score_cue_files(&dir.join("espeak.manifest"), &reference, ".ps.tsv");
    assert_scores(&espeak, [0.751, 0.100, 0.071, 0.000, 0.367]);
}

/// Analyses a manifest with the built-in model and scores the cues as written to TSV.
fn analyse_manifest(manifest: &Path) -> Scores {
    let line = LipSync::new();
    let out = std::env::temp_dir().join(format!("lipsync_data_{}_{}", std::process::id(), manifest.file_stem().unwrap().to_string_lossy()));
    std::fs::create_dir_all(&out).unwrap();
    for entry in read_manifest(manifest).expect("manifest readable") {
        let track = line.analyze(&entry.audio).unwrap_or_else(|e| panic!("{}: {e}", entry.audio.display())).output;
        assert!(!track.frames.is_empty());
        track.to_cues(30.0).save(out.join(format!("{}.tsv", entry.id))).unwrap();
    }
    let scores = score_cue_files(manifest, &out, ".tsv");
    std::fs::remove_dir_all(&out).unwrap();
    scores
}

/// Regression guard on real speech (dev.manifest is never used for fitting). The shipped model
/// measured set_acc 0.865, closed_f1 0.827, pbm_rec 0.639, vow_closed 0.034, open_r 0.605 here;
/// Rhubarb without transcript scores 0.850 / 0.752 / 0.306 / 0.072 / 0.504. The bounds keep every
/// score beating Rhubarb's, and pbm_rec at the 0.6.
#[test]
fn real_speech_scores_hold() {
    let Some(dir) = speech_dir() else { return };
    let s = analyse_manifest(&dir.join("dev.manifest"));
    println!("dev.manifest: {s}");
    assert_eq!(s.files, 5);
    assert!(s.set_acc > 0.850, "{s}");
    assert!(s.closed_f1 > 0.752, "{s}");
    assert!(s.pbm_rec >= 0.6, "{s}");
    assert!(s.vow_closed < 0.072, "{s}");
    assert!(s.open_r > 0.504, "{s}");
}

/// The synthetic espeak-ng files (the shipped model saw other espeak-ng sentences).
/// The pause detector on real speech (dev.manifest, its reference alignments): the share of its
/// vowel frames that are a pause, and of the 10 ms frames inside its silences of 0.3 s or more.
/// Measured 0 of 1050 and 0.216 of 733: the detector is conservative (WebRTC's least aggressive
/// mode) and where it stays silent the model already rests in dev's quiet pauses; its gain shows
/// on a noisy recording (README, Benchmarks). A pause must never shut a vowel; it must still fire.
#[test]
fn the_pause_detector_rests_real_pauses_and_not_vowels() {
    let Some(dir) = speech_dir() else { return };
    let line = LipSync::new();
    let (mut silence, mut silence_paused, mut vowels, mut vowels_paused) = (0usize, 0usize, 0usize, 0usize);
    for entry in read_manifest(&dir.join("dev.manifest")).expect("manifest readable") {
        let phones = parse_phones(&std::fs::read_to_string(&entry.phones).expect("alignment readable")).expect("alignment parses");
        let track = line.analyze(&entry.audio).unwrap_or_else(|e| panic!("{}: {e}", entry.audio.display())).output;
        for (i, frame) in track.frames.iter().enumerate() {
            let t = (i as f64 + 0.5) * 0.01;
            let Some(p) = phones.iter().find(|p| p.start <= t && t < p.end) else { continue };
            if p.phone == "sil" && p.end - p.start >= 0.3 {
                silence += 1;
                silence_paused += frame.pause as usize;
            } else if is_vowel(&p.phone) {
                vowels += 1;
                vowels_paused += frame.pause as usize;
            }
        }
    }
    let (s, v) = (silence_paused as f64 / silence as f64, vowels_paused as f64 / vowels as f64);
    println!("dev: {s:.3} of {silence} long-silence frames and {v:.3} of {vowels} vowel frames are a pause");
    assert!(silence > 300 && vowels > 500, "{silence} {vowels}");
    assert!(v <= 0.005, "vowels shown as a pause: {v:.3}");
    assert!(s >= 0.15, "long silences that are a pause: {s:.3}");
}

#[test]
fn synthetic_speech_scores_hold() {
    let Some(dir) = speech_dir() else { return };
    let s = analyse_manifest(&dir.join("espeak.manifest"));
    println!("espeak.manifest: {s}");
    assert!(s.set_acc > 0.9 && s.closed_f1 > 0.5 && s.pbm_rec > 0.8 && s.open_r > 0.7, "{s}");
}

/// Each manifest id's script from the shared `transcripts.tsv`.
fn scripts(dir: &std::path::Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(dir.join("transcripts.tsv")).expect("transcripts.tsv readable");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| l.split_once('\t').map(|(a, b)| (a.to_string(), b.trim().to_string())))
        .collect()
}

/// Analyses a manifest with and without each file's script (taken `offset` files later, so
/// `offset` 1 gives every file another file's script); pooled scores of both, the share of
/// aligned phones starting within 20 ms of the reference, as (without, with, share).
fn analyse_with_scripts(dir: &std::path::Path, manifest: &str, offset: usize) -> (Scores, Scores, f64) {
    use bevy_sketch_face::lipsync::score::boundary_agreement;
    use bevy_sketch_face::lipsync::Transcript;
    let table = scripts(dir);
    let entries = read_manifest(&dir.join(manifest)).expect("manifest readable");
    let (mut plain, mut scripted) = (ScoreAccumulator::new(30.0, 1), ScoreAccumulator::new(30.0, 1));
    let (mut pairs, mut within) = (0, 0);
    for (i, entry) in entries.iter().enumerate() {
        let id = &entries[(i + offset) % entries.len()].id;
        let text = &table.iter().find(|(k, _)| k == id).unwrap_or_else(|| panic!("no script for {id}")).1;
        let transcript = Transcript::parse(text).unwrap_or_else(|e| panic!("{id}: {e}"));
        let phones = parse_phones(&std::fs::read_to_string(&entry.phones).expect("alignment readable")).expect("alignment parses");
        let track = LipSync::new().analyze(&entry.audio).unwrap_or_else(|e| panic!("{}: {e}", entry.audio.display())).output;
        let aligned = LipSync::new().with_transcript(transcript).analyze(&entry.audio).unwrap();
        let (with, report) = (aligned.output, aligned.alignment.expect("a script gives a report"));
        // what a cue file holds (two decimals), as the benchmark scores it
        let written = |t: &LipSyncTrack| CueTrack::from_tsv(&t.to_cues(30.0).to_tsv()).unwrap();
        plain.add(&phones, &written(&track).cues);
        scripted.add(&phones, &written(&with).cues);
        let aligned: Vec<(f64, &str)> = report.phones.iter().map(|p| (p.start, p.phone.name())).collect();
        let (p, w) = boundary_agreement(&aligned, &phones, 0.02);
        pairs += p;
        within += w;
        println!("{} with script of {id}: {}", entry.id, report.summary());
    }
    (plain.scores(), scripted.scores(), within as f64 / pairs.max(1) as f64)
}

/// The synthetic files with their scripts: the aligned phones start where espeak-ng's own event
/// times put them (measured 66 of 76 matched phones within 20 ms).
#[test]
fn script_alignment_of_synthetic_speech_matches_espeak_timings() {
    let Some(dir) = speech_dir() else { return };
    let (plain, with, share) = analyse_with_scripts(&dir, "espeak.manifest", 0);
    println!("espeak.manifest: without {plain}\nwith {with}\nboundaries within 20 ms: {share:.3}");
    assert!(share > 0.75, "{share}");
    assert!(with.set_acc > 0.9 && with.pbm_rec > 0.9 && with.open_r > 0.75, "{with}");
}

/// Real speech with the scripts: beats Rhubarb with the transcript on all five scores
/// (0.867 / 0.775 / 0.458 / 0.078 / 0.531) and the no-transcript analysis on each (measured
/// 0.924 / 0.874 / 0.694 / 0.025 / 0.695 against 0.865 / 0.827 / 0.639 / 0.034 / 0.605), and with
/// another file's script stays within 0.02 set_acc of the no-transcript result.
#[test]
fn script_alignment_of_real_speech_beats_rhubarb_and_survives_wrong_scripts() {
    let Some(dir) = speech_dir() else { return };
    let (plain, with, _) = analyse_with_scripts(&dir, "dev.manifest", 0);
    println!("dev.manifest: without {plain}\nwith {with}");
    assert!(with.set_acc > 0.867 && with.closed_f1 > 0.775 && with.pbm_rec > 0.458 && with.vow_closed < 0.078 && with.open_r > 0.531, "{with}");
    assert!(
        with.set_acc > plain.set_acc
            && with.closed_f1 > plain.closed_f1
            && with.pbm_rec > plain.pbm_rec
            && with.vow_closed < plain.vow_closed
            && with.open_r > plain.open_r,
        "{with} vs {plain}"
    );
    for offset in [1, 2] {
        let (plain, wrong, _) = analyse_with_scripts(&dir, "dev.manifest", offset);
        println!("scripts {offset} files later: {wrong}");
        assert!(wrong.set_acc >= plain.set_acc - 0.02, "{wrong} vs {plain}");
    }
}

/// Issue 19: a French line's script given with no language is read with English spelling; the
/// alignment then falls back where the words do not fit (measured: five of the eight lines whole,
/// by the whole-line rule, three by stretch; 29 % of the French speech time still followed the
/// script, `lipsync_benchmark` on `multilingual.manifest`), never panics, and its stretches tile
/// the line.
#[test]
fn a_french_script_read_as_english_falls_back_by_stretch() {
    use bevy_sketch_face::lipsync::{StretchSource, Transcript};
    let Some(dir) = speech_dir() else { return };
    let dir = dir.join("multilingual");
    let table = std::fs::read_to_string(dir.join("transcripts.tsv")).expect("transcripts.tsv readable");
    let french: Vec<(&str, &str)> = table
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let mut parts = l.splitn(3, '\t');
            match (parts.next(), parts.next(), parts.next()) {
                (Some(id), Some("fr"), Some(text)) => Some((id, text)),
                _ => None,
            }
        })
        .collect();
    assert!(french.len() >= 8, "{} French lines", french.len());
    let (mut total, mut fell_back, mut followed) = (0.0, 0.0, 0);
    for (id, text) in french {
        let line = LipSync::new().with_transcript(Transcript::parse(text).unwrap_or_else(|e| panic!("{id}: {e}")));
        let result = line.analyze(dir.join(format!("{id}.wav"))).unwrap_or_else(|e| panic!("{id}: {e}"));
        let report = result.alignment.expect("a script gives a report");
        println!("{id}: {}", report.summary());
        // the stretches cover the line, end to end (to its last 10 ms frame)
        assert!(report.stretches.first().is_some_and(|s| s.start == 0.0), "{id}");
        assert!(report.stretches.windows(2).all(|w| (w[0].end - w[1].start).abs() < 1e-9), "{id}");
        let end = report.stretches.last().unwrap().end;
        assert!((end - report.duration).abs() <= 0.0101, "{id}: the stretches end at {end}, the line at {}", report.duration);
        total += report.duration;
        fell_back += report.fallback_seconds();
        assert!(result.output.frames.iter().all(|f| f.shapes.iter().all(|v| v.is_finite())), "{id}");
        if report.stretches.iter().any(|s| s.source == StretchSource::Script) {
            followed += 1;
        }
    }
    // most of the French falls back, but by stretch: some lines keep stretches that fit
    assert!(fell_back > 0.3 * total && fell_back < total, "{fell_back:.1} of {total:.1} s fell back");
    assert!(followed > 0, "no French line kept a stretch of its script");
}

/// Issue 19's must-show on the shared five-language set, each script read in its language:
/// at least 90 % of the audio from the script, pooled and per language; pooled and in each
/// language every score with the script at least the no-script one; without scripts every
/// language above Rhubarb's phonetic recognizer (the folder's README). Measured with the
/// multilingual model, the other languages' closure trims (three frames to the vowel before, one
/// to the vowel after; French four and two), their closure edges mixed with the no-script
/// decision, their placed filled pauses shown from the audio, a vowel's quiet end before a pause
/// given to the pause, a T, K, CH or JH allowed its silent closure, a pause between words allowed
/// quiet frames heard as closed lips, the tap as its own phone (heard as a brief R), and
/// Portuguese nasal vowels ending in a nasal consonant where the spelling closes them: 99.2 % of
/// the speech time from the script; with it 0.965 / 0.802 / 0.984 / 0.034 / 0.799 against 0.915
/// / 0.755 / 0.950 / 0.049 / 0.717 without, vow_closed 44 against 64 of 1,313 vowel frames
/// (French 14 against 14 of 251; README, "Lip-sync in other languages").
#[test]
fn scripts_in_five_languages_align_in_their_language() {
    use bevy_sketch_face::lipsync::Transcript;
    let Some(dir) = speech_dir() else { return };
    let dir = dir.join("multilingual");
    let table = std::fs::read_to_string(dir.join("transcripts.tsv")).expect("transcripts.tsv readable");
    let rhubarb: [(&str, [f64; 5]); 5] = [
        ("fr", [0.704, 0.218, 0.368, 0.080, 0.245]),
        ("es", [0.777, 0.194, 0.371, 0.097, 0.169]),
        ("de", [0.797, 0.364, 0.455, 0.058, 0.227]),
        ("it", [0.802, 0.307, 0.462, 0.095, 0.270]),
        ("pt", [0.792, 0.295, 0.404, 0.075, 0.250]),
    ];
    let (mut plain, mut scripted) = (ScoreAccumulator::new(30.0, 1), ScoreAccumulator::new(30.0, 1));
    for (tag, rhubarb) in rhubarb {
        let (mut language_plain, mut language_scripted, mut total, mut fell_back) = (ScoreAccumulator::new(30.0, 1), ScoreAccumulator::new(30.0, 1), 0.0, 0.0);
        for line in table.lines().filter(|l| !l.starts_with('#')) {
            let mut parts = line.splitn(3, '\t');
            let (Some(id), Some(language), Some(text)) = (parts.next(), parts.next(), parts.next()) else { continue };
            if language != tag {
                continue;
            }
            let phones = parse_phones(&std::fs::read_to_string(dir.join(format!("{id}.phones.tsv"))).expect("alignment readable")).expect("alignment parses");
            let wav = dir.join(format!("{id}.wav"));
            let options = LipSync::new().with_language(language).unwrap_or_else(|e| panic!("{id}: {e}"));
            let plain_cues = options.analyze(&wav).unwrap_or_else(|e| panic!("{id}: {e}")).output.to_cues(30.0);
            let transcript = Transcript::parse_in(text, options.language()).unwrap_or_else(|e| panic!("{id}: {e}"));
            assert!(transcript.words.iter().all(|w| w.kind != bevy_sketch_face::lipsync::WordKind::Unpronounceable), "{id}");
            let result = options.with_transcript(transcript).analyze(&wav).unwrap_or_else(|e| panic!("{id}: {e}"));
            let report = result.alignment.expect("a script gives a report");
            total += report.duration;
            fell_back += report.fallback_seconds();
            let cues = result.output.to_cues(30.0);
            for acc in [&mut plain, &mut language_plain] {
                acc.add(&phones, &plain_cues.cues);
            }
            for acc in [&mut scripted, &mut language_scripted] {
                acc.add(&phones, &cues.cues);
            }
        }
        let share = 1.0 - fell_back / total;
        let (s, w) = (language_plain.scores(), language_scripted.scores());
        println!("{tag}: {:.1} % of {total:.1} s from the script; no script {s}; with it {w}", 100.0 * share);
        assert!(share >= 0.9, "{tag}: {:.1} % from the script", 100.0 * share);
        assert!(s.set_acc > rhubarb[0] && s.closed_f1 > rhubarb[1] && s.pbm_rec > rhubarb[2] && s.vow_closed < rhubarb[3] && s.open_r > rhubarb[4], "{tag}: {s} against Rhubarb {rhubarb:?}");
        assert!(w.set_acc >= s.set_acc && w.closed_f1 >= s.closed_f1 && w.pbm_rec >= s.pbm_rec && w.vow_closed <= s.vow_closed && w.open_r >= s.open_r, "{tag}: {w} against {s}");
    }
    let (p, w) = (plain.scores(), scripted.scores());
    println!("pooled: no script {p}; with the scripts {w}");
    assert!(w.set_acc >= p.set_acc && w.closed_f1 >= p.closed_f1 && w.pbm_rec >= p.pbm_rec && w.vow_closed <= p.vow_closed && w.open_r >= p.open_r, "{w} against {p}");
}
