//! Building a [`TransitionLibrary`] (the run-time asset, which lives in
//! [`crate::timeline::library`]) from capture takes.
//!
//! [`build_take`] turns one capture into curves (the paper's transition information on virtual
//! markers, or on the weights directly) and per-region [`ProgressModel`]s; [`TransitionLibrary::assemble`]
//! merges takes and computes statistics; [`build_from_live_link_face`] does all of it for a set of
//! Live Link Face takes (`sketch-face transitions`). Saving
//! is atomic (temporary file, then rename).

use std::path::{Path, PathBuf};


use crate::timeline::{BlinkTiming, ScoredRegion, TransitionDirection, TransitionRegion};
use super::protocol::{self, ProtocolConfig, RegionTrack};
use super::resample::resample;
use super::progress_fit::fit_progress_model;
use super::transition::{
    self, MarkerTrajectories, SegmentConfig, TransitionInfo,
};
use super::virtual_markers::VirtualMarkerRig;
use super::{CaptureError, WeightCapture};
use crate::timeline::progress::ProgressModel;
use crate::timeline::library::round3;
use crate::timeline::library::{FORMAT_VERSION, TransitionCurve, TransitionLibrary};

/// Options of the library builder.
#[derive(Clone, Copy, Debug)]
pub struct BuildOptions {
    /// Animation rate every capture is resampled to, frames per second.
    pub frame_rate: f64,
    /// Segmentation constants.
    pub segment: SegmentConfig,
    /// Key/interval constants for the progress models (the scoring protocol's).
    pub protocol: ProtocolConfig,
    /// A curve keeps at most this much of its flat leading part, seconds.
    pub max_lead_seconds: f32,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            frame_rate: 30.0,
            segment: SegmentConfig::default(),
            protocol: ProtocolConfig::default(),
            max_lead_seconds: 2.0,
        }
    }
}

/// Where a take's transition information comes from.
#[derive(Clone, Copy, Debug)]
pub enum MarkerSource<'r> {
    /// Virtual markers of a character rig driven by the expression channels (the paper's way).
    Virtual(&'r VirtualMarkerRig),
    /// The expression weights themselves, one 1-D marker per channel.
    Weights,
}

impl MarkerSource<'_> {
    /// A description for the library's `marker_source`.
    pub fn describe(&self) -> String {
        match self {
            MarkerSource::Virtual(rig) => format!(
                "virtual markers: {} upper (brows, eyes) and {} lower (outer lips) landmarks of the character, \
                 driven by the expression channels; distances in mm",
                rig.upper_markers().len(),
                rig.lower_markers().len()
            ),
            MarkerSource::Weights => "weight space: one 1-D marker per expression channel of each region".into(),
        }
    }
}

/// Whether a capture channel is an expression channel of a scored region.
pub fn is_expression_channel(name: &str) -> bool {
    ScoredRegion::ALL.iter().any(|r| r.includes(name))
}

/// The transition information of one capture (resampled to the animation rate first).
pub fn take_transition_info(
    capture: &WeightCapture,
    source: MarkerSource,
    frame_rate: f64,
) -> Result<(WeightCapture, TransitionInfo), CaptureError> {
    let uniform = resample(capture, frame_rate)?;
    let expression: Vec<usize> =
        (0..uniform.channel_count()).filter(|&k| is_expression_channel(&uniform.channel_names[k])).collect();
    if expression.is_empty() {
        return Err(CaptureError::Invalid("the capture has no expression channels (ARKit names expected)".into()));
    }
    let neutral = transition::detect_neutral_frame(&uniform, &expression)?;
    let info = match source {
        MarkerSource::Virtual(rig) => {
            let markers = rig.drive(&uniform, is_expression_channel);
            transition::transition_information(&markers, &rig.upper_markers(), &rig.lower_markers(), neutral)?
        }
        MarkerSource::Weights => {
            let markers = MarkerTrajectories::from_weight_channels(&uniform, &expression);
            let names = &markers.names;
            let upper: Vec<usize> = (0..names.len()).filter(|&j| ScoredRegion::Upper.includes(&names[j])).collect();
            let lower: Vec<usize> = (0..names.len()).filter(|&j| ScoredRegion::Lower.includes(&names[j])).collect();
            transition::transition_information(&markers, &upper, &lower, neutral)?
        }
    };
    Ok((uniform, info))
}

/// Curves and progress models of one take.
#[derive(Clone, Debug, Default)]
pub struct TakeContribution {
    /// Take name.
    pub name: String,
    /// Curves cut from its transition information.
    pub curves: Vec<TransitionCurve>,
    /// One progress model per region fitted on its intervals.
    pub progress_models: Vec<ProgressModel>,
}

