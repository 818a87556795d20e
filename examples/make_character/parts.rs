//! The parts besides the skin: eyeballs (sclera, iris and pupil as separate primitives), teeth,
//! tongue, brows, hair and ears. Each builder takes the geometric "pose" it needs (a jaw
//! transform, a brow curve, ...) so that `targets.rs` can rebuild the same topology deformed.

use super::head::{SKIN_TONE, Skin};
use super::layout::*;
use super::math::*;
use super::mesh::{Mat, MeshData, TubeStation, sweep_tube};
use super::sdf;

// ----------------------------------------------------------------------------------------------
// Eyes
// ----------------------------------------------------------------------------------------------

/// Polar angle (from the gaze direction) of the pupil's edge, degrees.
pub const PUPIL_ANGLE: f64 = 13.5;
/// Polar angle of the iris's edge, degrees.
pub const IRIS_ANGLE: f64 = 31.0;
const EYE_SEGMENTS: usize = 48;

/// One eyeball centred at the origin looking down +Z, with analytic normals. The iris is a
/// shallow dome recessed under the cornea line for a little depth; the pupil and iris edges
/// are exact vertex rings so the three materials meet crisply.
pub fn eyeball() -> (MeshData, Vec<V3>) {
    let mut m = MeshData { has_colors: true, ..Default::default() };
    let mut normals = Vec::new();
    let bands: [(Mat, f64, f64, usize); 3] = [
        (Mat::Pupil, 0.0, PUPIL_ANGLE, 3),
        (Mat::Iris, PUPIL_ANGLE, IRIS_ANGLE, 6),
        // The back of the eyeball is never seen (it sits in the head): stop at 125 degrees.
        (Mat::Sclera, IRIS_ANGLE, 125.0, 11),
    ];
    for (mat, a0, a1, n_rings) in bands {
        let g = m.group(mat);
        let mut rings: Vec<Vec<u32>> = Vec::new();
        for r in 0..=n_rings {
            let a = deg(mix(a0, a1, r as f64 / n_rings as f64));
            let ring_count = if a.sin().abs() < 1e-9 { 1 } else { EYE_SEGMENTS };
            let mut ring = Vec::new();
            for k in 0..ring_count {
                let phi = k as f64 / EYE_SEGMENTS as f64 * std::f64::consts::TAU;
                let n = v3(a.sin() * phi.cos(), a.sin() * phi.sin(), a.cos());
                let id = m.vertex(n * EYE_RADIUS);
                normals.push(n);
                // Iris colour: a darker limbal ring, lighter toward the pupil.
                let t = (a.to_degrees() - PUPIL_ANGLE) / (IRIS_ANGLE - PUPIL_ANGLE);
                m.colors[id as usize] = match mat {
                    Mat::Iris => v3(0.85, 0.85, 0.85)
                        .lerp(v3(0.35, 0.35, 0.4), smoothstep(0.55, 1.0, t))
                        .lerp(v3(1.0, 1.0, 0.9), smoothstep(0.45, 0.0, t) * 0.8),
                    _ => v3(1.0, 1.0, 1.0),
                };
                ring.push(id);
            }
            rings.push(ring);
        }
        for r in 0..n_rings {
            let (inner, outer) = (&rings[r], &rings[r + 1]);
            for k in 0..EYE_SEGMENTS {
                let k1 = (k + 1) % EYE_SEGMENTS;
                // Looking at the eye from the front (+Z), phi turns counter-clockwise.
                if inner.len() == 1 {
                    m.tri(g, inner[0], outer[k], outer[k1]);
                } else if outer.len() == 1 {
                    m.tri(g, inner[k], outer[0], inner[k1]);
                } else {
                    m.quad(g, inner[k], outer[k], outer[k1], inner[k1]);
                }
            }
        }
    }
    // A painted catch-light: a small disc just above the cornea, up and toward the character's
    // right (where the key light of the gallery comes from), unlit so it always reads.
    let g = m.group(Mat::Highlight);
    let axis = v3(-0.19, 0.23, 1.0).normalize();
    let side = V3::Y.cross(axis).normalize();
    let up = axis.cross(side);
    let center = m.vertex(axis * (EYE_RADIUS + 0.00025));
    normals.push(axis);
    let ring: Vec<u32> = (0..HIGHLIGHT_SEGMENTS)
        .map(|k| {
            let a = k as f64 / HIGHLIGHT_SEGMENTS as f64 * std::f64::consts::TAU;
            // Slightly oval, about 5 degrees across at its widest.
            let d = (axis + side * (deg(5.2) * a.cos()) + up * (deg(4.2) * a.sin())).normalize();
            normals.push(d);
            m.vertex(d * (EYE_RADIUS + 0.00025))
        })
        .collect();
    for k in 0..HIGHLIGHT_SEGMENTS {
        m.tri(g, center, ring[k], ring[(k + 1) % HIGHLIGHT_SEGMENTS]);
    }
    (m, normals)
}

