//! Reading speech audio: WAV decoding with `hound` (PCM 8/16/24/32-bit integer and 32-bit
//! float, any channel count mixed down to mono), Ogg Vorbis, FLAC and MP3 through
//! [`super::coded`] (`symphonia`), and resampling with `rubato` to the analysis rate
//! [`INTERNAL_RATE`], streamed chunk by chunk so a file of any length is read in bounded memory.
//!
//! Which decoder reads a file is decided by its first bytes ([`detect_format`]), never by its
//! name. Entry points that take a path ([`MonoStream::open`], [`read_wav_16k`], and
//! [`super::LipSync`] given a file) read every format; entry points that take any `R: Read`
//! ([`MonoStream::new`], [`decode_mono_16k`]) read WAV only, and [`MonoStream::any_format`]
//! (behind [`super::LipSync`] given bytes or a reader) reads every format from a
//! `Read + Send + Sync + 'static` reader, which the compressed-format decoder needs. WAV goes through the same code on every
//! entry point, so its results are identical whichever is used.
//!
//! Non-finite samples (NaN, +-inf, only possible in float files) are replaced by silence (0.0)
//! and counted in [`MonoStream::non_finite_samples`]; they never reach the analysis. Float
//! samples beyond +-[`SAMPLE_LIMIT`](super::samples::SAMPLE_LIMIT) (36 dB over full scale: a broken file, not a recording) are
//! clipped to it, because sums of such values overflow `f32` inside the resampler's and the
//! features' FFTs (a fuzzer found a file that made `rubato` panic that way).

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use audioadapter_buffers::direct::InterleavedSlice;
use rubato::{Fft, FixedSync, Indexing, Resampler};

use super::coded::{AudioError, AudioFormat, CodedSource, SNIFF_BYTES, detect_format};
use super::samples::clean_sample;

/// Sample rate of everything after decoding: 16 kHz keeps all the speech formants (up to 8 kHz)
/// at the lowest cost.
pub const INTERNAL_RATE: u32 = 16_000;

/// Input frames per resampler call: small, so live input is not held back long. The same
/// value offline keeps offline and live output identical.
pub const RESAMPLER_CHUNK: usize = 256;

/// Mono samples per chunk handed out by [`MonoStream::read_chunk`] (before resampling).
pub const CHUNK_FRAMES: usize = 4096;


/// The encoding of an audio file, as found in its header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AudioInfo {
    /// The file's format.
    pub format: AudioFormat,
    /// Samples per second per channel.
    pub sample_rate: u32,
    /// Interleaved channels.
    pub channels: u16,
    /// Bits per sample (WAV, FLAC); 0 for codecs without a bit depth (Vorbis, MP3).
    pub bits_per_sample: u16,
    /// `true` for IEEE float WAV samples, `false` otherwise.
    pub float: bool,
    /// Frames (samples per channel) the header declares; 0 when a compressed file declares none
    /// (the length is then known once the stream is read: [`MonoStream::duration_seconds`]).
    pub frames: u64,
}

/// The name [`AudioInfo`] had when only WAV was read.
pub type WavInfo = AudioInfo;

impl AudioInfo {
    /// Length of the audio in seconds.
    pub fn duration_seconds(&self) -> f64 {
        self.frames as f64 / self.sample_rate as f64
    }
}

/// hound reports running out of bytes as an `Other` I/O error with this text.
fn is_end_of_data(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::UnexpectedEof || e.to_string().contains("Failed to read enough bytes")
}

fn map_hound(error: hound::Error) -> AudioError {
    match error {
        hound::Error::IoError(e) if is_end_of_data(&e) => AudioError::NotWav { detail: "the header ends early".into() },
        hound::Error::IoError(e) => AudioError::Io(e),
        // a well-formed header whose sample width hound cannot decode (e.g. 64-bit float)
        hound::Error::FormatError(detail) if detail.starts_with("bits per sample is not") => {
            AudioError::Unsupported { detail: detail.into() }
        }
        hound::Error::FormatError(detail) => AudioError::NotWav { detail: detail.into() },
        hound::Error::Unsupported => AudioError::Unsupported {
            detail: "compressed or unknown format tag (e.g. A-law, mu-law, ADPCM)".into(),
        },
        hound::Error::TooWide => AudioError::Unsupported { detail: "samples wider than 32 bits".into() },
        hound::Error::InvalidSampleFormat => {
            AudioError::Unsupported { detail: "sample format does not match the bit depth".into() }
        }
        hound::Error::UnfinishedSample => AudioError::NotWav { detail: "unfinished sample".into() },
    }
}

/// Streaming resampler from any rate to another, mono, built on `rubato`'s FFT resampler.
/// Output is aligned with the input (the resampler's start-up delay is trimmed) and, after
/// [`StreamResampler::finish`], has exactly `ceil(input_len * ratio)` samples.
pub struct StreamResampler {
    inner: Option<Fft<f32>>,
    pending: Vec<f32>,
    out_buffer: Vec<f32>,
    delay_left: usize,
    consumed: u64,
    produced: u64,
    ratio: f64,
}

