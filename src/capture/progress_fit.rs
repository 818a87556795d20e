//! Fitting the learned expected-progress model ([`ProgressModel`], used by
//! [`Interpolation::Learned`](crate::timeline::Interpolation::Learned)) to the
//! intervals the capture protocol observes in one performer's takes.

use super::protocol::ObservedInterval;
use crate::timeline::ScoredRegion;
use crate::timeline::progress::{IntervalShape, ProgressModel};

/// Fits a model to observed intervals (one performer's takes): coordinate descent on the
/// |Δ|²-weighted squared progress error over their valid inner frames, which is exactly the part
/// of the pose error that the timing controls. Deterministic.
pub fn fit_progress_model(region: ScoredRegion, performer: &str, intervals: &[&ObservedInterval]) -> ProgressModel {
    let usable: Vec<&ObservedInterval> =
        intervals.iter().copied().filter(|iv| iv.region == region && iv.magnitude > 1e-3 && iv.frames() >= 2).collect();
    let mut model = ProgressModel {
        region,
        performer: performer.to_string(),
        log_duration: [-1.4, 0.0, 0.0, 0.0],
        duration_spread: 0.3,
        linear_share: [0.2, 0.0],
        intervals: usable.len(),
    };
    if usable.is_empty() {
        return model;
    }
    let loss = |p: &[f32; 7]| -> f64 {
        let mut sum = 0.0f64;
        for iv in &usable {
            let shape = IntervalShape {
                region,
                seconds: (iv.frames() as f64 / iv.frame_rate) as f32,
                magnitude: iv.magnitude,
                outwardness: iv.outwardness,
            };
            let weight = (iv.magnitude as f64).powi(2);
            let n = iv.frames();
            for t in 1..n {
                if iv.valid[t] {
                    let e = (model.progress_with(p, &shape, t as f32 / n as f32) - iv.progress[t]) as f64;
                    sum += weight * e * e;
                }
            }
        }
        sum
    };
    let mut best = (f64::INFINITY, [0.0f32; 7]);
    for b0 in [-2.4f32, -1.4, -0.4] {
        for b1 in [0.0f32, 0.5] {
            for b2 in [0.0f32, 0.5] {
                let mut p = [b0, b1, b2, 0.0, 0.2, 0.0, 0.3];
                let mut current = loss(&p);
                let mut step = [0.5f32, 0.25, 0.25, 0.25, 0.1, 0.1, 0.2];
                for _ in 0..40 {
                    let mut improved = false;
                    for k in 0..7 {
                        for sign in [-1.0f32, 1.0] {
                            let mut q = p;
                            q[k] += sign * step[k];
                            q[6] = q[6].abs();
                            let l = loss(&q);
                            if l < current {
                                current = l;
                                p = q;
                                improved = true;
                            }
                        }
                    }
                    if !improved {
                        step.iter_mut().for_each(|s| *s *= 0.5);
                        if step[0] < 0.02 {
                            break;
                        }
                    }
                }
                if current < best.0 {
                    best = (current, p);
                }
            }
        }
    }
    let p = best.1;
    model.log_duration = [p[0], p[1], p[2], p[3]];
    model.linear_share = [p[4], p[5]];
    model.duration_spread = p[6].abs();
    model
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeline::progress::smoothstep;

    #[test]
    fn fit_recovers_a_late_ramp() {
        // Synthetic capture: every interval holds, then ramps over its last 0.3 s.
        let mut intervals = Vec::new();
        for (k, frames) in [20usize, 30, 45, 60, 90].iter().enumerate() {
            let ramp = 9.0;
            let progress: Vec<f32> =
                (0..=*frames).map(|t| smoothstep((t as f32 - (*frames as f32 - ramp)) / ramp)).collect();
            intervals.push(ObservedInterval {
                region: ScoredRegion::Lower,
                a: k * 100,
                b: k * 100 + frames,
                frame_rate: 30.0,
                magnitude: 0.5,
                outwardness: 0.0,
                valid: vec![true; frames + 1],
                progress,
            });
        }
        let refs: Vec<&ObservedInterval> = intervals.iter().collect();
        let model = fit_progress_model(ScoredRegion::Lower, "synthetic", &refs);
        let shape = IntervalShape { region: ScoredRegion::Lower, seconds: 2.0, magnitude: 0.5, outwardness: 0.0 };
        // 2 s interval: ramp over the last 0.3 s, so at 80 % (0.4 s before the end) it has not begun
        assert!(model.progress(&shape, 0.8) < 0.08, "{model:?}");
        assert!(model.progress(&shape, 0.95) > 0.3, "{model:?}");
    }
}
