//! Aligning a script to the audio: the [`Transcript`]'s phones, with optional pauses between
//! words, are placed on the 10 ms frames by dynamic programming over the model's per-frame
//! phone-group probabilities, each phone lasting between a minimum and a maximum number of
//! frames. Where the fit is poor (a changed line, an ad-lib, another language, a script for
//! silence), that stretch keeps the no-transcript analysis, and the [`AlignmentReport`] says so.
//!
//! The search is a segment (semi-Markov) Viterbi: a phone ending at frame `t` started at the best
//! `t - d`, `d` within its duration limits, which a sliding-window maximum finds in constant time
//! per frame because the score inside the limits does not depend on `d`; pauses are loops of any
//! length. Time is proportional to frames times phones (at most [`MAX_CELLS`] pairs: about
//! thirteen minutes of continuous speech in one line). Memory is bounded: back-pointers (3 bytes
//! per pair) are kept for at most [`BACKPOINTER_CELLS`] pairs at once, and a longer line is
//! searched in blocks of phones, each run again from scores saved at its start during the trace
//! back (the same alignment, in at most twice the time).
//!
//! A phone's frame score is its group's log probability, less `prior_weight` times the group's
//! mean probability over the file (so frequent groups do not win by default), less
//! `jaw_weight` times the squared gap between the model's jaw channel and the phone's openness.
//! The script knows more than the model: a P or B may take frames that sound like silence (its
//! closure; in the other languages a T, K, CH or JH too, [`AlignParams::stop_closure_cost`]), an
//! M frames that sound like another nasal, and in the other languages a pause between words
//! quiet frames that sound like closed lips ([`AlignParams::pause_closure_cost`]); a tap (DX)
//! sounds like a brief R. A word's fit is its mean per-frame gap to
//! a free phone loop over the same frames: a word the audio does not hold scores far below what
//! the audio itself suggests.
//!
//! Speech heard inside a pause is then explained pause by pause by what scripts omit (a
//! repetition of the word before, a filled pause, a repetition or false start of the word after:
//! [`Insertion`]), each optional at its cost; the script's words keep their frames (a placed
//! filled pause may show the no-transcript analysis: [`AlignParams::filled_pauses_from_audio`]).
//!
//! The shapes shown follow the aligned phones: every aligned P, B or M closure lasts at least
//! [`AlignParams::min_closure_frames`] (so that it wins an output frame), and the M of a filled
//! pause (`um`, `hmm`, `erm`) at least [`AlignParams::filled_pause_nasal_share`] of it. Near
//! the edges of each gap in the speech the no-transcript decision is mixed in
//! ([`AlignParams::edge_frames`]): the frame model hears speech stop sooner than phones end;
//! for the other languages near the edges of each shown closure too
//! ([`AlignParams::closure_edge_frames`]): their model hears when the lips close and open.

use std::collections::VecDeque;

use crate::face::MouthShape;

use super::features::FRAME_SECONDS;
use super::language::Language;
use super::phones::Phone;
use super::model::FrameOutput;
use super::phones::{PhoneGroup, allowed_shapes, is_closed, phone_openness, primary_shape, shape_openness};
use super::transcript::{PauseHint, Transcript, WordKind};

/// Most frame x node pairs one alignment searches (a bound on its time, a few seconds: about
/// thirteen minutes of continuous speech in one line).
pub const MAX_CELLS: usize = 1_000_000_000;

/// Most frame x node pairs whose back-pointers are held at once (48 MB: a line of about two
/// minutes); a longer line is searched in blocks.
pub const BACKPOINTER_CELLS: usize = 16_000_000;

/// Constants of the alignment and of the shapes it shows (how they were chosen and
/// what they score: README, "Lip-sync with the script").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlignParams {
    /// Weight of the log group prior subtracted from each log probability.
    pub prior_weight: f32,
    /// Weight of the squared jaw-openness gap in a phone's frame score.
    pub jaw_weight: f32,
    /// Fewest frames of a vowel / of a consonant.
    pub min_frames: (u16, u16),
    /// Most frames of a vowel / of a consonant.
    pub max_frames: (u16, u16),
    /// Cost per frame of a P or B taking a frame that sounds like silence (its closure); a
    /// large value turns this off.
    pub closure_cost: f32,
    /// Cost per frame of a T, K, CH or JH taking a frame that sounds like silence: a long
    /// closure (Italian `mattina`, French `cette table`) is then the stop's, not a pause the
    /// script does not have; infinite turns this off.
    pub stop_closure_cost: f32,
    /// Cost per frame of a pause between words taking a quiet frame (at least
    /// [`AlignParams::quiet_level`] below the speech level) that the model hears as closed lips
    /// rather than silence: a short silent gap inside speech sounds like a closure to a frame
    /// model, so the pause scored worse there than a vowel stretched over the gap (Portuguese
    /// `já | ele`); infinite turns this off.
    pub pause_closure_cost: f32,
    /// Cost per frame of an M taking a frame that sounds like another nasal (N, NG); a large
    /// value turns this off.
    pub nasal_cost: f32,
    /// Most frames of a phone of a disfluency (a hummed "mmm" may last a second).
    pub max_disfluency_frames: u16,
    /// Cost of a pause between words with no punctuation / after a comma / after a sentence.
    pub pause_cost: [f32; 3],
    /// Cost per frame of speech that the script does not account for (heard inside a pause).
    pub unscripted_cost: f32,
    /// A word whose mean per-frame gap is below this (log units, negative) falls back.
    pub poor_fit: f32,
    /// Shortest segment of the free phone loop that a word's fit is measured against (0: the
    /// per-frame best score instead).
    pub reference_min_frames: usize,
    /// A word falls back when the free phone loop hears silence on more than this many tenths
    /// of its frames.
    pub silent_word_tenths: usize,
    /// Words on each side whose frames join a word's own in its fit (a wrong script is wrong for
    /// a stretch, while one word may fit badly in a right one).
    pub fit_context: usize,
    /// When more than this share of the words' time fits poorly, the whole line falls back
    /// (the script is not this line's).
    pub whole_fallback_share: f32,
    /// Frames that a closed-lips stretch gives up where a P/B/M meets a neighbouring vowel (to
    /// the vowel before it, to the vowel after it), keeping at least two frames: boundaries are
    /// uncertain by a frame or two, and lips shown closed on a vowel are the worse error.
    pub closure_trim: (usize, usize),
    /// The same where a pause meets a vowel.
    pub pause_trim: usize,
    /// Unscripted speech inside a pause falls back when it lasts at least this many frames.
    pub unscripted_frames: usize,
    /// Shape choice: score of showing closed lips for closed phones (and open for open ones).
    pub closed_bonus: f32,
    /// Shape choice: extra score of A on P/B/M.
    pub bilabial_bonus: f32,
    /// Shape choice: weight of the squared openness gap between shape and phone.
    pub shape_jaw_weight: f32,
    /// Half-width, frames, of the co-articulation blend of the script's shapes and jaw.
    pub blend_radius: usize,
    /// Frames either side of an aligned P/B/M within which closed lips heard by the
    /// no-transcript analysis are shown closed too (the script says a closure is there, the
    /// audio says when); 0 turns this off.
    pub heard_closure_reach: usize,
    /// Whether an aligned P/B/M that the analysis hears open, with a heard closure within reach,
    /// moves onto it (its frames give way to their neighbours) and one heard closed anywhere
    /// keeps its aligned frames only, rather than both being shown.
    pub snap_closures: bool,
    /// Fewest frames an aligned P/B/M closure is shown for (widened into its neighbours, so that
    /// it lasts at least one output frame); 0 keeps the aligned length.
    pub min_closure_frames: usize,
    /// Least share of an aligned filled pause ending in M (`um`, `hmm`, `erm`) that its M
    /// takes: the hum of a filled pause is its long part and the lips are closed for it, while
    /// a frame model trained on read speech hears the hum as a vowel; 0 keeps the alignment.
    pub filled_pause_nasal_share: f32,
    /// Cost of a filled pause the script omits (`uh`, `um`, `er`, `hmm`: an optional H, a mid
    /// vowel and an optional M) before any word; infinite turns this off.
    pub filler_cost: f32,
    /// Cost of a repetition or false start the script omits (a copy of the next word, of which
    /// the second half may be cut off) before any word; infinite turns this off.
    pub repeat_cost: f32,
    /// A placed filled pause or repetition whose own mean per-frame gap is below this (log
    /// units, negative) is dropped: its frames keep the no-transcript analysis.
    pub inserted_fit: f32,
    /// For a script in a language other than English, [`AlignParams::poor_fit`] and
    /// [`AlignParams::inserted_fit`] are this much lower: the acoustic model, trained on English
    /// speech, is less sure of other languages' sounds, so a right script's words fit lower
    /// (median word fit -0.25 to -0.40 against English's -0.09 on generated sets; chosen on
    /// generated sets in five languages, right scripts against another line's).
    pub language_allowance: f32,
    /// A line the acoustic model hears unclearly (a hoarse or noisy voice, a real recording
    /// unlike the synthetic training speech) has every word of a right script fit lower too:
    /// `poor_fit` and `inserted_fit` are lowered by `clarity_slope` times how far the line's
    /// clarity (the mean largest group probability over its speech frames) is below
    /// `clarity_pivot`, at most by `clarity_allowance_max`.
    pub clarity_pivot: f32,
    /// See [`AlignParams::clarity_pivot`]; 0 turns the clarity allowance off.
    pub clarity_slope: f32,
    /// See [`AlignParams::clarity_pivot`].
    pub clarity_allowance_max: f32,
    /// Fewest frames of the vowel of a placed filled pause (a shorter one is a word's tail).
    pub min_filler_vowel_frames: u16,
    /// Frames either side of each edge of a gap in the speech (a pause, unscripted speech,
    /// non-speech: at least `EDGE_GAP_FRAMES`) whose shape decision mixes in the
    /// no-transcript analysis's: it hears where speech stops and starts more sharply than the
    /// aligned phones, which run on into the pause by a frame or two; 0 turns this off.
    pub edge_frames: usize,
    /// Share of the no-transcript decision scores in that mix (0 to 1).
    pub edge_mix: f32,
    /// Frames either side of each edge of a shown P/B/M closure (where it meets an open
    /// phone) whose shape decision mixes in the no-transcript analysis's, as at gap edges: the
    /// script says a closure is there, the audio when it starts and ends; 0 turns this off.
    pub closure_edge_frames: usize,
    /// Share of the no-transcript decision scores in that mix (0 to 1).
    pub closure_edge_mix: f32,
    /// Whether a filled pause the script omits, once placed, shows the no-transcript analysis
    /// (reported as unscripted speech): the script says nothing of its vowel or its timing,
    /// and placing it still keeps the script's words off its frames.
    pub filled_pauses_from_audio: bool,
    /// Up to this many frames at the end of a vowel or other sonorant before an aligned pause
    /// go to the pause where the audio there is at least [`AlignParams::quiet_level`] below
    /// the speech level: the model hears a vowel for 20-30 ms into digital silence, so the
    /// aligned vowel runs on into the pause; 0 turns this off.
    pub quiet_end_frames: usize,
    /// How far below the tracked speech level a frame counts as quiet, nats of energy
    /// ([`FrameOutput::level`]; 8 is 35 dB).
    pub quiet_level: f32,
}

/// Fewest frames of a gap in the speech whose edges mix in the no-transcript decision
/// ([`AlignParams::edge_frames`]); a shorter pause is a stop's closure or a breath between words.
pub const EDGE_GAP_FRAMES: usize = 8;

impl AlignParams {
    /// The defaults for a line in `language`: English's ([`AlignParams::default`]), and for the
    /// other languages closed lips heard within a frame of an aligned P/B/M shown too
    /// ([`AlignParams::heard_closure_reach`] 1): their model
    /// ([`ModelParams::builtin_for`](super::ModelParams::builtin_for)) hears closures well
    /// enough to say when they happen; and three frames of a P/B/M go to the vowel before it and
    /// one to the vowel after it ([`AlignParams::closure_trim`] (3, 1); French (4, 2): on the
    /// generated sets French alone showed more vowel frames closed with the script than without),
    /// where the script's closures otherwise reach into the vowel before and open a frame
    /// early; and within two
    /// frames of each closure's edge the shape decision is half the no-transcript analysis's
    /// ([`AlignParams::closure_edge_frames`] 2, [`AlignParams::closure_edge_mix`] 0.5), which
    /// says when a closure starts and ends;
    /// and a pause between words may take quiet frames heard as closed lips
    /// ([`AlignParams::pause_closure_cost`] 0.5);
    /// and a filled pause the script omits shows the no-transcript analysis once placed
    /// ([`AlignParams::filled_pauses_from_audio`]): their fillers (`hã`, `eh`, `euh`) are
    /// bare vowels whose end the model hears better than the aligned vowel's; and the quiet
    /// end of a vowel before a pause goes to the pause ([`AlignParams::quiet_end_frames`] 5)
    /// (chosen on generated speech; README, "Lip-sync in other languages").
    pub fn for_language(language: Language) -> AlignParams {
        if language == Language::English {
            return AlignParams::default();
        }
        let other = AlignParams {
            heard_closure_reach: 1,
            closure_trim: (3, 1),
            stop_closure_cost: 0.5,
            pause_closure_cost: 0.5,
            closure_edge_frames: 2,
            closure_edge_mix: 0.5,
            filled_pauses_from_audio: true,
            quiet_end_frames: 5,
            ..AlignParams::default()
        };
        match language {
            Language::French => AlignParams { closure_trim: (4, 2), ..other },
            _ => other,
        }
    }
}

