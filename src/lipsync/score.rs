//! The lip-sync metrics of `scoring.md` section 2, ported from `score_set.py`/`score_cues.py`:
//! cue tracks are sampled at 30 fps frame centres and compared with phone alignments
//! (tolerance +-1 frame on the ground-truth side), pooled over all frames of a set of files.

use crate::face::MouthShape;

use super::cues::MouthCue;
use super::phones::{allowed_shapes, is_closed, is_vowel, phone_openness, shape_openness};

/// One interval of a phone alignment.
#[derive(Clone, Debug, PartialEq)]
pub struct PhoneInterval {
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// ARPAbet phone without stress, `sil` for silence.
    pub phone: String,
}

/// A malformed phone alignment line.
#[derive(Debug, thiserror::Error)]
#[error("phone alignment line {line}: {detail} (expected `start<TAB>end<TAB>PHONE`)")]
pub struct PhoneParseError {
    /// 1-based line number.
    pub line: usize,
    /// What was wrong.
    pub detail: String,
}

/// Parses `start<TAB>end<TAB>PHONE` lines; lines with fewer than three fields are skipped, as
/// the reference script does.
pub fn parse_phones(text: &str) -> Result<Vec<PhoneInterval>, PhoneParseError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() < 3 {
            continue;
        }
        let number = |s: &str| {
            s.trim().parse::<f64>().map_err(|e| PhoneParseError { line: i + 1, detail: format!("{s:?}: {e}") })
        };
        out.push(PhoneInterval { start: number(fields[0])?, end: number(fields[1])?, phone: fields[2].to_string() });
    }
    Ok(out)
}

/// The phone spoken at time `t` (`sil` outside every interval).
pub fn phone_at(phones: &[PhoneInterval], t: f64) -> &str {
    phones.iter().find(|p| p.start <= t && t < p.end).map_or("sil", |p| p.phone.as_str())
}

/// The shape a cue track shows at time `t` (the first cue's shape before it starts).
pub fn shape_at(cues: &[MouthCue], t: f64) -> MouthShape {
    let mut shape = cues.first().map_or(MouthShape::X, |c| c.shape);
    for cue in cues {
        if cue.start <= t {
            shape = cue.shape;
        } else {
            break;
        }
    }
    shape
}

/// The five pooled scores.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Scores {
    /// Files scored.
    pub files: usize,
    /// Frames scored.
    pub frames: usize,
    /// Shape among those allowed for the phone.
    pub set_acc: f64,
    /// F1 of lips closed (A/X) against P B M and silence.
    pub closed_f1: f64,
    /// Share of P/B/M frames with closed lips within +-tol frames.
    pub pbm_rec: f64,
    /// Share of vowel frames shown closed (lower is better).
    pub vow_closed: f64,
    /// Pearson r of shown and spoken jaw openness.
    pub open_r: f64,
}

impl std::fmt::Display for Scores {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "files={} frames={} set_acc={:.3} closed_f1={:.3} pbm_rec={:.3} vow_closed={:.3} open_r={:.3}",
            self.files, self.frames, self.set_acc, self.closed_f1, self.pbm_rec, self.vow_closed, self.open_r
        )
    }
}

/// Pools frame counts over files (frame-weighted, like `score_set.py`).
#[derive(Clone, Debug)]
pub struct ScoreAccumulator {
    fps: f64,
    tolerance: i64,
    files: usize,
    frames: usize,
    allowed_ok: usize,
    true_pos: usize,
    false_pos: usize,
    false_neg: usize,
    pbm_frames: usize,
    pbm_ok: usize,
    vowel_frames: usize,
    vowel_closed: usize,
    shown_open: Vec<f64>,
    spoken_open: Vec<f64>,
    /// Index into `shown_open` where each file starts (bootstrap blocks never span two files).
    file_starts: Vec<usize>,
}

impl Default for ScoreAccumulator {
    fn default() -> Self {
        ScoreAccumulator::new(30.0, 1)
    }
}

impl ScoreAccumulator {
    /// Frames at `fps`, `tolerance` frames of slack on the ground-truth side.
    pub fn new(fps: f64, tolerance: i64) -> ScoreAccumulator {
        ScoreAccumulator {
            fps,
            tolerance,
            files: 0,
            frames: 0,
            allowed_ok: 0,
            true_pos: 0,
            false_pos: 0,
            false_neg: 0,
            pbm_frames: 0,
            pbm_ok: 0,
            vowel_frames: 0,
            vowel_closed: 0,
            shown_open: Vec::new(),
            spoken_open: Vec::new(),
            file_starts: Vec::new(),
        }
    }

