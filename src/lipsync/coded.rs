//! Compressed voice lines: which format a file is (read from its first bytes, never from its
//! name), and Ogg Vorbis, FLAC and MP3 decoded with `symphonia`, packet by packet, into the
//! interleaved float samples [`super::audio::MonoStream`] mixes down and resamples. WAV stays on
//! `hound` (`audio.rs`), whose output the shipped lip-sync scores were measured on.
//!
//! Memory is bounded like the WAV path: at most one decoded packet beyond the chunk being handed
//! out is held. Every decoder error is an [`AudioError`]; a panic inside the decoder (a bug the
//! crate cannot fix, but a file should not crash a build pipeline with) is caught and reported as
//! [`AudioError::Corrupt`], after which the stream stops.

use std::fmt;

use symphonia::core::codecs::audio::well_known::{CODEC_ID_FLAC, CODEC_ID_MP3, CODEC_ID_VORBIS};
use symphonia::core::codecs::audio::{AudioDecoder, AudioDecoderOptions};
use symphonia::core::errors::Error as SymphoniaError;
use symphonia::core::formats::probe::Hint;
use symphonia::core::formats::{FormatOptions, FormatReader, TrackType};
use symphonia::core::io::{MediaSource, MediaSourceStream};
use symphonia::core::meta::MetadataOptions;

use super::samples::clean_sample;

/// What can go wrong when reading audio.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AudioError {
    /// The bytes are not a RIFF/WAVE file (or its header is malformed), on a WAV-only entry point.
    #[error(
        "not a WAV file ({detail}); supply a RIFF/WAVE file (PCM or 32-bit float), or read Ogg Vorbis, FLAC \
         and MP3 by giving `LipSync` the file, its bytes or a reader (`SpeechSource`) instead of a WAV-only `MonoStream::new`"
    )]
    NotWav {
        /// hound's description of what was wrong.
        detail: String,
    },
    /// The file ends before the length its header declares.
    #[error("truncated WAV: the data chunk ends after {frames_read} of {frames_declared} frames; re-export or re-download the file")]
    Truncated {
        /// Frames decoded before the data ran out.
        frames_read: u64,
        /// Frames the header announced.
        frames_declared: u64,
    },
    /// The file holds no samples at all.
    #[error("the audio file holds no audio (zero frames); record or export some speech")]
    Empty,
    /// The bytes are none of the formats this crate reads.
    #[error("not a supported audio file ({detail}); supported formats: {}", SUPPORTED_FORMATS)]
    UnknownFormat {
        /// What the first bytes look like.
        detail: String,
    },
    /// A recognised format or codec this crate does not decode (Opus, AAC, AIFF, ...).
    #[error(
        "unsupported audio format: {detail}; supported formats: {}; convert it first, e.g. \
         `sox IN OUT.wav` or `ffmpeg -i IN OUT.flac`",
        SUPPORTED_FORMATS
    )]
    UnsupportedFormat {
        /// Which format or codec was found.
        detail: String,
    },
    /// A compressed file (Ogg Vorbis, FLAC, MP3) whose data does not decode.
    #[error("damaged {format} file: {detail}; re-export or re-download it")]
    Corrupt {
        /// The file's format.
        format: AudioFormat,
        /// What the decoder found wrong.
        detail: String,
    },
    /// A compressed file that ends early: in the middle of a packet, or before the length its
    /// container declares.
    #[error(
        "truncated {format} file: the audio ends after {frames_read} frames{}; re-export or re-download the file",
        frames_declared.map_or(String::new(), |n| format!(" of the {n} its header declares"))
    )]
    StreamTruncated {
        /// The file's format.
        format: AudioFormat,
        /// Frames decoded before the data ran out.
        frames_read: u64,
        /// Frames the container declared, when it does.
        frames_declared: Option<u64>,
    },
    /// A valid WAV in an encoding this reader does not decode.
    #[error("unsupported WAV encoding: {detail}; convert to PCM 8/16/24/32-bit integer or 32-bit float")]
    Unsupported {
        /// Which encoding was found.
        detail: String,
    },
    /// A sample rate or channel count the resampler cannot handle (e.g. 0 Hz).
    #[error("invalid audio format: {detail}")]
    InvalidFormat {
        /// What was invalid.
        detail: String,
    },
    /// Opening or reading the file failed.
    #[error("reading audio failed: {0}")]
    Io(#[from] std::io::Error),
}

