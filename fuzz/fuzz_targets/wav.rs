//! Any bytes as a WAV file: decoding, mixing down, resampling and the whole lip-sync analysis
//! must return a track (and the same playback curve) or a typed `AudioError`, never panic, and never allocate more than the
//! bytes can back (libFuzzer's `-rss_limit_mb` catches a header that lies about its length).
//! The same bytes given to `LipSync` as a file's bytes (format detection, then Ogg Vorbis, FLAC or
//! MP3 through symphonia) must give a track or a typed error too, and the WAV track when they are
//! a WAV. Seed it with `fuzz/seeds/wav` and `tests/fixtures/voice`.
#![no_main]

use std::io::Cursor;
use std::sync::OnceLock;

use bevy_sketch_face::lipsync::{LipSync, MonoStream, MouthCurve};
use libfuzzer_sys::fuzz_target;

fn line() -> &'static LipSync {
    static LINE: OnceLock<LipSync> = OnceLock::new();
    LINE.get_or_init(LipSync::new)
}

fuzz_target!(|data: &[u8]| {
    let any = line().analyze(data.to_vec()).map(|r| r.output);
    if let Ok(track) = &any {
        assert!(track.duration.is_finite() && track.duration >= 0.0);
        assert!(track.frames.iter().all(|f| f.jaw.is_finite() && f.shapes.iter().all(|w| w.is_finite())));
    }
    let wav = MonoStream::new(Cursor::new(data)).and_then(|stream| line().analyze_stream(stream));
    if let Ok(track) = wav.map(|r| r.output) {
        assert!(track.duration.is_finite() && track.duration >= 0.0);
        for frame in &track.frames {
            assert!(frame.jaw.is_finite() && frame.shapes.iter().all(|w| w.is_finite()));
        }
        let cues = track.to_cues(30.0);
        assert_eq!(cues.cues.first().map(|c| c.start), Some(0.0));
        // the playback curve, streamed from the same bytes, is the track's, quantised
        let curve = line().curve(data.to_vec()).expect("decoded once, decodes again").output;
        assert_eq!(curve, MouthCurve::from(&track));
        let w = curve.weights_at(track.duration * 0.5);
        assert!(w.jaw.is_finite() && w.shapes.iter().all(|s| s.is_finite()));
        assert_eq!(any.as_ref().ok(), Some(&track), "a WAV gives the same track on both entry points");
    }
});
