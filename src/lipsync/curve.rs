//! [`MouthCurve`]: what playback needs from an analysis, and nothing else: per 10 ms frame the
//! nine shape weights and the jaw, quantised to 16 bits (20 bytes a frame, against 140 for a
//! [`LipSyncTrack`] frame with its group probabilities and decision scores). A player holds a
//! curve for as long as the line may be spoken, so this is the form a game keeps in memory; it
//! can be built straight from a WAV stream without ever holding the full track, or from a cue file
//! (Rhubarb's TSV / JSON / XML), so teams can play cues made elsewhere.


use crate::face::MouthShape;

use super::cues::{CueError, CueTrack};
use super::features::FRAME_SECONDS;
use super::model::FrameOutput;
use super::align::{FallbackReason, Stretch, StretchSource};
use super::track::{LipSyncTrack, MouthWeights, weights_between_frames};

/// Values stored per frame: the nine shape weights, then the jaw.
const CHANNELS: usize = MouthShape::COUNT + 1;
/// Full scale of the quantisation (weights and jaw lie in `0..=1`).
const SCALE: f32 = u16::MAX as f32;
/// Longest cue track [`MouthCurve::from_cues`] plays (24 hours, 173 MB of frames): a cue file's
/// last time is only a number, and must not size an allocation unchecked.
pub const MAX_CUE_SECONDS: f64 = 86_400.0;

/// Shape weights and jaw per 10 ms frame, 16-bit, interpolated like [`LipSyncTrack::weights_at`]
/// (the two agree within 1e-5).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MouthCurve {
    frames: Vec<[u16; CHANNELS]>,
    duration: f64,
}

fn quantise(x: f32) -> u16 {
    // NaN cannot come out of the analysis, but a stored 0 is the safe reading of one
    if x.is_nan() { 0 } else { (x.clamp(0.0, 1.0) * SCALE).round() as u16 }
}

fn pack(shapes: &[f32; MouthShape::COUNT], jaw: f32) -> [u16; CHANNELS] {
    let mut out = [0; CHANNELS];
    for (o, s) in out.iter_mut().zip(shapes) {
        *o = quantise(*s);
    }
    out[MouthShape::COUNT] = quantise(jaw);
    out
}

impl MouthCurve {
    /// An empty curve for audio of `duration` seconds; add frames with [`MouthCurve::push`].
    pub fn with_duration(duration: f64) -> MouthCurve {
        MouthCurve { frames: Vec::new(), duration }
    }

    /// Appends the next analysed frame.
    pub fn push(&mut self, frame: &FrameOutput) {
        self.frames.push(pack(&frame.shapes, frame.jaw));
    }

    /// Makes room for `frames` more frames.
    pub(crate) fn reserve(&mut self, frames: usize) {
        self.frames.reserve(frames);
    }

    /// Sets the audio's length once the last frame is in.
    pub(crate) fn set_duration(&mut self, duration: f64) {
        self.duration = duration;
    }

    /// A curve showing each cue's shape fully from its start to the next cue (the jaw at the
    /// shape's openness), in 10 ms frames; reading between frame centres cross-fades over 10 ms.
    pub fn from_cues(cues: &CueTrack) -> Result<MouthCurve, CueError> {
        if !(0.0..=MAX_CUE_SECONDS).contains(&cues.duration) {
            return Err(CueError::TooLong(cues.duration));
        }
        let frames = (cues.duration / FRAME_SECONDS).ceil() as usize;
        let mut curve = MouthCurve::with_duration(cues.duration);
        curve.frames.reserve(frames);
        let mut next = 0;
        let mut shape = cues.cues.first().map_or(MouthShape::X, |c| c.shape);
        for i in 0..frames {
            let t = (i as f64 + 0.5) * FRAME_SECONDS;
            // cues are sorted (validated on reading), so one forward pass finds each frame's cue
            while next < cues.cues.len() && cues.cues[next].start <= t {
                shape = cues.cues[next].shape;
                next += 1;
            }
            let mut weights = [0.0; MouthShape::COUNT];
            weights[shape.index()] = 1.0;
            curve.frames.push(pack(&weights, super::phones::shape_openness(shape)));
        }
        Ok(curve)
    }

    /// Length of the audio, seconds.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Number of 10 ms frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether the curve has no frames.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Bytes held by the frames.
    pub fn frame_bytes(&self) -> usize {
        self.frames.capacity() * std::mem::size_of::<[u16; CHANNELS]>()
    }