impl Default for AlignParams {
    fn default() -> Self {
        AlignParams {
            prior_weight: 1.0,
            jaw_weight: 0.0,
            min_frames: (3, 2),
            max_frames: (60, 40),
            closure_cost: 0.0,
            stop_closure_cost: f32::INFINITY,
            pause_closure_cost: f32::INFINITY,
            nasal_cost: 0.5,
            max_disfluency_frames: 150,
            pause_cost: [4.0, 2.0, 0.5],
            unscripted_cost: 1.5,
            poor_fit: -0.6,
            reference_min_frames: 3,
            silent_word_tenths: 6,
            fit_context: 2,
            whole_fallback_share: 0.3,
            closure_trim: (1, 1),
            pause_trim: 1,
            unscripted_frames: 1,
            closed_bonus: 0.5,
            bilabial_bonus: 1.0,
            shape_jaw_weight: 1.0,
            blend_radius: 1,
            heard_closure_reach: 0,
            snap_closures: false,
            min_closure_frames: 3,
            filled_pause_nasal_share: 0.5,
            filler_cost: 3.0,
            repeat_cost: 4.0,
            inserted_fit: -0.5,
            language_allowance: 0.25,
            clarity_pivot: 0.5,
            clarity_slope: 3.0,
            clarity_allowance_max: 0.3,
            min_filler_vowel_frames: 8,
            edge_frames: 6,
            edge_mix: 0.6,
            closure_edge_frames: 0,
            closure_edge_mix: 0.0,
            filled_pauses_from_audio: false,
            quiet_end_frames: 0,
            quiet_level: 8.0,
        }
    }
}

/// Why a stretch shows the no-transcript analysis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FallbackReason {
    /// The script's words there fit the audio poorly.
    PoorFit,
    /// Speech the script does not hold (heard where the script has a pause).
    UnscriptedSpeech,
    /// Bracketed non-speech in the script (`[laughs]`).
    NonSpeech,
    /// A word the dictionary and rules cannot pronounce (another script).
    Unpronounceable,
    /// The script needs more time than the audio has (every phone at its shortest).
    ScriptTooLong,
    /// The alignment would exceed `MAX_CELLS` (a line of over ten minutes); split the recording.
    TooLongToAlign,
}

impl FallbackReason {
    /// Every reason, in declaration order.
    pub const ALL: [FallbackReason; 6] = [
        FallbackReason::PoorFit,
        FallbackReason::UnscriptedSpeech,
        FallbackReason::NonSpeech,
        FallbackReason::Unpronounceable,
        FallbackReason::ScriptTooLong,
        FallbackReason::TooLongToAlign,
    ];

    /// What the reason means, for a user.
    pub fn describe(self) -> &'static str {
        match self {
            FallbackReason::PoorFit => "the script's words fit the audio poorly here",
            FallbackReason::UnscriptedSpeech => "speech the script does not hold",
            FallbackReason::NonSpeech => "non-speech in the script ([laughs], <cough>)",
            FallbackReason::Unpronounceable => "words the dictionary cannot pronounce (another script)",
            FallbackReason::ScriptTooLong => "the script needs more time than the audio has",
            FallbackReason::TooLongToAlign => "the line is too long to align; split the recording",
        }
    }
}

/// Where a stretch of the result comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StretchSource {
    /// The aligned script.
    Script,
    /// The no-transcript analysis, and why.
    Fallback(FallbackReason),
}

/// A stretch of frames with one source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stretch {
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// Where its mouth comes from.
    pub source: StretchSource,
    /// Seconds of it the analysis without the script hears as speech (its frames whose silence
    /// probability is below one half), so a report can say how much of the speech, not of the
    /// audio, followed the script.
    pub speech: f64,
}

/// One aligned phone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlignedPhone {
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// The phone.
    pub phone: Phone,
    /// Index of its word in [`Transcript::words`] (of the word it precedes, when `inserted`).
    pub word: usize,
    /// A disfluency the script omits, which the alignment placed.
    pub inserted: Option<Insertion>,
}

/// A disfluency the script omits, placed by the alignment before a script word.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Insertion {
    /// A filled pause: `uh`, `um`, `er`, `hmm` ([`AlignParams::filler_cost`]).
    FilledPause,
    /// The word said once too often, whole or cut off ([`AlignParams::repeat_cost`]).
    Repetition,
}

/// One aligned script word, or a disfluency the script omits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlignedWord {
    /// Index in [`Transcript::words`] (of the word it precedes, when `inserted`).
    pub word: usize,
    /// A disfluency the script omits, which the alignment placed.
    pub inserted: Option<Insertion>,
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// Mean per-frame score gap to the audio's best phone (0 = perfect; more negative = worse).
    pub fit: f32,
    /// Whether its stretch fell back to the no-transcript analysis.
    pub fell_back: bool,
}

/// What an alignment did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AlignmentReport {
    /// Aligned phones in order (skipped disfluencies have none).
    pub phones: Vec<AlignedPhone>,
    /// Words placed (skipped disfluencies are missing).
    pub words: Vec<AlignedWord>,
    /// The result as stretches of one source, covering the audio.
    pub stretches: Vec<Stretch>,
    /// Length of the audio, seconds.
    pub duration: f64,
}

impl AlignmentReport {
    /// Seconds shown from the no-transcript analysis.
    pub fn fallback_seconds(&self) -> f64 {
        self.stretches.iter().filter(|s| s.source != StretchSource::Script).map(|s| s.end - s.start).sum()
    }

    /// Whether any stretch fell back.
    pub fn fell_back(&self) -> bool {
        self.stretches.iter().any(|s| s.source != StretchSource::Script)
    }

    /// Seconds of speech (as the analysis without the script hears it) and how many of them
    /// followed the script.
    pub fn speech_seconds(&self) -> (f64, f64) {
        speech_of(&self.stretches)
    }

    /// One line for logs: share of the audio and of the speech from the script, and each
    /// fallback reason with how much speech it holds.
    pub fn summary(&self) -> String {
        summary_of(&self.stretches, self.duration)
    }
}

/// Seconds of speech in `stretches` and how many of them followed the script.
fn speech_of(stretches: &[Stretch]) -> (f64, f64) {
    let speech = stretches.iter().map(|s| s.speech).sum();
    let followed = stretches.iter().filter(|s| s.source == StretchSource::Script).map(|s| s.speech).sum();
    (speech, followed)
}

/// [`AlignmentReport::summary`] from the stretches alone (all a cached analysis keeps).
pub fn summary_of(stretches: &[Stretch], duration: f64) -> String {
    let fallback_seconds: f64 = stretches.iter().filter(|s| s.source != StretchSource::Script).map(|s| s.end - s.start).sum();
    let mut reasons: Vec<(FallbackReason, f64, f64)> = Vec::new();
    for s in stretches {
        if let StretchSource::Fallback(r) = s.source {
            match reasons.iter_mut().find(|(q, _, _)| *q == r) {
                Some((_, t, speech)) => {
                    *t += s.end - s.start;
                    *speech += s.speech;
                }
                None => reasons.push((r, s.end - s.start, s.speech)),
            }
        }
    }
    let (speech, followed) = speech_of(stretches);
    let mut text = format!(
        "{:.1} of {:.1} s from the script",
        // rounding can leave a tiny negative when all of it fell back: never print "-0.0"
        (duration - fallback_seconds).max(0.0),
        duration
    );
    if speech > 0.0 {
        // an empty float sum is -0.0, which would print as "-0 %"
        text.push_str(&format!(" ({:.0} % of the {speech:.1} s of speech)", (100.0 * followed / speech).max(0.0)));
    }
    for (r, t, speech) in reasons {
        text.push_str(&format!(", {t:.1} s fallback ({r:?}, {speech:.1} s of it speech)"));
    }
    text
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum NodeKind {
    Phone(Phone),
    /// Any sound, from the no-transcript analysis (non-speech, unpronounceable words).
    Free(FallbackReason),
    /// An optional pause of any length, with its entry cost.
    Pause(f32),
    /// The vowel of a filled pause the script omits: AH, ER or EH, whichever fits.
    FillerVowel,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    kind: NodeKind,
    word: usize,
    min: usize,
    max: usize,
}

/// Per-frame label after alignment.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Label {
    Phone(Phone, usize),
    Pause,
    Unscripted,
    Free(FallbackReason),
}

const NEG: f64 = -1e30;

fn is_vowel_phone(p: Phone) -> bool {
    super::phones::is_vowel(p.name())
}

/// The phones' frame scores: log group probabilities adjusted by the prior, per phone with the
/// jaw term, as cumulative sums over frames (index `t` = sum of frames `0..t`).
struct Emissions {
    /// Per distinct phone of the script (unstressed code / 4): cumulative score.
    phone: Vec<Option<Vec<f64>>>,
    /// The best of AH, ER and EH per frame, cumulative (the vowel of an unscripted filled pause;
    /// empty when those are off).
    filler_vowel: Vec<f64>,
    silence: Vec<f64>,
    /// Cumulative score of "any sound" (non-speech, unpronounceable words): each frame's best
    /// single-phone score (the audio's own opinion) a little below, so that it never beats a
    /// phone that fits.
    any_sound: Vec<f64>,
    /// Per frame: silence score and unscripted-speech score of a pause frame.
    pause_frame: Vec<(f32, f32)>,
    /// Per frame: the free phone loop's score ([`free_loop`]), what a word's fit compares with.
    reference: Vec<f32>,
    /// Per frame: whether the free phone loop hears silence there.
    heard_silence: Vec<bool>,
}