/// Cuts one take into curves (all three regions) and fits its progress models.
pub fn build_take(
    name: &str,
    capture: &WeightCapture,
    source: MarkerSource,
    options: &BuildOptions,
) -> Result<TakeContribution, CaptureError> {
    let (uniform, info) = take_transition_info(capture, source, options.frame_rate)?;
    let rate = options.frame_rate as f32;
    let mut segment_config = options.segment;
    segment_config.frame_rate = options.frame_rate;
    let mut curves = Vec::new();
    for region in TransitionRegion::ALL {
        let signal = info.signal(region);
        for seg in transition::segment_transitions(signal, &segment_config) {
            if (seg.start..=seg.end).any(|i| !uniform.valid[i]) {
                continue; // a repaired tracking loss would fake a transition
            }
            // Keep at most `max_lead_seconds` of the flat part: the fit stretches it anyway.
            let max_lead = (options.max_lead_seconds * rate) as usize;
            let start = seg.onset.saturating_sub(max_lead).max(seg.start);
            let cropped = transition::Segment { start, ..seg };
            let Some(values) = transition::normalise_segment(signal, &cropped) else { continue };
            let change = signal[seg.end] - signal[start];
            curves.push(TransitionCurve {
                region,
                direction: if change >= 0.0 { TransitionDirection::Rise } else { TransitionDirection::Fall },
                lead: cropped.lead_frames() as f32 / rate,
                duration: cropped.transition_frames() as f32 / rate,
                magnitude: round3(change.abs()),
                sample_rate: rate,
                samples: values.into_iter().map(round3).collect(),
                take: name.to_string(),
            });
        }
    }
    let mut progress_models = Vec::new();
    for region in ScoredRegion::ALL {
        let intervals = protocol_intervals(&uniform, region, &options.protocol);
        let refs: Vec<_> = intervals.iter().collect();
        progress_models.push(fit_progress_model(region, name, &refs));
    }
    Ok(TakeContribution { name: name.to_string(), curves, progress_models })
}

/// The source and licence named in a capture folder's `ATTRIBUTION.md` (its `Source:` line and
/// its first line mentioning a License, without list markers and the detail in parentheses after
/// them, but keeping a copyright's `(c)`), to keep with data derived from it:
/// `GitHub owner/repo; License: MIT, Copyright (c) 2021 Name`.
pub fn attribution_licence(folder: &Path) -> Option<String> {
    let attribution = std::fs::read_to_string(folder.join("ATTRIBUTION.md")).ok()?;
    let clean = |line: &str| {
        let line = line.trim_start_matches(['-', ' ']);
        // cut at the first parenthesis that is not a copyright sign
        let mut end = line.len();
        let mut from = 0;
        while let Some(i) = line[from..].find(" (") {
            let at = from + i;
            if !line[at + 2..].to_ascii_lowercase().starts_with("c)") {
                end = at;
                break;
            }
            from = at + 2;
        }
        line[..end].trim_end_matches('.').trim().to_string()
    };
    let licence = attribution.lines().find(|l| l.contains("License")).map(clean)?;
    let source = attribution
        .lines()
        .map(clean)
        .find_map(|l| l.strip_prefix("Source:").map(|s| s.trim().to_string()))
        .filter(|s| !s.is_empty());
    Some(match source {
        Some(source) => format!("{source}; {licence}"),
        None => licence,
    })
}

/// Builds a library from Live Link Face CSV takes: each take is read, segmented and fitted
/// ([`build_take`]; `progress` is told what is being done before each step), blink timing is
/// learned over all takes, and the library assembled. `source_text` gets the take names (the file
/// stems) and returns the library's `source`.
pub fn build_from_live_link_face(
    takes: &[PathBuf],
    source: MarkerSource,
    options: &BuildOptions,
    source_text: impl FnOnce(&[String]) -> String,
    mut progress: impl FnMut(&str),
) -> Result<TransitionLibrary, CaptureError> {
    if takes.is_empty() {
        return Err(CaptureError::Invalid("no takes given".into()));
    }
    let mut contributions = Vec::new();
    let mut captures = Vec::new();
    let mut names = Vec::new();
    for path in takes {
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        progress(&format!("{name}: reading, segmenting, fitting"));
        let capture = super::livelinkface::read_live_link_face(path)?;
        contributions.push(build_take(&name, &capture, source, options)?);
        captures.push(capture);
        names.push(name);
    }
    progress("blink timing, statistics");
    let blink = BlinkTiming::learn(&captures.iter().collect::<Vec<_>>());
    Ok(TransitionLibrary::assemble(&source_text(&names), &source.describe(), contributions, blink))
}