/// The formats the any-format entry points read, for error messages and `--help`.
pub const SUPPORTED_FORMATS: &str = "WAV (PCM 8/16/24/32-bit integer or 32-bit float), Ogg Vorbis, FLAC, MP3 (MPEG-1/2 layer III)";

/// Bytes [`detect_format`] needs at most (fewer is fine for short inputs).
pub const SNIFF_BYTES: usize = 64;

/// An audio format this crate decodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AudioFormat {
    /// RIFF/WAVE, PCM or float (decoded by `hound`).
    Wav,
    /// Vorbis in an Ogg container.
    OggVorbis,
    /// Native FLAC.
    Flac,
    /// MPEG audio layer III.
    Mp3,
}

impl AudioFormat {
    /// Every format, in the order they are documented.
    pub const ALL: [AudioFormat; 4] = [AudioFormat::Wav, AudioFormat::OggVorbis, AudioFormat::Flac, AudioFormat::Mp3];

    /// The format's usual name.
    pub fn name(self) -> &'static str {
        match self {
            AudioFormat::Wav => "WAV",
            AudioFormat::OggVorbis => "Ogg Vorbis",
            AudioFormat::Flac => "FLAC",
            AudioFormat::Mp3 => "MP3",
        }
    }

    /// File extensions the format is usually saved with (lower case, no dot). Only folder scans
    /// use them, to pick candidate files; decoding goes by content.
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            AudioFormat::Wav => &["wav", "wave"],
            AudioFormat::OggVorbis => &["ogg", "oga"],
            AudioFormat::Flac => &["flac"],
            AudioFormat::Mp3 => &["mp3"],
        }
    }

    /// Whether `extension` (any case, no dot) is one of any format's usual extensions.
    pub fn is_audio_extension(extension: &str) -> bool {
        let lower = extension.to_ascii_lowercase();
        AudioFormat::ALL.iter().any(|f| f.extensions().contains(&lower.as_str()))
    }
}

impl fmt::Display for AudioFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The format of a file from its first bytes (up to [`SNIFF_BYTES`]). Recognised formats this
/// crate does not decode (Opus, AAC, AIFF, ...) are [`AudioError::UnsupportedFormat`] naming
/// them; anything else is [`AudioError::UnknownFormat`].
pub fn detect_format(head: &[u8]) -> Result<AudioFormat, AudioError> {
    let unsupported = |what: &str| Err(AudioError::UnsupportedFormat { detail: what.to_string() });
    let at = |range: std::ops::Range<usize>| head.get(range).unwrap_or(&[]);
    if head.is_empty() {
        return Err(AudioError::UnknownFormat { detail: "the file is empty".into() });
    }
    if at(0..4) == b"RIFF" && at(8..12) == b"WAVE" {
        return Ok(AudioFormat::Wav);
    }
    if (at(0..4) == b"RIFX" || at(0..4) == b"RF64") && at(8..12) == b"WAVE" {
        return unsupported("a big-endian (RIFX) or RF64 WAV");
    }
    if at(0..4) == b"fLaC" {
        return Ok(AudioFormat::Flac);
    }
    if at(0..4) == b"OggS" {
        // The first page holds the codec's identification packet, right after the segment table.
        let packet = head.get(26).map(|&segments| 27 + segments as usize);
        let first = packet.map(|p| at(p..p + 8)).unwrap_or(&[]);
        return match first {
            [] => Ok(AudioFormat::OggVorbis), // too short to tell: let the Vorbis reader judge
            f if f.starts_with(b"\x01vorbis") => Ok(AudioFormat::OggVorbis),
            f if f.starts_with(b"OpusHead") => unsupported("Ogg Opus"),
            f if f.starts_with(b"\x7fFLAC") => unsupported("FLAC inside Ogg (save it as native .flac)"),
            f if f.starts_with(b"Speex") => unsupported("Ogg Speex"),
            _ => unsupported("an Ogg stream of a codec other than Vorbis"),
        };
    }
    if at(0..3) == b"ID3" {
        // An ID3v2 tag comes before MP3 frames (and, rarely, before FLAC: the reader then tells).
        return Ok(AudioFormat::Mp3);
    }
    if let [0xFF, b1, ..] = head {
        let sync = b1 & 0xE0 == 0xE0;
        let version = (b1 >> 3) & 3; // 01 is reserved
        let layer = (b1 >> 1) & 3;
        if sync && version != 1 {
            return match layer {
                1 => Ok(AudioFormat::Mp3),
                2 | 3 => unsupported("MPEG audio layer I or II (MP1/MP2)"),
                _ => unsupported("AAC in ADTS frames"),
            };
        }
    }
    if at(0..4) == b"FORM" && matches!(at(8..12), b"AIFF" | b"AIFC") {
        return unsupported("AIFF");
    }
    if at(4..8) == b"ftyp" {
        return unsupported("MP4 / M4A (AAC or ALAC)");
    }
    if at(0..4) == b"\x1a\x45\xdf\xa3" {
        return unsupported("Matroska / WebM");
    }
    if at(0..4) == b"caff" {
        return unsupported("Core Audio (CAF)");
    }
    let shown: String = head.iter().take(8).map(|b| format!("{b:02x}")).collect::<Vec<_>>().join(" ");
    Err(AudioError::UnknownFormat { detail: format!("it starts with the bytes {shown}") })
}