impl StreamResampler {
    /// A resampler from `from` Hz to `to` Hz (pass-through when they are equal).
    pub fn new(from: u32, to: u32) -> Result<StreamResampler, AudioError> {
        if from == 0 || to == 0 {
            return Err(AudioError::InvalidFormat { detail: format!("sample rate {from} Hz -> {to} Hz") });
        }
        let inner = if from == to {
            None
        } else {
            Some(
                Fft::<f32>::new(from as usize, to as usize, RESAMPLER_CHUNK, 1, FixedSync::Input)
                    .map_err(|e| AudioError::InvalidFormat { detail: e.to_string() })?,
            )
        };
        let (out_max, delay) = inner.as_ref().map_or((0, 0), |r| (r.output_frames_max(), r.output_delay()));
        Ok(StreamResampler {
            inner,
            pending: Vec::with_capacity(2048),
            out_buffer: vec![0.0; out_max],
            delay_left: delay,
            consumed: 0,
            produced: 0,
            ratio: to as f64 / from as f64,
        })
    }

    fn run_chunk(&mut self, valid: usize, out: &mut Vec<f32>) {
        let Some(resampler) = self.inner.as_mut() else { return };
        let need = resampler.input_frames_next();
        self.pending.resize(need.max(self.pending.len()), 0.0);
        let input = InterleavedSlice::new(&self.pending[..], 1, self.pending.len()).expect("mono slice");
        let out_len = self.out_buffer.len();
        let mut output = InterleavedSlice::new_mut(&mut self.out_buffer[..], 1, out_len).expect("mono slice");
        let indexing = Indexing::new().partial_len(valid);
        // Fft::process_into_buffer only fails on undersized buffers, which the sizes above rule out.
        let (_, written) = resampler
            .process_into_buffer(&input, &mut output, Some(&indexing))
            .unwrap_or((0, 0));
        let skip = self.delay_left.min(written);
        self.delay_left -= skip;
        out.extend_from_slice(&self.out_buffer[skip..written]);
        self.produced += (written - skip) as u64;
        self.pending.drain(..need.min(self.pending.len()));
    }

    /// Input frames that may sit in the resampler before their output appears: one input chunk
    /// plus the filter delay (converted to input frames). Zero when no resampling is needed.
    pub fn latency_frames(&self) -> usize {
        self.inner.as_ref().map_or(0, |r| {
            r.input_frames_next() + (r.output_delay() as f64 / self.ratio).ceil() as usize
        })
    }

    /// Forgets all input, as if just made (the filter and buffers are kept).
    pub fn reset(&mut self) {
        self.pending.clear();
        self.consumed = 0;
        self.produced = 0;
        self.delay_left = 0;
        if let Some(resampler) = self.inner.as_mut() {
            resampler.reset();
            self.delay_left = resampler.output_delay();
        }
    }

    /// Feeds input samples; appends whatever output is ready to `out`.
    pub fn push(&mut self, input: &[f32], out: &mut Vec<f32>) {
        self.consumed += input.len() as u64;
        let Some(resampler) = self.inner.as_ref() else {
            out.extend_from_slice(input);
            self.produced += input.len() as u64;
            return;
        };
        let need = resampler.input_frames_next();
        let mut rest = input;
        while !rest.is_empty() {
            let take = (need - self.pending.len()).min(rest.len());
            self.pending.extend_from_slice(&rest[..take]);
            rest = &rest[take..];
            if self.pending.len() == need {
                self.run_chunk(need, out);
            }
        }
    }

    /// Flushes the tail: appends the remaining output so the total equals the input length
    /// times the rate ratio (rounded up). The resampler must not be used afterwards.
    pub fn finish(&mut self, out: &mut Vec<f32>) {
        if self.inner.is_none() {
            return;
        }
        let expected = (self.consumed as f64 * self.ratio).ceil() as u64;
        // The first flush chunk still carries the last real samples, later ones are silence.
        let mut valid = self.pending.len();
        let mut guard = 0;
        while self.produced < expected && guard < 64 {
            self.run_chunk(valid, out);
            valid = 0;
            guard += 1;
        }
        let excess = self.produced.saturating_sub(expected) as usize;
        out.truncate(out.len().saturating_sub(excess));
        self.produced = self.produced.min(expected);
    }
}

/// Passes reads through and keeps a copy of the first bytes (the header hound parses), so the
/// data chunk's byte length can be checked against the sample layout.
struct HeaderRecorder<R> {
    inner: R,
    head: std::sync::Arc<std::sync::Mutex<Vec<u8>>>,
    recording: bool,
}

const HEADER_LIMIT: usize = 1 << 16;