fn emissions(frames: &[FrameOutput], transcript: &Transcript, p: &AlignParams) -> Emissions {
    let n = frames.len();
    let mut prior = [0.0f64; PhoneGroup::COUNT];
    for f in frames {
        for (q, g) in prior.iter_mut().zip(&f.groups) {
            *q += *g as f64;
        }
    }
    // floored: on a line that is nearly all one group (silence) the others must not be boosted
    let log_prior: Vec<f32> = prior.iter().map(|q| ((q / n.max(1) as f64).max(0.01) as f32).ln()).collect();
    let group_score = |f: &FrameOutput, g: usize| f.groups[g].max(1e-5).ln() - p.prior_weight * log_prior[g];
    let phone_score = |f: &FrameOutput, name: &str| {
        let g = PhoneGroup::of_phone(name).index();
        let d = f.jaw - phone_openness(name);
        group_score(f, g) - p.jaw_weight * d * d
    };
    let mut phone: Vec<Option<Vec<f64>>> = vec![None; super::phones::ARPABET.len()];
    let fillers = if p.filler_cost.is_finite() { filler_phones().to_vec() } else { Vec::new() };
    for ph in transcript.words.iter().flat_map(|w| &w.phones).chain(&fillers) {
        {
            let slot = &mut phone[ph.code() as usize / 4];
            if slot.is_none() {
                let mut sum = Vec::with_capacity(n + 1);
                let mut acc = 0.0f64;
                sum.push(0.0);
                // a stop's closure sounds like silence: a P or B may take silent frames (at a cost),
                // which keeps the lips closed through the whole closure, and so may a T, K, CH or JH
                // where `stop_closure_cost` allows it; not G: it also stands for the velar
                // approximant (es `lago`), which never goes silent, nor D, left out with it while it
                // stood for the tap too (the tap is DX now; D alone was not scored again)
                let silence_cost = match ph.name() {
                    "P" | "B" => Some(p.closure_cost),
                    "T" | "K" | "CH" | "JH" => Some(p.stop_closure_cost),
                    _ => None,
                };
                // the script says which nasal it is: an M may take frames the model hears as
                // another nasal (place is a weak cue, and a hummed M sounds like N to a model
                // trained on read speech), at a cost
                let nasal = ph.name() == "M";
                for f in frames {
                    let mut v = phone_score(f, ph.name());
                    if let Some(cost) = silence_cost {
                        v = v.max(group_score(f, PhoneGroup::Silence.index()) - cost);
                    }
                    if nasal {
                        v = v.max(group_score(f, PhoneGroup::Nasal.index()) - p.nasal_cost);
                    }
                    acc += v as f64;
                    sum.push(acc);
                }
                *slot = Some(sum);
            }
        }
    }
    let sil = PhoneGroup::Silence.index();
    let mut silence = Vec::with_capacity(n + 1);
    let mut best = Vec::with_capacity(n);
    let mut pause_frame = Vec::with_capacity(n);
    let mut acc = 0.0f64;
    silence.push(0.0);
    let bilabial = PhoneGroup::Bilabial.index();
    for f in frames {
        let mut s = group_score(f, sil);
        if f.level < -p.quiet_level {
            s = s.max(group_score(f, bilabial) - p.pause_closure_cost);
        }
        acc += s as f64;
        silence.push(acc);
        let speech = super::phones::ARPABET.iter().map(|name| phone_score(f, name)).fold(f32::NEG_INFINITY, f32::max);
        best.push(speech.max(s));
        pause_frame.push((s, speech - p.unscripted_cost));
    }
    let (loop_scores, heard_silence) = free_loop(frames, p.reference_min_frames.max(1), |f, g| group_score(f, g));
    let reference = if p.reference_min_frames == 0 { best.clone() } else { loop_scores };
    let mut filler_vowel = Vec::new();
    if !fillers.is_empty() {
        let vowels: Vec<&[f64]> = filler_vowels().iter().map(|v| phone[v.code() as usize / 4].as_deref().unwrap_or(&silence)).collect();
        filler_vowel.reserve(n + 1);
        filler_vowel.push(0.0);
        let mut acc = 0.0;
        for t in 0..n {
            acc += vowels.iter().map(|v| v[t + 1] - v[t]).fold(f64::NEG_INFINITY, f64::max);
            filler_vowel.push(acc);
        }
    }
    let mut any_sound = Vec::with_capacity(n + 1);
    any_sound.push(0.0);
    let mut acc = 0.0f64;
    for b in &best {
        acc += (*b - 0.5) as f64;
        any_sound.push(acc);
    }
    Emissions { phone, filler_vowel, silence, any_sound, pause_frame, reference, heard_silence }
}

