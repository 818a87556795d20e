//! Writes the bundled demo cutscene, `assets/cutscenes/hello.cutscene.ron`: Kiko's bundled line
//! with keys sketched as a user would, each stroke drawn by hand-like code (the default profile's
//! shape, scaled, moved, wobbling a little, drawn in 0.4 s) and recognized with the default
//! profile, so the keys hold the recognizer's own weights and the strokes they came from.
//! Deterministic: the same build writes the same bytes (a test checks the committed file).
//!
//! ```text
//! cargo run --example make_cutscene [-- --out assets/cutscenes/hello.cutscene.ron]
//! ```

use std::path::PathBuf;

use bevy_sketch_face::cutscene::{Blinks, Cutscene, CutsceneKey, GazeKey, LipSyncSource, Look};
use bevy_sketch_face::face::{Expression, FaceRegion};
use bevy_sketch_face::io::RonDocument;
use bevy_sketch_face::sketch::canonical_stroke;
use bevy_sketch_face::sketch::{RecognitionMode, SketchProfile, SketchRecognizer, Stroke};
use bevy_sketch_face::timeline::Interpolation;

/// The keys: time, the expression drawn for each region (left eye, right eye, mouth), and the
/// interpolation into the key for each region.
const KEYS: [(f64, [Expression; 3], [Interpolation; 3]); 6] = {
    use Expression::*;
    use Interpolation::*;
    [
        (0.0, [Neutral, Neutral, Neutral], [Learned, Learned, Learned]),
        // "Hello!": a greeting smile
        (0.55, [Happy, Happy, Happy], [Learned, Learned, Learned]),
        // "Draw my eyes": eyebrows up
        (2.3, [Surprised, Surprised, Happy], [Learned, Learned, Paper]),
        // "three quick strokes": one eye narrowed, a playful mixed face (the paper's key model)
        (3.9, [Happy, Angry, Neutral], [Paper, Paper, Learned]),
        // "give me your voice": warm again
        (5.5, [Happy, Happy, Happy], [Learned, Learned, Learned]),
        (6.9, [Happy, Happy, Neutral], [Smoothstep, Smoothstep, Smoothstep]),
    ]
};

/// A stroke as a person might draw it: the canonical shape, 1.6x larger, placed over the region
/// on a 1280 x 720 screen, with a slow wobble, sampled as a pointer reports it (every fourth
/// point: about 75 events a second) with timestamps over 0.4 s.
fn hand_drawn(region: FaceRegion, expression: Expression, key: usize) -> Stroke {
    let base = canonical_stroke(region, expression);
    let (x0, y0) = match region {
        FaceRegion::RightEye => (420.0, 180.0),
        FaceRegion::LeftEye => (700.0, 180.0),
        FaceRegion::Mouth => (560.0, 460.0),
    };
    let n = base.points.len().max(2);
    let phase = key as f32 * 1.7 + region.index() as f32;
    Stroke::from_xy(base.points.iter().enumerate().filter(|(i, _)| i % 4 == 0 || *i == n - 1).map(|(i, p)| {
        let s = i as f32 / (n - 1) as f32;
        let wobble = 1.8 * (phase + 9.0 * s).sin();
        (x0 + 1.6 * p.x + 0.6 * wobble, y0 + 1.6 * p.y + wobble)
    }))
    .with_duration(0.4)
}

trait WithDuration {
    fn with_duration(self, seconds: f32) -> Self;
}

impl WithDuration for Stroke {
    fn with_duration(mut self, seconds: f32) -> Stroke {
        let n = self.points.len().max(2) - 1;
        for (i, p) in self.points.iter_mut().enumerate() {
            p.t = seconds * i as f32 / n as f32;
        }
        self
    }
}

/// The demo cutscene.
pub fn demo_cutscene() -> Result<Cutscene, Box<dyn std::error::Error>> {
    let recognizer = SketchRecognizer::new(&SketchProfile::default_profile(), RecognitionMode::Best)?;
    let mut cutscene = Cutscene::new("../characters/kiko.glb");
    cutscene.name = "hello".into();
    cutscene.audio = Some("../audio/kiko_hello.wav".into());
    cutscene.lip_sync = LipSyncSource::Analyze { calibration: None, cache: None };
    cutscene.blinks = Blinks { enabled: true, seed: 7 };
    cutscene.transcript =
        Some("Hello! I'm Kiko. Draw my eyes and my mouth with three quick strokes, and give me your voice.".into());
    for (k, (time, drawn, interpolation)) in KEYS.iter().enumerate() {
        let mut key = CutsceneKey { time: *time, ..CutsceneKey::default() };
        for region in FaceRegion::ALL {
            let stroke = hand_drawn(region, drawn[region.index()], k);
            let recognition = recognizer.recognize(region, &stroke)?;
            if recognition.best() != drawn[region.index()] {
                return Err(format!("key {k} {}: drew {:?}, recognized {:?}", region.name(), drawn[region.index()], recognition.best()).into());
            }
            let slot = key.region_mut(region);
            // Weights rounded to 3 decimals: a readable file, and the same bytes on every machine.
            let row = recognition.weights().map(|w| (w * 1000.0).round() / 1000.0);
            slot.set_row(&row);
            slot.interpolation = interpolation[region.index()];
            // Points rounded to 0.1 px and 1 ms, as a pointer reports them.
            let mut stroke = stroke;
            for p in &mut stroke.points {
                p.x = (p.x * 10.0).round() / 10.0;
                p.y = (p.y * 10.0).round() / 10.0;
                p.t = (p.t * 1000.0).round() / 1000.0;
            }
            slot.stroke = Some(stroke);
        }
        cutscene.keys.push(key);
    }
    // The gaze lane: Kiko greets the viewer, glances down to her left at "draw my eyes" (where a
    // user's pen would be), looks back at the camera for the rest of the line, and her eyes
    // wander after it.
    cutscene.gaze.seed = 7;
    for (time, look) in [
        (0.0, Look::Idle),
        (0.45, Look::Camera),
        (2.2, Look::Direction { yaw: -14.0, pitch: 12.0 }),
        (3.4, Look::Camera),
        (6.8, Look::Idle),
    ] {
        cutscene.gaze.insert_key(GazeKey { time, look });
    }
    Ok(cutscene)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cutscenes/hello.cutscene.ron"));
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let [flag, path] = args.as_slice()
        && flag == "--out"
    {
        out = PathBuf::from(path);
    }
    let cutscene = demo_cutscene()?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    cutscene.save(&out)?;
    println!("wrote {} ({} keys)", out.display(), cutscene.keys.len());
    Ok(())
}
