//! Any bytes as a WAV file: decoding, mixing down, resampling and the whole lip-sync analysis
//! must return a track or a typed `AudioError`, never panic, and never allocate more than the
//! bytes can back (libFuzzer's `-rss_limit_mb` catches a header that lies about its length).
#![no_main]

use std::sync::OnceLock;

use bevy_sketch_face::lipsync::{LipSyncTrack, ModelParams};
use libfuzzer_sys::fuzz_target;

fn model() -> &'static ModelParams {
    static MODEL: OnceLock<ModelParams> = OnceLock::new();
    MODEL.get_or_init(ModelParams::builtin)
}

fuzz_target!(|data: &[u8]| {
    if let Ok(track) = LipSyncTrack::analyze_wav_reader(model(), std::io::Cursor::new(data)) {
        assert!(track.duration.is_finite() && track.duration >= 0.0);
        for frame in &track.frames {
            assert!(frame.jaw.is_finite() && frame.shapes.iter().all(|w| w.is_finite()));
        }
        let cues = track.to_cues(30.0);
        assert_eq!(cues.cues.first().map(|c| c.start), Some(0.0));
    }
});
