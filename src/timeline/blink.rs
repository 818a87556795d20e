//! Procedural blinks: blinks at intervals, closing and opening at speeds drawn from timing
//! learned from capture ([`BlinkTiming`]), reproducible from a seed.
//!
//! Blinks are independent of the key poses: their weight drives the rig's blink channels
//! ([`FacePose::blink`](crate::face::FacePose::blink)), which take the larger of a blink and the
//! expression's own eye closure.

use serde::{Deserialize, Serialize};

/// Probabilities at which the timing distributions are stored (for inverse-CDF sampling).
pub const QUANTILE_LEVELS: [f32; 9] = [0.02, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 0.98];

/// Empirical quantiles of one timing, seconds, at `QUANTILE_LEVELS`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quantiles(pub Vec<f32>);

impl Quantiles {
    /// Quantiles of a sample (empty sample: all zeros).
    pub fn of(values: &[f32]) -> Quantiles {
        let mut v = values.to_vec();
        v.sort_by(|a, b| a.total_cmp(b));
        Quantiles(
            QUANTILE_LEVELS
                .iter()
                .map(|q| if v.is_empty() { 0.0 } else { v[((v.len() - 1) as f32 * q).round() as usize] })
                .collect(),
        )
    }

    /// The median.
    pub fn median(&self) -> f32 {
        self.0.get(4).copied().unwrap_or(0.0)
    }

    /// Inverse CDF: the value at probability `p` (0..1), linear between stored quantiles.
    pub fn at(&self, p: f32) -> f32 {
        let q = &self.0;
        if q.is_empty() {
            return 0.0;
        }
        let levels = &QUANTILE_LEVELS[..q.len()];
        if p <= levels[0] {
            return q[0];
        }
        for k in 1..levels.len() {
            if p <= levels[k] {
                let s = (p - levels[k - 1]) / (levels[k] - levels[k - 1]);
                return q[k - 1] + s * (q[k] - q[k - 1]);
            }
        }
        q[q.len() - 1]
    }
}

/// Learned blink timing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlinkTiming {
    /// Number of blinks measured.
    pub blinks: usize,
    /// Eye closing time, seconds.
    pub close_seconds: Quantiles,
    /// Eye opening time, seconds.
    pub open_seconds: Quantiles,
    /// Time between consecutive blink peaks, seconds.
    pub interval_seconds: Quantiles,
    /// Peak blink weight above the resting level.
    pub amplitude: Quantiles,
}

/// One scheduled blink.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScheduledBlink {
    /// Time the eye starts closing, seconds.
    pub start: f32,
    /// Closing time, seconds.
    pub close: f32,
    /// Opening time, seconds.
    pub open: f32,
    /// Peak weight (0..1).
    pub amplitude: f32,
}

impl ScheduledBlink {
    /// Time the eye is open again.
    pub fn end(&self) -> f32 {
        self.start + self.close + self.open
    }

    /// Blink weight at time `t`: an ease-in close to the peak, then an ease-out open.
    pub fn weight_at(&self, t: f32) -> f32 {
        let peak = self.start + self.close;
        if t <= self.start || t >= self.end() {
            0.0
        } else if t <= peak {
            let s = (t - self.start) / self.close;
            self.amplitude * s * s * (3.0 - 2.0 * s)
        } else {
            let s = (t - peak) / self.open;
            self.amplitude * (1.0 - s * s * (3.0 - 2.0 * s))
        }
    }
}

/// Schedules blinks over a duration.
#[derive(Clone, Debug)]
pub struct BlinkGenerator {
    timing: BlinkTiming,
    seed: u64,
}

impl BlinkGenerator {
    /// A layer with learned timing and a seed (the same seed gives the same blinks).
    pub fn new(timing: BlinkTiming, seed: u64) -> BlinkGenerator {
        BlinkGenerator { timing, seed }
    }

    /// The learned timing.
    pub fn timing(&self) -> &BlinkTiming {
        &self.timing
    }

    /// Blinks from time 0 to `duration` seconds: intervals, closing and opening times and
    /// amplitudes are drawn independently from the learned distributions (inverse CDF).
    pub fn schedule(&self, duration: f32) -> Vec<ScheduledBlink> {
        let mut rng = SplitMix64(self.seed);
        let mut blinks = Vec::new();
        let draw = |q: &Quantiles, rng: &mut SplitMix64, floor: f32| q.at(rng.unit()).max(floor);
        // Start at a random phase of the first interval so layers with different seeds differ.
        let mut t = draw(&self.timing.interval_seconds, &mut rng, 0.5) * rng.unit();
        while t < duration {
            let close = draw(&self.timing.close_seconds, &mut rng, 1.0 / 60.0);
            let open = draw(&self.timing.open_seconds, &mut rng, 1.0 / 60.0);
            let amplitude = draw(&self.timing.amplitude, &mut rng, 0.1).min(1.0);
            let blink = ScheduledBlink { start: t, close, open, amplitude };
            blinks.push(blink);
            // The next blink's peak follows this one's by a drawn interval (at least this blink long).
            let interval = draw(&self.timing.interval_seconds, &mut rng, 0.5).max(close + open + 0.05);
            t += interval;
        }
        blinks
    }

    /// The blink weight at `t` for a schedule (blinks do not overlap, so the first hit is it).
    pub fn weight_at(schedule: &[ScheduledBlink], t: f32) -> f32 {
        let i = schedule.partition_point(|b| b.end() <= t);
        schedule.get(i).map_or(0.0, |b| b.weight_at(t))
    }
}

/// A small deterministic generator (SplitMix64), enough for scheduling.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Quantiles;

    fn timing() -> BlinkTiming {
        BlinkTiming {
            blinks: 10,
            close_seconds: Quantiles::of(&[0.08, 0.1, 0.12]),
            open_seconds: Quantiles::of(&[0.15, 0.17, 0.2]),
            interval_seconds: Quantiles::of(&[2.0, 3.0, 4.0, 5.0]),
            amplitude: Quantiles::of(&[0.8, 0.9]),
        }
    }

    #[test]
    fn schedule_follows_the_learned_timing_and_is_reproducible() {
        let layer = BlinkGenerator::new(timing(), 7);
        let blinks = layer.schedule(120.0);
        assert_eq!(blinks, layer.schedule(120.0));
        assert_ne!(blinks, BlinkGenerator::new(timing(), 8).schedule(120.0));
        // about 120 s / 3.5 s
        assert!((25..=50).contains(&blinks.len()), "{}", blinks.len());
        for b in &blinks {
            assert!((0.08..=0.12).contains(&b.close) && (0.15..=0.2).contains(&b.open), "{b:?}");
        }
        for w in blinks.windows(2) {
            assert!(w[1].start >= w[0].end(), "blinks overlap");
        }
    }

    #[test]
    fn blink_weight_closes_then_opens() {
        let b = ScheduledBlink { start: 1.0, close: 0.1, open: 0.2, amplitude: 1.0 };
        assert_eq!(b.weight_at(1.0), 0.0);
        assert!((b.weight_at(1.1) - 1.0).abs() < 1e-6);
        assert!(b.weight_at(1.05) > 0.3 && b.weight_at(1.05) < 0.7);
        assert_eq!(b.weight_at(1.3), 0.0);
        assert!((BlinkGenerator::weight_at(&[b], 1.1) - 1.0).abs() < 1e-6);
        assert_eq!(BlinkGenerator::weight_at(&[b], 5.0), 0.0);
    }
}
