//! Figures for the README, from real capture:
//!
//! `cargo run --example figures -- --out docs/`
//!
//! - `fig8.png` (the paper's Fig. 8): per-marker distance from neutral D_j(t) of the virtual markers
//!   above and below the eyes, their region means, and w(t) with the segmented transitions.
//! - `fig10.png` (the paper's Fig. 10): blend weights between keys at settle points, captured
//!   against linear, the paper's data-driven curve and the learned expected progress (learned from
//!   the other takes only).
//!
//! Data: `$SKETCH_FACE_DATA/capture/livelinkface` and `$SKETCH_FACE_DATA/characters/ict_face`.

use std::path::{Path, PathBuf};

use clap::Parser;
use plotters::prelude::*;
use plotters::style::FontStyle;

use bevy_sketch_face::capture::{
    self, BuildOptions, MarkerSource, ProtocolConfig, RegionTrack, SegmentConfig, VirtualMarkerRig, build_take,
    read_live_link_face, take_transition_info,
};
use bevy_sketch_face::timeline::{Interpolation, IntervalShape, PreparedInterval, ScoredRegion, TransitionLibrary, TransitionRegion};

#[derive(Parser)]
#[command(about = "Draw Fig. 8 and Fig. 10 from real capture")]
struct Args {
    /// Output folder.
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    /// Shared data folder (default: $SKETCH_FACE_DATA).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Take to draw (file stem in capture/livelinkface).
    #[arg(long, default_value = "alex_rom_3")]
    take: String,
    /// Window start, seconds.
    #[arg(long, default_value_t = 24.0)]
    from: f64,
    /// Window end, seconds.
    #[arg(long, default_value_t = 44.0)]
    to: f64,
}

type Fallible<T> = Result<T, Box<dyn std::error::Error>>;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Fallible<()> {
    let args = Args::parse();
    plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT)
        .map_err(|_| "cannot load the embedded font")?;
    let data = args
        .data
        .clone()
        .or_else(|| std::env::var_os("SKETCH_FACE_DATA").map(PathBuf::from))
        .ok_or("set SKETCH_FACE_DATA or pass --data")?;
    let capture_dir = data.join("capture/livelinkface");
    let character = data.join("characters/ict_face");
    let rig = VirtualMarkerRig::load(&character.join("ict_face_landmarks.json"), &character.join("ict_face_arkit53.glb"))?;
    std::fs::create_dir_all(&args.out)?;
    let take_path = capture_dir.join(format!("{}.csv", args.take));
    let capture = read_live_link_face(&take_path)?;
    fig8(&args, &rig, &capture, &args.out.join("fig8.png"))?;
    // Library from the other takes only, as in the benchmark.
    let mut contributions = Vec::new();
    let mut others: Vec<PathBuf> = std::fs::read_dir(&capture_dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv") && p != &take_path)
        .collect();
    others.sort();
    for path in &others {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        contributions.push(build_take(&name, &read_live_link_face(path)?, MarkerSource::Virtual(&rig), &BuildOptions::default())?);
    }
    let library = TransitionLibrary::assemble("figure", "", contributions, None);
    fig10(&args, &capture, &library, &args.out.join("fig10.png"))?;
    println!("wrote {} and {}", args.out.join("fig8.png").display(), args.out.join("fig10.png").display());
    Ok(())
}

fn window(times: &[f64], from: f64, to: f64) -> std::ops::Range<usize> {
    let a = times.partition_point(|t| *t < from);
    let b = times.partition_point(|t| *t <= to);
    a..b.max(a + 2).min(times.len())
}

/// Writes an RGB picture as PNG with the `png` crate the library already uses (plotters' own
/// encoder would bring a second, older `image` crate into the build).
fn write_png(path: &Path, (width, height): (u32, u32), rgb: &[u8]) -> Fallible<()> {
    let file = std::io::BufWriter::new(std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?);
    let mut encoder = png::Encoder::new(file, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(rgb)?;
    Ok(())
}

fn fig8(args: &Args, rig: &VirtualMarkerRig, capture: &bevy_sketch_face::capture::WeightCapture, path: &Path) -> Fallible<()> {
    let (uniform, info) = take_transition_info(capture, MarkerSource::Virtual(rig), 30.0)?;
    let range = window(&uniform.times, args.from, args.to);
    let t: Vec<f64> = uniform.times[range.clone()].to_vec();
    let mut pixels = vec![0u8; 1400 * 1050 * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (1400, 1050)).into_drawing_area();
        root.fill(&WHITE)?;
        let (title_area, body) = root.split_vertically(50);
        title_area.titled(
            &format!(
                "Transition information from real capture (take {}, {:.0}-{:.0} s): virtual markers on the ICT face driven by Live Link Face weights",
                args.take, args.from, args.to
            ),
            ("sans-serif", 24),
        )?;
        let panels = body.split_evenly((3, 1));
        let segment_config = SegmentConfig::default();
        let specs = [
            (TransitionRegion::Upper, "(a) above the eyes: D_j of 22 brow and eye markers (thin), region mean (bold)", RGBColor(30, 90, 180)),
            (TransitionRegion::Lower, "(b) below the eyes: D_j of 12 outer-lip markers (thin), region mean (bold)", RGBColor(190, 50, 40)),
            (TransitionRegion::Whole, "(c) w(t) = mean of the region means; shaded: segmented transitions (flat lead, then movement)", RGBColor(20, 20, 20)),
        ];
        for (panel, (region, caption, color)) in panels.iter().zip(specs) {
            let markers: &[usize] = match region {
                TransitionRegion::Upper => &info.upper_markers,
                TransitionRegion::Lower => &info.lower_markers,
                TransitionRegion::Whole => &[],
            };
            let signal = info.signal(region);
            let mut y_max = signal[range.clone()].iter().fold(0.0f32, |m, v| m.max(*v));
            for &j in markers {
                y_max = y_max.max(info.distances[j][range.clone()].iter().fold(0.0f32, |m, v| m.max(*v)));
            }
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, ("sans-serif", 21))
                .margin(12)
                .x_label_area_size(38)
                .y_label_area_size(70)
                .build_cartesian_2d(args.from..args.to, 0.0f32..(y_max * 1.08).max(1e-3))?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc("distance from neutral (mm)")
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(WHITE.mix(0.0))
                .draw()?;
            if region == TransitionRegion::Whole {
                for seg in capture::segment_transitions(signal, &segment_config) {
                    if seg.end < range.start || seg.onset > range.end {
                        continue;
                    }
                    let (a, b) = (uniform.times[seg.onset], uniform.times[seg.end]);
                    let lead = uniform.times[seg.start].max(args.from);
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [(lead, 0.0), (a, y_max * 1.08)],
                        RGBColor(120, 120, 120).mix(0.08).filled(),
                    )))?;
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [(a, 0.0), (b, y_max * 1.08)],
                        RGBColor(230, 150, 0).mix(0.35).filled(),
                    )))?;
                }
            }
            for &j in markers {
                let series = t.iter().zip(&info.distances[j][range.clone()]).map(|(x, y)| (*x, *y));
                chart.draw_series(LineSeries::new(series, color.mix(0.35).stroke_width(1)))?;
            }
            let series = t.iter().zip(&signal[range.clone()]).map(|(x, y)| (*x, *y));
            chart.draw_series(LineSeries::new(series, color.stroke_width(3)))?;
        }
        root.present()?;
    }
    write_png(path, (1400, 1050), &pixels)
}