    /// Scores one file's cues against its alignment and adds the counts.
    pub fn add(&mut self, phones: &[PhoneInterval], cues: &[MouthCue]) {
        let gt_end = phones.last().map_or(0.0, |p| p.end);
        let end = gt_end.max(cues.last().map_or(0.0, |c| c.start));
        let n = (end * self.fps) as usize;
        let predicted: Vec<MouthShape> = (0..n).map(|f| shape_at(cues, (f as f64 + 0.5) / self.fps)).collect();
        self.files += 1;
        self.file_starts.push(self.shown_open.len());
        for (f, &pred) in predicted.iter().enumerate() {
            let t = (f as f64 + 0.5) / self.fps;
            let mut allowed = [false; MouthShape::COUNT];
            for d in -self.tolerance..=self.tolerance {
                let phone = phone_at(phones, t + d as f64 / self.fps);
                for letter in allowed_shapes(phone).unwrap_or("").chars() {
                    if let Some(shape) = MouthShape::from_letter(letter) {
                        allowed[shape.index()] = true;
                    }
                }
            }
            // Rhubarb's basic-shape fallback: G -> A, H -> C, X -> A
            if allowed[MouthShape::G.index()] || allowed[MouthShape::X.index()] {
                allowed[MouthShape::A.index()] = true;
            }
            if allowed[MouthShape::H.index()] {
                allowed[MouthShape::C.index()] = true;
            }
            self.frames += 1;
            self.allowed_ok += allowed[pred.index()] as usize;
            let phone = phone_at(phones, t);
            let spoken_closed = matches!(phone, "P" | "B" | "M" | "sil");
            let shown_closed = is_closed(pred);
            self.true_pos += (spoken_closed && shown_closed) as usize;
            self.false_pos += (shown_closed && !spoken_closed) as usize;
            self.false_neg += (spoken_closed && !shown_closed) as usize;
            if matches!(phone, "P" | "B" | "M") {
                self.pbm_frames += 1;
                let lo = f.saturating_sub(self.tolerance as usize);
                let hi = (f + self.tolerance as usize + 1).min(n);
                self.pbm_ok += predicted[lo..hi].iter().any(|&s| is_closed(s)) as usize;
            }
            if is_vowel(phone) {
                self.vowel_frames += 1;
                self.vowel_closed += shown_closed as usize;
            }
            self.shown_open.push(shape_openness(pred) as f64);
            self.spoken_open.push(phone_openness(phone) as f64);
        }
    }

    /// The pooled scores so far.
    pub fn scores(&self) -> Scores {
        let f1 = if self.true_pos > 0 {
            2.0 * self.true_pos as f64 / (2 * self.true_pos + self.false_pos + self.false_neg) as f64
        } else {
            0.0
        };
        Scores {
            files: self.files,
            frames: self.frames,
            set_acc: self.allowed_ok as f64 / self.frames.max(1) as f64,
            closed_f1: f1,
            pbm_rec: self.pbm_ok as f64 / self.pbm_frames.max(1) as f64,
            vow_closed: self.vowel_closed as f64 / self.vowel_frames.max(1) as f64,
            open_r: pearson(&self.shown_open, &self.spoken_open),
        }
    }
}

/// A two-sided confidence interval of a score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
    /// Share of resamples at or above the threshold asked for.
    pub share_at_least: f64,
}

impl ScoreAccumulator {
    /// A 95 % block-bootstrap interval of the pooled `open_r`: the frames are cut into blocks
    /// of `block_frames` (never spanning two files, because neighbouring frames are strongly
    /// correlated and a plain frame bootstrap would be far too narrow), the blocks are resampled
    /// with replacement `resamples` times, and the 2.5 % / 97.5 % quantiles of `open_r` are
    /// returned, with the share of resamples reaching `threshold`. Deterministic for a seed.
    /// `None` with fewer than two blocks or no finite resample.
    pub fn open_r_interval(&self, block_frames: usize, resamples: usize, threshold: f64, seed: u64) -> Option<Interval> {
        let block_frames = block_frames.max(1);
        let mut blocks = Vec::new();
        for (k, &start) in self.file_starts.iter().enumerate() {
            let end = self.file_starts.get(k + 1).copied().unwrap_or(self.shown_open.len());
            let mut b = start;
            while b < end {
                blocks.push(b..(b + block_frames).min(end));
                b += block_frames;
            }
        }
        if blocks.len() < 2 {
            return None;
        }
        let mut rng = super::train::Rng::new(seed);
        let (mut x, mut y) = (Vec::with_capacity(self.shown_open.len()), Vec::with_capacity(self.shown_open.len()));
        let mut rs = Vec::with_capacity(resamples);
        for _ in 0..resamples {
            x.clear();
            y.clear();
            for _ in 0..blocks.len() {
                let block = blocks[rng.below(blocks.len())].clone();
                x.extend_from_slice(&self.shown_open[block.clone()]);
                y.extend_from_slice(&self.spoken_open[block]);
            }
            let r = pearson(&x, &y);
            if r.is_finite() {
                rs.push(r);
            }
        }
        if rs.is_empty() {
            return None;
        }
        rs.sort_by(f64::total_cmp);
        let quantile = |q: f64| rs[((rs.len() - 1) as f64 * q).round() as usize];
        Some(Interval {
            low: quantile(0.025),
            high: quantile(0.975),
            share_at_least: rs.iter().filter(|&&r| r >= threshold).count() as f64 / rs.len() as f64,
        })
    }
}