/// A compressed stream under decoding: symphonia's container reader and codec, the decoded
/// samples not yet handed out, and what the container declared.
pub(crate) struct CodedSource {
    format: AudioFormat,
    reader: Box<dyn FormatReader>,
    decoder: Box<dyn AudioDecoder>,
    track_id: u32,
    sample_rate: u32,
    channels: usize,
    declared_frames: Option<u64>,
    bits_per_sample: u16,
    /// Interleaved decoded samples; `decoded[start..]` are not handed out yet.
    decoded: Vec<f32>,
    start: usize,
    /// Scratch for the sample-format conversion of one packet.
    scratch: Vec<f32>,
    frames_decoded: u64,
    ended: bool,
}

/// The text of a caught panic.
fn panic_text(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "no detail".into())
}

/// Runs decoder code, turning a panic into [`AudioError::Corrupt`].
fn guarded<T>(format: AudioFormat, run: impl FnOnce() -> Result<T, AudioError>) -> Result<T, AudioError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)).unwrap_or_else(|panic| {
        Err(AudioError::Corrupt { format, detail: format!("the decoder stopped on malformed data ({})", panic_text(&*panic)) })
    })
}

impl CodedSource {
    /// Reads the container's headers and makes the codec's decoder. `format` is what
    /// [`detect_format`] found; the codec found by the container reader has the last word.
    pub(crate) fn open(format: AudioFormat, source: Box<dyn MediaSource>) -> Result<CodedSource, AudioError> {
        guarded(format, || CodedSource::open_unguarded(format, source))
    }

    fn open_unguarded(format: AudioFormat, source: Box<dyn MediaSource>) -> Result<CodedSource, AudioError> {
        let stream = MediaSourceStream::new(source, Default::default());
        let mut hint = Hint::new();
        hint.with_extension(format.extensions()[0]);
        let reader = symphonia::default::get_probe()
            .probe(&hint, stream, FormatOptions::default(), MetadataOptions::default())
            .map_err(|e| match e {
                // The first bytes said which format this is, so a reader that refuses it means
                // broken headers (or a file cut inside them), not an unknown format.
                SymphoniaError::Unsupported(what) => {
                    AudioError::Corrupt { format, detail: format!("its headers do not parse ({what})") }
                }
                other => map_error(format, 0, None, other),
            })?;
        let track = reader
            .default_track(TrackType::Audio)
            .ok_or_else(|| AudioError::Corrupt { format, detail: "the container holds no audio track".into() })?;
        let params = track
            .codec_params
            .as_ref()
            .and_then(|p| p.audio())
            .ok_or_else(|| AudioError::Corrupt { format, detail: "the audio track has no codec parameters".into() })?
            .clone();
        let format = match params.codec {
            c if c == CODEC_ID_VORBIS => AudioFormat::OggVorbis,
            c if c == CODEC_ID_FLAC => AudioFormat::Flac,
            c if c == CODEC_ID_MP3 => AudioFormat::Mp3,
            other => {
                return Err(AudioError::UnsupportedFormat { detail: format!("a {format} container holding codec {other:?}") });
            }
        };
        let (track_id, declared_frames) = (track.id, track.num_frames);
        let sample_rate = params.sample_rate.filter(|&r| r > 0).ok_or_else(|| AudioError::InvalidFormat {
            detail: format!("the {format} stream declares no sample rate"),
        })?;
        let channels = params.channels.as_ref().map_or(0, |c| c.count());
        if channels == 0 {
            return Err(AudioError::InvalidFormat { detail: format!("the {format} stream declares no channels") });
        }
        let decoder = symphonia::default::get_codecs()
            .make_audio_decoder(&params, &AudioDecoderOptions::default())
            .map_err(|e| map_error(format, 0, None, e))?;
        Ok(CodedSource {
            format,
            reader,
            decoder,
            track_id,
            sample_rate,
            channels,
            declared_frames: declared_frames.filter(|&n| n > 0),
            bits_per_sample: params.bits_per_sample.unwrap_or(0).min(u16::MAX as u32) as u16,
            decoded: Vec::new(),
            start: 0,
            scratch: Vec::new(),
            frames_decoded: 0,
            ended: false,
        })
    }