impl<R: Read> Read for HeaderRecorder<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if self.recording {
            let mut head = self.head.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
            let keep = n.min(HEADER_LIMIT - head.len());
            head.extend_from_slice(&buf[..keep]);
            self.recording = head.len() < HEADER_LIMIT;
        }
        Ok(n)
    }
}

/// Where samples come from once the header is parsed.
enum SampleSource<R: Read> {
    /// Ogg Vorbis, FLAC or MP3 through symphonia (boxed: it is large, and holds its own reader).
    Coded(Box<CodedSource>),
    /// hound's per-sample reader (any layout hound accepts).
    Hound(hound::WavReader<HeaderRecorder<R>>),
    /// Packed little-endian samples read in bulk: the common layout where each sample takes
    /// exactly `bits / 8` bytes (checked against the data chunk's length), decoded by
    /// [`decode_packed`] with hound's conventions (8-bit unsigned, wider signed, f32).
    Packed { reader: R, bytes: Vec<u8> },
}


/// Decodes packed little-endian samples: 8-bit unsigned, 16/24/32-bit signed, 32-bit float.
fn decode_packed(bytes: &[u8], bits: u16, float: bool, out: &mut Vec<f32>, non_finite: &mut u64) {
    match (float, bits) {
        (true, _) => out.extend(bytes.chunks_exact(4).map(|b| clean_sample(f32::from_le_bytes([b[0], b[1], b[2], b[3]]), non_finite))),
        (false, 8) => out.extend(bytes.iter().map(|&b| (b as f32 - 128.0) / 128.0)),
        (false, 16) => out.extend(bytes.chunks_exact(2).map(|b| i16::from_le_bytes([b[0], b[1]]) as f32 / 32768.0)),
        (false, 24) => out.extend(
            bytes.chunks_exact(3).map(|b| (i32::from_le_bytes([0, b[0], b[1], b[2]]) >> 8) as f32 / 8_388_608.0),
        ),
        (false, _) => out.extend(
            bytes.chunks_exact(4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32 / 2_147_483_648.0),
        ),
    }
}

/// Reads until `buf` is full or the input ends; returns the bytes read.
fn read_full<R: Read>(reader: &mut R, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match reader.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

/// A reader whose first bytes were read to detect its format, put back in front of the rest.
pub type Sniffed<R> = std::io::Chain<std::io::Cursor<Vec<u8>>, R>;

/// An audio file read as mono chunks at [`INTERNAL_RATE`], in bounded memory.
pub struct MonoStream<R: Read> {
    source: SampleSource<R>,
    info: AudioInfo,
    frames_read: u64,
    interleaved: Vec<f32>,
    mono: Vec<f32>,
    resampler: StreamResampler,
    non_finite: u64,
    finished: bool,
}

impl MonoStream<BufReader<File>> {
    /// Opens an audio file on disk in any supported format ([`SUPPORTED_FORMATS`](super::coded::SUPPORTED_FORMATS)), chosen by
    /// its content. A WAV is read exactly as [`MonoStream::new`] reads it.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, AudioError> {
        let mut reader = BufReader::new(File::open(path)?);
        // Peeking in the buffer consumes nothing: the chosen decoder reads from the first byte.
        let format = detect_format(reader.fill_buf()?)?;
        if format == AudioFormat::Wav {
            return MonoStream::new(reader);
        }
        // A seekable file lets the container reader find the declared length (Ogg's last page);
        // seeking back also drops what the peek buffered, so the decoder starts at byte 0.
        if reader.seek(SeekFrom::Start(0)).is_ok() {
            return MonoStream::coded(format, Box::new(reader.into_inner()));
        }
        // A pipe: the failed seek left the peeked bytes in the buffer, read from there.
        MonoStream::coded(format, Box::new(symphonia::core::io::ReadOnlySource::new(reader)))
    }
}

impl<R: Read + Send + Sync + 'static> MonoStream<Sniffed<R>> {
    /// Reads audio in any supported format ([`SUPPORTED_FORMATS`](super::coded::SUPPORTED_FORMATS)) from `reader`, chosen by its
    /// first bytes. A WAV is read exactly as [`MonoStream::new`] reads it; the compressed
    /// formats' decoder needs a reader it can own and send, hence the bounds.
    pub fn any_format(mut reader: R) -> Result<Self, AudioError> {
        let mut head = vec![0; SNIFF_BYTES];
        let got = read_full(&mut reader, &mut head)?;
        head.truncate(got);
        let format = detect_format(&head)?;
        let sniffed = std::io::Cursor::new(head).chain(reader);
        if format == AudioFormat::Wav {
            return MonoStream::new(sniffed);
        }
        MonoStream::coded(format, Box::new(symphonia::core::io::ReadOnlySource::new(sniffed)))
    }
}

