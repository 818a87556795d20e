//! A procedural blink layer: blinks at intervals, closing and opening at speeds drawn from timing
//! learned from capture ([`BlinkTiming`]), reproducible from a seed.
//!
//! The layer is independent of the key poses: its weight is added on top of the eye-blink channels.

use crate::capture::blink::BlinkTiming;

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
pub struct BlinkLayer {
    timing: BlinkTiming,
    seed: u64,
}

impl BlinkLayer {
    /// A layer with learned timing and a seed (the same seed gives the same blinks).
    pub fn new(timing: BlinkTiming, seed: u64) -> BlinkLayer {
        BlinkLayer { timing, seed }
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
        let draw = |q: &crate::capture::blink::Quantiles, rng: &mut SplitMix64, floor: f32| q.at(rng.unit()).max(floor);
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
    use crate::capture::blink::Quantiles;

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
        let layer = BlinkLayer::new(timing(), 7);
        let blinks = layer.schedule(120.0);
        assert_eq!(blinks, layer.schedule(120.0));
        assert_ne!(blinks, BlinkLayer::new(timing(), 8).schedule(120.0));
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
        assert!((BlinkLayer::weight_at(&[b], 1.1) - 1.0).abs() < 1e-6);
        assert_eq!(BlinkLayer::weight_at(&[b], 5.0), 0.0);
    }
}