/// Pearson correlation; NaN when undefined (fewer than two values or zero variance).
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    if n < 2 {
        return f64::NAN;
    }
    let mx = x[..n].iter().sum::<f64>() / n as f64;
    let my = y[..n].iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
        syy += (y[i] - my) * (y[i] - my);
    }
    if sxx > 0.0 && syy > 0.0 { sxy / (sxx * syy).sqrt() } else { f64::NAN }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cue(start: f64, letter: char) -> MouthCue {
        MouthCue { start, shape: MouthShape::from_letter(letter).unwrap() }
    }

    #[test]
    fn a_perfect_track_scores_perfectly() {
        let phones = parse_phones("0.0\t0.3\tsil\n0.3\t0.5\tM\n0.5\t0.9\tAA\n0.9\t1.2\tsil\n").unwrap();
        let cues = [cue(0.0, 'X'), cue(0.3, 'A'), cue(0.5, 'D'), cue(0.9, 'X'), cue(1.2, 'X')];
        let mut acc = ScoreAccumulator::default();
        acc.add(&phones, &cues);
        let s = acc.scores();
        assert_eq!(s.frames, 36);
        assert_eq!(s.set_acc, 1.0);
        assert_eq!(s.closed_f1, 1.0);
        assert_eq!(s.pbm_rec, 1.0);
        assert_eq!(s.vow_closed, 0.0);
        assert!((s.open_r - 1.0).abs() < 1e-9);
    }

    #[test]
    fn always_closed_fails_the_vowels() {
        let phones = parse_phones("0.0\t0.3\tsil\n0.3\t0.5\tM\n0.5\t0.9\tAA\n0.9\t1.2\tsil\n").unwrap();
        let mut acc = ScoreAccumulator::default();
        acc.add(&phones, &[cue(0.0, 'A'), cue(1.2, 'A')]);
        let s = acc.scores();
        assert_eq!(s.vow_closed, 1.0);
        assert_eq!(s.pbm_rec, 1.0);
        assert!(s.open_r.is_nan(), "constant output has no correlation");
        assert!(s.set_acc < 0.75);
    }

    #[test]
    fn open_r_interval_brackets_the_estimate_and_widens_with_noise() {
        // Alternating open vowels and closures; a noisy track shows D for some closures.
        let mut text = String::new();
        let mut clean = Vec::new();
        let mut noisy = Vec::new();
        for k in 0..40 {
            let t = k as f64 * 0.5;
            text.push_str(&format!("{t:.2}\t{:.2}\tAA\n{:.2}\t{:.2}\tM\n", t + 0.25, t + 0.25, t + 0.5));
            clean.push(cue(t, 'D'));
            clean.push(cue(t + 0.25, 'A'));
            noisy.push(cue(t, if k % 3 == 0 { 'B' } else { 'D' }));
            noisy.push(cue(t + 0.25, if k % 4 == 1 { 'D' } else { 'A' }));
        }
        let phones = parse_phones(&text).unwrap();
        clean.push(cue(20.0, 'X'));
        noisy.push(cue(20.0, 'X'));
        let interval = |cues: &[MouthCue]| {
            let mut acc = ScoreAccumulator::default();
            acc.add(&phones, cues);
            (acc.scores().open_r, acc.open_r_interval(30, 500, 0.9, 7).unwrap())
        };
        let (r_clean, i_clean) = interval(&clean);
        let (r_noisy, i_noisy) = interval(&noisy);
        assert!(r_clean > 0.99 && i_clean.low > 0.99, "{r_clean} {i_clean:?}");
        assert!(i_noisy.low < r_noisy && r_noisy < i_noisy.high, "{r_noisy} {i_noisy:?}");
        assert!(i_noisy.high - i_noisy.low > i_clean.high - i_clean.low);
        assert!(i_clean.share_at_least == 1.0 && i_noisy.share_at_least < 0.5, "{i_clean:?} {i_noisy:?}");
        // one block is not enough to resample
        let mut short = ScoreAccumulator::default();
        short.add(&phones, &clean);
        assert!(short.open_r_interval(100_000, 10, 0.5, 1).is_none());
    }

    #[test]
    fn tolerance_is_one_frame_on_the_ground_truth_side() {
        // B at 0.40-0.45 s covers frame 12 (centre 0.4167); the cue closes one frame late
        let phones = parse_phones("0.0\t0.40\tAA\n0.40\t0.45\tB\n0.45\t1.0\tAA\n").unwrap();
        let mut acc = ScoreAccumulator::default();
        acc.add(&phones, &[cue(0.0, 'D'), cue(13.0 / 30.0, 'A'), cue(14.0 / 30.0, 'D'), cue(1.0, 'X')]);
        assert_eq!(acc.scores().pbm_rec, 1.0);
    }
}