fn fig10(args: &Args, capture: &bevy_sketch_face::capture::WeightCapture, library: &TransitionLibrary, path: &Path) -> Fallible<()> {
    let config = ProtocolConfig::default();
    let mut pixels = vec![0u8; 1400 * 1000 * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (1400, 1000)).into_drawing_area();
        root.fill(&WHITE)?;
        let (title_area, body) = root.split_vertically(50);
        title_area.titled(
            &format!(
                "Blend weights between keys at settle points (take {}, {:.0}-{:.0} s; data-driven methods learned from the other takes)",
                args.take, args.from, args.to
            ),
            ("sans-serif", 24),
        )?;
        let panels = body.split_evenly((2, 1));
        let methods = [
            (Interpolation::Linear, "linear", RGBColor(40, 90, 200)),
            (Interpolation::Paper, "paper (library curve, stretched flat lead)", RGBColor(230, 130, 0)),
            (Interpolation::Learned, "learned expected progress", RGBColor(20, 150, 60)),
        ];
        for (panel, region) in panels.iter().zip(ScoredRegion::ALL) {
            let track = RegionTrack::from_capture(capture, region);
            let keys = capture::settle_keys(&track, &capture::movement_episodes(&track, &config));
            let range = window(&capture.times, args.from, args.to);
            // The region channel that moves most in the window.
            let names: Vec<&String> = capture.channel_names.iter().filter(|n| region.includes(n)).collect();
            let spread = |c: usize| {
                let v: Vec<f32> = range.clone().map(|i| track.pose(i)[c]).collect();
                v.iter().fold(f32::MIN, |m, x| m.max(*x)) - v.iter().fold(f32::MAX, |m, x| m.min(*x))
            };
            let channel = (0..track.dims).max_by(|a, b| spread(*a).total_cmp(&spread(*b))).unwrap_or(0);
            let mut chart = ChartBuilder::on(panel)
                .caption(
                    format!("({}) {} face: channel {} (keys: black dots)", if region == ScoredRegion::Upper { "a" } else { "b" }, region.name(), names[channel]),
                    ("sans-serif", 21),
                )
                .margin(12)
                .x_label_area_size(38)
                .y_label_area_size(60)
                .build_cartesian_2d(args.from..args.to, -0.02f32..1.05f32)?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc("blend weight")
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(WHITE.mix(0.0))
                .draw()?;
            let t = &capture.times;
            chart
                .draw_series(LineSeries::new(range.clone().map(|i| (t[i], track.pose(i)[channel])), RGBColor(120, 120, 120).stroke_width(5)))?
                .label("captured")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], RGBColor(120, 120, 120).stroke_width(5)));
            for (method, label, color) in methods {
                let mut points = Vec::new();
                for k in keys.windows(2) {
                    let (a, b) = (k[0], k[1]);
                    if b < range.start || a > range.end {
                        continue;
                    }
                    let (pa, pb) = (track.pose(a), track.pose(b));
                    let shape = IntervalShape::between(region, ((b - a) as f64 / track.frame_rate) as f32, pa, pb);
                    let prepared = PreparedInterval::new(method, &shape, Some(library))?;
                    for f in a..=b {
                        if range.contains(&f) {
                            let u = prepared.progress((f - a) as f32 / (b - a) as f32);
                            points.push((t[f], pa[channel] + u * (pb[channel] - pa[channel])));
                        }
                    }
                }
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(2)))?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], color.stroke_width(3)));
            }
            chart.draw_series(
                keys.iter().filter(|k| range.contains(k)).map(|&k| Circle::new((t[k], track.pose(k)[channel]), 5, BLACK.filled())),
            )?;
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .label_font(("sans-serif", 17))
                .draw()?;
        }
        root.present()?;
    }
    write_png(path, (1400, 1000), &pixels)
}
