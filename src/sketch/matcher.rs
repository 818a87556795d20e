//! Template matching: stroke descriptors, the distances of the two recognition modes, and a
//! nearest-template classifier over any label type (expressions for faces, gesture names for
//! the $1 benchmark).
//!
//! # The two modes
//! - [`RecognitionMode::Paper`]: the paper's features alone ([`PaperFeatures`]): a penalty for each
//!   differing class (coarse class, detail class, corner class), plus the coarse distance (sum of
//!   distances between normalised control points, or the slope difference when both strokes are
//!   straight), plus the neighbour-weighted histogram distance of the detail curves.
//! - [`RecognitionMode::Best`]: the project's best, with a cue of its own: the stroke resampled
//!   to [`BestSettings::points`] points, centred on its centroid and scaled to unit RMS radius
//!   (orientation kept: an arc bowed up is not an arc bowed down), compared by dynamic time
//!   warping within a Sakoe-Chiba band of [`BestSettings::band`] points, the local cost being the
//!   squared point distance plus [`BestSettings::direction_weight`] x (1 - cosine) of the local
//!   drawing directions (a $1/Protractor-style resampled point distance, made elastic). The
//!   continuous part of the paper's distance can be added with [`BestSettings::paper_weight`];
//!   the default is 0 because on the pilot subject (s01, the only data used to choose constants)
//!   every positive weight lowered accuracy. To stay fast, only the
//!   [`BestSettings::refine_per_label`] stored orientations of each label that are nearest by the
//!   plain point distance (the warp's diagonal, an upper bound of the warp) are warped, two at a
//!   time interleaved, with early abandoning; the result is the same as warping them one by one.
//!
//! Constants of the best mode were chosen on s01-pilot only, made harder by crossing speeds
//! (templates at one speed, candidates at another): warping beat the plain point distance
//! (T=1: 99.93 % against 98.04 %), the direction term helped (99.14 % without), the band gained
//! nothing beyond 5 points of 32, and warping only the 2 nearest orientations per label lost
//! nothing against warping all of them.
//!
//! Both modes accept a stroke drawn in either direction ([`MatchSettings::either_direction`]):
//! each template is stored both ways and the nearer counts.
//!
//! The distance of a label is that of its nearest template. Soft weights (usable as the blend's
//! `a_i`) are inverse-distance weights, `w_i ~ d_i^-p` with `p` = [`SOFT_WEIGHT_POWER`],
//! normalised to sum 1: a stroke halfway between two templates gets about half of each.

use nalgebra::Vector2;

use super::analysis::{self, PaperFeatures};
use super::bspline;
use super::detail;
use super::stroke::{Stroke, StrokeError};
use super::table::CoarseClass;

/// Which features recognition uses (see the module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum RecognitionMode {
    /// The paper's features alone.
    Paper,
    /// The paper's features plus the project's elastic point cue.
    #[default]
    Best,
}

/// Penalty of differing coarse classes in the paper distance. The coarse distance between two
/// shapes of one class rarely exceeds 0.5, so 1 keeps the class decisive unless the shapes are
/// close anyway.
pub const COARSE_CLASS_PENALTY: f64 = 1.0;
/// Penalty of differing detail classes.
pub const DETAIL_CLASS_PENALTY: f64 = 0.5;
/// Penalty of differing corner classes.
pub const CORNER_CLASS_PENALTY: f64 = 0.5;
/// Weight of the histogram distance (in `[0, 1]`) next to the coarse distance (in `[0, 2]`).
pub const HISTOGRAM_WEIGHT: f64 = 1.0;
/// Default [`MatchSettings::reverse_penalty`]: a tenth of the typical distance between two
/// different gestures, enough for a user's own same-direction template to win a near tie.
pub const REVERSE_PENALTY: f32 = 0.1;
/// Exponent of the inverse-distance soft weights.
pub const SOFT_WEIGHT_POWER: f32 = 4.0;
/// Default [`BestSettings::nearest_per_label`].
pub const NEAREST_PER_LABEL: usize = 3;
/// Default [`BestSettings::templates_per_nearest`].
pub const TEMPLATES_PER_NEAREST: usize = 4;
/// Default [`BestSettings::closed_gap`].
pub const CLOSED_GAP: f32 = 0.2;

/// The constants of the best mode's point cue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BestSettings {
    /// Resampled points of the point cue.
    pub points: usize,
    /// Half-width of the warping band, in points (0 is a plain point-to-point distance).
    pub band: usize,
    /// Weight of the direction term of the local cost.
    pub direction_weight: f32,
    /// Weight of the continuous part of the paper's distance added to the point cue.
    pub paper_weight: f32,
    /// Stored orientations per label that get the warping distance, chosen by the plain point
    /// distance (0: all of them).
    pub refine_per_label: usize,
    /// A label's distance is the mean of the warped distances of its `k` nearest templates (each
    /// at its nearer orientation), `k` at most this (1: the nearest template alone).
    pub nearest_per_label: usize,
    /// With `n` templates of a label, `k = clamp(n / templates_per_nearest, 1,
    /// nearest_per_label)`: one more neighbour per this many templates, so that a user's few
    /// own templates count one by one while many templates from other people vote (0: `k` is
    /// `nearest_per_label` for every label).
    pub templates_per_nearest: usize,
    /// How two closed strokes are compared (see [`ClosedMatch`]).
    pub closed: ClosedMatch,
    /// Largest end-to-end gap, as a fraction of the path length, of a stroke that
    /// [`BestSettings::closed`] treats as closed.
    pub closed_gap: f32,
}