impl<R: Read> MonoStream<R> {
    /// A stream of a compressed format (the reader type `R` is then unused).
    fn coded(format: AudioFormat, source: Box<dyn symphonia::core::io::MediaSource>) -> Result<Self, AudioError> {
        let source = CodedSource::open(format, source)?;
        let channels = u16::try_from(source.channels())
            .map_err(|_| AudioError::InvalidFormat { detail: format!("{} channels", source.channels()) })?;
        let info = AudioInfo {
            format: source.format(),
            sample_rate: source.sample_rate(),
            channels,
            bits_per_sample: source.bits_per_sample(),
            float: false,
            frames: source.declared_frames().unwrap_or(0),
        };
        let resampler = StreamResampler::new(info.sample_rate, INTERNAL_RATE)?;
        Ok(MonoStream {
            source: SampleSource::Coded(Box::new(source)),
            info,
            frames_read: 0,
            interleaved: Vec::with_capacity(CHUNK_FRAMES * channels as usize),
            mono: Vec::with_capacity(CHUNK_FRAMES),
            resampler,
            non_finite: 0,
            finished: false,
        })
    }

    /// Reads the WAV header from `reader` and checks the encoding (WAV only; see
    /// [`MonoStream::any_format`] for the other formats).
    pub fn new(reader: R) -> Result<Self, AudioError> {
        let head = std::sync::Arc::new(std::sync::Mutex::new(Vec::with_capacity(256)));
        let reader = hound::WavReader::new(HeaderRecorder { inner: reader, head: head.clone(), recording: true })
            .map_err(map_hound)?;
        let spec = reader.spec();
        let float = spec.sample_format == hound::SampleFormat::Float;
        match (float, spec.bits_per_sample) {
            (false, 8 | 16 | 24 | 32) | (true, 32) => {}
            (f, bits) => {
                return Err(AudioError::Unsupported {
                    detail: format!("{}-bit {}", bits, if f { "float" } else { "integer" }),
                });
            }
        }
        if spec.channels == 0 {
            return Err(AudioError::InvalidFormat { detail: "zero channels".into() });
        }
        let info = AudioInfo {
            format: AudioFormat::Wav,
            sample_rate: spec.sample_rate,
            channels: spec.channels,
            bits_per_sample: spec.bits_per_sample,
            float,
            frames: reader.duration() as u64,
        };
        if info.frames == 0 {
            return Err(AudioError::Empty);
        }
        let resampler = StreamResampler::new(info.sample_rate, INTERNAL_RATE)?;
        // hound stops reading right after the data chunk's length field: when that length
        // matches packed samples, read them in bulk (much faster than sample by sample).
        let head = std::mem::take(&mut *head.lock().unwrap_or_else(|poisoned| poisoned.into_inner()));
        let data_len = (head.len() >= 8 && head.len() < HEADER_LIMIT && &head[head.len() - 8..head.len() - 4] == b"data")
            .then(|| u32::from_le_bytes([head[head.len() - 4], head[head.len() - 3], head[head.len() - 2], head[head.len() - 1]]));
        let packed_frame = spec.bits_per_sample as u64 / 8 * spec.channels as u64;
        let source = match data_len {
            Some(len) if len as u64 / packed_frame == info.frames => {
                SampleSource::Packed { reader: reader.into_inner().inner, bytes: Vec::new() }
            }
            _ => SampleSource::Hound(reader),
        };
        Ok(MonoStream {
            source,
            info,
            frames_read: 0,
            interleaved: Vec::with_capacity(CHUNK_FRAMES * spec.channels as usize),
            mono: Vec::with_capacity(CHUNK_FRAMES),
            resampler,
            non_finite: 0,
            finished: false,
        })
    }

    /// The header's description of the audio.
    pub fn info(&self) -> AudioInfo {
        self.info
    }

    /// Length of the audio in seconds: the header's for WAV (a shorter file is an error), the
    /// frames decoded so far for compressed formats (the whole length once the stream has ended).
    pub fn duration_seconds(&self) -> f64 {
        match &self.source {
            SampleSource::Coded(source) => source.frames_decoded() as f64 / self.info.sample_rate as f64,
            _ => self.info.duration_seconds(),
        }
    }

    /// Samples that were NaN or infinite and were replaced by 0.0 so far.
    pub fn non_finite_samples(&self) -> u64 {
        self.non_finite
    }