    /// The codec found in the file.
    pub(crate) fn format(&self) -> AudioFormat {
        self.format
    }

    /// Samples per second per channel.
    pub(crate) fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Interleaved channels.
    pub(crate) fn channels(&self) -> usize {
        self.channels
    }

    /// The codec's nominal bit depth (FLAC), 0 for codecs without one.
    pub(crate) fn bits_per_sample(&self) -> u16 {
        self.bits_per_sample
    }

    /// Frames the container declares, when it does.
    pub(crate) fn declared_frames(&self) -> Option<u64> {
        self.declared_frames
    }

    /// Frames decoded so far (all of them once the stream has ended).
    pub(crate) fn frames_decoded(&self) -> u64 {
        self.frames_decoded
    }

    /// Appends up to `frames` whole frames of interleaved samples to `out` (cleaned with
    /// [`clean_sample`]); fewer only at the end of the stream, none after it.
    pub(crate) fn read_frames(&mut self, frames: usize, out: &mut Vec<f32>, non_finite: &mut u64) -> Result<(), AudioError> {
        let want = frames * self.channels;
        let mut taken = 0;
        while taken < want {
            if self.start == self.decoded.len() {
                if self.ended {
                    break;
                }
                self.decoded.clear();
                self.start = 0;
                let format = self.format;
                guarded(format, || self.decode_next_packet(non_finite))?;
                continue;
            }
            let n = (want - taken).min(self.decoded.len() - self.start);
            out.extend_from_slice(&self.decoded[self.start..self.start + n]);
            self.start += n;
            taken += n;
        }
        Ok(())
    }

    /// Decodes the next packet of the track into `decoded`, or marks the end (checking the
    /// declared length).
    fn decode_next_packet(&mut self, non_finite: &mut u64) -> Result<(), AudioError> {
        loop {
            let packet = match self.reader.next_packet() {
                Ok(Some(packet)) => packet,
                Ok(None) => return self.end(),
                Err(e) => return Err(map_error(self.format, self.frames_decoded, self.declared_frames, e)),
            };
            if packet.track_id != self.track_id {
                continue;
            }
            let buffer = self
                .decoder
                .decode(&packet)
                .map_err(|e| map_error(self.format, self.frames_decoded, self.declared_frames, e))?;
            if buffer.spec().channels().count() != self.channels || buffer.spec().rate() != self.sample_rate {
                return Err(AudioError::Corrupt {
                    format: self.format,
                    detail: format!(
                        "the stream changes from {} Hz, {} channels to {} Hz, {} channels after {} frames",
                        self.sample_rate,
                        self.channels,
                        buffer.spec().rate(),
                        buffer.spec().channels().count(),
                        self.frames_decoded
                    ),
                });
            }
            buffer.copy_to_vec_interleaved::<f32>(&mut self.scratch);
            self.frames_decoded += (self.scratch.len() / self.channels) as u64;
            self.decoded.extend(self.scratch.iter().map(|&v| clean_sample(v, non_finite)));
            if !self.decoded.is_empty() {
                return Ok(());
            }
        }
    }