/// The scoring protocol's key intervals of a capture (keys at settle points), for learning.
pub fn protocol_intervals(
    capture: &WeightCapture,
    region: ScoredRegion,
    config: &ProtocolConfig,
) -> Vec<protocol::ObservedInterval> {
    let track = RegionTrack::from_capture(capture, region);
    let keys = protocol::settle_keys(&track, &protocol::movement_episodes(&track, config));
    protocol::observed_intervals(&track, &keys)
}

impl TransitionLibrary {
    /// Merges take contributions, adds statistics and blink timing.
    pub fn assemble(
        source: &str,
        marker_source: &str,
        contributions: Vec<TakeContribution>,
        blink: Option<BlinkTiming>,
    ) -> TransitionLibrary {
        let mut library = TransitionLibrary {
            format_version: FORMAT_VERSION,
            source: source.to_string(),
            marker_source: marker_source.to_string(),
            blink,
            ..TransitionLibrary::default()
        };
        for c in contributions {
            library.takes.push(c.name);
            library.curves.extend(c.curves);
            library.progress_models.extend(c.progress_models);
        }
        library.statistics = library.compute_statistics();
        library
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::RonDocument;
    use std::path::Path;

    fn synthetic_take() -> WeightCapture {
        // Brow and smile channels: hold, step up, hold, step down; 30 fps, 12 s.
        let names = vec!["BrowInnerUp".to_string(), "MouthSmileLeft".to_string(), "EyeBlinkLeft".to_string()];
        let n = 360;
        let mut weights = Vec::new();
        for i in 0..n {
            let level = |on: usize, off: usize| -> f32 {
                let up = ((i as f32 - on as f32) / 8.0).clamp(0.0, 1.0);
                let down = ((i as f32 - off as f32) / 10.0).clamp(0.0, 1.0);
                0.7 * (up - down)
            };
            weights.extend([level(60, 200), level(100, 260), 0.0]);
        }
        WeightCapture { channel_names: names, times: (0..n).map(|i| i as f64 / 30.0).collect(), weights, valid: vec![true; n] }
    }

    #[test]
    fn builds_curves_models_and_round_trips_through_ron() {
        let take = synthetic_take();
        let contribution = build_take("synthetic", &take, MarkerSource::Weights, &BuildOptions::default()).unwrap();
        let upper: Vec<_> = contribution.curves.iter().filter(|c| c.region == TransitionRegion::Upper).collect();
        assert_eq!(upper.len(), 2, "{upper:?}");
        assert_eq!(upper[0].direction, TransitionDirection::Rise);
        assert_eq!(upper[1].direction, TransitionDirection::Fall);
        for c in &contribution.curves {
            assert_eq!(c.samples[0], 0.0);
            assert_eq!(*c.samples.last().unwrap(), 1.0);
            assert!((c.lead + c.duration) * c.sample_rate + 1.0 - c.samples.len() as f32 <= 1e-3);
            assert!(c.duration > 0.1 && c.duration < 0.8, "{c:?}");
        }
        assert_eq!(contribution.progress_models.len(), 2);
        let library = TransitionLibrary::assemble("test", "weights", vec![contribution], None);
        assert!(!library.statistics.is_empty());
        let dir = std::env::temp_dir().join(format!("sketch_face_lib_{}", std::process::id()));
        let path = dir.join("t.transitions.ron");
        library.save(&path).unwrap();
        let back = TransitionLibrary::load(&path).unwrap();
        assert_eq!(back, library);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_shipped_default_library_loads_and_serves_both_regions() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/transitions/default.transitions.ron");
        let library = TransitionLibrary::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(library.source.contains("MIT"), "the derived asset keeps its licence: {}", library.source);
        for region in ScoredRegion::ALL {
            assert!(library.curves.iter().any(|c| c.region == TransitionRegion::from(region)));
            assert!(library.progress_models.iter().any(|m| m.region == region));
        }
        assert!(library.blink.as_ref().is_some_and(|b| b.blinks > 0));
        assert_eq!(library.statistics, library.compute_statistics());
    }


    #[test]
    fn attribution_keeps_the_source_and_the_copyright_holder() {
        let dir = std::env::temp_dir().join(format!("bsf_attribution_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("ATTRIBUTION.md"),
            "# Takes\n\n- Source: GitHub someone/takes (6492a4a1, 2022-02-11).\n- License: MIT, Copyright (c) 2021 Some One (LICENSE.txt covers it).\n",
        )
        .unwrap();
        assert_eq!(attribution_licence(&dir).as_deref(), Some("GitHub someone/takes; License: MIT, Copyright (c) 2021 Some One"));
        std::fs::write(dir.join("ATTRIBUTION.md"), "License: CC0.\n").unwrap();
        assert_eq!(attribution_licence(&dir).as_deref(), Some("License: CC0"));
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(attribution_licence(&dir), None);
    }

}