    /// Decodes up to `CHUNK_FRAMES` frames at the file's own rate, mixed to mono, into `out`
    /// (cleared first). Returns the number of frames; 0 at the end.
    pub fn read_native_chunk(&mut self, out: &mut Vec<f32>) -> Result<usize, AudioError> {
        out.clear();
        let channels = self.info.channels as usize;
        if let SampleSource::Coded(source) = &mut self.source {
            self.interleaved.clear();
            source.read_frames(CHUNK_FRAMES, &mut self.interleaved, &mut self.non_finite)?;
            let gain = 1.0 / channels as f32;
            out.extend(self.interleaved.chunks_exact(channels).map(|f| f.iter().sum::<f32>() * gain));
            self.frames_read += out.len() as u64;
            return Ok(out.len());
        }
        let left = self.info.frames - self.frames_read;
        let frames = (CHUNK_FRAMES as u64).min(left) as usize;
        if frames == 0 {
            return Ok(0);
        }
        self.interleaved.clear();
        let want = frames * channels;
        let truncated = |read: u64, info: &AudioInfo| AudioError::Truncated {
            frames_read: read,
            frames_declared: info.frames,
        };
        if let SampleSource::Packed { reader, bytes } = &mut self.source {
            let width = self.info.bits_per_sample as usize / 8;
            bytes.resize(want * width, 0);
            let got = read_full(reader, bytes)?;
            decode_packed(&bytes[..got - got % width], self.info.bits_per_sample, self.info.float, &mut self.interleaved, &mut self.non_finite);
        } else if let SampleSource::Hound(reader) = &mut self.source
            && self.info.float
        {
            for sample in reader.samples::<f32>().take(want) {
                match sample {
                    Ok(v) => self.interleaved.push(clean_sample(v, &mut self.non_finite)),
                    Err(hound::Error::IoError(e)) if is_end_of_data(&e) => break,
                    Err(e) => return Err(map_hound(e)),
                }
            }
        } else if let SampleSource::Hound(reader) = &mut self.source {
            let scale = 1.0 / (1u64 << (self.info.bits_per_sample - 1)) as f32;
            for sample in reader.samples::<i32>().take(want) {
                match sample {
                    Ok(v) => self.interleaved.push(v as f32 * scale),
                    Err(hound::Error::IoError(e)) if is_end_of_data(&e) => break,
                    Err(e) => return Err(map_hound(e)),
                }
            }
        }
        if self.interleaved.len() < want {
            let whole = (self.interleaved.len() / channels) as u64;
            return Err(truncated(self.frames_read + whole, &self.info));
        }
        let gain = 1.0 / channels as f32;
        out.extend(self.interleaved.chunks_exact(channels).map(|f| f.iter().sum::<f32>() * gain));
        self.frames_read += frames as u64;
        Ok(frames)
    }

    /// Decodes the next chunk, resampled to [`INTERNAL_RATE`], into `out` (cleared first).
    /// Returns `Ok(false)` once the whole file has been delivered.
    pub fn read_chunk(&mut self, out: &mut Vec<f32>) -> Result<bool, AudioError> {
        out.clear();
        if self.finished {
            return Ok(false);
        }
        let mut mono = std::mem::take(&mut self.mono);
        let frames = self.read_native_chunk(&mut mono);
        let frames = match frames {
            Ok(n) => n,
            Err(e) => {
                self.mono = mono;
                return Err(e);
            }
        };
        if frames == 0 {
            self.resampler.finish(out);
            self.finished = true;
        } else {
            self.resampler.push(&mono, out);
        }
        self.mono = mono;
        Ok(true)
    }
}

/// Most samples reserved up front from a header's claimed length (65 s at 16 kHz): a header may
/// lie (a fuzzer found one claiming 2 GB in 400 bytes), so longer signals grow as they decode.
pub const PREALLOCATE_LIMIT: usize = 1 << 20;

/// Decodes a whole WAV file to mono at its own rate. Returns the samples and the rate.
pub fn decode_mono_native<R: Read>(reader: R) -> Result<(Vec<f32>, u32), AudioError> {
    let mut stream = MonoStream::new(reader)?;
    let mut all = Vec::with_capacity((stream.info.frames as usize).min(PREALLOCATE_LIMIT));
    let mut chunk = Vec::new();
    while stream.read_native_chunk(&mut chunk)? > 0 {
        all.extend_from_slice(&chunk);
    }
    Ok((all, stream.info.sample_rate))
}

/// Decodes a whole stream (any format) to mono at [`INTERNAL_RATE`].
pub fn collect_16k<R: Read>(mut stream: MonoStream<R>) -> Result<Vec<f32>, AudioError> {
    let expected = (stream.info.frames as f64 * INTERNAL_RATE as f64 / stream.info.sample_rate as f64).ceil();
    let mut all = Vec::with_capacity((expected as usize).min(PREALLOCATE_LIMIT));
    let mut chunk = Vec::new();
    while stream.read_chunk(&mut chunk)? {
        all.extend_from_slice(&chunk);
    }
    Ok(all)
}

/// Decodes a whole WAV stream to mono at [`INTERNAL_RATE`].
pub fn decode_mono_16k<R: Read>(reader: R) -> Result<Vec<f32>, AudioError> {
    collect_16k(MonoStream::new(reader)?)
}

