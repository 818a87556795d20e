//! Capture readers and the interpolation protocol on the real shared data (`SKETCH_FACE_DATA`).
//! Skipped when the variable is unset; a failure when it is set and the data is missing.

use std::path::PathBuf;

use bevy_sketch_face::capture::read_live_link_face;
use bevy_sketch_face::capture::{self, ErrorSums, ProtocolConfig, RegionTrack};
use bevy_sketch_face::timeline::ScoredRegion;
use bevy_sketch_face::capture::VirtualMarkerRig;

const TAKES: [&str; 4] = ["S07-001", "S88-001", "alex_rom_3", "apfel"];

fn data_dir() -> Option<PathBuf> {
    match std::env::var_os("SKETCH_FACE_DATA") {
        Some(dir) => Some(PathBuf::from(dir)),
        None => {
            println!("skipped: SKETCH_FACE_DATA not set");
            None
        }
    }
}

fn take_path(data: &std::path::Path, take: &str) -> PathBuf {
    let path = data.join("capture/livelinkface").join(format!("{take}.csv"));
    assert!(path.exists(), "SKETCH_FACE_DATA is set but {} is missing", path.display());
    path
}

#[test]
fn readers_handle_the_tracking_loss_rows_of_the_real_takes() {
    let Some(data) = data_dir() else { return };
    for take in TAKES {
        let path = take_path(&data, take);
        let text = std::fs::read_to_string(&path).unwrap();
        let header_fields = text.lines().next().unwrap().split(',').count();
        // Independent count of the rows the reader must treat as tracking losses.
        let lost_rows = text
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .filter(|l| {
                let f: Vec<&str> = l.split(',').collect();
                f.len() < header_fields || f.get(1).is_some_and(|c| c.trim() == "0")
            })
            .count();
        let cap = read_live_link_face(&path).unwrap_or_else(|e| panic!("{take}: {e}"));
        assert_eq!(cap.lost_frame_count(), lost_rows, "{take}");
        assert_eq!(cap.frame_count(), text.lines().skip(1).filter(|l| !l.trim().is_empty()).count());
        assert!(cap.times.windows(2).all(|w| w[1] > w[0]), "{take}: time must increase");
        assert!(cap.weights.iter().all(|w| w.is_finite()), "{take}: repaired weights must be finite");
        // Every repaired frame lies between the valid frames around it (linear repair).
        let c = cap.channel_count();
        for i in 1..cap.frame_count() - 1 {
            if cap.valid[i] {
                continue;
            }
            let before = (0..i).rev().find(|&j| cap.valid[j]);
            let after = (i + 1..cap.frame_count()).find(|&j| cap.valid[j]);
            if let (Some(a), Some(b)) = (before, after) {
                for k in 0..c {
                    let (lo, hi) = (cap.frame(a)[k].min(cap.frame(b)[k]), cap.frame(a)[k].max(cap.frame(b)[k]));
                    let v = cap.frame(i)[k];
                    assert!(v >= lo - 1e-5 && v <= hi + 1e-5, "{take} frame {i} channel {k}: {v} outside {lo}..{hi}");
                }
            }
        }
    }
    // The data's own documentation: S88-001 has 277 lost frames, apfel 35.
    let s88 = read_live_link_face(&take_path(&data, "S88-001")).unwrap();
    assert_eq!(s88.lost_frame_count(), 277);
    assert_eq!(read_live_link_face(&take_path(&data, "apfel")).unwrap().lost_frame_count(), 35);
}

fn pooled(data: &std::path::Path, fill: &dyn capture::ProgressMethod) -> [ErrorSums; 2] {
    let config = ProtocolConfig::default();
    let mut sums = [ErrorSums::default(); 2];
    for take in TAKES {
        let cap = read_live_link_face(&take_path(data, take)).unwrap();
        for region in ScoredRegion::ALL {
            let track = RegionTrack::from_capture(&cap, region);
            let keys = capture::settle_keys(&track, &capture::movement_episodes(&track, &config));
            sums[region.index()].add(&capture::score_track(&track, &keys, &config, fill));
        }
    }
    sums
}

fn assert_row(name: &str, sums: &[ErrorSums; 2], reference: [(f64, f64); 2]) {
    for region in ScoredRegion::ALL {
        let s = &sums[region.index()];
        let (pose, progress) = reference[region.index()];
        assert!(
            (s.pose_rmse() - pose).abs() <= 0.0005 && (s.progress_rmse() - progress).abs() <= 0.0005,
            "{name} {}: measured {:.5}/{:.5}, reference {pose}/{progress}",
            region.name(),
            s.pose_rmse(),
            s.progress_rmse()
        );
    }
}

#[test]
fn the_protocols_linear_and_smoothstep_rows_match_the_reference() {
    let Some(data) = data_dir() else { return };
    let linear = |q: &capture::IntervalQuery, u: &mut [f32]| {
        for (k, x) in u.iter_mut().enumerate() {
            *x = k as f32 / q.frames as f32;
        }
    };
    let smooth = |q: &capture::IntervalQuery, u: &mut [f32]| {
        for (k, x) in u.iter_mut().enumerate() {
            let s = k as f32 / q.frames as f32;
            *x = s * s * (3.0 - 2.0 * s);
        }
    };
    // the interpolation protocol's reference table (README, Benchmarks, section 3)
    assert_row("linear", &pooled(&data, &linear), [(0.0982, 0.439), (0.0790, 0.410)]);
    assert_row("smoothstep", &pooled(&data, &smooth), [(0.1010, 0.458), (0.0804, 0.423)]);
}

#[test]
fn virtual_marker_rig_matches_the_landmark_displacements() {
    let Some(data) = data_dir() else { return };
    let dir = data.join("characters/ict_face");
    let json_path = dir.join("ict_face_landmarks.json");
    assert!(json_path.exists(), "SKETCH_FACE_DATA is set but {} is missing", json_path.display());
    let rig = VirtualMarkerRig::load(&json_path, &dir.join("ict_face_arkit53.glb")).unwrap();
    assert_eq!(rig.landmark_count(), 68);
    assert_eq!(rig.upper_markers().len(), 22);
    assert_eq!(rig.lower_markers().len(), 12);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let table = &json["landmark_displacement_mm_per_target"];
    for (k, name) in rig.target_names.iter().enumerate() {
        let expected = table[name].as_array().unwrap_or_else(|| panic!("no displacements for {name}"));
        for (i, mm) in expected.iter().enumerate() {
            let d = rig.deltas[k][i];
            let length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            assert!((length - mm.as_f64().unwrap() as f32).abs() < 0.01, "{name} landmark {i}: {length} vs {mm}");
        }
    }
}