    fn unpack(frame: &[u16; CHANNELS]) -> MouthWeights {
        let mut shapes = [0.0; MouthShape::COUNT];
        for (s, q) in shapes.iter_mut().zip(frame) {
            *s = *q as f32 / SCALE;
        }
        MouthWeights { shapes, jaw: frame[MouthShape::COUNT] as f32 / SCALE }
    }

    /// Weights at `t` seconds, interpolated linearly between frame centres (no allocation).
    pub fn weights_at(&self, t: f64) -> MouthWeights {
        weights_between_frames(self.frames.len(), t, |i| MouthCurve::unpack(&self.frames[i]))
    }
}

/// Magic bytes of a mouth curve file (a cache of one analysis).
const FILE_MAGIC: &[u8; 8] = b"BSFMOUTH";
/// Version of the mouth curve file layout.
const FILE_VERSION: u32 = 3;
/// Bytes per stored stretch: start and end (f64), its source's code, and its speech seconds (f64).
const STRETCH_BYTES: usize = 8 + 8 + 1 + 8;
/// A stretch of a version 2 file, which had no speech seconds.
const STRETCH_BYTES_V2: usize = 8 + 8 + 1;

/// Header bytes: magic, version, source hash, duration, frame count.
const FILE_HEADER: usize = 8 + 4 + 32 + 8 + 4;

/// Why a mouth curve file cannot be read.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum CurveFileError {
    /// Not a mouth curve file, or one cut short.
    #[error("not a mouth curve file ({0}); delete it and it is rebuilt from the audio")]
    Invalid(&'static str),
    /// Written by another version.
    #[error("mouth curve file version {0} is not supported (this build reads 1 and 2); delete it and it is rebuilt")]
    Version(u32),
}

/// A curve file read back ([`MouthCurve::from_bytes`]).
#[derive(Clone, Debug, PartialEq)]
pub struct CurveFile {
    /// The curve.
    pub curve: MouthCurve,
    /// The content hash of what it was analysed from (the audio, and what else the writer hashed).
    pub source_hash: [u8; 32],
    /// With a script: which stretches followed it and which fell back, and why (empty without a
    /// script, and in version 1 files).
    pub stretches: Vec<Stretch>,
}

/// A stretch source as one byte: 0 for the script, then the fallback reasons in order.
fn source_code(source: StretchSource) -> u8 {
    match source {
        StretchSource::Script => 0,
        StretchSource::Fallback(reason) => {
            1 + FallbackReason::ALL.iter().position(|r| *r == reason).expect("ALL lists every reason") as u8
        }
    }
}

fn source_of(code: u8) -> Option<StretchSource> {
    match code {
        0 => Some(StretchSource::Script),
        c => FallbackReason::ALL.get(c as usize - 1).map(|r| StretchSource::Fallback(*r)),
    }
}