/// How the best mode compares two closed strokes (both with an end-to-end gap under
/// [`BestSettings::closed_gap`]): a circle started at its top and one started at its left are the
/// same circle, but their resampled points are a quarter turn apart.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ClosedMatch {
    /// Like open strokes: point `i` against point `i`.
    Off,
    /// Each stroke closed into a loop and its start moved to a canonical point (the topmost,
    /// smallest `y`), then compared like open strokes.
    CanonicalStart,
    /// The loops compared at every cyclic start shift of the template; the shift with the
    /// smallest plain point distance is warped.
    #[default]
    AllShifts,
}

impl Default for BestSettings {
    fn default() -> Self {
        BestSettings {
            points: 32,
            band: 5,
            direction_weight: 1.0,
            paper_weight: 0.0,
            refine_per_label: 2,
            nearest_per_label: NEAREST_PER_LABEL,
            templates_per_nearest: TEMPLATES_PER_NEAREST,
            closed: ClosedMatch::AllShifts,
            closed_gap: CLOSED_GAP,
        }
    }
}

/// All matching constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchSettings {
    /// The mode.
    pub mode: RecognitionMode,
    /// Accept strokes drawn in either direction.
    pub either_direction: bool,
    /// Added to the distance of a match against a template's reversed copy, so that a user's
    /// own templates, drawn their own way, win over look-alikes drawn the other way (the $1
    /// set's triangle and delete mark are such a pair).
    pub reverse_penalty: f32,
    /// Constants of the best mode.
    pub best: BestSettings,
}

impl MatchSettings {
    /// Default settings of a mode.
    pub fn new(mode: RecognitionMode) -> Self {
        MatchSettings {
            mode,
            either_direction: true,
            reverse_penalty: REVERSE_PENALTY,
            best: BestSettings::default(),
        }
    }
}

impl Default for MatchSettings {
    fn default() -> Self {
        MatchSettings::new(RecognitionMode::Best)
    }
}

/// The best mode's point cue: per resampled point `[x, y, dx, dy]`, the point centred on the
/// centroid at unit RMS radius, and its unit drawing direction (central difference; one-sided at
/// the ends).
#[derive(Clone, Debug, PartialEq)]
pub struct PointCue {
    /// `[x, y, dx, dy]` per point.
    pub samples: Vec<[f32; 4]>,
    /// For a closed stroke (see [`BestSettings::closed_gap`]): the stroke closed into a loop
    /// (its end joined to its start), resampled to `samples.len() - 1` distinct points, centred
    /// and scaled like `samples`, directions by cyclic central differences. With
    /// [`ClosedMatch::CanonicalStart`] the loop starts at its topmost point.
    pub looped: Option<Vec<[f32; 4]>>,
}

/// Centred, RMS-scaled points with unit directions; `cyclic` takes the directions around the
/// loop (the points are then the loop's distinct points).
fn cue_samples(raw: &[Vector2<f64>], cyclic: bool) -> Vec<[f32; 4]> {
    let n = raw.len();
    let centroid = raw.iter().sum::<Vector2<f64>>() / n as f64;
    let rms = (raw.iter().map(|p| (p - centroid).norm_squared()).sum::<f64>() / n as f64).sqrt();
    let scale = if rms > 1e-12 { 1.0 / rms } else { 1.0 };
    (0..n)
        .map(|i| {
            let p = (raw[i] - centroid) * scale;
            let d = if cyclic {
                raw[(i + 1) % n] - raw[(i + n - 1) % n]
            } else {
                raw[(i + 1).min(n - 1)] - raw[i.saturating_sub(1)]
            };
            let len = d.norm();
            let d = if len > 1e-12 { d / len } else { Vector2::zeros() };
            [p.x as f32, p.y as f32, d.x as f32, d.y as f32]
        })
        .collect()
}

impl PointCue {
    /// The cue of a stroke resampled to `count` points (at most `MAX_CUE_POINTS`), without a
    /// loop (as with [`ClosedMatch::Off`]).
    pub fn new(stroke: &Stroke, count: usize) -> Result<PointCue, StrokeError> {
        PointCue::with_closed(stroke, count, ClosedMatch::Off, CLOSED_GAP)
    }