const HIGHLIGHT_SEGMENTS: usize = 12;

// ----------------------------------------------------------------------------------------------
// Jaw-carried parts
// ----------------------------------------------------------------------------------------------

/// A rigid placement of the lower jaw: rotation about [`JAW_PIVOT`]'s X axis by `open`
/// radians (positive opens), then a translation.
#[derive(Clone, Copy, Debug, Default)]
pub struct JawPose {
    pub open: f64,
    pub shift: V3,
}

impl JawPose {
    /// Where the jaw pose carries a point of the neutral jaw.
    pub fn apply(&self, p: V3) -> V3 {
        // Rotating about +X by a positive angle turns +Z toward -Y: the chin drops.
        rotate_about(p, JAW_PIVOT, V3::X, self.open) + self.shift
    }
}

/// Lip-line depth the teeth are placed from (front of the mouth).
fn mouth_front_z(skin: &Skin) -> f64 {
    skin.mouth
        .vertices
        .iter()
        .filter(|v| v.depth == 0.0)
        .map(|v| skin.mesh.positions[v.vertex as usize].z)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// One tooth row as a rounded band following the dental arch. `upper` selects the row.
pub fn teeth(skin: &Skin, upper: bool) -> MeshData {
    let mut m = MeshData::default();
    let g = m.group(Mat::Teeth);
    let z0 = mouth_front_z(skin) - if upper { 0.0055 } else { 0.0072 };
    let half_w = if upper { 0.0175 } else { 0.0158 };
    let arch_depth = if upper { 0.012 } else { 0.011 };
    let (y_lo, y_hi) = if upper { (MOUTH_Y + 0.0006, MOUTH_Y + 0.0095) } else { (MOUTH_Y - 0.0088, MOUTH_Y - 0.0012) };
    let n = 41;
    let stations: Vec<TubeStation> = (0..n)
        .map(|k| {
            // From the left end (+X) to the right end, so that side x up runs along the path.
            let s = 1.0 - 2.0 * k as f64 / (n - 1) as f64;
            let x = s * half_w;
            let z = z0 - arch_depth * s * s;
            // Outward normal of the arch (x, z) curve.
            let tangent = v3(-half_w, 0.0, 4.0 * arch_depth * s).normalize();
            let side = tangent.cross(V3::Y).normalize() * -1.0;
            let side = if side.z < 0.0 { side * -1.0 } else { side };
            // Rounded ends: the band narrows toward the back.
            let taper = (1.0 - s.abs().powf(6.0)).max(0.0).sqrt();
            // Front teeth slightly longer; a small scallop marks the individual teeth.
            let scallop = 0.00045 * (1.0 - (s * 6.5 * std::f64::consts::PI).cos()) * 0.5;
            let length = (y_hi - y_lo) * (1.0 - 0.25 * s * s) - scallop;
            let y_mid = if upper { y_lo + (y_hi - y_lo) - length * 0.5 } else { y_hi - (y_hi - y_lo) + length * 0.5 };
            TubeStation {
                center: v3(x, y_mid, z),
                side,
                up: V3::Y,
                half_width: 0.0021 * taper.max(0.15),
                half_height: 0.5 * length * taper.max(0.3),
            }
        })
        .collect();
    sweep_tube(&mut m, g, &stations, 16, 5.0);
    m
}

/// The tongue at rest on the floor of the mouth, or stuck out by `out` in [0, 1].
pub fn tongue(skin: &Skin, out: f64) -> MeshData {
    let mut m = MeshData::default();
    let g = m.group(Mat::Tongue);
    let front = mouth_front_z(skin);
    let center = v3(0.0, MOUTH_Y - 0.0095, front - 0.021);
    let radii = v3(0.0145, 0.0052, 0.0185);
    let (rings, segs) = (18, 28);
    let mut grid = Vec::new();
    for r in 0..=rings {
        // Polar angle from the tip (+Z).
        let a = std::f64::consts::PI * r as f64 / rings as f64;
        let mut ring = Vec::new();
        let count = if r == 0 || r == rings { 1 } else { segs };
        for k in 0..count {
            let phi = k as f64 / segs as f64 * std::f64::consts::TAU;
            let d = v3(a.sin() * phi.cos(), a.sin() * phi.sin(), a.cos());
            let mut p = center + d.mul_elem(radii);
            // A shallow groove along the middle of the upper side.
            if d.y > 0.0 {
                p.y -= 0.0012 * bump(d.x.abs(), 0.45) * d.y;
            }
            // Sticking out: the front half slides forward and droops over the lower lip.
            let front_part = smoothstep(-0.6, 0.9, d.z);
            p += v3(0.0, -0.0045 * front_part * front_part, 0.024 * front_part) * out;
            p.x *= 1.0 - 0.12 * out * front_part;
            ring.push(m.vertex(p));
        }
        grid.push(ring);
    }
    for r in 0..rings {
        for k in 0..segs {
            let k1 = (k + 1) % segs;
            let (a, b) = (&grid[r], &grid[r + 1]);
            // Seen from outside with the tip toward the viewer, phi turns counter-clockwise.
            if a.len() == 1 {
                m.tri(g, a[0], b[k], b[k1]);
            } else if b.len() == 1 {
                m.tri(g, a[k], b[0], a[k1]);
            } else {
                m.quad(g, a[k], b[k], b[k1], a[k1]);
            }
        }
    }
    m
}

// ----------------------------------------------------------------------------------------------
// Brows
// ----------------------------------------------------------------------------------------------

/// Number of stations along each brow.
pub const BROW_STATIONS: usize = 24;

/// x of the inner and outer end of the left brow's centre line.
pub const BROW_X: (f64, f64) = (0.013, 0.054);

/// The neutral centre line of the left brow (before projection onto the skin), inner end first.
pub fn brow_line() -> Vec<V3> {
    (0..BROW_STATIONS)
        .map(|k| {
            let t = k as f64 / (BROW_STATIONS - 1) as f64;
            let x = mix(BROW_X.0, BROW_X.1, t);
            // A friendly arch, highest a bit outside the middle, outer end dropping.
            let y = EYE_LEFT.y + 0.0305 + 0.0065 * (std::f64::consts::PI * (0.1 + 0.85 * t)).sin() - 0.0055 * t;
            v3(x, y, 0.1)
        })
        .collect()
}

/// Projects a point onto the skin's neutral surface along the ray from the head centre.
pub fn onto_skin(p: V3) -> V3 {
    let dir = (p - HEAD_CENTER).normalize();
    sdf::outermost_hit(sdf::skin, HEAD_CENTER, dir, 0.3).expect("ray hits the skin")
}

/// Both brows as thick tapered strokes lying on the skin, from the left brow's centre line
/// (given in left-brow space, i.e. +X) and the right brow's (also given mirrored to +X).
pub fn brows(left_line: &[V3], right_line_mirrored: &[V3]) -> MeshData {
    let mut m = MeshData::default();
    let left = brow_mesh(left_line);
    let right = mirror_mesh(&brow_mesh(right_line_mirrored));
    m.append(&left);
    m.append(&right);
    m
}

fn brow_mesh(line: &[V3]) -> MeshData {
    let mut m = MeshData::default();
    let g = m.group(Mat::Brow);
    let on: Vec<V3> = line.iter().map(|&p| onto_skin(p)).collect();
    let n = on.len();
    let stations: Vec<TubeStation> = (0..n)
        .map(|k| {
            let t = k as f64 / (n - 1) as f64;
            let normal = sdf::gradient(sdf::skin, on[k]);
            let along = (on[(k + 1).min(n - 1)] - on[k.saturating_sub(1)]).normalize();
            let up = along.cross(normal).normalize();
            let along = normal.cross(up);
            let _ = along;
            // Thick inner end, tapering to a point at the outer end; rounded inner end.
            let thickness = (t * 12.0).min(1.0).sqrt() * (1.0 - t).powf(0.6);
            TubeStation {
                center: on[k] + normal * 0.0009,
                side: normal,
                up,
                half_width: 0.0017 * thickness.max(0.05),
                half_height: 0.0052 * thickness.max(0.05),
            }
        })
        .collect();
    sweep_tube(&mut m, g, &stations, 14, 2.6);
    m
}

/// Mirror image through x = 0 with the winding reversed (so it stays outward-facing).
pub fn mirror_mesh(src: &MeshData) -> MeshData {
    let mut m = src.clone();
    for p in &mut m.positions {
        *p = p.mirror_x();
    }
    for g in &mut m.groups {
        for t in &mut g.triangles {
            t.swap(1, 2);
        }
    }
    m
}

// ----------------------------------------------------------------------------------------------
// Hair
// ----------------------------------------------------------------------------------------------

/// Number of chunky locks around the head (grooves between them, fringe tips at their middles).
const LOCKS: f64 = 17.0;
/// Azimuth of one lock's middle (the others follow every 360/LOCKS degrees), degrees.
const LOCK_PHASE: f64 = 6.0;
/// How much the locks swirl from the crown toward the hairline, radians of phase.
const LOCK_TWIST: f64 = 2.2;

/// Phase of the lock pattern at polar angle `theta`, azimuth `phi` (0 at a lock's middle).
fn lock_phase(theta: f64, phi: f64) -> f64 {
    LOCKS * (phi - deg(LOCK_PHASE)) + LOCK_TWIST * (1.0 - theta / deg(120.0))
}

/// The hair volume: a thick cap over the skull with a soft quiff, chunky swirling locks and a
/// scalloped fringe.
pub fn hair_field(p: V3) -> f64 {
    let pm = v3(p.x.abs(), p.y, p.z);
    let shell = sdf::ellipsoid(p, v3(0.0, 0.207, -0.006), v3(0.099, 0.111, 0.108));
    let mut d = shell;
    // Fuller at the back.
    let back = sdf::ellipsoid(p, v3(0.0, 0.2, -0.03), v3(0.097, 0.1, 0.09));
    d = sdf::smin(d, back, 0.03);
    // A quiff rising over the forehead, swept toward the character's right.
    let quiff = sdf::ellipsoid(p, v3(-0.014, 0.292, 0.046), v3(0.06, 0.034, 0.056));
    d = sdf::smin(d, quiff, 0.035);
    // Side volume above the ears.
    let puff = sdf::ellipsoid(pm, v3(0.072, 0.235, 0.005), v3(0.03, 0.04, 0.055));
    d = sdf::smin(d, puff, 0.03);
    // Grooves between the locks, fading out at the crown where the locks start.
    let q = p - HEAD_CENTER;
    let r = q.length();
    let theta = (q.y / r).clamp(-1.0, 1.0).acos();
    let phi = q.x.atan2(q.z);
    let wave = 0.5 - 0.5 * lock_phase(theta, phi).cos();
    d + 0.0026 * wave * wave * smoothstep(deg(12.0), deg(40.0), theta)
}

/// Polar angle (from +Y, about the head centre) of the hairline at azimuth `phi`, radians.
fn hairline(phi: f64) -> f64 {
    let a = phi.to_degrees();
    let base = {
        let t = a.abs();
        let table = [(0.0, 55.0), (30.0, 59.0), (55.0, 72.0), (75.0, 86.0), (95.0, 92.0), (120.0, 104.0), (150.0, 116.0), (180.0, 120.0)];
        let mut v = table[table.len() - 1].1;
        for w in table.windows(2) {
            if t <= w[1].0 {
                let f = smoothstep(w[0].0, w[1].0, t);
                v = mix(w[0].1, w[1].1, f);
                break;
            }
        }
        v
    };
    // Each lock ends in a rounded tip: the hairline dips under the middle of every lock
    // (deepest over the forehead, where they form the fringe).
    let theta_h = deg(base);
    let tip = (0.5 + 0.5 * lock_phase(theta_h, phi).cos()).powf(2.5);
    let fringe_len = 6.5 * bump(a.abs() / 70.0, 1.0) + 3.5;
    let fringe = fringe_len * tip;
    // Sideburn tufts in front of the ears.
    let burn = 8.0 * bump((a.abs() - 78.0) / 8.0, 1.0).sqrt();
    deg(base + fringe.max(burn))
}

/// The hair shell: outer surface from the hair field, rolled under at the hairline so its edge
/// lies beneath the skin.
#[allow(clippy::needless_range_loop)] // grid code reads best with (row, column) indices
pub fn hair() -> MeshData {
    let mut m = MeshData::default();
    let g = m.group(Mat::Hair);
    let cols = 104;
    let rows = 36;
    let phis: Vec<f64> = (0..cols).map(|j| -std::f64::consts::PI + std::f64::consts::TAU * j as f64 / cols as f64).collect();
    let mut grid = vec![vec![0u32; cols]; rows + 2];
    for (j, &phi) in phis.iter().enumerate() {
        let th = hairline(phi);
        for i in 0..rows {
            let f = (i + 1) as f64 / rows as f64;
            // Denser rows near the hairline, where the locks curve.
            let theta = th * (1.0 - (1.0 - f) * (1.0 - f) * 0.0) * f.powf(0.85);
            let dir = polar_dir(theta, phi);
            let p = sdf::outermost_hit(hair_field, HEAD_CENTER, dir, 0.35).expect("hair ray");
            grid[i][j] = m.vertex(p);
        }
        // Roll under: a point between hair and skin, then one just inside the skin.
        let dir = polar_dir(th + deg(0.8), phi);
        let outer = sdf::outermost_hit(hair_field, HEAD_CENTER, dir, 0.35).expect("hair ray");
        let skin = sdf::outermost_hit(sdf::skin, HEAD_CENTER, dir, 0.35).expect("skin ray");
        grid[rows][j] = m.vertex(outer.lerp(skin, 0.55));
        let dir2 = polar_dir(th + deg(0.3), phi);
        let skin2 = sdf::outermost_hit(sdf::skin, HEAD_CENTER, dir2, 0.35).expect("skin ray");
        grid[rows + 1][j] = m.vertex(skin2 - dir2 * 0.0025);
    }
    let crown = sdf::outermost_hit(hair_field, HEAD_CENTER, V3::Y, 0.35).expect("hair crown");
    let pole = m.vertex(v3(0.0, crown.y, crown.z));
    for j in 0..cols {
        let j1 = (j + 1) % cols;
        m.tri(g, pole, grid[0][j], grid[0][j1]);
        for i in 0..rows + 1 {
            m.quad(g, grid[i][j], grid[i + 1][j], grid[i + 1][j1], grid[i][j1]);
        }
    }
    m
}

// ----------------------------------------------------------------------------------------------
// Ears
// ----------------------------------------------------------------------------------------------

/// Both ears: rounded shells with a hollow, set into the sides of the head.
pub fn ears() -> MeshData {
    let mut left = MeshData { has_colors: true, ..Default::default() };
    let g = left.group(Mat::Skin);
    let (rings, segs) = (16, 28);
    let center = v3(0.0885, 0.19, -0.006);
    let mut grid = Vec::new();
    for r in 0..=rings {
        let a = std::f64::consts::PI * r as f64 / rings as f64;
        let count = if r == 0 || r == rings { 1 } else { segs };
        let mut ring = Vec::new();
        for k in 0..count {
            let phi = k as f64 / segs as f64 * std::f64::consts::TAU;
            // Local frame: d.x out of the head, (d.y, d.z) in the ear's plane.
            let d = v3(a.cos(), a.sin() * phi.sin(), a.sin() * phi.cos());
            let mut q = v3(d.x * 0.0065, d.y * 0.0175, d.z * 0.0125);
            // The bowl: the outer face is hollowed in the middle.
            if d.x > 0.0 {
                q.x -= 0.0075 * bump((d.y * d.y + d.z * d.z).sqrt(), 0.8) * d.x;
            }
            // Stick out a little at the back: turn the ear plane about Y.
            let p = rotate_about(center + q, center, V3::Y, deg(-22.0));
            let id = left.vertex(p);
            left.colors[id as usize] = SKIN_TONE.lerp(v3(0.86, 0.33, 0.27), 0.35 * smoothstep(0.5, 0.0, d.x.abs()));
            ring.push(id);
        }
        grid.push(ring);
    }
    for r in 0..rings {
        for k in 0..segs {
            let k1 = (k + 1) % segs;
            let (a, b) = (&grid[r], &grid[r + 1]);
            // This frame is mirrored relative to the tongue's, so the winding is too.
            if a.len() == 1 {
                left.tri(g, a[0], b[k1], b[k]);
            } else if b.len() == 1 {
                left.tri(g, a[k1], b[0], a[k]);
            } else {
                left.quad(g, a[k1], b[k1], b[k], a[k]);
            }
        }
    }
    let mut both = left.clone();
    both.append(&mirror_mesh(&left));
    both
}