/// Reads an audio file from disk (any supported format; the name is from when only WAV was
/// read) as mono at [`INTERNAL_RATE`].
pub fn read_wav_16k(path: impl AsRef<Path>) -> Result<Vec<f32>, AudioError> {
    collect_16k(MonoStream::open(path)?)
}

/// Resamples a whole mono signal from `from` Hz to `to` Hz.
pub fn resample(input: &[f32], from: u32, to: u32) -> Result<Vec<f32>, AudioError> {
    let mut resampler = StreamResampler::new(from, to)?;
    let mut out = Vec::with_capacity((input.len() as f64 * to as f64 / from as f64) as usize + 1024);
    resampler.push(input, &mut out);
    resampler.finish(&mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::samples::SAMPLE_LIMIT;
    use std::io::Cursor;

    /// A test signal: two tones, amplitude below 0.6.
    fn signal(rate: u32, seconds: f32) -> Vec<f32> {
        let n = (rate as f32 * seconds) as usize;
        (0..n)
            .map(|i| {
                let t = i as f32 / rate as f32;
                0.4 * (2.0 * std::f32::consts::PI * 220.0 * t).sin() + 0.15 * (2.0 * std::f32::consts::PI * 1250.0 * t).sin()
            })
            .collect()
    }

    /// Encodes `mono` as a WAV with `channels` copies (channel c scaled by `1 + c/4`, so the
    /// mix-down is a known multiple of the signal).
    fn encode(mono: &[f32], rate: u32, channels: u16, bits: u16, float: bool) -> Vec<u8> {
        let spec = hound::WavSpec {
            channels,
            sample_rate: rate,
            bits_per_sample: bits,
            sample_format: if float { hound::SampleFormat::Float } else { hound::SampleFormat::Int },
        };
        let mut bytes = Cursor::new(Vec::new());
        let mut writer = hound::WavWriter::new(&mut bytes, spec).unwrap();
        for &x in mono {
            for c in 0..channels {
                let v = x * (1.0 + c as f32 / 4.0) / channel_gain(channels);
                if float {
                    writer.write_sample(v).unwrap();
                } else {
                    let max = (1i64 << (bits - 1)) as f32;
                    let q = (v * max).round().clamp(-max, max - 1.0) as i32;
                    writer.write_sample(q).unwrap();
                }
            }
        }
        writer.finalize().unwrap();
        bytes.into_inner()
    }

    /// Mean channel gain of `encode`, so every encoding mixes down to `mono` itself.
    fn channel_gain(channels: u16) -> f32 {
        (0..channels).map(|c| 1.0 + c as f32 / 4.0).sum::<f32>() / channels as f32
    }

    #[test]
    fn every_encoding_decodes_to_the_same_mono_signal() {
        let reference = signal(16_000, 0.5);
        for channels in [1u16, 2, 3, 6] {
            for (bits, float, tolerance) in [(8u16, false, 1.5 / 128.0), (16, false, 1e-4), (24, false, 1e-6), (32, false, 1e-6), (32, true, 1e-6)] {
                let bytes = encode(&reference, 16_000, channels, bits, float);
                let (decoded, rate) = decode_mono_native(Cursor::new(bytes)).unwrap();
                assert_eq!(rate, 16_000);
                assert_eq!(decoded.len(), reference.len(), "{bits}-bit float={float} x{channels}");
                let worst = decoded.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
                assert!(worst <= tolerance, "{bits}-bit float={float} x{channels}: error {worst}");
            }
        }
    }

    #[test]
    fn any_rate_is_resampled_to_the_internal_rate() {
        for rate in [8_000u32, 11_025, 22_050, 44_100, 48_000, 96_000] {
            let bytes = encode(&signal(rate, 0.5), rate, 2, 16, false);
            let decoded = decode_mono_16k(Cursor::new(bytes)).unwrap();
            assert_eq!(decoded.len(), 8_000, "{rate} Hz");
            // the 220 Hz tone survives every rate; compare against the 16 kHz original mid-signal
            let reference = signal(16_000, 0.5);
            let worst = decoded[500..7500].iter().zip(&reference[500..7500]).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
            // at most about one 16 kHz sample of misalignment (the steepest slope is 0.11 per sample)
            assert!(worst < 0.12, "{rate} Hz: error {worst}");
        }
    }

    /// Frequency of the strongest DFT bin between 50 Hz and the Nyquist limit.
    fn dominant_frequency(x: &[f32], rate: u32) -> f32 {
        let n = x.len();
        let mut best = (0.0, 0.0f32);
        let mut hz = 50.0;
        while hz < rate as f32 / 2.0 {
            let w = 2.0 * std::f32::consts::PI * hz / rate as f32;
            let (mut re, mut im) = (0.0f32, 0.0f32);
            for (i, v) in x.iter().enumerate() {
                re += v * (w * i as f32).cos();
                im += v * (w * i as f32).sin();
            }
            let p = (re * re + im * im) / n as f32;
            if p > best.1 {
                best = (hz, p);
            }
            hz += 2.0;
        }
        best.0
    }

    #[test]
    fn resampling_preserves_a_tone_frequency() {
        for (from, to) in [(44_100u32, 16_000u32), (48_000, 16_000), (8_000, 16_000), (22_050, 16_000)] {
            let tone: Vec<f32> = (0..from / 4).map(|i| (2.0 * std::f32::consts::PI * 1000.0 * i as f32 / from as f32).sin() * 0.5).collect();
            let out = resample(&tone, from, to).unwrap();
            assert_eq!(out.len(), (tone.len() as f64 * to as f64 / from as f64).ceil() as usize);
            let f = dominant_frequency(&out[200..out.len() - 200], to);
            assert!((f - 1000.0).abs() <= 4.0, "{from}->{to}: {f} Hz");
        }
    }

    #[test]
    fn not_a_wav_is_a_typed_error() {
        let err = decode_mono_16k(Cursor::new(b"hello, this is plainly not audio at all".to_vec())).unwrap_err();
        assert!(matches!(err, AudioError::NotWav { .. }), "{err}");
        let err = decode_mono_16k(Cursor::new(Vec::new())).unwrap_err();
        assert!(matches!(err, AudioError::NotWav { .. }), "{err}");
    }

    #[test]
    fn truncated_data_is_a_typed_error() {
        let mut bytes = encode(&signal(16_000, 0.2), 16_000, 1, 16, false);
        bytes.truncate(bytes.len() - 1001);
        match decode_mono_16k(Cursor::new(bytes)).unwrap_err() {
            AudioError::Truncated { frames_read, frames_declared } => {
                assert_eq!(frames_declared, 3200);
                assert!(frames_read < frames_declared);
            }
            other => panic!("expected Truncated, got {other}"),
        }
    }

    #[test]
    fn zero_length_is_a_typed_error() {
        let bytes = encode(&[], 16_000, 1, 16, false);
        assert!(matches!(decode_mono_16k(Cursor::new(bytes)).unwrap_err(), AudioError::Empty));
    }

    /// A WAV header with an arbitrary format tag and bit depth, followed by `data_len` zero bytes.
    fn raw_wav(format_tag: u16, bits: u16, data_len: u32) -> Vec<u8> {
        let channels = 1u16;
        let rate = 8000u32;
        let block = channels * bits.div_ceil(8);
        let mut b = Vec::new();
        b.extend_from_slice(b"RIFF");
        b.extend_from_slice(&(36 + data_len).to_le_bytes());
        b.extend_from_slice(b"WAVEfmt ");
        b.extend_from_slice(&16u32.to_le_bytes());
        b.extend_from_slice(&format_tag.to_le_bytes());
        b.extend_from_slice(&channels.to_le_bytes());
        b.extend_from_slice(&rate.to_le_bytes());
        b.extend_from_slice(&(rate * block as u32).to_le_bytes());
        b.extend_from_slice(&block.to_le_bytes());
        b.extend_from_slice(&bits.to_le_bytes());
        b.extend_from_slice(b"data");
        b.extend_from_slice(&data_len.to_le_bytes());
        b.extend(std::iter::repeat_n(0u8, data_len as usize));
        b
    }

    #[test]
    fn unsupported_encodings_are_typed_errors() {
        // 64-bit float, A-law, mu-law, IMA ADPCM
        for (tag, bits) in [(3u16, 64u16), (6, 8), (7, 8), (0x11, 4)] {
            let err = decode_mono_16k(Cursor::new(raw_wav(tag, bits, 64))).unwrap_err();
            assert!(matches!(err, AudioError::Unsupported { .. } | AudioError::NotWav { .. }), "tag {tag}: {err}");
        }
        let err = decode_mono_16k(Cursor::new(raw_wav(3, 64, 64))).unwrap_err();
        assert!(matches!(err, AudioError::Unsupported { .. }), "{err}");
    }

    #[test]
    fn nan_samples_become_silence_and_are_counted() {
        let mut x = signal(16_000, 0.1);
        x[10] = f32::NAN;
        x[20] = f32::INFINITY;
        x[30] = f32::NEG_INFINITY;
        let bytes = encode(&x, 16_000, 1, 32, true);
        let mut stream = MonoStream::new(Cursor::new(bytes)).unwrap();
        let mut all = Vec::new();
        let mut chunk = Vec::new();
        while stream.read_chunk(&mut chunk).unwrap() {
            all.extend_from_slice(&chunk);
        }
        assert_eq!(stream.non_finite_samples(), 3);
        assert!(all.iter().all(|v| v.is_finite()));
        assert_eq!(all[10], 0.0);
        assert_eq!(all[11], x[11]);
    }

    /// Fuzz finding: float samples near `f32::MAX` overflowed inside the resampler's FFT and
    /// `rubato` panicked; they are now clipped, and the whole analysis stays finite.
    #[test]
    fn huge_float_samples_are_clipped_not_a_panic() {
        let mut x = signal(48_000, 0.3);
        for (i, v) in x.iter_mut().enumerate().skip(100).step_by(7) {
            *v = if i % 2 == 0 { f32::MAX } else { -3.0e38 };
        }
        x[5000] = 1.0e30;
        let bytes = encode(&x, 48_000, 2, 32, true);
        let mut stream = MonoStream::new(Cursor::new(bytes.clone())).unwrap();
        let mut all = Vec::new();
        let mut chunk = Vec::new();
        while stream.read_chunk(&mut chunk).unwrap() {
            all.extend_from_slice(&chunk);
        }
        assert!(all.iter().all(|v| v.is_finite() && v.abs() <= 2.0 * SAMPLE_LIMIT), "resampled samples stay bounded");
        let model = crate::lipsync::ModelParams::builtin();
        let track = crate::lipsync::LipSync::new().analyze_stream(MonoStream::new(Cursor::new(bytes)).unwrap()).unwrap().output;
        assert!(track.frames.iter().all(|f| f.jaw.is_finite() && f.shapes.iter().all(|w| w.is_finite())));
        // samples handed in directly get the same cleaning
        let raw = [0.1, f32::NAN, f32::MAX, -f32::MAX, f32::INFINITY, 0.2].repeat(2000);
        let direct = crate::lipsync::LipSyncTrack::from_samples(&model, &raw);
        assert!(direct.frames.iter().all(|f| f.jaw.is_finite() && f.shapes.iter().all(|w| w.is_finite())));
        assert_eq!(clean_sample(1.0e9, &mut 0), SAMPLE_LIMIT);
        assert_eq!(clean_sample(-0.5, &mut 0), -0.5);
    }

    /// A WAV of `frames` 16-bit mono samples generated on the fly: never held in memory.
    struct SyntheticWav {
        header: Vec<u8>,
        position: u64,
        total: u64,
    }

    impl SyntheticWav {
        fn new(rate: u32, frames: u64) -> SyntheticWav {
            let data = (frames * 2) as u32;
            let mut header = raw_wav(1, 16, 0);
            header[4..8].copy_from_slice(&(36 + data).to_le_bytes());
            header[24..28].copy_from_slice(&rate.to_le_bytes());
            header[28..32].copy_from_slice(&(rate * 2).to_le_bytes());
            header[40..44].copy_from_slice(&data.to_le_bytes());
            let total = header.len() as u64 + frames * 2;
            SyntheticWav { header, position: 0, total }
        }
    }

    impl Read for SyntheticWav {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            let mut n = 0;
            while n < buf.len() && self.position < self.total {
                let p = self.position as usize;
                buf[n] = if p < self.header.len() {
                    self.header[p]
                } else {
                    // a 16-bit square-ish wave: low byte then high byte
                    let sample_index = (p - self.header.len()) / 2;
                    let value: i16 = if (sample_index / 40).is_multiple_of(2) { 3000 } else { -3000 };
                    value.to_le_bytes()[(p - self.header.len()) % 2]
                };
                n += 1;
                self.position += 1;
            }
            Ok(n)
        }
    }

    #[test]
    fn a_two_hour_file_streams_in_bounded_memory() {
        let rate = 8_000;
        let frames = 2 * 3600 * rate as u64;
        let mut stream = MonoStream::new(SyntheticWav::new(rate, frames)).unwrap();
        assert_eq!(stream.info().frames, frames);
        let mut chunk = Vec::new();
        let mut produced = 0u64;
        let mut largest = 0;
        while stream.read_chunk(&mut chunk).unwrap() {
            produced += chunk.len() as u64;
            largest = largest.max(chunk.capacity());
        }
        assert_eq!(produced, frames * 2, "8 kHz doubles to 16 kHz");
        // every buffer stays the size of a chunk, whatever the file's length
        assert!(largest <= 4 * CHUNK_FRAMES, "chunk buffer grew to {largest}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..2000)) {
            let _ = decode_mono_16k(Cursor::new(bytes));
        }

        #[test]
        fn random_bodies_after_a_valid_header_never_panic(
            tag in proptest::prop_oneof![proptest::prelude::Just(1u16), proptest::prelude::Just(3u16), proptest::prelude::Just(0xFFFEu16)],
            bits in 0u16..70,
            body in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..600),
            cut in 0usize..700,
        ) {
            let mut bytes = raw_wav(tag, bits, body.len() as u32);
            let header = bytes.len() - body.len();
            bytes[header..].copy_from_slice(&body);
            bytes.truncate(cut.max(1).min(bytes.len()) + header.min(cut));
            let _ = decode_mono_16k(Cursor::new(bytes));
        }
    }
}
