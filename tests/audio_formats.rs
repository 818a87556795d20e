//! Voice lines in Ogg Vorbis, FLAC and MP3 against the WAV they were encoded from
//! (`tests/fixtures/voice`, made by `tools/make_voice_fixtures.sh`: espeak-ng, then `flac`,
//! `oggenc -q 4` and `lame --cbr -b 64`): the decoded samples, the lip-sync analysis, and typed
//! errors for damaged files of each format.

use std::io::Cursor;
use std::path::PathBuf;

use bevy_sketch_face::lipsync::{AudioFormat, MonoStream};
use bevy_sketch_face::lipsync::{AudioError, LipSync, LipSyncTrack, MouthCurve, SpeechSource};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/voice").join(name)
}

fn bytes(name: &str) -> Vec<u8> {
    std::fs::read(fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Mono samples at the file's own rate, and the rate.
fn native<R: std::io::Read>(mut stream: MonoStream<R>) -> (Vec<f32>, u32) {
    let rate = stream.info().sample_rate;
    let mut all = Vec::new();
    let mut chunk = Vec::new();
    while stream.read_native_chunk(&mut chunk).unwrap() > 0 {
        all.extend_from_slice(&chunk);
    }
    (all, rate)
}

fn decode_file(name: &str) -> (Vec<f32>, u32) {
    native(MonoStream::open(fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}")))
}

/// Signal-to-noise ratio of `decoded` against `reference` at lag 0, dB.
fn snr_db(reference: &[f32], decoded: &[f32]) -> f64 {
    let n = reference.len().min(decoded.len());
    let signal: f64 = reference[..n].iter().map(|&x| (x as f64).powi(2)).sum();
    let noise: f64 = reference[..n].iter().zip(&decoded[..n]).map(|(&a, &b)| (a as f64 - b as f64).powi(2)).sum();
    10.0 * (signal / noise.max(1e-30)).log10()
}

/// The lag (decoded later than reference by `lag` samples) in `-range..=range` with the highest
/// normalised cross-correlation, and that correlation.
fn best_lag(reference: &[f32], decoded: &[f32], range: i64) -> (i64, f64) {
    let mut best = (0, f64::MIN);
    for lag in -range..=range {
        let (mut dot, mut ea, mut eb) = (0.0f64, 0.0f64, 0.0f64);
        for (i, &a) in reference.iter().enumerate() {
            let j = i as i64 + lag;
            if j < 0 || j as usize >= decoded.len() {
                continue;
            }
            let b = decoded[j as usize] as f64;
            dot += a as f64 * b;
            ea += (a as f64).powi(2);
            eb += b * b;
        }
        let r = dot / (ea * eb).sqrt().max(1e-30);
        if r > best.1 {
            best = (lag, r);
        }
    }
    best
}

#[test]
fn the_format_is_read_from_the_content() {
    for (name, format) in [
        ("line.wav", AudioFormat::Wav),
        ("line.flac", AudioFormat::Flac),
        ("line.ogg", AudioFormat::OggVorbis),
        ("line.mp3", AudioFormat::Mp3),
    ] {
        let info = MonoStream::open(fixture(name)).unwrap().info();
        assert_eq!(info.format, format, "{name}");
        assert_eq!((info.sample_rate, info.channels), (22_050, 1), "{name}");
        // a wrong extension changes nothing
        let dir = std::env::temp_dir().join(format!("audio_formats_ext_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let lying = dir.join(format!("{}.wav.txt", format.name().replace(' ', "_")));
        std::fs::write(&lying, bytes(name)).unwrap();
        assert_eq!(MonoStream::open(&lying).unwrap().info().format, format, "{name} under another name");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn flac_decodes_to_exactly_the_wav_samples() {
    let (wav, rate) = decode_file("line.wav");
    let (flac, flac_rate) = decode_file("line.flac");
    assert_eq!(rate, flac_rate);
    assert_eq!(wav.len(), flac.len());
    assert!(wav.iter().zip(&flac).all(|(a, b)| a.to_bits() == b.to_bits()), "FLAC is lossless: every sample equal");
    // the same through a reader of any kind
    let (from_reader, _) = native(MonoStream::any_format(Cursor::new(bytes("line.flac"))).unwrap());
    assert_eq!(from_reader, flac);
}

/// Measured on the committed fixtures: Vorbis q4 21.1 dB SNR at lag 0, MP3 64 kbit/s 22.8 dB;
/// both correlate best at lag 0 (symphonia trims the encoder delay and padding: LAME's Info tag
/// for MP3, the granule positions for Vorbis) and have the WAV's length to the sample.
#[test]
fn lossy_formats_decode_to_the_wav_samples_within_the_codec_tolerance() {
    let (wav, _) = decode_file("line.wav");
    for (name, min_snr) in [("line.ogg", 18.0), ("line.mp3", 19.0)] {
        let (decoded, rate) = decode_file(name);
        assert_eq!(rate, 22_050);
        assert_eq!(decoded.len(), wav.len(), "{name}: gapless length");
        let (lag, r) = best_lag(&wav[..22_050], &decoded[..22_050], 1200);
        let snr = snr_db(&wav, &decoded);
        println!("{name}: best lag {lag} samples (correlation {r:.4}), SNR {snr:.1} dB at lag 0");
        assert_eq!(lag, 0, "{name}: encoder delay not trimmed");
        assert!(r > 0.98, "{name}: correlation {r}");
        assert!(snr >= min_snr, "{name}: SNR {snr:.1} dB under {min_snr} dB");
    }
}

#[test]
fn wav_results_are_identical_on_every_source() {
    let line = LipSync::new();
    let wav = bytes("line.wav");
    let reference = line.analyze_stream(MonoStream::new(Cursor::new(wav.clone())).unwrap()).unwrap().output;
    assert_eq!(line.analyze(fixture("line.wav")).unwrap().output, reference);
    assert_eq!(line.analyze(wav.clone()).unwrap().output, reference);
    assert_eq!(line.analyze(SpeechSource::Reader(Box::new(Cursor::new(wav.clone())))).unwrap().output, reference);
    let cues = line.cues(wav.clone(), 30.0).unwrap().output;
    assert_eq!(cues, reference.to_cues(30.0));
    assert_eq!(line.cues(fixture("line.wav"), 30.0).unwrap().output, cues);
    let curve = line.curve(wav.clone()).unwrap().output;
    assert_eq!(curve, MouthCurve::from(&reference));
    assert_eq!(line.curve(fixture("line.wav")).unwrap().output, curve);
    assert_eq!(line.curve(SpeechSource::Reader(Box::new(Cursor::new(wav)))).unwrap().output, curve);
}

/// Largest and mean absolute difference between two curves' weights at every 10 ms frame centre.
fn curve_difference(a: &MouthCurve, b: &MouthCurve) -> (f32, f32) {
    let (mut worst, mut sum, mut n) = (0.0f32, 0.0f32, 0);
    for i in 0..a.len().min(b.len()) {
        let t = (i as f64 + 0.5) * 0.01;
        let (p, q) = (a.weights_at(t), b.weights_at(t));
        for (x, y) in p.shapes.iter().chain([&p.jaw]).zip(q.shapes.iter().chain([&q.jaw])) {
            worst = worst.max((x - y).abs());
            sum += (x - y).abs();
            n += 1;
        }
    }
    (worst, sum / n.max(1) as f32)
}

/// Pearson correlation of two equally long series.
fn correlation(a: &[f32], b: &[f32]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    let (ma, mb) = (a.iter().map(|&x| x as f64).sum::<f64>() / n, b.iter().map(|&x| x as f64).sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (&x, &y) in a.iter().zip(b) {
        let (dx, dy) = (x as f64 - ma, y as f64 - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    sab / (saa * sbb).sqrt().max(1e-30)
}

/// FLAC gives the WAV's curve exactly. Lossy, measured on the fixtures: the weights differ by
/// 0.018 (Vorbis q4) and 0.017 (MP3 64 kbit/s) on average, the jaw channel correlates with the
/// WAV's at r = 0.965 / 0.982, and 90.0 % / 91.7 % of the 30 fps cue frames show the same shape
/// (the others sit at shape changes, where a small difference tips the decision).
#[test]
fn every_format_gives_the_wav_mouth_curve() {
    let line = LipSync::new();
    let wav = line.curve(fixture("line.wav")).map(|r| r.output).unwrap();
    let wav_track = line.analyze(fixture("line.wav")).map(|r| r.output).unwrap();
    assert_eq!(line.curve(fixture("line.flac")).map(|r| r.output).unwrap(), wav, "FLAC: the identical curve");
    for (name, max_mean, min_same) in [("line.ogg", 0.03, 0.85), ("line.mp3", 0.03, 0.85)] {
        let curve = line.curve(fixture(name)).map(|r| r.output).unwrap();
        assert_eq!(curve.len(), wav.len(), "{name}");
        assert!((curve.duration() - wav.duration()).abs() < 1e-9, "{name}: {} s vs {} s", curve.duration(), wav.duration());
        let (worst, mean) = curve_difference(&wav, &curve);
        let track = line.analyze(bytes(name)).map(|r| r.output).unwrap();
        assert_eq!(MouthCurve::from(&track), curve, "{name}: reader and file agree");
        let frames = wav_track.frame_count(30.0);
        let same = (0..frames).filter(|&k| track.shape_at_frame(k, 30.0) == wav_track.shape_at_frame(k, 30.0)).count();
        let share = same as f64 / frames as f64;
        let jaw = |t: &LipSyncTrack| t.frames.iter().map(|f| f.jaw).collect::<Vec<_>>();
        let jaw_r = correlation(&jaw(&wav_track), &jaw(&track));
        println!(
            "{name}: weights differ by {mean:.4} on average, {worst:.3} at most; jaw r = {jaw_r:.4}; {:.1} % of cue frames equal",
            share * 100.0
        );
        assert!(jaw_r > 0.95, "{name}: jaw correlation {jaw_r}");
        assert!(mean <= max_mean, "{name}: mean weight difference {mean}");
        assert!(share >= min_same, "{name}: only {share:.2} of the cue frames agree");
    }
}

/// Every way a compressed file was found broken in testing gives a typed error, not a panic and
/// not a silently shorter analysis where the file says how long it is.
#[test]
fn damaged_files_of_every_format_are_typed_errors() {
    let line = LipSync::new();
    for name in ["line.flac", "line.ogg", "line.mp3"] {
        let whole = bytes(name);
        // Cut at several places: mid-stream and inside the headers.
        for cut in [whole.len() * 2 / 3, whole.len() / 3, 60, 12] {
            let file = std::env::temp_dir().join(format!("audio_formats_cut_{}_{cut}_{name}", std::process::id()));
            std::fs::write(&file, &whole[..cut]).unwrap();
            let from_file = line.curve(&file).map(|r| r.output);
            std::fs::remove_file(&file).unwrap();
            let from_reader = line.curve(whole[..cut].to_vec()).map(|r| r.output);
            for (how, result) in [("file", from_file), ("reader", from_reader)] {
                match result {
                    Err(AudioError::StreamTruncated { .. } | AudioError::Corrupt { .. } | AudioError::Empty) => {}
                    Err(other) => panic!("{name} cut at {cut} ({how}): unexpected error kind: {other}"),
                    Ok(curve) => panic!("{name} cut at {cut} ({how}): decoded {} s without an error", curve.duration()),
                }
            }
        }
        // Garbage after the format's magic bytes.
        let mut garbage = whole[..4].to_vec();
        garbage.extend((0..4000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8));
        let err = line.curve(garbage).map(|r| r.output).unwrap_err();
        assert!(
            matches!(err, AudioError::Corrupt { .. } | AudioError::StreamTruncated { .. } | AudioError::UnsupportedFormat { .. }),
            "{name} garbage: {err}"
        );
        println!("{name}: garbage after the magic: {err}");
    }
}

#[test]
fn an_id3_tag_before_mp3_frames_is_skipped() {
    let line = LipSync::new();
    // An ID3v2.3 tag with one title frame, as taggers write it.
    let title = b"\x03Maybe we should meet for food";
    let mut frame = b"TIT2".to_vec();
    frame.extend_from_slice(&(title.len() as u32).to_be_bytes());
    frame.extend_from_slice(&[0, 0]);
    frame.extend_from_slice(title);
    let size = frame.len() as u32;
    let syncsafe = [(size >> 21) as u8 & 0x7F, (size >> 14) as u8 & 0x7F, (size >> 7) as u8 & 0x7F, size as u8 & 0x7F];
    let mut tagged = b"ID3\x03\x00\x00".to_vec();
    tagged.extend_from_slice(&syncsafe);
    tagged.extend_from_slice(&frame);
    tagged.extend_from_slice(&bytes("line.mp3"));
    let plain = line.curve(fixture("line.mp3")).map(|r| r.output).unwrap();
    assert_eq!(line.curve(tagged).map(|r| r.output).unwrap(), plain);
}

#[test]
fn unsupported_and_unknown_inputs_name_the_supported_formats() {
    let line = LipSync::new();
    for (input, expect_unknown) in [(&b"plain text, not audio"[..], true), (b"FORM\0\0\0\x20AIFFCOMM", false)] {
        let err = line.curve(input.to_vec()).map(|r| r.output).unwrap_err();
        assert_eq!(matches!(err, AudioError::UnknownFormat { .. }), expect_unknown, "{err}");
        let text = err.to_string();
        for format in ["WAV", "Ogg Vorbis", "FLAC", "MP3"] {
            assert!(text.contains(format), "{text}");
        }
    }
    // The WAV-only stream says where the other formats go.
    let Err(err) = MonoStream::new(Cursor::new(bytes("line.ogg"))) else { panic!("Ogg read as WAV") };
    assert!(matches!(err, AudioError::NotWav { .. }) && err.to_string().contains("SpeechSource"), "{err}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
    /// Random bodies behind each format's magic, and random cuts and flips of the real files,
    /// return a value or a typed error.
    #[test]
    fn random_damage_never_panics(
        which in 0usize..3,
        flips in proptest::collection::vec((0usize..1_000_000, proptest::prelude::any::<u8>()), 0..12),
        cut in 0usize..1_000_000,
    ) {
        let name = ["line.flac", "line.ogg", "line.mp3"][which];
        let mut data = bytes(name);
        for (at, value) in flips {
            let i = at % data.len();
            data[i] ^= value;
        }
        data.truncate(cut % (data.len() + 1));
        let _ = LipSync::new().curve(data);
    }
}

/// A path that cannot seek (a named pipe, as a pipeline might hand over) still decodes, from
/// the first byte, for every format.
#[cfg(unix)]
#[test]
fn a_named_pipe_decodes_like_the_file() {
    for name in ["line.wav", "line.flac", "line.ogg", "line.mp3"] {
        let fifo = std::env::temp_dir().join(format!("audio_formats_fifo_{}_{name}", std::process::id()));
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.as_ref().is_ok_and(|s| s.success()) {
            panic!("mkfifo failed: {made:?}");
        }
        let writer = {
            let (fifo, data) = (fifo.clone(), bytes(name));
            std::thread::spawn(move || std::fs::write(fifo, data))
        };
        let from_pipe = native(MonoStream::open(&fifo).unwrap_or_else(|e| panic!("{name}: {e}")));
        writer.join().unwrap().unwrap();
        std::fs::remove_file(&fifo).unwrap();
        assert_eq!(from_pipe, decode_file(name), "{name}");
    }
}