    /// The cue of a stroke, with its loop when it is closed and `closed` is not
    /// [`ClosedMatch::Off`].
    pub fn with_closed(
        stroke: &Stroke,
        count: usize,
        closed: ClosedMatch,
        closed_gap: f32,
    ) -> Result<PointCue, StrokeError> {
        let count = count.clamp(2, MAX_CUE_POINTS);
        let raw = stroke.resample_unit(count)?;
        let samples = cue_samples(&raw, false);
        // `raw` is at unit path length, so the gap is a fraction of it.
        let gap = (raw[raw.len() - 1] - raw[0]).norm();
        let looped = (closed != ClosedMatch::Off && gap <= closed_gap as f64).then(|| {
            let mut closed_stroke = stroke.clone();
            let (first, last) = (stroke.points[0], stroke.points[stroke.points.len() - 1]);
            closed_stroke
                .points
                .push(super::stroke::StrokePoint::new(first.x, first.y, last.t));
            let mut ring = closed_stroke.resample_unit(count).expect("a valid stroke closed stays valid");
            ring.pop(); // the last point is the first again
            let mut loop_samples = cue_samples(&ring, true);
            if closed == ClosedMatch::CanonicalStart {
                let top = (0..loop_samples.len())
                    .min_by(|&a, &b| loop_samples[a][1].total_cmp(&loop_samples[b][1]))
                    .unwrap_or(0);
                loop_samples.rotate_left(top);
            }
            loop_samples
        });
        Ok(PointCue { samples, looped })
    }

    /// The cue of the same stroke drawn backwards.
    pub fn reversed(&self) -> PointCue {
        let flip = |&[x, y, dx, dy]: &[f32; 4]| [x, y, -dx, -dy];
        PointCue {
            samples: self.samples.iter().rev().map(flip).collect(),
            // Backwards from the same start point, so a canonical start stays canonical.
            looped: self.looped.as_ref().map(|l| {
                let m = l.len();
                (0..m).map(|i| flip(&l[(m - i) % m])).collect()
            }),
        }
    }

    /// The loop as a cue of its own, started `shift` points later.
    pub fn loop_cue(&self, shift: usize) -> Option<PointCue> {
        self.looped.as_ref().map(|l| {
            let mut samples = l.clone();
            samples.rotate_left(shift % l.len().max(1));
            PointCue { samples, looped: None }
        })
    }
}

/// The plain point distance (mean local cost, no warping) of loop `a` against loop `b` started
/// `shift` points later, abandoned (infinity) once over `limit`.
fn loop_plain_distance(a: &[[f32; 4]], b: &[[f32; 4]], shift: usize, direction_weight: f32, limit: f32) -> f32 {
    let m = a.len().min(b.len());
    if m == 0 {
        return 0.0;
    }
    let total_limit = limit * m as f32;
    let mut total = 0.0;
    let (head, tail) = b.split_at(shift % m);
    for (p, q) in a.iter().zip(tail.iter().chain(head)) {
        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
        total += dx * dx + dy * dy + direction_weight * (1.0 - (p[2] * q[2] + p[3] * q[3]));
        if total > total_limit {
            return f32::INFINITY;
        }
    }
    (total / m as f32).max(0.0)
}

/// The best cyclic start shift of template loop `b` against candidate loop `a` by the plain
/// point distance: `(distance, shift)`.
pub fn best_loop_shift(a: &[[f32; 4]], b: &[[f32; 4]], direction_weight: f32) -> (f32, usize) {
    let mut best = (f32::INFINITY, 0);
    for shift in 0..a.len().min(b.len()) {
        let d = loop_plain_distance(a, b, shift, direction_weight, best.0);
        if d < best.0 {
            best = (d, shift);
        }
    }
    best
}

/// Everything matching needs of one stroke, computed once.
#[derive(Clone, Debug, PartialEq)]
pub struct StrokeDescriptor {
    /// The paper's features (computed in paper mode, and in best mode when its paper weight is
    /// positive).
    pub paper: Option<PaperFeatures>,
    /// The best mode's cue (none in paper mode).
    pub cue: Option<PointCue>,
}

impl StrokeDescriptor {
    /// Describes a stroke for the given settings.
    pub fn new(stroke: &Stroke, settings: &MatchSettings) -> Result<StrokeDescriptor, StrokeError> {
        let (paper, cue) = match settings.mode {
            RecognitionMode::Paper => (true, false),
            RecognitionMode::Best => (settings.best.paper_weight > 0.0, true),
        };
        let paper = if paper {
            Some(analysis::analyze(stroke)?.features)
        } else {
            None
        };
        let cue = if cue {
            Some(PointCue::with_closed(
                stroke,
                settings.best.points,
                settings.best.closed,
                settings.best.closed_gap,
            )?)
        } else {
            None
        };
        if paper.is_none() && cue.is_none() {
            stroke.validate()?;
        }
        Ok(StrokeDescriptor { paper, cue })
    }

    /// The same descriptor without the loop of a closed stroke: matched point for point from its
    /// start, whatever [`BestSettings::closed`] says. For a user's own templates: a person starts
    /// their circles where they always do, and that start helps tell their shapes apart (the
    /// user-dependent $1 protocol scores higher so), while the default profile's templates and
    /// other people's keep their loops and match a closed stroke from any start.
    pub fn keeping_start(mut self) -> StrokeDescriptor {
        if let Some(cue) = &mut self.cue {
            cue.looped = None;
        }
        self
    }

