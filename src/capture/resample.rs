//! Resampling a capture recorded at any rate (or with dropped frames) to a uniform animation rate.

use super::{CaptureError, WeightCapture};

/// Resamples to `frame_rate` frames per second from time 0 to the last frame, by linear
/// interpolation in time. A new frame is valid only if both source frames it is interpolated
/// from are valid (a new frame that lands exactly on a source frame takes that frame's validity).
pub fn resample(capture: &WeightCapture, frame_rate: f64) -> Result<WeightCapture, CaptureError> {
    if !(frame_rate.is_finite() && frame_rate > 0.0) {
        return Err(CaptureError::Invalid(format!("frame rate {frame_rate} must be positive")));
    }
    let n = capture.frame_count();
    if n == 0 {
        return Err(CaptureError::Invalid("cannot resample an empty capture".into()));
    }
    let c = capture.channel_count();
    let duration = capture.times[n - 1] - capture.times[0];
    // A tiny tolerance keeps the last source frame when the duration is a whole number of frames.
    let frames = (duration * frame_rate + 1e-6).floor() as usize + 1;
    let mut out = WeightCapture {
        channel_names: capture.channel_names.clone(),
        times: Vec::with_capacity(frames),
        weights: Vec::with_capacity(frames * c),
        valid: Vec::with_capacity(frames),
    };
    let mut j = 0; // source frame at or before the current time
    for i in 0..frames {
        let t = i as f64 / frame_rate;
        let absolute = capture.times[0] + t;
        while j + 1 < n && capture.times[j + 1] <= absolute {
            j += 1;
        }
        out.times.push(t);
        if j + 1 >= n || capture.times[j] == absolute {
            out.weights.extend_from_slice(capture.frame(j));
            out.valid.push(capture.valid[j]);
            continue;
        }
        let (t0, t1) = (capture.times[j], capture.times[j + 1]);
        let s = ((absolute - t0) / (t1 - t0)) as f32;
        let (a, b) = (capture.frame(j), capture.frame(j + 1));
        out.weights.extend(a.iter().zip(b).map(|(x, y)| x + s * (y - x)));
        out.valid.push(capture.valid[j] && capture.valid[j + 1]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resamples_60_to_30_and_irregular_to_uniform() {
        let cap = WeightCapture {
            channel_names: vec!["a".into()],
            times: (0..=60).map(|i| i as f64 / 60.0).collect(),
            weights: (0..=60).map(|i| i as f32).collect(),
            valid: vec![true; 61],
        };
        let r = resample(&cap, 30.0).unwrap();
        assert_eq!(r.frame_count(), 31);
        assert!((r.frame(10)[0] - 20.0).abs() < 1e-4);
        let irregular = WeightCapture {
            channel_names: vec!["a".into()],
            times: vec![0.0, 0.1, 0.35, 0.4],
            weights: vec![0.0, 1.0, 3.5, 4.0],
            valid: vec![true, true, false, true],
        };
        let r = resample(&irregular, 10.0).unwrap();
        assert_eq!(r.frame_count(), 5);
        assert!((r.frame(2)[0] - 2.0).abs() < 1e-5);
        assert_eq!(r.valid, vec![true, true, false, false, true]);
        assert!(resample(&irregular, 0.0).is_err());
    }
}
