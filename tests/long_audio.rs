//! A two-hour recording is analysed to mouth cues in bounded memory.
//!
//! The WAV (16 kHz, 16-bit mono, 230 MB) is generated while it is read, never stored. Alone in
//! its own test binary, so the process's peak resident memory belongs to this test.

use std::io::Read;

use bevy_sketch_face::face::MouthShape;
use bevy_sketch_face::lipsync::{LipSync, SpeechSource};

const RATE: u32 = 16_000;
const SECONDS: u64 = 2 * 60 * 60;

/// A WAV stream of `SECONDS` of a repeating "syllable": 0.5 s of a voiced vowel-like tone,
/// then 0.3 s of silence.
struct SyntheticSpeech {
    header: Vec<u8>,
    period: Vec<u8>,
    position: u64,
    total: u64,
}

impl SyntheticSpeech {
    fn new() -> Self {
        let data_bytes = SECONDS * RATE as u64 * 2;
        let mut header = Vec::new();
        header.extend_from_slice(b"RIFF");
        header.extend_from_slice(&((36 + data_bytes) as u32).to_le_bytes());
        header.extend_from_slice(b"WAVEfmt ");
        header.extend_from_slice(&16u32.to_le_bytes());
        header.extend_from_slice(&1u16.to_le_bytes());
        header.extend_from_slice(&1u16.to_le_bytes());
        header.extend_from_slice(&RATE.to_le_bytes());
        header.extend_from_slice(&(RATE * 2).to_le_bytes());
        header.extend_from_slice(&2u16.to_le_bytes());
        header.extend_from_slice(&16u16.to_le_bytes());
        header.extend_from_slice(b"data");
        header.extend_from_slice(&(data_bytes as u32).to_le_bytes());
        let voiced = (0.5 * RATE as f32) as usize;
        let silent = (0.3 * RATE as f32) as usize;
        let mut period = Vec::with_capacity(2 * (voiced + silent));
        for i in 0..voiced + silent {
            let t = i as f32 / RATE as f32;
            let v = if i < voiced {
                let envelope = (std::f32::consts::PI * i as f32 / voiced as f32).sin();
                // Harmonics of 120 Hz shaped like an open vowel (strong around 700-1100 Hz).
                (1..30)
                    .map(|k| {
                        let f = 120.0 * k as f32;
                        let gain = 1.0 / (1.0 + ((f - 850.0) / 300.0).powi(2)) + 0.2 / k as f32;
                        gain * (2.0 * std::f32::consts::PI * f * t).sin()
                    })
                    .sum::<f32>()
                    * 0.12
                    * envelope
            } else {
                0.0
            };
            period.extend_from_slice(&((v.clamp(-1.0, 1.0) * 32767.0) as i16).to_le_bytes());
        }
        SyntheticSpeech { total: header.len() as u64 + data_bytes, header, period, position: 0 }
    }
}

impl Read for SyntheticSpeech {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let mut written = 0;
        while written < buf.len() && self.position < self.total {
            let (source, offset) = if self.position < self.header.len() as u64 {
                (&self.header, self.position as usize)
            } else {
                let data = self.position - self.header.len() as u64;
                (&self.period, (data % self.period.len() as u64) as usize)
            };
            let n = (source.len() - offset).min(buf.len() - written).min((self.total - self.position) as usize);
            buf[written..written + n].copy_from_slice(&source[offset..offset + n]);
            written += n;
            self.position += n as u64;
        }
        Ok(written)
    }
}

/// Peak resident memory of this process so far, bytes (Linux).
fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn a_two_hour_wav_becomes_cues_in_bounded_memory() {
    let before = peak_resident_bytes();
    let source = SpeechSource::Reader(Box::new(SyntheticSpeech::new()));
    let cues = LipSync::new().cues(source, 30.0).expect("the stream decodes").output;
    assert_eq!(cues.duration, SECONDS as f64);
    // Every 0.8 s syllable opens and closes the mouth: about two cues per syllable.
    let syllables = SECONDS as f64 / 0.8;
    assert!(cues.cues.len() as f64 > 1.5 * syllables, "{} cues for {syllables} syllables", cues.cues.len());
    let open = cues.cues.iter().filter(|c| !matches!(c.shape, MouthShape::A | MouthShape::X)).count();
    assert!(open as f64 > 0.9 * syllables, "{open} open cues for {syllables} syllables");
    assert!(cues.cues.last().unwrap().start < cues.duration);
    if let (Some(before), Some(after)) = (before, peak_resident_bytes()) {
        let growth = after.saturating_sub(before);
        println!("peak resident memory grew by {:.1} MB for {} cues", growth as f64 / 1e6, cues.cues.len());
        // The whole track would be 720,000 frames x 140 bytes = 100 MB; the audio 230 MB.
        assert!(growth < 40_000_000, "memory grew by {growth} bytes");
    }
}