    /// The descriptor of the same stroke drawn backwards.
    pub fn reversed(&self) -> StrokeDescriptor {
        StrokeDescriptor {
            paper: self.paper.as_ref().map(PaperFeatures::reversed),
            cue: self.cue.as_ref().map(PointCue::reversed),
        }
    }
}

/// The paper's distance between two strokes (module doc).
pub fn paper_distance(a: &PaperFeatures, b: &PaperFeatures) -> f64 {
    let mut d = 0.0;
    if a.coarse != b.coarse {
        d += COARSE_CLASS_PENALTY;
    }
    if a.detail != b.detail {
        d += DETAIL_CLASS_PENALTY;
    }
    if a.corners != b.corners {
        d += CORNER_CLASS_PENALTY;
    }
    d += if a.coarse == CoarseClass::Straight && b.coarse == CoarseClass::Straight {
        bspline::slope_distance(a.slope, b.slope)
    } else {
        bspline::control_distance(&a.controls, &b.controls)
    };
    d + HISTOGRAM_WEIGHT * detail::histogram_distance(&a.histogram, &b.histogram) as f64
}

/// The continuous part of the paper's distance (coarse distance plus weighted histogram
/// distance, no class penalties): what the best mode adds to its point cue, since class
/// thresholds make steps in the distance that hurt a nearest-template classifier.
pub fn paper_shape_distance(a: &PaperFeatures, b: &PaperFeatures) -> f64 {
    let coarse = if a.coarse == CoarseClass::Straight && b.coarse == CoarseClass::Straight {
        bspline::slope_distance(a.slope, b.slope)
    } else {
        bspline::control_distance(&a.controls, &b.controls)
    };
    coarse + HISTOGRAM_WEIGHT * detail::histogram_distance(&a.histogram, &b.histogram) as f64
}

/// Most points the warping cue supports (its rows live on the stack).
pub const MAX_CUE_POINTS: usize = 128;

/// Banded dynamic time warping of two cues of equal length: the mean local cost along the best
/// path, the local cost being `|p - q|^2 + direction_weight * (1 - d . e)`. Gives up and returns
/// infinity as soon as the result must exceed `limit` (early abandoning: every path crosses
/// every row, and costs only grow along a path).
pub fn warp_distance(a: &PointCue, b: &PointCue, band: usize, direction_weight: f32, limit: f32) -> f32 {
    warp_samples(&a.samples, &b.samples, band, direction_weight, limit)
}

/// [`warp_distance`] of two sample sequences.
fn warp_samples(sa: &[[f32; 4]], sb: &[[f32; 4]], band: usize, direction_weight: f32, limit: f32) -> f32 {
    let n = sa.len().min(sb.len()).min(MAX_CUE_POINTS);
    if n == 0 {
        return 0.0;
    }
    let (sa, sb) = (&sa[..n], &sb[..n]);
    let cost = |p: &[f32; 4], q: &[f32; 4]| {
        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
        dx * dx + dy * dy + direction_weight * (1.0 - (p[2] * q[2] + p[3] * q[3]))
    };
    let total_limit = limit * n as f32;
    if band == 0 {
        return (sa.iter().zip(sb).map(|(p, q)| cost(p, q)).sum::<f32>() / n as f32).max(0.0);
    }
    // Column j of the matrix lives at index j + 1; index 0 is the border (0 before the first
    // row, so that the path starts at (0, 0); infinite after).
    let mut rows = [[f32::INFINITY; MAX_CUE_POINTS + 1]; 2];
    let [prev, cur] = &mut rows;
    // Swapping the references, not the rows: a row is 516 bytes, copied three times a swap.
    let (mut prev, mut cur) = (prev, cur);
    prev[0] = 0.0;
    // `if a < b` rather than `f32::min`: costs are never NaN, and the plain compare keeps the
    // serial dependency of the row short.
    let min = |a: f32, b: f32| if a < b { a } else { b };
    for (i, p) in sa.iter().enumerate() {
        let lo = i.saturating_sub(band);
        let hi = (i + band).min(n - 1);
        let mut left = f32::INFINITY;
        let mut row_min = f32::INFINITY;
        let above = &prev[lo..=hi + 1];
        for ((out, q), pair) in cur[lo + 1..=hi + 1]
            .iter_mut()
            .zip(&sb[lo..=hi])
            .zip(above.windows(2))
        {
            let (diag, up) = (pair[0], pair[1]);
            left = cost(p, q) + min(min(diag, up), left);
            *out = left;
            row_min = min(row_min, left);
        }
        if row_min > total_limit {
            return f32::INFINITY;
        }
        cur[lo] = f32::INFINITY;
        std::mem::swap(&mut prev, &mut cur);
    }
    // Rounding can leave 1 - d.e a hair below 0 for equal directions.
    (prev[n] / n as f32).max(0.0)
}