    fn end(&mut self) -> Result<(), AudioError> {
        self.ended = true;
        if self.frames_decoded == 0 {
            return Err(AudioError::Empty);
        }
        match self.declared_frames {
            Some(declared) if self.frames_decoded < declared => Err(AudioError::StreamTruncated {
                format: self.format,
                frames_read: self.frames_decoded,
                frames_declared: Some(declared),
            }),
            _ => Ok(()),
        }
    }
}

/// A symphonia error as an [`AudioError`] of `format`, `frames` into the stream.
fn map_error(format: AudioFormat, frames: u64, declared: Option<u64>, error: SymphoniaError) -> AudioError {
    match error {
        SymphoniaError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            AudioError::StreamTruncated { format, frames_read: frames, frames_declared: declared }
        }
        SymphoniaError::IoError(e) => AudioError::Io(e),
        SymphoniaError::DecodeError(what) => AudioError::Corrupt { format, detail: format!("{what} (after {frames} frames)") },
        SymphoniaError::LimitError(what) => AudioError::Corrupt { format, detail: format!("a limit was exceeded: {what}") },
        SymphoniaError::SeekError(kind) => AudioError::Corrupt { format, detail: format!("seek failed: {kind:?}") },
        SymphoniaError::Unsupported(what) => AudioError::UnsupportedFormat { detail: format!("{format} using {what}") },
        SymphoniaError::ResetRequired => AudioError::UnsupportedFormat {
            detail: format!("a chained {format} stream (several streams one after another); re-encode it as one stream"),
        },
        other => AudioError::Corrupt { format, detail: other.to_string() },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_are_detected_by_content() {
        let mut riff = b"RIFF\x24\0\0\0WAVEfmt ".to_vec();
        riff.resize(44, 0);
        assert_eq!(detect_format(&riff).unwrap(), AudioFormat::Wav);
        assert_eq!(detect_format(b"fLaC\0\0\0\x22").unwrap(), AudioFormat::Flac);
        assert_eq!(detect_format(b"ID3\x04\0\0\0\0\0\x10").unwrap(), AudioFormat::Mp3);
        assert_eq!(detect_format(&[0xFF, 0xFB, 0x90, 0x64]).unwrap(), AudioFormat::Mp3);
        let mut ogg = b"OggS\0\x02".to_vec();
        ogg.resize(26, 0);
        ogg.push(1); // one segment
        ogg.push(30);
        ogg.extend_from_slice(b"\x01vorbis\0\0\0\0");
        assert_eq!(detect_format(&ogg).unwrap(), AudioFormat::OggVorbis);
        let opus: Vec<u8> = ogg[..28].iter().copied().chain(*b"OpusHead").collect();
        let err = detect_format(&opus).unwrap_err();
        assert!(matches!(err, AudioError::UnsupportedFormat { .. }) && err.to_string().contains("Opus"), "{err}");
        assert!(err.to_string().contains("Ogg Vorbis, FLAC, MP3"), "the message lists what is supported: {err}");
        for (bytes, what) in [(&b"\xFF\xF1\x50\x80"[..], "AAC"), (b"\xFF\xFD\x90\x00", "layer I or II"), (b"FORM\0\0\0\0AIFF", "AIFF")] {
            let err = detect_format(bytes).unwrap_err();
            assert!(err.to_string().contains(what), "{what}: {err}");
        }
        for junk in [&b"hello, plainly not audio"[..], b"\0\0\0\0"] {
            let err = detect_format(junk).unwrap_err();
            assert!(matches!(err, AudioError::UnknownFormat { .. }), "{err}");
            assert!(err.to_string().contains("WAV") && err.to_string().contains("MP3"), "{err}");
        }
        assert!(matches!(detect_format(b""), Err(AudioError::UnknownFormat { .. })));
    }

    #[test]
    fn extensions_pick_candidates_case_blind() {
        assert!(AudioFormat::is_audio_extension("WAV"));
        assert!(AudioFormat::is_audio_extension("flac"));
        assert!(AudioFormat::is_audio_extension("Mp3"));
        assert!(!AudioFormat::is_audio_extension("txt"));
    }
}