/// The audio's own opinion with the script's topology: the best sequence of any phone groups
/// (silence included), each lasting at least `min` frames, as the per-frame score of the group
/// chosen. A right script scores close to it; a wrong one far below, also where the frame
/// probabilities flicker (real speech), which a per-frame maximum would overrate.
fn free_loop(frames: &[FrameOutput], min: usize, score: impl Fn(&FrameOutput, usize) -> f32) -> (Vec<f32>, Vec<bool>) {
    let n = frames.len();
    const G: usize = PhoneGroup::COUNT;
    let mut cum = vec![[0.0f64; G]; n + 1];
    for (t, f) in frames.iter().enumerate() {
        let previous = cum[t];
        for (g, (c, p)) in cum[t + 1].iter_mut().zip(previous).enumerate() {
            *c = p + score(f, g) as f64;
        }
    }
    // best[t]: best score of segments covering frames 0..t; entry[g]: max over tau <= t - min of
    // best[tau] - cum[tau][g]
    let mut best = vec![NEG; n + 1];
    let mut from = vec![(0u32, 0u8); n + 1];
    best[0] = 0.0;
    let mut entry = [(NEG, 0usize); G];
    for t in min..=n {
        let tau = t - min;
        for (g, e) in entry.iter_mut().enumerate() {
            let v = best[tau] - cum[tau][g];
            if v > e.0 {
                *e = (v, tau);
            }
        }
        for (g, &(v, start)) in entry.iter().enumerate() {
            let total = v + cum[t][g];
            if total > best[t] {
                best[t] = total;
                from[t] = (start as u32, g as u8);
            }
        }
    }
    let mut out = vec![0.0f32; n];
    let mut silent = vec![false; n];
    let sil = PhoneGroup::Silence.index();
    if best[n] <= NEG / 2.0 {
        // shorter than one segment: the per-frame maximum
        for (t, f) in frames.iter().enumerate() {
            let (g, v) = (0..G).map(|g| (g, score(f, g))).fold((0, f32::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
            out[t] = v;
            silent[t] = g == sil;
        }
        return (out, silent);
    }
    let mut t = n;
    while t > 0 {
        let (start, g) = from[t];
        for k in start as usize..t {
            out[k] = score(&frames[k], g as usize);
            silent[k] = g as usize == sil;
        }
        t = start as usize;
    }
    (out, silent)
}

/// The phones of an unscripted filled pause: H, the vowel (AH or ER), M.
fn filler_phones() -> [Phone; 5] {
    let phone = |name| Phone::parse(name).expect("an ARPAbet phone");
    [phone("HH"), phone("AH"), phone("ER"), phone("EH"), phone("M")]
}

/// The vowels a filled pause may have (mid and central: `uh`, `er`, `eh`).
fn filler_vowels() -> [Phone; 3] {
    let [_, ah, er, eh, _] = filler_phones();
    [ah, er, eh]
}

/// In a node's `word`: a filled pause the script omits, before the word.
const FILLER: usize = 1 << (usize::BITS - 2);
/// In a node's `word`: a repetition or false start the script omits, of the word.
const REPEAT: usize = 1 << (usize::BITS - 3);
/// The index in [`Transcript::words`] of a node's or label's `word`.
const WORD: usize = !(START | FILLER | REPEAT);

/// An optional run of nodes: first node, one past the last, the cost of taking it.
#[derive(Clone, Copy, Debug)]
struct Optional {
    first: usize,
    end: usize,
    cost: f32,
}

fn build_nodes(transcript: &Transcript, p: &AlignParams) -> (Vec<Node>, Vec<Optional>) {
    let mut nodes = vec![Node { kind: NodeKind::Pause(0.0), word: usize::MAX, min: 0, max: usize::MAX }];
    // scripted disfluencies and non-speech
    let mut optional = Vec::new();
    let last = transcript.words.len().saturating_sub(1);
    for (w, word) in transcript.words.iter().enumerate() {
        let first = nodes.len();
        match word.kind {
            WordKind::Spoken(_) | WordKind::Disfluency if !word.phones.is_empty() => {
                for &ph in &word.phones {
                    let (min, mut max) = if is_vowel_phone(ph) {
                        (p.min_frames.0, p.max_frames.0)
                    } else {
                        (p.min_frames.1, p.max_frames.1)
                    };
                    if word.kind == WordKind::Disfluency {
                        max = max.max(p.max_disfluency_frames);
                    }
                    nodes.push(Node { kind: NodeKind::Phone(ph), word: w, min: min.max(1) as usize, max: max.max(min.max(1)) as usize });
                }
            }
            WordKind::Spoken(_) | WordKind::Disfluency => continue,
            WordKind::NonSpeech => {
                nodes.push(Node { kind: NodeKind::Free(FallbackReason::NonSpeech), word: w, min: 5, max: 1000 })
            }
            WordKind::Unpronounceable => {
                nodes.push(Node { kind: NodeKind::Free(FallbackReason::Unpronounceable), word: w, min: 8, max: 300 })
            }
        }
        if matches!(word.kind, WordKind::Disfluency | WordKind::NonSpeech) {
            optional.push(Optional { first, end: nodes.len(), cost: 0.0 });
        }
        let cost = if w == last {
            0.0
        } else {
            match word.pause_after {
                PauseHint::None => p.pause_cost[0],
                PauseHint::Weak => p.pause_cost[1],
                PauseHint::Strong => p.pause_cost[2],
            }
        };
        nodes.push(Node { kind: NodeKind::Pause(cost), word: usize::MAX, min: 0, max: usize::MAX });
    }
    (nodes, optional)
}

/// The nodes that may explain speech heard in a pause between the script words `previous` and
/// `next`: a repetition of `previous`, a filled pause and a repetition or false start of
/// `next`, in that order, each optional at its cost, with pauses around them.
fn insertion_nodes(transcript: &Transcript, previous: Option<usize>, next: Option<usize>, p: &AlignParams) -> (Vec<Node>, Vec<Optional>) {
    let pause = Node { kind: NodeKind::Pause(0.0), word: usize::MAX, min: 0, max: usize::MAX };
    let mut nodes = vec![pause];
    let mut optional = Vec::new();
    let spoken = |w: Option<usize>| w.filter(|&w| transcript.words.get(w).is_some_and(|word| matches!(word.kind, WordKind::Spoken(_)) && !word.phones.is_empty()));
    let copy = |nodes: &mut Vec<Node>, optional: &mut Vec<Optional>, w: usize| {
        let first = nodes.len();
        let phones = &transcript.words[w].phones;
        // a false start keeps the word's first half
        let kept = phones.len().div_ceil(2);
        for (i, &ph) in phones.iter().enumerate() {
            let (min, max) = if is_vowel_phone(ph) { (p.min_frames.0, p.max_frames.0) } else { (p.min_frames.1, p.max_frames.1) };
            let min = if i < kept { min.max(1) as usize } else { 0 };
            nodes.push(Node { kind: NodeKind::Phone(ph), word: w | REPEAT, min, max: max.max(1) as usize });
        }
        nodes.push(pause);
        optional.push(Optional { first, end: nodes.len(), cost: p.repeat_cost });
    };
    if p.repeat_cost.is_finite()
        && let Some(w) = spoken(previous)
    {
        copy(&mut nodes, &mut optional, w);
    }
    if p.filler_cost.is_finite()
        && let Some(w) = next.or(previous)
    {
        let [hh, .., m] = filler_phones();
        let first = nodes.len();
        // a filled pause may be long (a hummed "mmm" lasts a second)
        let long = p.max_disfluency_frames.max(p.min_frames.0).max(1) as usize;
        nodes.push(Node { kind: NodeKind::Phone(hh), word: w | FILLER, min: 0, max: p.max_frames.1.max(1) as usize });
        nodes.push(Node { kind: NodeKind::FillerVowel, word: w | FILLER, min: p.min_filler_vowel_frames.max(1) as usize, max: long.max(p.min_filler_vowel_frames as usize) });
        nodes.push(Node { kind: NodeKind::Phone(m), word: w | FILLER, min: 0, max: long });
        nodes.push(pause);
        optional.push(Optional { first, end: nodes.len(), cost: p.filler_cost });
    }
    if p.repeat_cost.is_finite()
        && let Some(w) = spoken(next)
    {
        copy(&mut nodes, &mut optional, w);
    }
    (nodes, optional)
}

/// Explains speech heard inside the pauses of the aligned `labels` by disfluencies the script
/// omits ([`insertion_nodes`]), each pause on its own: the script's words keep their frames.
fn place_insertions(labels: &mut [Label], transcript: &Transcript, em: &Emissions, p: &AlignParams) {
    if !p.filler_cost.is_finite() && !p.repeat_cost.is_finite() {
        return;
    }
    let t_len = labels.len();
    let width = t_len + 1;
    let (mut ready, mut out, mut occupied) = (vec![NEG; width], vec![NEG; width], vec![NEG; width]);
    let word_of = |l: Label| match l {
        Label::Phone(_, w) => Some(w & WORD),
        _ => None,
    };
    let mut a = 0;
    while a < t_len {
        if !matches!(labels[a], Label::Pause | Label::Unscripted) {
            a += 1;
            continue;
        }
        let mut b = a;
        while b < t_len && matches!(labels[b], Label::Pause | Label::Unscripted) {
            b += 1;
        }
        if labels[a..b].contains(&Label::Unscripted) {
            let previous = a.checked_sub(1).and_then(|t| word_of(labels[t]));
            let next = labels.get(b).and_then(|&l| word_of(l));
            let (nodes, optional) = insertion_nodes(transcript, previous, next, p);
            if !optional.is_empty() {
                // the path starts at the pause's first frame and ends at its last: only those
                // frames are searched (the buffers are the whole line's, reused)
                let mut search = Search::new(&nodes, &optional, em, (a, b), (std::mem::take(&mut out), std::mem::take(&mut occupied)));
                let mut backs = search.backs(0, nodes.len());
                ready[a..=b].iter_mut().for_each(|v| *v = NEG);
                ready[a] = 0.0;
                search.forward(0..nodes.len(), &mut ready, Some(&mut backs));
                if ready[b] > NEG / 2.0 {
                    search.trace(&backs, nodes.len(), b, labels);
                }
                (out, occupied) = (search.out, search.occupied);
            }
        }
        a = b;
    }
}

/// Back-pointers of the nodes `first..`, one row of the search's frames `lo..=hi` each: for a
/// segment node, its length ending at `t`; for a pause, 0 = skipped (ready at `t`), 1 = occupied
/// up to `t`; `enter`: pause frame `t - 1` entered the pause rather than stayed in it; `skipped`:
/// an optional run of the block (from `first_optional` on) was skipped to be ready at `t`.
struct Backs {
    first: usize,
    first_optional: usize,
    back: Vec<u16>,
    enter: Vec<bool>,
    skipped: Vec<bool>,
}

/// The search's fixed inputs and its scratch buffers (reused by every block of nodes).
struct Search<'a> {
    nodes: &'a [Node],
    optional: &'a [Optional],
    /// Per node: the optional run it starts, and the one it is the last of.
    opens: Vec<Option<usize>>,
    closes: Vec<Option<usize>>,
    em: &'a Emissions,
    /// The first and last entries of `ready` searched (a pause's own frames, or all of them).
    lo: usize,
    hi: usize,
    out: Vec<f64>,
    occupied: Vec<f64>,
    window: VecDeque<(usize, f64)>,
}

impl<'a> Search<'a> {
    /// A search of `nodes` over the entries `lo..=hi` of `ready`, with scratch buffers
    /// (`out`, `occupied`) as long as `ready`.
    fn new(nodes: &'a [Node], optional: &'a [Optional], em: &'a Emissions, (lo, hi): (usize, usize), (out, occupied): (Vec<f64>, Vec<f64>)) -> Self {
        let mut opens = vec![None; nodes.len()];
        let mut closes = vec![None; nodes.len()];
        for (i, o) in optional.iter().enumerate() {
            opens[o.first] = Some(i);
            closes[o.end - 1] = Some(i);
        }
        Search { nodes, optional, opens, closes, em, lo, hi, out, occupied, window: VecDeque::new() }
    }

    /// Empty back-pointers for the nodes `first..end` (which split no optional run).
    fn backs(&self, first: usize, end: usize) -> Backs {
        let span = self.hi + 1 - self.lo;
        let first_optional = self.optional.iter().position(|o| o.first >= first).unwrap_or(self.optional.len());
        let runs = self.optional[first_optional..].iter().take_while(|o| o.first < end).count();
        Backs {
            first,
            first_optional,
            back: vec![0u16; (end - first) * span],
            enter: vec![false; (end - first) * span],
            skipped: vec![false; runs * span],
        }
    }

    /// Advances `ready` (the best score of having passed the nodes before `range` at each frame)
    /// over the nodes of `range`, which splits no optional word, writing their back-pointers
    /// when `backs` is given.
    fn forward(&mut self, range: std::ops::Range<usize>, ready: &mut Vec<f64>, mut backs: Option<&mut Backs>) {
        let (lo, hi) = (self.lo, self.hi);
        let span = hi + 1 - lo;
        let em = self.em;
        let mut held: Option<(usize, Vec<f64>)> = None;
        for k in range {
            let node = self.nodes[k];
            if let Some(o) = self.opens[k] {
                held = Some((o, ready[lo..=hi].to_vec()));
            }
            let mut row = backs.as_deref_mut().map(|b| {
                let r = k - b.first;
                (&mut b.back[r * span..(r + 1) * span], &mut b.enter[r * span..(r + 1) * span])
            });
            let out = &mut self.out;
            out[lo..=hi].iter_mut().for_each(|v| *v = NEG);
            match node.kind {
                NodeKind::Pause(cost) => {
                    let occupied = &mut self.occupied;
                    occupied[lo] = NEG;
                    for t in lo + 1..=hi {
                        let (sil, speech) = em.pause_frame[t - 1];
                        let stay = occupied[t - 1];
                        let start = ready[t - 1] - cost as f64;
                        let (from, entered) = if start > stay { (start, true) } else { (stay, false) };
                        occupied[t] = from + sil.max(speech) as f64;
                        if let Some((_, erow)) = row.as_mut() {
                            erow[t - lo] = entered;
                        }
                    }
                    for t in lo..=hi {
                        let taken = occupied[t] > ready[t];
                        out[t] = if taken { occupied[t] } else { ready[t] };
                        if let Some((brow, _)) = row.as_mut() {
                            brow[t - lo] = taken as u16;
                        }
                    }
                }
                NodeKind::Phone(_) | NodeKind::Free(_) | NodeKind::FillerVowel => {
                    let sum: &[f64] = match node.kind {
                        NodeKind::Phone(ph) => em.phone[ph.code() as usize / 4].as_deref().unwrap_or(&em.silence),
                        NodeKind::FillerVowel => &em.filler_vowel,
                        _ => &em.any_sound,
                    };
                    let window = &mut self.window;
                    window.clear();
                    for t in lo + node.min..=hi {
                        // candidates tau = t - max ..= t - min
                        let tau = t - node.min;
                        let v = ready[tau] - sum[tau];
                        if v > NEG / 2.0 {
                            while window.back().is_some_and(|&(_, w)| w <= v) {
                                window.pop_back();
                            }
                            window.push_back((tau, v));
                        }
                        while window.front().is_some_and(|&(s, _)| t - s > node.max) {
                            window.pop_front();
                        }
                        if let Some(&(s, v)) = window.front() {
                            out[t] = v + sum[t];
                            if let Some((brow, _)) = row.as_mut() {
                                brow[t - lo] = (t - s).min(u16::MAX as usize) as u16;
                            }
                        }
                    }
                }
            }
            std::mem::swap(ready, out);
            if let Some((o, before)) = held.take_if(|(o, _)| self.closes[k] == Some(*o)) {
                let cost = self.optional[o].cost as f64;
                let mut srow = backs.as_deref_mut().map(|b| {
                    let r = o - b.first_optional;
                    &mut b.skipped[r * span..(r + 1) * span]
                });
                for t in lo..=hi {
                    let taken = ready[t] - cost;
                    if before[t - lo] > taken {
                        ready[t] = before[t - lo];
                        if let Some(s) = srow.as_mut() {
                            s[t - lo] = true;
                        }
                    } else {
                        ready[t] = taken;
                    }
                }
            }
        }
    }

    /// Follows the back-pointers of `backs`' nodes from node `k` (one past the block's last)
    /// and frame `t` to the block's first node, labelling the frames passed; the frame reached.
    fn trace(&self, backs: &Backs, mut k: usize, mut t: usize, labels: &mut [Label]) -> usize {
        let (em, lo) = (self.em, self.lo);
        let span = self.hi + 1 - lo;
        while k > backs.first {
            let node_index = k - 1;
            if let Some(o) = self.closes[node_index]
                && backs.skipped[(o - backs.first_optional) * span + t - lo]
            {
                k = self.optional[o].first;
                continue;
            }
            let node = self.nodes[node_index];
            let r = node_index - backs.first;
            let b = backs.back[r * span + t - lo];
            match node.kind {
                NodeKind::Pause(_) => {
                    if b == 1 {
                        // occupied: walk back until the frame that entered
                        loop {
                            let (sil, speech) = em.pause_frame[t - 1];
                            labels[t - 1] = if speech > sil { Label::Unscripted } else { Label::Pause };
                            let entered = backs.enter[r * span + t - lo];
                            t -= 1;
                            if entered {
                                break;
                            }
                        }
                    }
                }
                NodeKind::Phone(_) | NodeKind::FillerVowel => {
                    let d = b as usize;
                    let ph = match node.kind {
                        NodeKind::Phone(ph) => ph,
                        // whichever vowel scored the segment's frames best
                        _ => {
                            let sum = |ph: &Phone| em.phone[ph.code() as usize / 4].as_deref().map_or(NEG, |s| s[t] - s[t - d]);
                            filler_vowels().into_iter().max_by(|a, b| sum(a).total_cmp(&sum(b))).expect("three vowels")
                        }
                    };
                    for (i, l) in labels[t - d..t].iter_mut().enumerate() {
                        *l = Label::Phone(ph, if i == 0 { node.word | START } else { node.word });
                    }
                    t -= d;
                }
                NodeKind::Free(reason) => {
                    let d = b as usize;
                    labels[t - d..t].iter_mut().for_each(|l| *l = Label::Free(reason));
                    t -= d;
                }
            }
            k -= 1;
        }
        t
    }
}

/// Splits the nodes into blocks of about `size` nodes (at least one), none splitting an
/// optional word; the blocks' first nodes and the end.
fn node_blocks(nodes: usize, optional: &[Optional], size: usize) -> Vec<usize> {
    let mut inside_optional = vec![false; nodes];
    for o in optional {
        inside_optional[o.first + 1..o.end].iter_mut().for_each(|v| *v = true);
    }
    let mut starts = vec![0];
    for (k, &inside) in inside_optional.iter().enumerate().skip(1) {
        if k - starts.last().copied().unwrap_or(0) >= size && !inside {
            starts.push(k);
        }
    }
    starts.push(nodes);
    starts
}

/// Aligns `transcript` to analysed `frames`; the labels of each frame and the report.
///
/// A line longer than `backpointer_cells` allows is searched in blocks of nodes: the forward
/// pass keeps the scores at each block's start, and the trace back runs each block forward again
/// from them, keeping that block's back-pointers only. The result is the same as one pass's;
/// memory stays bounded and the time is at most twice.
fn search(frames: &[FrameOutput], transcript: &Transcript, p: &AlignParams, backpointer_cells: usize) -> (Vec<Label>, Vec<f32>, Vec<bool>, Option<FallbackReason>) {
    let t_len = frames.len();
    let (nodes, optional) = build_nodes(transcript, p);
    let whole = |reason| (vec![Label::Free(reason); t_len], vec![0.0; t_len], vec![false; t_len], Some(reason));
    let shortest: usize = nodes
        .iter()
        .enumerate()
        .filter(|(k, _)| !optional.iter().any(|o| (o.first..o.end).contains(k)))
        .map(|(_, n)| n.min)
        .sum();
    if shortest > t_len {
        return whole(FallbackReason::ScriptTooLong);
    }
    let width = t_len + 1;
    if nodes.len().saturating_mul(width) > MAX_CELLS {
        return whole(FallbackReason::TooLongToAlign);
    }
    let em = emissions(frames, transcript, p);
    // about sqrt(nodes) blocks at least, so that the saved scores do not outgrow the back-pointers
    let block = (backpointer_cells / width).max(nodes.len().isqrt()).max(1);
    let starts = node_blocks(nodes.len(), &optional, block);
    let mut search = Search::new(&nodes, &optional, &em, (0, t_len), (vec![NEG; width], vec![NEG; width]));
    let mut ready = vec![NEG; width];
    ready[0] = 0.0;
    let mut labels = vec![Label::Pause; t_len];
    if starts.len() == 2 {
        // one block: back-pointers in the one pass
        let mut backs = search.backs(0, nodes.len());
        search.forward(0..nodes.len(), &mut ready, Some(&mut backs));
        if ready[t_len] <= NEG / 2.0 {
            return whole(FallbackReason::ScriptTooLong);
        }
        search.trace(&backs, nodes.len(), t_len, &mut labels);
    } else {
        let mut saved = Vec::with_capacity(starts.len() - 1);
        for pair in starts.windows(2) {
            saved.push(ready.clone());
            search.forward(pair[0]..pair[1], &mut ready, None);
        }
        if ready[t_len] <= NEG / 2.0 {
            return whole(FallbackReason::ScriptTooLong);
        }
        let mut t = t_len;
        for (pair, mut start) in starts.windows(2).zip(saved).rev() {
            let mut backs = search.backs(pair[0], pair[1]);
            search.forward(pair[0]..pair[1], &mut start, Some(&mut backs));
            t = search.trace(&backs, pair[1], t, &mut labels);
        }
    }
    place_insertions(&mut labels, transcript, &em, p);
    let gap: Vec<f32> = (0..t_len)
        .map(|t| {
            let own = match labels[t] {
                Label::Phone(ph, _) => {
                    let s = em.phone[ph.code() as usize / 4].as_deref().unwrap_or(&em.silence);
                    (s[t + 1] - s[t]) as f32
                }
                Label::Pause => (em.silence[t + 1] - em.silence[t]) as f32,
                _ => em.reference[t],
            };
            own - em.reference[t]
        })
        .collect();
    (labels, gap, em.heard_silence, None)
}

/// How clearly the acoustic model hears a line: the mean, over the frames it hears as speech, of
/// the largest phone-group probability (1 when it is sure of every frame; about 0.65 on clean
/// synthetic speech, 0.4-0.55 on real recordings). 1 when no frame is speech.
fn clarity(frames: &[FrameOutput]) -> f32 {
    let sil = PhoneGroup::Silence.index();
    let (sum, count) = frames
        .iter()
        .filter(|f| f.groups[sil] < 0.5)
        .fold((0.0f64, 0usize), |(s, c), f| (s + f.groups.iter().copied().fold(0.0f32, f32::max) as f64, c + 1));
    if count == 0 { 1.0 } else { (sum / count as f64) as f32 }
}

/// Marks the first frame of each phone segment in [`Label::Phone`]'s word field.
const START: usize = 1 << (usize::BITS - 1);

/// Aligns `transcript` to the analysed `frames` and rewrites the frames where it fits: shapes,
/// jaw and decision scores from the aligned phones (group probabilities one-hot on the phone's
/// group, blended over `blend_radius` frames). Frames where the fit is poor keep their
/// no-transcript values. Returns what was done.
pub fn apply_transcript(frames: &mut [FrameOutput], transcript: &Transcript, p: &AlignParams) -> AlignmentReport {
    let language = if transcript.language == Language::English { 0.0 } else { p.language_allowance };
    let clarity_allowance = (p.clarity_slope * (p.clarity_pivot - clarity(frames))).clamp(0.0, p.clarity_allowance_max);
    let allowance = language + clarity_allowance;
    let adjusted = AlignParams { poor_fit: p.poor_fit - allowance, inserted_fit: p.inserted_fit - allowance, ..*p };
    let p = &adjusted;
    let duration = frames.len() as f64 * FRAME_SECONDS;
    // speech as the analysis without the script hears it, before the script rewrites the frames
    let heard_speech: Vec<bool> = frames.iter().map(|f| f.groups[PhoneGroup::Silence.index()] < 0.5).collect();
    let speech_in = |a: usize, b: usize| heard_speech[a..b].iter().filter(|&&s| s).count() as f64 * FRAME_SECONDS;
    let (mut labels, gap, heard_silence, whole) = search(frames, transcript, p, BACKPOINTER_CELLS);
    lengthen_filled_pause_nasals(&mut labels, transcript, p.filled_pause_nasal_share);
    let t_len = frames.len();
    let at = |t: usize| t as f64 * FRAME_SECONDS;
    let mut report = AlignmentReport { duration, ..AlignmentReport::default() };
    if let Some(reason) = whole {
        if t_len > 0 {
            report.stretches.push(Stretch { start: 0.0, end: duration, source: StretchSource::Fallback(reason), speech: speech_in(0, t_len) });
        }
        return report;
    }
    // words: spans, mean gap
    let mut source = vec![StretchSource::Script; t_len];
    let mut t = 0;
    while t < t_len {
        match labels[t] {
            Label::Phone(ph, w) if w & START != 0 => {
                let tagged = w & !START;
                let mut end = t + 1;
                while end < t_len && matches!(labels[end], Label::Phone(_, v) if v == tagged) {
                    end += 1;
                }
                let word = tagged & WORD;
                let inserted = if tagged & FILLER != 0 {
                    Some(Insertion::FilledPause)
                } else if tagged & REPEAT != 0 {
                    Some(Insertion::Repetition)
                } else {
                    None
                };
                report.phones.push(AlignedPhone { start: at(t), end: at(end), phone: ph, word, inserted });
                match report.words.last_mut() {
                    Some(last) if last.word == word && last.inserted == inserted && (last.end - at(t)).abs() < 1e-9 => last.end = at(end),
                    _ => report.words.push(AlignedWord { word, inserted, start: at(t), end: at(end), fit: 0.0, fell_back: false }),
                }
                t = end;
            }
            Label::Unscripted => {
                let mut end = t + 1;
                while end < t_len && labels[end] == Label::Unscripted {
                    end += 1;
                }
                if end - t >= p.unscripted_frames {
                    source[t..end].iter_mut().for_each(|s| *s = StretchSource::Fallback(FallbackReason::UnscriptedSpeech));
                }
                t = end;
            }
            Label::Free(reason) => {
                source[t] = StretchSource::Fallback(reason);
                t += 1;
            }
            _ => t += 1,
        }
    }
    let spans: Vec<(usize, usize)> = report
        .words
        .iter()
        .map(|w| ((w.start / FRAME_SECONDS).round() as usize, (w.end / FRAME_SECONDS).round() as usize))
        .collect();
    for (w, &(a, b)) in report.words.iter_mut().zip(&spans) {
        w.fit = gap[a..b].iter().sum::<f32>() / (b - a).max(1) as f32;
    }
    let mut poor_frames = 0;
    let mut word_frames = 0;
    // placed disfluencies stand on their own fit; the script's words on theirs and their
    // neighbours'
    let scripted: Vec<usize> = (0..report.words.len()).filter(|&i| report.words[i].inserted.is_none()).collect();
    for (i, &(a, b)) in spans.iter().enumerate() {
        let inserted = report.words[i].inserted;
        let from_audio = p.filled_pauses_from_audio && inserted == Some(Insertion::FilledPause);
        if inserted.is_some() && (report.words[i].fit < p.inserted_fit || from_audio) {
            report.words[i].fell_back = true;
            source[a..b].iter_mut().for_each(|s| *s = StretchSource::Fallback(FallbackReason::UnscriptedSpeech));
        }
    }
    for (j, &i) in scripted.iter().enumerate() {
        let lo = j.saturating_sub(p.fit_context);
        let hi = (j + p.fit_context + 1).min(scripted.len());
        let (sum, count) = scripted[lo..hi].iter().map(|&k| spans[k]).fold((0.0f32, 0usize), |(s, c), (a, b)| (s + gap[a..b].iter().sum::<f32>(), c + b - a));
        let context_fit = sum / count.max(1) as f32;
        let (a, b) = spans[i];
        word_frames += b - a;
        // a word placed where the audio is silent was not said (a script for silence, a
        // sentence too many): closures alone sound like silence, so only a mostly silent word
        let silent = heard_silence[a..b].iter().filter(|&&s| s).count();
        let unheard = silent * 10 > (b - a) * p.silent_word_tenths;
        if context_fit < p.poor_fit || report.words[i].fit < 2.0 * p.poor_fit || unheard {
            report.words[i].fell_back = true;
            poor_frames += b - a;
            source[a..b].iter_mut().for_each(|s| *s = StretchSource::Fallback(FallbackReason::PoorFit));
        }
    }
    if word_frames > 0 && poor_frames as f32 > p.whole_fallback_share * word_frames as f32 {
        report.words.iter_mut().for_each(|w| w.fell_back = true);
        report.stretches =
            vec![Stretch { start: 0.0, end: duration, source: StretchSource::Fallback(FallbackReason::PoorFit), speech: speech_in(0, t_len) }];
        return report;
    }
    // a pause between two fallen-back stretches belongs to them (the mouth must not snap shut
    // between two words it could not place)
    let mut t = 0;
    while t < t_len {
        if source[t] == StretchSource::Script && labels[t] != Label::Pause {
            t += 1;
            continue;
        }
        let mut end = t;
        while end < t_len && source[end] == StretchSource::Script && labels[end] == Label::Pause {
            end += 1;
        }
        if end > t && t > 0 && end < t_len && source[t - 1] != StretchSource::Script && source[end] != StretchSource::Script {
            let fill = source[t - 1];
            source[t..end].iter_mut().for_each(|s| *s = fill);
        }
        t = end.max(t + 1);
    }
    let mut start = 0;
    for t in 1..=t_len {
        if t == t_len || source[t] != source[start] {
            report.stretches.push(Stretch { start: at(start), end: at(t), source: source[start], speech: speech_in(start, t) });
            start = t;
        }
    }
    let mixes = (p.edge_frames > 0 && p.edge_mix > 0.0) || (p.closure_edge_frames > 0 && p.closure_edge_mix > 0.0);
    let plain_scores: Vec<[f32; MouthShape::COUNT]> = if mixes { frames.iter().map(|f| f.scores).collect() } else { Vec::new() };
    // a pause the voice-activity detector heard stays at rest: the script's words may stretch
    // over a breath, the mouth does not
    let rests: Vec<(usize, FrameOutput)> = frames.iter().enumerate().filter(|(_, f)| f.pause).map(|(t, f)| (t, *f)).collect();
    quiet_ends_to_pauses(&mut labels, frames, &source, p);
    let shown = rewrite(frames, &labels, &source, p);
    if !plain_scores.is_empty() {
        mix_edges(frames, &plain_scores, &labels, &shown, &source, p);
    }
    for (t, rest) in rests {
        frames[t] = FrameOutput { groups: frames[t].groups, ..rest };
    }
    report
}

/// Mixes the no-transcript decision scores `plain` into the script's within
/// [`AlignParams::edge_frames`] of each edge of a gap in the aligned speech `labels`
/// ([`EDGE_GAP_FRAMES`] or longer), and within [`AlignParams::closure_edge_frames`] of each
/// edge of a P/B/M closure in the `shown` labels where it meets an open phone; a frame near
/// both takes the larger share.
fn mix_edges(frames: &mut [FrameOutput], plain: &[[f32; MouthShape::COUNT]], labels: &[Label], shown: &[Label], source: &[StretchSource], p: &AlignParams) {
    let t_len = labels.len();
    let mut share = vec![0.0f32; t_len];
    let mut mark = |edge: usize, frames: usize, mix: f32| {
        for s in &mut share[edge.saturating_sub(frames)..(edge + frames).min(t_len)] {
            *s = s.max(mix.clamp(0.0, 1.0));
        }
    };
    let gap = |l: &Label| !matches!(l, Label::Phone(..));
    let mut t = 0;
    while t < t_len {
        if !gap(&labels[t]) {
            t += 1;
            continue;
        }
        let mut end = t;
        while end < t_len && gap(&labels[end]) {
            end += 1;
        }
        if end - t >= EDGE_GAP_FRAMES && p.edge_frames > 0 {
            mark(t, p.edge_frames, p.edge_mix);
            mark(end, p.edge_frames, p.edge_mix);
        }
        t = end;
    }
    if p.closure_edge_frames > 0 {
        let open = |l: &Label| matches!(l, Label::Phone(..)) && !closes(l);
        for t in 1..t_len {
            let (a, b) = (&shown[t - 1], &shown[t]);
            if (is_bilabial(a) && open(b)) || (open(a) && is_bilabial(b)) {
                mark(t, p.closure_edge_frames, p.closure_edge_mix);
            }
        }
    }
    for (k, &mix) in share.iter().enumerate() {
        if mix > 0.0 && source[k] == StretchSource::Script {
            for (a, b) in frames[k].scores.iter_mut().zip(&plain[k]) {
                *a = (1.0 - mix) * *a + mix * b;
            }
        }
    }
}

/// Gives the pause after a vowel or other sonorant up to [`AlignParams::quiet_end_frames`] of
/// the sonorant's last frames where they are quiet ([`AlignParams::quiet_level`] below the
/// speech level), inside scripted speech; the sonorant keeps at least one frame.
fn quiet_ends_to_pauses(labels: &mut [Label], frames: &[FrameOutput], source: &[StretchSource], p: &AlignParams) {
    if p.quiet_end_frames == 0 {
        return;
    }
    let sonorant = |l: &Label| {
        matches!(l, Label::Phone(ph, _) if !matches!(
            PhoneGroup::of_phone(ph.name()),
            PhoneGroup::Silence | PhoneGroup::Bilabial | PhoneGroup::Labiodental | PhoneGroup::Sibilant | PhoneGroup::Alveolar | PhoneGroup::Velar
        ))
    };
    for t in 1..labels.len() {
        if labels[t] != Label::Pause || !sonorant(&labels[t - 1]) || source[t] != StretchSource::Script || source[t - 1] != StretchSource::Script {
            continue;
        }
        let phone = labels[t - 1];
        let mut start = t;
        while start > 1 && t - start < p.quiet_end_frames && labels[start - 1] == phone && labels[start - 2] == phone && frames[start - 1].level < -p.quiet_level {
            start -= 1;
        }
        labels[start..t].iter_mut().for_each(|l| *l = Label::Pause);
    }
}

/// Gives the final M of each aligned filled pause at least `share` of the filled pause's frames,
/// taken from the phones before it (see [`AlignParams::filled_pause_nasal_share`]).
fn lengthen_filled_pause_nasals(labels: &mut [Label], transcript: &Transcript, share: f32) {
    let word_of = |l: &Label| match l {
        Label::Phone(_, w) => Some(w & !START),
        _ => None,
    };
    let mut t = 0;
    while t < labels.len() {
        let Some(word) = word_of(&labels[t]) else {
            t += 1;
            continue;
        };
        let mut end = t + 1;
        while end < labels.len() && word_of(&labels[end]) == Some(word) {
            end += 1;
        }
        let ends_in_m = matches!(labels[end - 1], Label::Phone(ph, _) if ph.name() == "M");
        // a placed filled pause's M is as long as it was heard (only a scripted one is assumed hummed)
        let filled_pause = word & FILLER == 0 && transcript.words.get(word & WORD).is_some_and(|w| w.kind == WordKind::Disfluency);
        if share > 0.0 && ends_in_m && filled_pause {
            let mut nasal = end - 1;
            while nasal > t && matches!(labels[nasal - 1], Label::Phone(ph, _) if ph.name() == "M") {
                nasal -= 1;
            }
            let wanted = ((end - t) as f32 * share.min(1.0)).ceil() as usize;
            // the first phone keeps a frame
            let start = end.saturating_sub(wanted).max(t + 1).min(nasal);
            if let Label::Phone(m, _) = labels[end - 1] {
                for (i, l) in labels.iter_mut().enumerate().take(end).skip(start) {
                    *l = Label::Phone(m, if i == start { word | START } else { word });
                }
            }
        }
        t = end;
    }
}

/// Shape decision scores for a known phone (`None` = pause): agreement with the shapes the
/// phone allows, closed-lips agreement, A on bilabials, and openness closeness.
fn phone_scores(phone: Option<&str>, p: &AlignParams) -> [f32; MouthShape::COUNT] {
    let name = phone.unwrap_or("sil");
    let allowed = allowed_shapes(name).unwrap_or("");
    let open = phone_openness(name);
    let closed_phone = matches!(name, "P" | "B" | "M" | "sil");
    let mut scores = [0.0; MouthShape::COUNT];
    for s in MouthShape::ALL {
        let mut v = allowed.contains(s.letter()) as u8 as f32;
        if closed_phone == is_closed(s) {
            v += p.closed_bonus;
        }
        if s == MouthShape::A && matches!(name, "P" | "B" | "M") {
            v += p.bilabial_bonus;
        }
        if s == MouthShape::X && name == "sil" {
            v += 0.1;
        }
        let d = shape_openness(s) - open;
        scores[s.index()] = v - p.shape_jaw_weight * d * d;
    }
    scores
}

/// Whether a label shows closed lips (P/B/M or a pause) and whether it is a vowel.
fn closes(l: &Label) -> bool {
    match l {
        Label::Phone(ph, _) => matches!(ph.name(), "P" | "B" | "M"),
        Label::Pause | Label::Unscripted => true,
        Label::Free(_) => false,
    }
}

/// Gives up to [`AlignParams::closure_trim`] frames of each closed run to a neighbouring vowel
/// where the run's edge is a P/B/M (its first for the vowel before, its second for the vowel
/// after), [`AlignParams::pause_trim`] where it is a pause.
fn trim_closures(labels: &[Label], p: &AlignParams) -> Vec<Label> {
    let mut out = labels.to_vec();
    let vowel_at = |i: usize| matches!(labels[i], Label::Phone(ph, _) if is_vowel_phone(ph));
    let trim_at = |i: usize, closure_trim: usize| if is_bilabial(&labels[i]) { closure_trim } else { p.pause_trim };
    let mut t = 0;
    while t < labels.len() {
        if !closes(&labels[t]) {
            t += 1;
            continue;
        }
        let mut end = t + 1;
        while end < labels.len() && closes(&labels[end]) {
            end += 1;
        }
        let keep = (end - t).saturating_sub(2) / 2;
        if t > 0 && vowel_at(t - 1) {
            let give = trim_at(t, p.closure_trim.0).min(keep);
            out[t..t + give].iter_mut().for_each(|l| *l = labels[t - 1]);
        }
        if end < labels.len() && vowel_at(end) {
            let give = trim_at(end - 1, p.closure_trim.1).min(keep);
            out[end - give..end].iter_mut().for_each(|l| *l = labels[end]);
        }
        t = end;
    }
    out
}

/// Whether the no-transcript analysis shows closed lips (A or X wins the decision) on a frame.
fn shows_closed(f: &FrameOutput) -> bool {
    let best = MouthShape::ALL.into_iter().fold(MouthShape::X, |b, s| if f.scores[s.index()] > f.scores[b.index()] { s } else { b });
    is_closed(best)
}

fn is_bilabial(l: &Label) -> bool {
    matches!(l, Label::Phone(ph, _) if matches!(ph.name(), "P" | "B" | "M"))
}

/// Places the aligned P/B/M closures (see [`AlignParams::heard_closure_reach`],
/// [`AlignParams::snap_closures`] and [`AlignParams::min_closure_frames`]): closed lips that the
/// no-transcript analysis hears near an aligned bilabial, inside the same scripted stretch, are
/// shown closed too (or instead); a closure still shorter than the minimum widens into its
/// neighbours that are neither closures nor pauses.
fn place_closures(labels: &[Label], heard_closed: &[bool], source: &[StretchSource], p: &AlignParams) -> Vec<Label> {
    let n = labels.len();
    let mut out = labels.to_vec();
    let scripted = |t: usize| source[t] == StretchSource::Script;
    let mut runs = Vec::new();
    let mut t = 0;
    while t < n {
        if !(scripted(t) && is_bilabial(&labels[t])) {
            t += 1;
            continue;
        }
        let mut end = t + 1;
        while end < n && scripted(end) && is_bilabial(&labels[end]) {
            end += 1;
        }
        runs.push((t, end));
        t = end;
    }
    for &(a, b) in &runs {
        let closure = labels[a];
        let (mut lo, mut hi) = (a, b);
        if p.heard_closure_reach > 0 {
            // the window stays inside the scripted stretch and stops at another word's closure
            let mut start = a;
            while start > 0 && a - start < p.heard_closure_reach && scripted(start - 1) && !is_bilabial(&labels[start - 1]) {
                start -= 1;
            }
            let mut stop = b;
            while stop < n && stop - b < p.heard_closure_reach && scripted(stop) && !is_bilabial(&labels[stop]) {
                stop += 1;
            }
            // closed lips heard where the script shows open ones
            let heard: Vec<usize> = (start..stop).filter(|&i| heard_closed[i] && !closes(&labels[i])).collect();
            let heard_inside = (a..b).any(|i| heard_closed[i]);
            if let (Some(&first), Some(&last)) = (heard.first(), heard.last()) {
                if p.snap_closures && !heard_inside {
                    // the aligned closure sounds open: it moves onto the heard one, its frames
                    // going to the neighbours on their side
                    let before = if a > 0 { labels[a - 1] } else { Label::Pause };
                    let after = if b < n { labels[b] } else { Label::Pause };
                    let middle = (first + last).div_ceil(2);
                    for (i, l) in out.iter_mut().enumerate().take(b).skip(a) {
                        *l = if i < middle { before } else { after };
                    }
                    (lo, hi) = (first, last + 1);
                } else if !p.snap_closures {
                    (lo, hi) = (lo.min(first), hi.max(last + 1));
                }
            }
        }
        // at least the minimum, widened evenly into open neighbours of the scripted stretch
        let open = |l: &Label| !closes(l) && !matches!(l, Label::Free(_));
        while hi - lo < p.min_closure_frames {
            let left = lo > 0 && scripted(lo - 1) && open(&out[lo - 1]);
            let right = hi < n && scripted(hi) && open(&out[hi]);
            if left && (!right || (hi - lo) % 2 == 0) {
                lo -= 1;
                out[lo] = closure;
            } else if right {
                out[hi] = closure;
                hi += 1;
            } else {
                break;
            }
        }
        for l in &mut out[lo..hi] {
            if !closes(l) {
                *l = closure;
            }
        }
    }
    out
}

/// What one scripted frame shows before blending: group one-hot, primary shape, jaw, decision scores.
type FrameTarget = ([f32; PhoneGroup::COUNT], [f32; MouthShape::COUNT], f32, [f32; MouthShape::COUNT]);

/// Writes the script's shapes over the scripted frames; returns the labels shown (after
/// [`trim_closures`] and [`place_closures`]).
fn rewrite(frames: &mut [FrameOutput], labels: &[Label], source: &[StretchSource], p: &AlignParams) -> Vec<Label> {
    let t_len = frames.len();
    let heard_closed: Vec<bool> = frames.iter().map(shows_closed).collect();
    let shown = place_closures(&trim_closures(labels, p), &heard_closed, source, p);
    let labels = &shown;
    let phone_of = |t: usize| match labels[t] {
        Label::Phone(ph, _) => Some(ph.name()),
        _ => None,
    };
    // per-frame targets, then a triangular blend over the scripted neighbours
    let targets: Vec<FrameTarget> = (0..t_len)
        .map(|t| {
            let phone = phone_of(t);
            let name = phone.unwrap_or("sil");
            let mut shapes = [0.0; MouthShape::COUNT];
            shapes[primary_shape(name).index()] = 1.0;
            (PhoneGroup::of_phone(name).one_hot(), shapes, phone_openness(name), phone_scores(phone, p))
        })
        .collect();
    let r = p.blend_radius as isize;
    for t in 0..t_len {
        if source[t] != StretchSource::Script {
            continue;
        }
        let mut out = FrameOutput {
            index: frames[t].index,
            groups: [0.0; PhoneGroup::COUNT],
            shapes: [0.0; MouthShape::COUNT],
            jaw: 0.0,
            scores: [0.0; MouthShape::COUNT],
            pause: frames[t].pause,
            level: frames[t].level,
        };
        let mut total = 0.0;
        for o in -r..=r {
            let j = t as isize + o;
            if j < 0 || j >= t_len as isize || source[j as usize] != StretchSource::Script {
                continue;
            }
            let w = (r + 1 - o.abs()) as f32;
            let (g, s, jaw, sc) = &targets[j as usize];
            for (a, b) in out.groups.iter_mut().zip(g) {
                *a += w * b;
            }
            for (a, b) in out.shapes.iter_mut().zip(s) {
                *a += w * b;
            }
            out.jaw += w * jaw;
            // the frame's own phone decides; neighbours only nudge the weights
            if o == 0 {
                out.scores = *sc;
            }
            total += w;
        }
        out.groups.iter_mut().for_each(|v| *v /= total);
        out.shapes.iter_mut().for_each(|v| *v /= total);
        out.jaw /= total;
        frames[t] = out;
    }
    shown
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::transcript::Transcript;

    /// Frames whose group probabilities say `groups[i]` for runs of frames.
    fn frames_of(runs: &[(PhoneGroup, f32, usize)]) -> Vec<FrameOutput> {
        let mut out = Vec::new();
        for &(g, jaw, n) in runs {
            for _ in 0..n {
                let mut groups = [0.02 / 13.0; PhoneGroup::COUNT];
                groups[g.index()] = 0.98;
                out.push(FrameOutput { index: out.len() as u64, groups, shapes: [0.0; MouthShape::COUNT], jaw, scores: [0.0; MouthShape::COUNT], pause: false, level: 0.0 });
            }
        }
        out
    }

    #[test]
    fn an_unclear_line_lowers_the_fit_a_word_needs() {
        // clear frames: the largest group probability 0.98, no allowance
        let clear = frames_of(&[(PhoneGroup::Silence, 0.0, 5), (PhoneGroup::Mid, 0.6, 20)]);
        assert!((clarity(&clear) - 0.98).abs() < 1e-6);
        // unclear speech: 0.4 on the heard group, the rest spread; silence frames do not count
        let mut unclear = clear.clone();
        for f in unclear.iter_mut().skip(5) {
            f.groups = [0.6 / 12.0; PhoneGroup::COUNT];
            f.groups[PhoneGroup::Mid.index()] = 0.4;
        }
        assert!((clarity(&unclear) - 0.4).abs() < 1e-6);
        assert_eq!(clarity(&frames_of(&[(PhoneGroup::Silence, 0.0, 5)])), 1.0, "no speech: nothing to allow for");
        let p = AlignParams::default();
        let allowance = |c: f32| (p.clarity_slope * (p.clarity_pivot - c)).clamp(0.0, p.clarity_allowance_max);
        assert_eq!(allowance(0.98), 0.0);
        assert!((allowance(0.45) - 0.15).abs() < 1e-6);
        assert_eq!(allowance(0.2), p.clarity_allowance_max);
    }

    #[test]
    fn a_line_that_fell_back_whole_says_0_percent() {
        let stretches = vec![Stretch { start: 0.0, end: 2.0, source: StretchSource::Fallback(FallbackReason::PoorFit), speech: 1.5 }];
        let report = AlignmentReport { duration: 2.0, stretches, ..AlignmentReport::default() };
        let summary = report.summary();
        assert!(summary.contains("(0 % of the 1.5 s of speech)") && !summary.contains("-0"), "{summary}");
    }

    /// "map": M AE P between silences.
    fn map_frames() -> Vec<FrameOutput> {
        frames_of(&[
            (PhoneGroup::Silence, 0.0, 20),
            (PhoneGroup::Bilabial, 0.0, 8),
            (PhoneGroup::Mid, 0.8, 15),
            (PhoneGroup::Bilabial, 0.0, 6),
            (PhoneGroup::Silence, 0.0, 20),
        ])
    }

    #[test]
    fn phones_land_on_the_frames_that_sound_like_them() {
        let mut frames = map_frames();
        let transcript = Transcript::parse("map").unwrap();
        let report = apply_transcript(&mut frames, &transcript, &AlignParams::default());
        let names: Vec<&str> = report.phones.iter().map(|p| p.phone.name()).collect();
        assert_eq!(names, ["M", "AE", "P"]);
        let starts: Vec<f64> = report.phones.iter().map(|p| p.start).collect();
        for (s, expected) in starts.iter().zip([0.20, 0.28, 0.43]) {
            assert!((s - expected).abs() < 0.015, "{starts:?}");
        }
        assert!(!report.fell_back(), "{report:?}");
        assert_eq!(frames[24].scores.iter().cloned().fold(f32::MIN, f32::max), frames[24].scores[MouthShape::A.index()]);
    }

    #[test]
    fn a_pause_the_detector_heard_stays_at_rest_under_the_script() {
        // "map" as above, with the vowel's middle frames marked as a heard pause (rest shown):
        // the alignment is the same (it reads the groups), and those frames still show rest
        let transcript = Transcript::parse("map").unwrap();
        let mut plain = map_frames();
        let expected = apply_transcript(&mut plain, &transcript, &AlignParams::default());
        let mut frames = map_frames();
        let mut rest = [0.0; MouthShape::COUNT];
        rest[MouthShape::X.index()] = 1.0;
        for f in &mut frames[32..36] {
            f.pause = true;
            f.shapes = rest;
            f.jaw = 0.0;
            f.scores = rest;
        }
        let report = apply_transcript(&mut frames, &transcript, &AlignParams::default());
        assert_eq!(report, expected);
        for t in 0..frames.len() {
            if (32..36).contains(&t) {
                assert_eq!((frames[t].shapes, frames[t].jaw, frames[t].scores), (rest, 0.0, rest), "frame {t}");
            } else {
                assert_eq!(frames[t], plain[t], "frame {t}");
            }
        }
    }

    #[test]
    fn a_script_the_audio_does_not_hold_falls_back() {
        let original = frames_of(&[(PhoneGroup::Silence, 0.0, 20), (PhoneGroup::Open, 1.0, 30), (PhoneGroup::Silence, 0.0, 20)]);
        // lips-closed phones over an open vowel: poor fit
        let mut frames = original.clone();
        let report = apply_transcript(&mut frames, &Transcript::parse("mmm pm bmp").unwrap(), &AlignParams::default());
        assert!(report.fell_back(), "{report:?}");
        // a script longer than the audio can hold
        let mut frames = original.clone();
        let long = "supercalifragilistic ".repeat(10);
        let report = apply_transcript(&mut frames, &Transcript::parse(&long).unwrap(), &AlignParams::default());
        assert_eq!(report.stretches.len(), 1);
        assert_eq!(report.stretches[0].source, StretchSource::Fallback(FallbackReason::ScriptTooLong));
        assert!((report.stretches[0].end - 0.7).abs() < 1e-9);
        assert_eq!(frames, original);
        // a script for silence
        let mut silence = frames_of(&[(PhoneGroup::Silence, 0.0, 100)]);
        let report = apply_transcript(&mut silence, &Transcript::parse("Hello there, my friend.").unwrap(), &AlignParams::default());
        assert!(report.fallback_seconds() > 0.3, "{report:?}");
        // no frames at all
        let report = apply_transcript(&mut [], &Transcript::parse("hello").unwrap(), &AlignParams::default());
        assert!(report.stretches.is_empty());
    }

    #[test]
    fn non_speech_and_skipped_disfluencies() {
        // a laugh (breathy noise the model hears as fricatives), a pause, then "ma"
        let mut frames = frames_of(&[
            (PhoneGroup::Silence, 0.0, 10),
            (PhoneGroup::Sibilant, 0.3, 30),
            (PhoneGroup::Silence, 0.0, 10),
            (PhoneGroup::Bilabial, 0.0, 8),
            (PhoneGroup::Open, 0.9, 12),
            (PhoneGroup::Silence, 0.0, 10),
        ]);
        let original = frames.clone();
        let report = apply_transcript(&mut frames, &Transcript::parse("[laughs] ma").unwrap(), &AlignParams::default());
        let laugh: Vec<&Stretch> = report.stretches.iter().filter(|s| s.source == StretchSource::Fallback(FallbackReason::NonSpeech)).collect();
        assert_eq!(laugh.len(), 1, "{report:?}");
        assert!(laugh[0].start <= 0.11 && laugh[0].end >= 0.39, "{report:?}");
        // the laugh keeps the no-transcript frames
        assert_eq!(frames[25], original[25]);
        let names: Vec<&str> = report.phones.iter().map(|p| p.phone.name()).collect();
        assert_eq!(names, ["M", "AA"]);
        assert!((report.phones[0].start - 0.5).abs() < 0.015, "{report:?}");
        // "um" that is not heard is skipped
        let mut frames = original[40..].to_vec();
        let report = apply_transcript(&mut frames, &Transcript::parse("um, ma").unwrap(), &AlignParams::default());
        let names: Vec<&str> = report.phones.iter().map(|p| p.phone.name()).collect();
        assert_eq!(names, ["M", "AA"], "{report:?}");
        assert!(!report.fell_back(), "{report:?}");
    }

    /// Searching in blocks of nodes (a few words each) finds what one pass finds, with
    /// optional words, non-speech and pauses on block edges.
    #[test]
    fn a_search_in_blocks_finds_what_one_pass_finds() {
        let groups = [PhoneGroup::Silence, PhoneGroup::Bilabial, PhoneGroup::Open, PhoneGroup::Mid, PhoneGroup::Sibilant, PhoneGroup::Nasal];
        let mut state = 0x2545_f491u32;
        let mut runs = Vec::new();
        for _ in 0..60 {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            let g = groups[(state % groups.len() as u32) as usize];
            runs.push((g, (state >> 8) as f32 % 100.0 / 100.0, 3 + (state >> 16) as usize % 12));
        }
        let frames = frames_of(&runs);
        let script = "Um, map the ship. [laughs] Uh, I see my mom, hmm, and a bus, er, map.";
        let transcript = Transcript::parse(script).unwrap();
        let p = AlignParams::default();
        let whole = search(&frames, &transcript, &p, usize::MAX);
        assert!(whole.3.is_none(), "{:?}", whole.3);
        for cells in [1, 3 * (frames.len() + 1), 20 * (frames.len() + 1)] {
            let blocks = search(&frames, &transcript, &p, cells);
            assert_eq!(blocks.0, whole.0, "labels, {cells} cells");
            assert_eq!(blocks.1, whole.1, "gaps, {cells} cells");
        }
    }

    /// Frames of the aligned phone `name`, as (first, one past last), from the report.
    fn span_of(report: &AlignmentReport, name: &str) -> (usize, usize) {
        let p = report.phones.iter().find(|p| p.phone.name() == name).unwrap_or_else(|| panic!("no {name}: {report:?}"));
        ((p.start / FRAME_SECONDS).round() as usize, (p.end / FRAME_SECONDS).round() as usize)
    }

    fn closed_frames(frames: &[FrameOutput]) -> usize {
        frames.iter().filter(|f| shows_closed(f)).count()
    }

    #[test]
    fn a_short_closure_is_shown_for_the_minimum_frames() {
        // "pa" with a 2-frame closure between silence-free vowels: "ah pa"
        let original = frames_of(&[
            (PhoneGroup::Silence, 0.0, 10),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Bilabial, 0.0, 2),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Silence, 0.0, 10),
        ]);
        let script = Transcript::parse("ah pa").unwrap();
        let off = AlignParams { min_closure_frames: 0, ..AlignParams::default() };
        let mut frames = original.clone();
        apply_transcript(&mut frames, &script, &off);
        let (a, b) = (10, 42);
        assert_eq!(closed_frames(&frames[a..b]), 2);
        let mut frames = original.clone();
        let report = apply_transcript(&mut frames, &script, &AlignParams::default());
        assert_eq!(span_of(&report, "P"), (25, 27), "{report:?}");
        assert_eq!(closed_frames(&frames[a..b]), 3);
        assert!(frames[24..28].iter().filter(|f| shows_closed(f)).count() == 3);
    }

    #[test]
    fn an_m_heard_as_another_nasal_is_placed_on_it() {
        // "ah ma" where the model hears the M as N
        let original = frames_of(&[
            (PhoneGroup::Silence, 0.0, 10),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Nasal, 0.3, 8),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Silence, 0.0, 10),
        ]);
        let script = Transcript::parse("ah ma").unwrap();
        let mut frames = original.clone();
        let report = apply_transcript(&mut frames, &script, &AlignParams::default());
        let (a, b) = span_of(&report, "M");
        assert!(a.abs_diff(25) <= 1 && b.abs_diff(33) <= 1, "{report:?}");
        assert!(frames[26..32].iter().all(shows_closed));
        // without it the M lands wherever its (poor) bilabial score is least bad
        let off = AlignParams { nasal_cost: 1e6, ..AlignParams::default() };
        let mut frames = original.clone();
        let report = apply_transcript(&mut frames, &script, &off);
        let (a, b) = span_of(&report, "M");
        assert!(b - a < 6, "{report:?}");
    }

    /// "So, um, the the map." read from the script "So the map.": the filled pause and the
    /// repeated word are placed as what they are, the script's words keep theirs, and nothing
    /// falls back; with both kinds turned off, they are unscripted speech.
    #[test]
    fn disfluencies_the_script_omits_are_placed() {
        let original = frames_of(&[
            (PhoneGroup::Silence, 0.0, 10),
            (PhoneGroup::Sibilant, 0.2, 6),
            (PhoneGroup::Back, 0.6, 12),
            (PhoneGroup::Silence, 0.0, 15),
            (PhoneGroup::Open, 0.8, 15),
            (PhoneGroup::Bilabial, 0.0, 8),
            (PhoneGroup::Silence, 0.0, 15),
            (PhoneGroup::Sibilant, 0.2, 4),
            (PhoneGroup::Open, 0.8, 6),
            (PhoneGroup::Silence, 0.0, 6),
            (PhoneGroup::Sibilant, 0.2, 4),
            (PhoneGroup::Open, 0.8, 6),
            (PhoneGroup::Bilabial, 0.0, 6),
            (PhoneGroup::Mid, 0.7, 12),
            (PhoneGroup::Bilabial, 0.0, 5),
            (PhoneGroup::Silence, 0.0, 10),
        ]);
        let script = Transcript::parse("So the map.").unwrap();
        let mut frames = original.clone();
        let report = apply_transcript(&mut frames, &script, &AlignParams::default());
        assert!(!report.fell_back(), "{report:?}");
        let kinds: Vec<Option<Insertion>> = report.words.iter().map(|w| w.inserted).collect();
        assert_eq!(kinds.iter().filter(|k| **k == Some(Insertion::FilledPause)).count(), 1, "{report:?}");
        assert_eq!(kinds.iter().filter(|k| **k == Some(Insertion::Repetition)).count(), 1, "{report:?}");
        let scripted: Vec<usize> = report.words.iter().filter(|w| w.inserted.is_none()).map(|w| w.word).collect();
        assert_eq!(scripted, [0, 1, 2]);
        let filler = report.words.iter().find(|w| w.inserted == Some(Insertion::FilledPause)).unwrap();
        assert!((filler.start - 0.43).abs() < 0.03 && (filler.end - 0.66).abs() < 0.03, "{filler:?}");
        // the filled pause's M closes the lips
        assert!(frames[60..64].iter().all(shows_closed));
        // shown from the audio: the same placement, the filled pause's frames as analysed
        let from_audio = AlignParams { filled_pauses_from_audio: true, ..AlignParams::default() };
        let mut heard = original.clone();
        let report = apply_transcript(&mut heard, &script, &from_audio);
        let filler = report.words.iter().find(|w| w.inserted == Some(Insertion::FilledPause)).unwrap();
        assert!(filler.fell_back && (filler.start - 0.43).abs() < 0.03 && (filler.end - 0.66).abs() < 0.03, "{filler:?}");
        let (a, b) = ((filler.start / FRAME_SECONDS).round() as usize, (filler.end / FRAME_SECONDS).round() as usize);
        assert_eq!(heard[a..b], original[a..b]);
        assert_ne!(frames[a..b], original[a..b]);
        let unscripted: Vec<&Stretch> = report.stretches.iter().filter(|s| s.source == StretchSource::Fallback(FallbackReason::UnscriptedSpeech)).collect();
        assert!(unscripted.len() == 1 && (unscripted[0].start - filler.start).abs() < 1e-9 && (unscripted[0].end - filler.end).abs() < 1e-9, "{report:?}");
        // the script's words before it still show the script (but for the blend into it)
        let before = a - 1 - from_audio.blend_radius;
        assert_eq!(heard[..before], frames[..before]);
        let off = AlignParams { filler_cost: f32::INFINITY, repeat_cost: f32::INFINITY, ..AlignParams::default() };
        let mut frames = original.clone();
        let report = apply_transcript(&mut frames, &script, &off);
        assert!(report.words.iter().all(|w| w.inserted.is_none()), "{report:?}");
        let unscripted = report.stretches.iter().filter(|s| s.source == StretchSource::Fallback(FallbackReason::UnscriptedSpeech)).map(|s| s.end - s.start).sum::<f64>();
        assert!(unscripted >= 0.2, "{report:?}");
    }

    #[test]
    fn a_hummed_filled_pause_closes_the_lips_for_its_second_half() {
        // "um" whose hum the model hears as an open vowel throughout
        let original = frames_of(&[(PhoneGroup::Silence, 0.0, 10), (PhoneGroup::Open, 0.8, 40), (PhoneGroup::Silence, 0.0, 10)]);
        let script = Transcript::parse("um").unwrap();
        let mut frames = original.clone();
        let report = apply_transcript(&mut frames, &script, &AlignParams::default());
        let (a, b) = span_of(&report, "M");
        let word = &report.words[0];
        let (wa, wb) = ((word.start / FRAME_SECONDS).round() as usize, (word.end / FRAME_SECONDS).round() as usize);
        assert_eq!(b, wb, "{report:?}");
        assert!(2 * (b - a) >= wb - wa, "{report:?}");
        assert!(closed_frames(&frames[wa..wb]) * 2 >= wb - wa - 2, "{report:?}");
        // a word that is not a filled pause keeps its alignment ("mum" is not one)
        let off = AlignParams { filled_pause_nasal_share: 0.0, ..AlignParams::default() };
        let mut frames = original.clone();
        let report = apply_transcript(&mut frames, &script, &off);
        let (a, b) = span_of(&report, "M");
        assert!(b - a < 10, "{report:?}");
    }

    /// "ah pa" with the model's groups putting the P on frames 25..28 and its shape decisions
    /// hearing the lips closed (besides the silences) on `heard` instead.
    fn pa_frames(heard: std::ops::Range<usize>) -> Vec<FrameOutput> {
        let mut frames = frames_of(&[
            (PhoneGroup::Silence, 0.0, 10),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Bilabial, 0.0, 3),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Silence, 0.0, 10),
        ]);
        for (t, f) in frames.iter_mut().enumerate() {
            let closed = t < 10 || heard.contains(&t) || t >= 43;
            f.scores[MouthShape::D.index()] = if closed { 0.0 } else { 1.0 };
            f.scores[MouthShape::A.index()] = if closed { 1.0 } else { 0.0 };
        }
        frames
    }

    /// The frames between the silences of [`pa_frames`] shown closed once "ah pa" is aligned
    /// with `params` (the P aligned on 25..28).
    fn pa_shown_closed(mut frames: Vec<FrameOutput>, params: &AlignParams) -> Vec<usize> {
        let report = apply_transcript(&mut frames, &Transcript::parse("ah pa").unwrap(), params);
        assert_eq!(span_of(&report, "P"), (25, 28), "{report:?}");
        (10..43).filter(|&t| shows_closed(&frames[t])).collect()
    }

    #[test]
    fn closures_heard_near_an_aligned_bilabial_are_shown_too_or_instead() {
        let shown = |params: &AlignParams| pa_shown_closed(pa_frames(29..32), params);
        assert_eq!(shown(&AlignParams::default()), [25, 26, 27]);
        let union = AlignParams { heard_closure_reach: 4, ..AlignParams::default() };
        assert_eq!(shown(&union), (25..32).collect::<Vec<_>>());
        let snap = AlignParams { heard_closure_reach: 4, snap_closures: true, ..AlignParams::default() };
        assert_eq!(shown(&snap), [29, 30, 31]);
        // out of reach: the aligned closure stays where it is
        let short = AlignParams { heard_closure_reach: 1, snap_closures: true, ..AlignParams::default() };
        assert_eq!(shown(&short), [25, 26, 27]);
    }

    /// "satta" with a geminate's long closure (12 silent frames inside the word): with the
    /// other languages' stop closure cost the T spans the closure and its release; without it
    /// the T keeps to the frames that sound alveolar.
    #[test]
    fn a_long_stop_closure_inside_a_word_is_the_stop_s() {
        let original = frames_of(&[
            (PhoneGroup::Silence, 0.0, 10),
            (PhoneGroup::Sibilant, 0.2, 5),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Silence, 0.0, 12),
            (PhoneGroup::Alveolar, 0.3, 3),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Silence, 0.0, 10),
        ]);
        let script = Transcript::parse_in("satta", Language::Italian).unwrap();
        let other = AlignParams::for_language(Language::Italian);
        assert_eq!(other.stop_closure_cost, 0.5);
        let report = apply_transcript(&mut original.clone(), &script, &other);
        assert!(!report.fell_back(), "{report:?}");
        let (a, b) = span_of(&report, "T");
        assert!(a.abs_diff(30) <= 1 && b.abs_diff(45) <= 1, "{report:?}");
        let report = apply_transcript(&mut original.clone(), &script, &AlignParams::default());
        let (a, b) = span_of(&report, "T");
        assert!(b - a <= 4, "{report:?}");
    }

    /// "sa a" with a quiet 12-frame gap between the words that the model hears as closed lips,
    /// not as silence: with the other languages' pause closure cost the gap is a pause of the
    /// script (the lips rest there); without it the gap sounds like speech the script does not
    /// have and falls back (or a vowel is stretched over it, as in Portuguese `já | ele`).
    #[test]
    fn a_quiet_gap_heard_as_closed_lips_is_a_pause() {
        let mut original = frames_of(&[
            (PhoneGroup::Silence, 0.0, 10),
            (PhoneGroup::Sibilant, 0.2, 5),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Bilabial, 0.0, 12),
            (PhoneGroup::Open, 0.9, 15),
            (PhoneGroup::Silence, 0.0, 10),
        ]);
        for f in &mut original[30..42] {
            f.level = -10.0;
        }
        let script = Transcript::parse_in("sa a", Language::Italian).unwrap();
        let other = AlignParams::for_language(Language::Italian);
        assert_eq!(other.pause_closure_cost, 0.5);
        let frame = |s: f64| (s / FRAME_SECONDS).round() as usize;
        // no vowel on the gap and every stretch from the script
        let gap_is_a_pause = |report: &AlignmentReport| {
            let vowel = report.phones.iter().filter(|p| p.phone.name() == "AA").map(|p| frame(p.end).min(42).saturating_sub(frame(p.start).max(30))).sum::<usize>();
            vowel <= 1 && report.stretches.iter().all(|s| s.source == StretchSource::Script)
        };
        let report = apply_transcript(&mut original.clone(), &script, &other);
        assert!(gap_is_a_pause(&report), "{report:?}");
        let off = AlignParams { pause_closure_cost: f32::INFINITY, ..other };
        let report = apply_transcript(&mut original.clone(), &script, &off);
        assert!(!gap_is_a_pause(&report), "{report:?}");
        // a gap at the speech level is not a pause's: the closure cost needs quiet frames
        let mut loud = original.clone();
        loud[30..42].iter_mut().for_each(|f| f.level = 0.0);
        let report = apply_transcript(&mut loud, &script, &other);
        assert!(!gap_is_a_pause(&report), "{report:?}");
    }

    #[test]
    fn a_closure_gives_each_neighbouring_vowel_its_own_trim() {
        let phone = |name| Label::Phone(Phone::parse(name).unwrap(), 0);
        let (aa, b) = (phone("AA"), phone("B"));
        // "aba": 4 vowel frames, a 10-frame B, 4 vowel frames
        let labels: Vec<Label> = [vec![aa; 4], vec![b; 10], vec![aa; 4]].concat();
        let closed = |p: &AlignParams| -> Vec<usize> { trim_closures(&labels, p).iter().enumerate().filter(|(_, l)| **l == b).map(|(t, _)| t).collect() };
        assert_eq!(closed(&AlignParams::default()), (5..13).collect::<Vec<_>>());
        let other = AlignParams::for_language(Language::Italian);
        assert_eq!(other.closure_trim, (3, 1));
        assert_eq!(closed(&other), (7..13).collect::<Vec<_>>());
        // French gives four to the vowel before and two to the vowel after
        let french = AlignParams::for_language(Language::French);
        assert_eq!(french.closure_trim, (4, 2));
        assert_eq!(closed(&french), (8..12).collect::<Vec<_>>());
        assert_eq!(AlignParams { closure_trim: (3, 1), ..french }, other, "French differs only in its trims");
        // a short closure keeps two frames whatever the trims ask
        let short: Vec<Label> = [vec![aa; 4], vec![b; 4], vec![aa; 4]].concat();
        let kept = trim_closures(&short, &AlignParams { closure_trim: (3, 3), ..AlignParams::default() });
        assert_eq!(kept.iter().filter(|l| **l == b).count(), 2);
        // a pause's edge keeps the pause trim
        let paused: Vec<Label> = [vec![aa; 4], vec![Label::Pause; 10], vec![aa; 4]].concat();
        let trimmed = trim_closures(&paused, &other);
        assert_eq!(trimmed.iter().filter(|l| **l == Label::Pause).count(), 8);
    }

    #[test]
    fn a_vowel_s_quiet_end_goes_to_the_pause_after_it() {
        let aa = Label::Phone(Phone::parse("AA").unwrap(), 0);
        let frame = |level: f32| FrameOutput { index: 0, groups: [0.0; PhoneGroup::COUNT], shapes: [0.0; MouthShape::COUNT], jaw: 0.0, scores: [0.0; MouthShape::COUNT], pause: false, level };
        let labels: Vec<Label> = [vec![aa; 6], vec![Label::Pause; 4]].concat();
        let source = vec![StretchSource::Script; labels.len()];
        let run = |levels: &[f32], p: &AlignParams| {
            let frames: Vec<FrameOutput> = levels.iter().map(|&l| frame(l)).collect();
            let mut out = labels.clone();
            quiet_ends_to_pauses(&mut out, &frames, &source, p);
            out.iter().filter(|l| **l == aa).count()
        };
        let other = AlignParams::for_language(Language::Spanish);
        // the audio stops two frames before the aligned vowel ends
        let stops_early = [0.0, 0.0, 0.0, 0.0, -16.0, -16.0, -16.0, -16.0, -16.0, -16.0];
        assert_eq!(run(&stops_early, &other), 4);
        // English keeps the script's vowel, and a quiet that is not quiet enough keeps it too
        assert_eq!(run(&stops_early, &AlignParams::default()), 6);
        assert_eq!(run(&[-5.0; 10], &other), 6);
        // a vowel quiet all through keeps a frame
        assert_eq!(run(&[-16.0; 10], &other), 1);
    }

    #[test]
    fn the_audio_decides_near_a_closure_s_edges() {
        // the P heard one frame after it is aligned, on 26..29
        let shown = |params: &AlignParams| pa_shown_closed(pa_frames(26..29), params);
        assert_eq!(shown(&AlignParams::default()), [25, 26, 27]);
        let follow = AlignParams { closure_edge_frames: 2, closure_edge_mix: 1.0, ..AlignParams::default() };
        assert_eq!(shown(&follow), [26, 27, 28]);
        // out of reach of the edges, the script decides: closed lips heard in the vowel stay open
        let mut far = pa_frames(26..29);
        for f in &mut far[15..17] {
            f.scores[MouthShape::D.index()] = 0.0;
            f.scores[MouthShape::A.index()] = 1.0;
        }
        assert_eq!(pa_shown_closed(far, &follow), [26, 27, 28]);
    }
}