/// [`warp_distance`] of one cue against `L` others at once. The warp's rows are a serial chain
/// (each cell needs its left neighbour); interleaving independent warps lets the processor
/// overlap their chains. Same results as `L` separate calls.
pub fn warp_distances<const L: usize>(
    a: &PointCue,
    others: [&PointCue; L],
    band: usize,
    direction_weight: f32,
    limits: [f32; L],
) -> [f32; L] {
    let n = others
        .iter()
        .fold(a.samples.len().min(MAX_CUE_POINTS), |n, b| n.min(b.samples.len()));
    if n == 0 || band == 0 {
        return std::array::from_fn(|k| warp_distance(a, others[k], band, direction_weight, limits[k]));
    }
    let cost = |p: &[f32; 4], q: &[f32; 4]| {
        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
        dx * dx + dy * dy + direction_weight * (1.0 - (p[2] * q[2] + p[3] * q[3]))
    };
    let min = |a: f32, b: f32| if a < b { a } else { b };
    let total_limits: [f32; L] = std::array::from_fn(|k| limits[k] * n as f32);
    let mut rows = [[[f32::INFINITY; MAX_CUE_POINTS + 1]; L]; 2];
    let [prev, cur] = &mut rows;
    // Swapping the references, not the rows (see `warp_distance`).
    let (mut prev, mut cur) = (prev, cur);
    for row in prev.iter_mut() {
        row[0] = 0.0;
    }
    let mut alive = [true; L];
    for (i, p) in a.samples[..n].iter().enumerate() {
        let lo = i.saturating_sub(band);
        let hi = (i + band).min(n - 1);
        let mut left = [f32::INFINITY; L];
        let mut row_min = [f32::INFINITY; L];
        for j in lo..=hi {
            for k in 0..L {
                let m = min(prev[k][j], prev[k][j + 1]);
                left[k] = cost(p, &others[k].samples[j]) + min(m, left[k]);
                cur[k][j + 1] = left[k];
                row_min[k] = min(row_min[k], left[k]);
            }
        }
        for k in 0..L {
            if row_min[k] > total_limits[k] {
                alive[k] = false;
            }
            cur[k][lo] = f32::INFINITY;
        }
        if !alive.contains(&true) {
            return [f32::INFINITY; L];
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    std::array::from_fn(|k| {
        if alive[k] {
            (prev[k][n] / n as f32).max(0.0)
        } else {
            f32::INFINITY
        }
    })
}

/// Distance between a candidate and one stored orientation of a template; may return infinity
/// once it is sure to exceed `limit`.
pub fn descriptor_distance(
    candidate: &StrokeDescriptor,
    template: &StrokeDescriptor,
    settings: &MatchSettings,
    limit: f32,
) -> f32 {
    let paper = || match (&candidate.paper, &template.paper) {
        (Some(a), Some(b)) => Some((a, b)),
        _ => None,
    };
    match (settings.mode, &candidate.cue, &template.cue) {
        (RecognitionMode::Best, Some(a), Some(b)) => {
            let best = &settings.best;
            let extra = match paper() {
                Some((pa, pb)) if best.paper_weight > 0.0 => {
                    best.paper_weight * paper_shape_distance(pa, pb) as f32
                }
                _ => 0.0,
            };
            cue_distance(a, b, best, limit - extra, None) + extra
        }
        _ => paper().map_or(f32::INFINITY, |(a, b)| paper_distance(a, b) as f32),
    }
}

/// The best mode's point-cue distance (no paper part): two closed strokes compare their loops
/// (see [`ClosedMatch`]; `shift` is a start shift of the template's loop already chosen, else it
/// is searched), anything else point `i` against point `i`, warped within the band.
pub fn cue_distance(a: &PointCue, b: &PointCue, best: &BestSettings, limit: f32, shift: Option<usize>) -> f32 {
    match (best.closed, &a.looped, &b.looped) {
        (ClosedMatch::Off, _, _) | (_, None, _) | (_, _, None) => {
            warp_distance(a, b, best.band, best.direction_weight, limit)
        }
        (ClosedMatch::CanonicalStart, Some(la), Some(lb)) => {
            warp_samples(la, lb, best.band, best.direction_weight, limit)
        }
        (ClosedMatch::AllShifts, Some(la), Some(lb)) => {
            let shift = match shift {
                Some(s) => s,
                None => {
                    let (plain, s) = best_loop_shift(la, lb, best.direction_weight);
                    if best.band == 0 {
                        return plain;
                    }
                    s
                }
            };
            let m = la.len().min(lb.len()).min(MAX_CUE_POINTS);
            if m == 0 {
                return 0.0;
            }
            if best.band == 0 {
                return loop_plain_distance(la, lb, shift, best.direction_weight, limit);
            }
            let mut shifted = [[0.0f32; 4]; MAX_CUE_POINTS];
            for (i, out) in shifted[..m].iter_mut().enumerate() {
                *out = lb[(i + shift) % m];
            }
            warp_samples(&la[..m], &shifted[..m], best.band, best.direction_weight, limit)
        }
    }
}

/// True when [`cue_distance`] compares the two cues' loops rather than their points.
fn chosen_shift_applies(a: &PointCue, b: &PointCue, best: &BestSettings) -> bool {
    best.closed != ClosedMatch::Off && a.looped.is_some() && b.looped.is_some()
}

/// A label's score in a ranking.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelScore<L> {
    /// The label.
    pub label: L,
    /// Distance to its nearest template (lower is closer).
    pub distance: f32,
    /// Soft weight in `[0, 1]`; the weights of a ranking sum to 1.
    pub weight: f32,
}

/// A nearest-template classifier over labels `L`.
#[derive(Clone, Debug)]
pub struct TemplateMatcher<L> {
    settings: MatchSettings,
    /// (label, forward descriptor, reversed descriptor when either direction is accepted)
    templates: Vec<(L, StrokeDescriptor, Option<StrokeDescriptor>)>,
}

impl<L: Copy + PartialEq> TemplateMatcher<L> {
    /// An empty matcher.
    pub fn new(settings: MatchSettings) -> Self {
        TemplateMatcher {
            settings,
            templates: Vec::new(),
        }
    }

    /// The settings.
    pub fn settings(&self) -> &MatchSettings {
        &self.settings
    }

    /// Number of templates.
    pub fn len(&self) -> usize {
        self.templates.len()
    }

    /// True without templates.
    pub fn is_empty(&self) -> bool {
        self.templates.is_empty()
    }

    /// Registers a template stroke.
    pub fn add(&mut self, label: L, stroke: &Stroke) -> Result<(), StrokeError> {
        let descriptor = StrokeDescriptor::new(stroke, &self.settings)?;
        self.add_descriptor(label, descriptor);
        Ok(())
    }

    /// Registers a template of the user's own, matched from its start point even when closed
    /// (see [`StrokeDescriptor::keeping_start`]).
    pub fn add_keeping_start(&mut self, label: L, stroke: &Stroke) -> Result<(), StrokeError> {
        let descriptor = StrokeDescriptor::new(stroke, &self.settings)?.keeping_start();
        self.add_descriptor(label, descriptor);
        Ok(())
    }

    /// Registers a template already described with this matcher's settings.
    pub fn add_descriptor(&mut self, label: L, descriptor: StrokeDescriptor) {
        let reversed = self.settings.either_direction.then(|| descriptor.reversed());
        self.templates.push((label, descriptor, reversed));
    }

    /// Describes a stroke with this matcher's settings.
    pub fn describe(&self, stroke: &Stroke) -> Result<StrokeDescriptor, StrokeError> {
        StrokeDescriptor::new(stroke, &self.settings)
    }

    /// Distance of every label (nearest template), unsorted, into `out` (cleared first).
    pub fn label_distances(&self, candidate: &StrokeDescriptor, out: &mut Vec<(L, f32)>) {
        out.clear();
        let penalty = self.settings.reverse_penalty;
        let refine = self.settings.best.refine_per_label;
        let slot_of = |out: &mut Vec<(L, f32)>, label: L| match out.iter().position(|(l, _)| *l == label) {
            Some(i) => i,
            None => {
                out.push((label, f32::INFINITY));
                out.len() - 1
            }
        };
        if self.settings.mode == RecognitionMode::Best && refine > 0 {
            // Stage 1: plain point distance (the warp's diagonal, an upper bound of the warp) of
            // every stored orientation; stage 2: warp the `refine` nearest of each label.
            let mut plain = Vec::with_capacity(self.templates.len() * 2);
            let plain_settings = MatchSettings {
                best: BestSettings {
                    band: 0,
                    ..self.settings.best
                },
                ..self.settings
            };
            for (index, (label, forward, reversed)) in self.templates.iter().enumerate() {
                let slot = slot_of(out, *label);
                let d = descriptor_distance(candidate, forward, &plain_settings, f32::INFINITY);
                plain.push((slot, d, index, false));
                if let Some(r) = reversed {
                    let d = descriptor_distance(candidate, r, &plain_settings, f32::INFINITY) + penalty;
                    plain.push((slot, d, index, true));
                }
            }
            plain.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let best_settings = self.settings.best;
            if best_settings.nearest_per_label > 1 {
                self.mean_of_nearest(candidate, &plain, out);
                return;
            }
            let paired = best_settings.paper_weight <= 0.0;
            let mut start = 0;
            while start < plain.len() {
                let slot = plain[start].0;
                let end = start + plain[start..].iter().take_while(|e| e.0 == slot).count();
                let chosen = &plain[start..end.min(start + refine)];
                start = end;
                // The plain distance bounds the warp from above, so the label's distance is at
                // most its nearest plain distance.
                let mut best = out[slot].1.min(chosen[0].1);
                let stored = |&(_, _, index, is_reversed): &(usize, f32, usize, bool)| {
                    let (_, forward, reversed) = &self.templates[index];
                    match (is_reversed, reversed) {
                        (true, Some(r)) => (r, penalty),
                        _ => (forward, 0.0),
                    }
                };
                let mut pairs = chosen.chunks_exact(2);
                for pair in pairs.by_ref() {
                    let ((t0, p0), (t1, p1)) = (stored(&pair[0]), stored(&pair[1]));
                    // Loops compared at a start shift take the one-by-one path.
                    let looped = |t: &StrokeDescriptor| match (&candidate.cue, &t.cue) {
                        (Some(c), Some(tc)) => chosen_shift_applies(c, tc, &best_settings),
                        _ => false,
                    };
                    match (paired && !looped(t0) && !looped(t1), &candidate.cue, &t0.cue, &t1.cue) {
                        (true, Some(c), Some(c0), Some(c1)) => {
                            let [d0, d1] = warp_distances(
                                c,
                                [c0, c1],
                                best_settings.band,
                                best_settings.direction_weight,
                                [best - p0, best - p1],
                            );
                            best = best.min(d0 + p0).min(d1 + p1);
                        }
                        _ => {
                            for (t, p) in [(t0, p0), (t1, p1)] {
                                best =
                                    best.min(descriptor_distance(candidate, t, &self.settings, best - p) + p);
                            }
                        }
                    }
                }
                for entry in pairs.remainder() {
                    let (t, p) = stored(entry);
                    best = best.min(descriptor_distance(candidate, t, &self.settings, best - p) + p);
                }
                out[slot].1 = best;
            }
            return;
        }
        for (label, forward, reversed) in &self.templates {
            let slot = slot_of(out, *label);
            // Only a template nearer than the label's best so far can change it.
            let mut best = out[slot].1;
            best = best.min(descriptor_distance(candidate, forward, &self.settings, best));
            if let Some(r) = reversed {
                best = best.min(descriptor_distance(candidate, r, &self.settings, best - penalty) + penalty);
            }
            out[slot].1 = best;
        }
    }

    /// Stage 2 of [`TemplateMatcher::label_distances`] for [`BestSettings::nearest_per_label`]
    /// over 1: per label (`k` from its template count), the `max(refine, 2k)` stored
    /// orientations nearest by the plain distance are warped, each template keeps its nearer orientation, and the label's
    /// distance is the mean of its `k` nearest templates.
    fn mean_of_nearest(
        &self,
        candidate: &StrokeDescriptor,
        plain: &[(usize, f32, usize, bool)],
        out: &mut [(L, f32)],
    ) {
        let penalty = self.settings.reverse_penalty;
        let best = &self.settings.best;
        let orientations = if self.settings.either_direction { 2 } else { 1 };
        let mut warped: Vec<(usize, f32)> = Vec::new();
        let mut start = 0;
        while start < plain.len() {
            let slot = plain[start].0;
            let end = start + plain[start..].iter().take_while(|e| e.0 == slot).count();
            let templates = (end - start) / orientations;
            let k = match best.templates_per_nearest {
                0 => best.nearest_per_label,
                per => (templates / per).clamp(1, best.nearest_per_label.max(1)),
            };
            let take = if best.refine_per_label == 0 { end - start } else { best.refine_per_label.max(2 * k) };
            warped.clear();
            for &(_, _, index, is_reversed) in &plain[start..end.min(start + take)] {
                let (_, forward, reversed) = &self.templates[index];
                let (t, p) = match (is_reversed, reversed) {
                    (true, Some(r)) => (r, penalty),
                    _ => (forward, 0.0),
                };
                let d = descriptor_distance(candidate, t, &self.settings, f32::INFINITY) + p;
                match warped.iter_mut().find(|(i, _)| *i == index) {
                    Some(entry) => entry.1 = entry.1.min(d),
                    None => warped.push((index, d)),
                }
            }
            start = end;
            warped.sort_by(|a, b| a.1.total_cmp(&b.1));
            let n = warped.len().min(k);
            out[slot].1 = warped[..n].iter().map(|e| e.1).sum::<f32>() / n as f32;
        }
    }

    /// Every label ranked, nearest first, with soft weights. Empty without templates.
    pub fn rank(&self, candidate: &StrokeDescriptor) -> Vec<LabelScore<L>> {
        let mut distances = Vec::new();
        self.label_distances(candidate, &mut distances);
        let mut ranking: Vec<LabelScore<L>> = distances
            .iter()
            .map(|&(label, distance)| LabelScore {
                label,
                distance,
                weight: 0.0,
            })
            .collect();
        ranking.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        soft_weights(&mut ranking);
        ranking
    }

    /// The nearest label (None without templates).
    pub fn classify(&self, candidate: &StrokeDescriptor) -> Option<L> {
        let mut distances = Vec::new();
        self.label_distances(candidate, &mut distances);
        distances
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|&(l, _)| l)
    }
}

