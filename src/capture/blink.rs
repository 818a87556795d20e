//! Blink timing learned from capture: how fast eyes close and open, and how often they blink.
//!
//! A blink is a short excursion of the mean of `EyeBlinkLeft`/`EyeBlinkRight` above half-way
//! between the take's resting level (20th percentile) and its closed level (99th percentile),
//! shorter than [`MAX_BLINK_SECONDS`] (longer closures are deliberate, not blinks). Closing time
//! runs from the last frame below 10 % of the excursion before the peak to the peak; opening time
//! from the peak to the first frame below 10 % after it. Blinks touching a tracking loss are skipped.

use super::WeightCapture;

/// Longest closure counted as a blink, seconds.
pub const MAX_BLINK_SECONDS: f64 = 0.6;

use crate::timeline::blink::{BlinkTiming, Quantiles};

/// One measured blink (frame indices into the capture it was found in).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredBlink {
    /// Frame where closing starts.
    pub close_start: usize,
    /// Frame of the fullest closure.
    pub peak: usize,
    /// Frame where the eye is open again.
    pub open_end: usize,
    /// Peak minus resting level.
    pub amplitude: f32,
}

/// Finds the blinks of one capture (needs `EyeBlinkLeft` and `EyeBlinkRight`; empty otherwise).
pub fn find_blinks(capture: &WeightCapture) -> Vec<MeasuredBlink> {
    let (Some(l), Some(r)) = (capture.channel("EyeBlinkLeft"), capture.channel("EyeBlinkRight")) else {
        return Vec::new();
    };
    let n = capture.frame_count();
    let b: Vec<f32> = (0..n).map(|i| 0.5 * (capture.frame(i)[l] + capture.frame(i)[r])).collect();
    let mut valid: Vec<f32> = (0..n).filter(|&i| capture.valid[i]).map(|i| b[i]).collect();
    if valid.len() < 10 {
        return Vec::new();
    }
    valid.sort_by(|x, y| x.total_cmp(y));
    let rest = valid[(valid.len() - 1) / 5];
    let closed = valid[((valid.len() - 1) as f32 * 0.99) as usize];
    if closed - rest < 0.1 {
        return Vec::new();
    }
    let threshold = rest + 0.5 * (closed - rest);
    let rate = capture.nominal_frame_rate();
    let mut blinks = Vec::new();
    let mut t = 0;
    while t < n {
        if b[t] <= threshold {
            t += 1;
            continue;
        }
        let run_start = t;
        while t < n && b[t] > threshold {
            t += 1;
        }
        let run_end = t;
        let peak = (run_start..run_end).max_by(|&x, &y| b[x].total_cmp(&b[y])).unwrap_or(run_start);
        let low = rest + 0.1 * (b[peak] - rest);
        let mut close_start = peak;
        while close_start > 0 && b[close_start] > low {
            close_start -= 1;
        }
        let mut open_end = peak;
        while open_end + 1 < n && b[open_end] > low {
            open_end += 1;
        }
        let seconds = (capture.times[open_end] - capture.times[close_start]).max(0.0);
        let untracked = (close_start..=open_end).any(|i| !capture.valid[i]);
        let touches_ends = close_start == 0 || b[open_end] > low;
        if !untracked && !touches_ends && seconds <= MAX_BLINK_SECONDS && rate > 0.0 {
            blinks.push(MeasuredBlink { close_start, peak, open_end, amplitude: b[peak] - rest });
        }
        t = t.max(open_end + 1);
    }
    blinks
}

impl BlinkTiming {
    /// Learns the timing from several captures. `None` if no blink was found.
    pub fn learn(captures: &[&WeightCapture]) -> Option<BlinkTiming> {
        let (mut close, mut open, mut interval, mut amplitude) = (vec![], vec![], vec![], vec![]);
        for cap in captures {
            let blinks = find_blinks(cap);
            for (k, blink) in blinks.iter().enumerate() {
                close.push((cap.times[blink.peak] - cap.times[blink.close_start]) as f32);
                open.push((cap.times[blink.open_end] - cap.times[blink.peak]) as f32);
                amplitude.push(blink.amplitude);
                if k > 0 {
                    interval.push((cap.times[blink.peak] - cap.times[blinks[k - 1].peak]) as f32);
                }
            }
        }
        if close.is_empty() {
            return None;
        }
        Some(BlinkTiming {
            blinks: close.len(),
            close_seconds: Quantiles::of(&close),
            open_seconds: Quantiles::of(&open),
            interval_seconds: Quantiles::of(&interval),
            amplitude: Quantiles::of(&amplitude),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_synthetic_blinks_with_their_timing() {
        // 30 fps, blinks every 3 s: close over 3 frames, open over 5 frames.
        let n = 300;
        let mut w = vec![0.05f32; n];
        for start in [40usize, 130, 220] {
            for k in 0..=3 {
                w[start + k] = 0.05 + 0.85 * k as f32 / 3.0;
            }
            for k in 1..=5 {
                w[start + 3 + k] = 0.9 - 0.85 * k as f32 / 5.0;
            }
        }
        let mut weights = Vec::new();
        for x in &w {
            weights.extend([*x, *x]);
        }
        let cap = WeightCapture {
            channel_names: vec!["EyeBlinkLeft".into(), "EyeBlinkRight".into()],
            times: (0..n).map(|i| i as f64 / 30.0).collect(),
            weights,
            valid: vec![true; n],
        };
        let timing = BlinkTiming::learn(&[&cap]).unwrap();
        assert_eq!(timing.blinks, 3);
        assert!((timing.close_seconds.median() - 0.1).abs() < 0.04, "{timing:?}");
        assert!((timing.open_seconds.median() - 0.16).abs() < 0.04, "{timing:?}");
        assert!((timing.interval_seconds.median() - 3.0).abs() < 0.01);
        assert!((timing.close_seconds.at(0.5) - timing.close_seconds.median()).abs() < 1e-6);
    }
}