impl MouthCurve {
    /// The curve as a file: a small header (with `source_hash`, the content hash of the audio it
    /// was analysed from, so a cache can tell when the audio changed), the 16-bit frames, and
    /// the alignment's `stretches` (none without a script), so a cached line still shows where
    /// it followed its script.
    pub fn to_bytes(&self, source_hash: &[u8; 32], stretches: &[Stretch]) -> Vec<u8> {
        let mut out = Vec::with_capacity(FILE_HEADER + self.frames.len() * CHANNELS * 2);
        out.extend_from_slice(FILE_MAGIC);
        out.extend_from_slice(&FILE_VERSION.to_le_bytes());
        out.extend_from_slice(source_hash);
        out.extend_from_slice(&self.duration.to_le_bytes());
        out.extend_from_slice(&(self.frames.len() as u32).to_le_bytes());
        for frame in &self.frames {
            for v in frame {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out.extend_from_slice(&(stretches.len() as u32).to_le_bytes());
        for s in stretches {
            out.extend_from_slice(&s.start.to_le_bytes());
            out.extend_from_slice(&s.end.to_le_bytes());
            out.push(source_code(s.source));
            out.extend_from_slice(&s.speech.to_le_bytes());
        }
        out
    }

    /// Reads [`MouthCurve::to_bytes`]'s form back (and version 1 files, which hold no stretches).
    pub fn from_bytes(bytes: &[u8]) -> Result<CurveFile, CurveFileError> {
        if bytes.len() < FILE_HEADER || &bytes[..8] != FILE_MAGIC {
            return Err(CurveFileError::Invalid("no BSFMOUTH header"));
        }
        let u32_at = |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        let version = u32_at(8);
        if !(1..=FILE_VERSION).contains(&version) {
            return Err(CurveFileError::Version(version));
        }
        let mut hash = [0u8; 32];
        hash.copy_from_slice(&bytes[12..44]);
        let mut d = [0u8; 8];
        d.copy_from_slice(&bytes[44..52]);
        let duration = f64::from_le_bytes(d);
        if !(duration.is_finite() && (0.0..=MAX_CUE_SECONDS).contains(&duration)) {
            return Err(CurveFileError::Invalid("duration out of range"));
        }
        let count = u32_at(52) as usize;
        let body = &bytes[FILE_HEADER..];
        let frame_bytes = count.saturating_mul(CHANNELS * 2);
        let (frame_data, rest) = match version {
            1 if body.len() == frame_bytes => (body, &[][..]),
            2 | 3 if body.len() >= frame_bytes.saturating_add(4) => body.split_at(frame_bytes),
            _ => return Err(CurveFileError::Invalid("frame data does not match its count")),
        };
        let frames = frame_data
            .chunks_exact(CHANNELS * 2)
            .map(|c| std::array::from_fn(|k| u16::from_le_bytes([c[2 * k], c[2 * k + 1]])))
            .collect();
        let mut stretches = Vec::new();
        if version >= 2 {
            let stretch_count = u32::from_le_bytes([rest[0], rest[1], rest[2], rest[3]]) as usize;
            let data = &rest[4..];
            let size = if version == 2 { STRETCH_BYTES_V2 } else { STRETCH_BYTES };
            if data.len() != stretch_count.saturating_mul(size) {
                return Err(CurveFileError::Invalid("stretch data does not match its count"));
            }
            for s in data.chunks_exact(size) {
                let f64_at = |i: usize| f64::from_le_bytes(s[i..i + 8].try_into().expect("8 bytes"));
                let (start, end) = (f64_at(0), f64_at(8));
                let source = source_of(s[16]).ok_or(CurveFileError::Invalid("unknown stretch source"))?;
                if !(start.is_finite() && end.is_finite() && start <= end) {
                    return Err(CurveFileError::Invalid("a stretch's times are out of order"));
                }
                // version 2 kept no speech seconds: the whole stretch counts
                let speech = if version == 2 { end - start } else { f64_at(17) };
                if !(speech.is_finite() && (0.0..=end - start + 1e-6).contains(&speech)) {
                    return Err(CurveFileError::Invalid("a stretch's speech seconds are out of range"));
                }
                stretches.push(Stretch { start, end, source, speech });
            }
        }
        Ok(CurveFile { curve: MouthCurve { frames, duration }, source_hash: hash, stretches })
    }
}

impl From<&LipSyncTrack> for MouthCurve {
    fn from(track: &LipSyncTrack) -> MouthCurve {
        MouthCurve { frames: track.frames.iter().map(|f| pack(&f.shapes, f.jaw)).collect(), duration: track.duration }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::model::{ModelParams, test_signals};

    fn speechlike() -> Vec<f32> {
        let mut s = test_signals::vowel(0.6, 0.3, test_signals::AA);
        s.extend(test_signals::vowel(0.5, 0.2, test_signals::IY));
        s
    }

    #[test]
    fn reads_like_the_track_at_a_seventh_of_the_memory() {
        let model = ModelParams::builtin();
        let samples = speechlike();
        let track = LipSyncTrack::from_samples(&model, &samples);
        let curve = crate::lipsync::LipSync::new().curve(&samples).unwrap().output;
        assert_eq!(curve, MouthCurve::from(&track));
        assert_eq!(curve.len(), track.frames.len());
        assert_eq!(curve.duration(), track.duration);
        let mut worst = 0.0f32;
        for k in -5..((track.duration / 0.0037) as i64 + 5) {
            let t = k as f64 * 0.0037;
            let (a, b) = (track.weights_at(t), curve.weights_at(t));
            worst = worst.max((a.jaw - b.jaw).abs());
            for s in 0..MouthShape::COUNT {
                worst = worst.max((a.shapes[s] - b.shapes[s]).abs());
            }
        }
        assert!(worst < 1e-5, "largest difference {worst}");
        let track_bytes = track.frames.len() * std::mem::size_of::<FrameOutput>();
        assert!(curve.frame_bytes() * 6 < track_bytes, "{} vs {track_bytes}", curve.frame_bytes());
        // a NaN time reads as the start instead of panicking
        assert_eq!(curve.weights_at(f64::NAN), curve.weights_at(0.0));
        assert_eq!(track.weights_at(f64::NAN), track.weights_at(0.0));
        assert_eq!(MouthCurve::default().weights_at(1.0), MouthWeights::default());
    }

    #[test]
    fn cues_play_as_full_shapes_and_long_claims_are_refused() {
        let cues = CueTrack::from_tsv("0.00\tX\n0.50\tD\n0.80\tA\n1.00\tX\n").unwrap();
        let curve = MouthCurve::from_cues(&cues).unwrap();
        assert_eq!(curve.len(), 100);
        for (t, shape) in [(0.2, MouthShape::X), (0.6, MouthShape::D), (0.9, MouthShape::A)] {
            let w = curve.weights_at(t);
            assert_eq!(w.shapes[shape.index()], 1.0, "{shape:?} at {t}");
            assert_eq!(w.shapes.iter().sum::<f32>(), 1.0);
            assert!((w.jaw - crate::lipsync::phones::shape_openness(shape)).abs() < 1e-4);
        }
        // the same shapes a cue reader sees, at every frame centre
        for i in 0..100 {
            let t = (i as f64 + 0.5) * 0.01;
            assert_eq!(curve.weights_at(t).shapes[cues.shape_at(t).index()], 1.0, "at {t}");
        }
        let long = CueTrack::from_tsv("0.00\tX\n1000000000.00\tX\n").unwrap();
        assert!(matches!(MouthCurve::from_cues(&long), Err(CueError::TooLong(_))));
    }

    #[test]
    fn curve_files_round_trip_and_reject_damage() {
        let curve = crate::lipsync::LipSync::new().curve(speechlike()).unwrap().output;
        let hash = [7u8; 32];
        let stretches = [
            Stretch { start: 0.0, end: 0.4, source: StretchSource::Script, speech: 0.3 },
            Stretch { start: 0.4, end: 1.1, source: StretchSource::Fallback(FallbackReason::NonSpeech), speech: 0.0 },
        ];
        let with_stretches = curve.to_bytes(&hash, &stretches);
        let read = MouthCurve::from_bytes(&with_stretches).unwrap();
        assert_eq!(read, CurveFile { curve: curve.clone(), source_hash: hash, stretches: stretches.to_vec() });
        for reason in FallbackReason::ALL {
            let one = [Stretch { start: 0.0, end: 1.0, source: StretchSource::Fallback(reason), speech: 0.5 }];
            assert_eq!(MouthCurve::from_bytes(&curve.to_bytes(&hash, &one)).unwrap().stretches, one);
        }
        let mut unknown = with_stretches.clone();
        let source_byte = unknown.len() - 9;
        unknown[source_byte] = 200;
        assert_eq!(MouthCurve::from_bytes(&unknown).unwrap_err(), CurveFileError::Invalid("unknown stretch source"));
        let bytes = curve.to_bytes(&hash, &[]);
        assert_eq!(MouthCurve::from_bytes(&bytes).unwrap(), CurveFile { curve: curve.clone(), source_hash: hash, stretches: vec![] });
        // version 1 (no stretch section) still reads
        let mut version1 = bytes[..bytes.len() - 4].to_vec();
        version1[8..12].copy_from_slice(&1u32.to_le_bytes());
        assert_eq!(MouthCurve::from_bytes(&version1).unwrap().curve, curve);
        assert!(matches!(MouthCurve::from_bytes(&bytes[..bytes.len() - 1]), Err(CurveFileError::Invalid(_))));
        assert!(matches!(MouthCurve::from_bytes(b"BSFMOUTH"), Err(CurveFileError::Invalid(_))));
        let mut newer = bytes.clone();
        newer[8] = 9;
        assert_eq!(MouthCurve::from_bytes(&newer).unwrap_err(), CurveFileError::Version(9));
        let mut huge = bytes;
        huge[52..56].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(MouthCurve::from_bytes(&huge).is_err());
    }

    #[test]
    fn a_wav_stream_gives_the_same_curve() {
        let samples = speechlike();
        let mut bytes = std::io::Cursor::new(Vec::new());
        {
            let spec = hound::WavSpec { channels: 1, sample_rate: 16_000, bits_per_sample: 32, sample_format: hound::SampleFormat::Float };
            let mut writer = hound::WavWriter::new(&mut bytes, spec).unwrap();
            for s in &samples {
                writer.write_sample(*s).unwrap();
            }
            writer.finalize().unwrap();
        }
        let line = crate::lipsync::LipSync::new();
        let from_wav = line.curve(bytes.into_inner()).unwrap().output;
        assert_eq!(from_wav, line.curve(&samples).unwrap().output);
        assert!(line.curve(b"not a wav".to_vec()).is_err());
    }
}