/// Fills inverse-distance weights (module doc) into a ranking.
pub fn soft_weights<L>(ranking: &mut [LabelScore<L>]) {
    let zero = ranking.iter().filter(|s| s.distance <= f32::MIN_POSITIVE).count();
    if zero > 0 {
        for s in ranking.iter_mut() {
            s.weight = if s.distance <= f32::MIN_POSITIVE {
                1.0 / zero as f32
            } else {
                0.0
            };
        }
        return;
    }
    let Some(nearest) = ranking.iter().map(|s| s.distance).reduce(f32::min) else {
        return;
    };
    // Relative to the nearest, so that the powers stay in range.
    let mut total = 0.0;
    for s in ranking.iter_mut() {
        s.weight = (nearest / s.distance).powf(SOFT_WEIGHT_POWER);
        total += s.weight;
    }
    for s in ranking.iter_mut() {
        s.weight /= total;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Textbook banded DTW over the full matrix, for comparison.
    fn naive_warp(a: &PointCue, b: &PointCue, band: usize, w: f32) -> f32 {
        let n = a.samples.len();
        let mut d = vec![vec![f32::INFINITY; n]; n];
        for i in 0..n {
            for j in 0..n {
                if i.abs_diff(j) > band {
                    continue;
                }
                let (p, q) = (a.samples[i], b.samples[j]);
                let c =
                    (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + w * (1.0 - (p[2] * q[2] + p[3] * q[3]));
                let best = if i == 0 && j == 0 {
                    0.0
                } else {
                    let up = if i > 0 { d[i - 1][j] } else { f32::INFINITY };
                    let left = if j > 0 { d[i][j - 1] } else { f32::INFINITY };
                    let diag = if i > 0 && j > 0 {
                        d[i - 1][j - 1]
                    } else {
                        f32::INFINITY
                    };
                    up.min(left).min(diag)
                };
                d[i][j] = c + best;
            }
        }
        d[n - 1][n - 1] / n as f32
    }

    fn cue(f: impl Fn(f32) -> (f32, f32)) -> PointCue {
        PointCue::new(&Stroke::from_xy((0..50).map(|i| f(i as f32 / 49.0))), 32).unwrap()
    }

    #[test]
    fn banded_warp_matches_the_textbook_recurrence() {
        let a = cue(|s| (100.0 * s, 20.0 * (6.0 * s).sin()));
        let b = cue(|s| (100.0 * s * s, 25.0 * (5.0 * s).cos()));
        for band in [0, 1, 3, 5, 40] {
            let fast = warp_distance(&a, &b, band, 1.0, f32::INFINITY);
            let slow = naive_warp(&a, &b, band, 1.0);
            assert!(
                (fast - slow).abs() < 1e-5 * slow.max(1.0),
                "band {band}: {fast} vs {slow}"
            );
        }
        assert!(warp_distance(&a, &a, 5, 1.0, f32::INFINITY) < 1e-6);
        // Early abandoning only ever answers "more than the limit".
        let full = warp_distance(&a, &b, 5, 1.0, f32::INFINITY);
        assert_eq!(warp_distance(&a, &b, 5, 1.0, full * 0.5), f32::INFINITY);
        assert_eq!(warp_distance(&a, &b, 5, 1.0, full * 2.0), full);
        let c = cue(|s| (60.0 * s, 40.0 * (2.0 * s).sin()));
        let [ab, ac] = warp_distances(&a, [&b, &c], 5, 1.0, [f32::INFINITY; 2]);
        assert!((ab - full).abs() < 1e-6 * full.max(1.0));
        assert!((ac - naive_warp(&a, &c, 5, 1.0)).abs() < 1e-5);
        let [_, ac_abandoned] = warp_distances(&a, [&b, &c], 5, 1.0, [f32::INFINITY, ac * 0.5]);
        assert_eq!(ac_abandoned, f32::INFINITY);
    }

    #[test]
    fn the_point_cue_is_invariant_to_translation_and_scale_not_rotation() {
        let f = |s: f32| (100.0 * s, 30.0 * (3.0 * s).sin());
        let a = cue(f);
        let moved = cue(|s| {
            let (x, y) = f(s);
            (x * 4.0 + 300.0, y * 4.0 - 50.0)
        });
        assert!(warp_distance(&a, &moved, 5, 1.0, f32::INFINITY) < 1e-6);
        let upside_down = cue(|s| {
            let (x, y) = f(s);
            (100.0 - x, -y)
        });
        assert!(warp_distance(&a, &upside_down, 5, 1.0, f32::INFINITY) > 0.5);
    }

    #[test]
    fn soft_weights_sum_to_one_and_favour_the_nearest() {
        let mut ranking = vec![
            LabelScore {
                label: 'a',
                distance: 0.1,
                weight: 0.0,
            },
            LabelScore {
                label: 'b',
                distance: 0.1,
                weight: 0.0,
            },
            LabelScore {
                label: 'c',
                distance: 1.0,
                weight: 0.0,
            },
        ];
        soft_weights(&mut ranking);
        assert!((ranking.iter().map(|s| s.weight).sum::<f32>() - 1.0).abs() < 1e-6);
        assert!((ranking[0].weight - ranking[1].weight).abs() < 1e-6 && ranking[2].weight < 1e-3);
        ranking[0].distance = 0.0;
        soft_weights(&mut ranking);
        assert_eq!(ranking[0].weight, 1.0);
    }
}
