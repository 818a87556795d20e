//! The head skin: one watertight surface from the crown to the neck rim, sampled from the skin
//! field (`sdf.rs`) on a latitude/longitude grid of rays from [`HEAD_CENTER`].
//!
//! The grid is feature-aligned so that the blend shapes can open and close things:
//! - one grid row passes through both eyes; along it the grid is *cut* over each eye's width
//!   (the vertices are doubled), and the two sides of each cut are pulled apart along the
//!   eyeball into the upper and lower eyelid. The lid margins then roll in over a rim to just
//!   inside the eyeball, which fills the hole.
//! - another row is cut over the mouth's width: the lips meet along it, and the cut's edge
//!   continues inward into a closed mouth bag (the inner mouth, its own material).
//!
//! Besides the mesh, [`Skin`] keeps the coordinates the blend shapes need (eye-local lid
//! coordinates, the mouth loop) so `targets.rs` can re-pose the lids exactly the way the
//! neutral face was made.

use super::layout::*;
use super::math::*;
use super::mesh::{Mat, MeshData, bridge_rings, cap_ring, orient_boundary_loop};
use super::sdf;

/// Eyelid aperture, in degrees of elevation on the eyeball above the cut row, as a function of
/// `u` in [-1 (inner corner), 1 (outer corner)]. Both are exactly 0 at the corners.
#[derive(Clone, Copy, Debug)]
pub struct LidEdges {
    pub upper: f64,
    pub lower: f64,
}

/// The lid shape of the neutral face.
pub fn neutral_lids(u: f64) -> LidEdges {
    let t = (1.0 - u * u).max(0.0);
    LidEdges {
        // A round, wide-open upper lid whose highest point is a little toward the nose.
        upper: 34.0 * t.powf(0.55) * (1.0 - 0.10 * u),
        // A flatter lower lid, lowest slightly toward the outer corner.
        lower: -25.0 * t.powf(0.75) * (1.0 + 0.12 * u),
    }
}

/// Lid shape with the eye shut: both margins on one line a little below the eye's middle.
pub fn closed_lids(u: f64) -> LidEdges {
    let t = (1.0 - u * u).max(0.0);
    let line = -7.0 * t.powf(0.8);
    LidEdges { upper: line, lower: line }
}

/// Eye-space elevation limits of the lid remapping: skin above `LID_TOP` or below
/// `LID_BOTTOM` (degrees, eye-local) never moves with the lids...
pub const LID_TOP: f64 = 62.0;
pub const LID_BOTTOM: f64 = -50.0;
/// ...and neither does skin farther than this from the eyeball's surface.
pub const LID_REACH: f64 = 0.014;
/// Eye-local azimuths of the aperture's corners (degrees): the inner corner is closer to the
/// eye's axis because the face rises toward the nose bridge.
pub const APERTURE_INNER: f64 = -39.0;
pub const APERTURE_OUTER: f64 = 47.0;

/// A vertex of one eye's boundary loop (lid margin), in left-eye space.
#[derive(Clone, Copy, Debug)]
pub struct EyeLoopVertex {
    pub vertex: u32,
    /// Eye-local azimuth (radians, left-eye space).
    pub alpha: f64,
    /// Position across the aperture, -1 inner corner .. 1 outer corner.
    pub u: f64,
    /// Eye-local elevation of the cut at this column (radians).
    pub beta_cut: f64,
    /// +1 upper lid, -1 lower lid, 0 corner.
    pub side: i8,
}

/// A grid vertex that the lids move, in left-eye space.
#[derive(Clone, Copy, Debug)]
pub struct LidVertex {
    pub vertex: u32,
    pub alpha: f64,
    pub u: f64,
    pub beta_cut: f64,
    /// Elevation of the un-remapped surface sample (radians).
    pub beta_raw: f64,
    /// Elevation of the first vertex of this column that the lids do not move (radians).
    pub beta_limit: f64,
    /// Distance of the un-remapped sample from the eye centre.
    pub r_raw: f64,
    pub upper: bool,
}

/// One eye's lid rig.
#[derive(Clone, Debug, Default)]
pub struct EyeRig {
    /// The lid margin loop (also the first ring of the rim).
    pub margin: Vec<EyeLoopVertex>,
    /// Rim rings following the margin: `rims[k][i]` belongs to `margin[i]`.
    pub rims: Vec<Vec<u32>>,
    pub lid_vertices: Vec<LidVertex>,
}

/// A vertex of the mouth loop or the mouth bag.
#[derive(Clone, Copy, Debug)]
pub struct MouthVertex {
    pub vertex: u32,
    /// Angle around the mouth loop (elliptic coordinate): (0, pi) upper lip, (-pi, 0) lower lip,
    /// 0 the left corner, pi the right corner.
    pub omega: f64,
    /// Depth behind the lip line (0 on the loop).
    pub depth: f64,
}

/// The mouth rig: the slit between the lips and the bag behind it.
#[derive(Clone, Debug, Default)]
pub struct MouthRig {
    /// x of the left corner (the right one is at `-corner_x`).
    pub corner_x: f64,
    /// y of the corners.
    pub corner_y: f64,
    /// The lip line: loop vertices, then bag rings; all with elliptic angle and depth.
    pub vertices: Vec<MouthVertex>,
}

/// Per-vertex role in the skin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// On the skin surface, free to slide along it.
    Surface,
    /// Moved by an eye's lid rig (eye index).
    Lid(usize),
    /// Lid rim ring vertex (eye index), off the surface.
    Rim(usize),
    /// Lip line or mouth bag.
    Mouth,
    /// Neck bottom cap (never moves).
    Cap,
}

/// The head skin with its rigs.
pub struct Skin {
    pub mesh: MeshData,
    pub kind: Vec<Kind>,
    /// +1 for the upper copy of a mouth-cut vertex, -1 for the lower copy, else 0.
    pub mouth_side: Vec<i8>,
    pub eyes: [EyeRig; 2],
    pub mouth: MouthRig,
}

/// Ray sampling of the skin field from the head centre.
fn sample(theta: f64, phi: f64) -> V3 {
    sdf::outermost_hit(sdf::skin, HEAD_CENTER, polar_dir(theta, phi), 0.3)
        .expect("every ray from the head centre leaves the skin")
}

/// Places samples on [a, b] with spacing following `spacing(x)` (same units), both ends
/// included; returns the interior and end points in increasing order.
fn distribute(a: f64, b: f64, spacing: &dyn Fn(f64) -> f64) -> Vec<f64> {
    const STEPS: usize = 4000;
    let h = (b - a) / STEPS as f64;
    let mut cdf = vec![0.0; STEPS + 1];
    for k in 0..STEPS {
        let x = a + (k as f64 + 0.5) * h;
        cdf[k + 1] = cdf[k] + h / spacing(x);
    }
    let total = cdf[STEPS];
    let n = (total.round() as usize).max(1);
    let mut out = vec![a];
    let mut k = 0;
    for m in 1..n {
        let target = total * m as f64 / n as f64;
        while cdf[k + 1] < target {
            k += 1;
        }
        let f = (target - cdf[k]) / (cdf[k + 1] - cdf[k]);
        out.push(a + (k as f64 + f) * h);
    }
    out.push(b);
    out
}

/// Piecewise-linear interpolation through (x, y) knots.
fn knots(x: f64, table: &[(f64, f64)]) -> f64 {
    if x <= table[0].0 {
        return table[0].1;
    }
    for w in table.windows(2) {
        if x <= w[1].0 {
            let t = (x - w[0].0) / (w[1].0 - w[0].0);
            return mix(w[0].1, w[1].1, t);
        }
    }
    table[table.len() - 1].1
}

/// Row spacing (degrees of polar angle): fine around brows, eyes and lips.
fn row_spacing(theta_deg: f64) -> f64 {
    knots(
        theta_deg,
        &[
            (0.0, 4.5),
            (35.0, 4.0),
            (55.0, 2.2),
            (66.0, 1.25),
            (104.0, 1.25),
            (112.0, 1.6),
            (118.0, 1.0),
            (133.0, 1.0),
            (142.0, 1.9),
            (165.0, 2.4),
        ],
    )
}

/// Column spacing (degrees of azimuth, symmetric): fine across the face.
fn col_spacing(phi_deg: f64) -> f64 {
    knots(phi_deg.abs(), &[(0.0, 1.2), (46.0, 1.2), (62.0, 2.6), (80.0, 5.0), (180.0, 7.0)])
}

/// Finds the polar angle whose sample at azimuth `phi` has height `y` (bisection).
fn theta_for_height(phi: f64, y: f64, lo_deg: f64, hi_deg: f64) -> f64 {
    let (mut lo, mut hi) = (deg(lo_deg), deg(hi_deg));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if sample(mid, phi).y > y { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// Eye-local spherical coordinates (left-eye space): (radius, azimuth, elevation).
pub fn eye_coords(p: V3) -> (f64, f64, f64) {
    let q = p - EYE_LEFT;
    let r = q.length();
    (r, q.x.atan2(q.z), (q.y / r).clamp(-1.0, 1.0).asin())
}

/// Unit direction for eye-local azimuth and elevation (left-eye space).
pub fn eye_dir(alpha: f64, beta: f64) -> V3 {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    v3(cb * sa, sb, cb * ca)
}

/// Left-eye space <-> eye `eye`'s space (the right eye is the mirror image).
pub fn eye_space(p: V3, eye: usize) -> V3 {
    if eye == 0 { p } else { p.mirror_x() }
}

/// Where a lid-zone vertex goes for the given lid edges (left-eye space in and out).
pub fn lid_vertex_position(v: &LidVertex, edges: &dyn Fn(f64) -> LidEdges) -> V3 {
    let e = edges(v.u);
    let limit = v.beta_limit;
    let beta = if v.upper {
        let edge = v.beta_cut + deg(e.upper);
        edge + (v.beta_raw - v.beta_cut) * (limit - edge) / (limit - v.beta_cut)
    } else {
        let edge = v.beta_cut + deg(e.lower);
        edge - (v.beta_cut - v.beta_raw) * (edge - limit) / (v.beta_cut - limit)
    };
    // Search only near the eye so that a ray cannot land on the nose or the cheek.
    sdf::outermost_hit(sdf::skin, EYE_LEFT, eye_dir(v.alpha, beta), v.r_raw * 1.25 + 0.004)
        .expect("eye rays leave the skin")
}

/// Rim geometry: (elevation offset toward the aperture in degrees, radius) of each rim ring
/// behind the margin. The last ring lies inside the eyeball, which hides the opening.
const RIM_RINGS: [(f64, f64); 2] = [(1.6, EYE_RADIUS + 0.00035), (2.6, EYE_RADIUS - 0.0015)];

/// Positions of the margin loop and the rim rings for the given lid edges (left-eye space).
/// Returns `(margin positions, rim ring positions)` in loop order.
pub fn margin_positions(rig: &EyeRig, edges: &dyn Fn(f64) -> LidEdges) -> (Vec<V3>, Vec<Vec<V3>>) {
    let mut margin = Vec::new();
    let mut rims = vec![Vec::new(); RIM_RINGS.len()];
    for m in &rig.margin {
        let e = edges(m.u);
        let offset = match m.side {
            1 => deg(e.upper),
            -1 => deg(e.lower),
            _ => 0.0,
        };
        let beta = m.beta_cut + offset;
        margin.push(
            sdf::outermost_hit(sdf::skin, EYE_LEFT, eye_dir(m.alpha, beta), 0.06)
                .expect("eye rays leave the skin"),
        );
        for (k, (dbeta, radius)) in RIM_RINGS.iter().enumerate() {
            // Upper rims step down toward the aperture, lower rims up; corners step inward.
            let (b, a) = match m.side {
                1 => (beta - deg(*dbeta), m.alpha),
                -1 => (beta + deg(*dbeta), m.alpha),
                _ => (beta, m.alpha - m.u.signum() * deg(*dbeta)),
            };
            rims[k].push(EYE_LEFT + eye_dir(a, b) * *radius);
        }
    }
    (margin, rims)
}

/// Builds the skin.
#[allow(clippy::needless_range_loop)] // grid code reads best with (row, column) indices
pub fn build() -> Skin {
    // --- Rows: three segments so the eye row and the mouth row are exact grid rows. -------
    let phi_eye = EYE_LEFT.x.atan2(EYE_LEFT.z - HEAD_CENTER.z);
    let theta_eye = theta_for_height(phi_eye, EYE_LEFT.y, 60.0, 110.0);
    let theta_mouth = theta_for_height(0.0, MOUTH_Y, 100.0, 150.0);
    let theta_top = deg(3.0);
    let theta_end = deg(157.0);
    let spacing = |t: f64| deg(row_spacing(t.to_degrees()));
    let mut thetas = distribute(theta_top, theta_eye, &spacing);
    let i_eye = thetas.len() - 1;
    thetas.pop();
    thetas.extend(distribute(theta_eye, theta_mouth, &spacing));
    let i_mouth = thetas.len() - 1;
    thetas.pop();
    thetas.extend(distribute(theta_mouth, theta_end, &spacing));
    let fan_rows = thetas.len();
    const NECK_ROWS: usize = 9;
    let rows = fan_rows + NECK_ROWS;

    // --- Columns: symmetric, phi = 0 straight ahead, increasing toward +X. ----------------
    let half = distribute(0.0, std::f64::consts::PI, &|p: f64| deg(col_spacing(p.to_degrees())));
    // half = [0, p1, .., pk, pi]
    let k = half.len() - 2;
    let mut phis: Vec<f64> = (1..=k).rev().map(|i| -half[i]).collect();
    phis.extend_from_slice(&half); // [-pk..-p1, 0, p1..pk, pi]
    let cols = phis.len();
    let center_col = k;
    // Mirror partner of a column.
    let mirror = |j: usize| if j == cols - 1 { j } else { 2 * k - j };

    // --- Raw samples (left half computed, right half mirrored for exact symmetry). --------
    let mut raw = vec![vec![V3::ZERO; cols]; rows];
    for j in center_col..cols {
        for i in 0..fan_rows {
            let mut p = sample(thetas[i], phis[j]);
            if j == center_col || j == cols - 1 {
                p.x = 0.0;
            }
            raw[i][j] = p;
        }
        // Neck: horizontal rays from the neck axis, from the last fan row down to the rim.
        let y_end = raw[fan_rows - 1][j].y;
        for n in 1..=NECK_ROWS {
            let y = mix(y_end, NECK_BASE_Y, n as f64 / NECK_ROWS as f64);
            let axis = v3(0.0, y, -0.012 - 0.01 * (y + 0.05) / 0.19);
            let dir = v3(phis[j].sin(), 0.0, phis[j].cos());
            let mut p = sdf::outermost_hit(sdf::skin, axis, dir, 0.2).expect("neck ray hits");
            if j == center_col || j == cols - 1 {
                p.x = 0.0;
            }
            raw[fan_rows - 1 + n][j] = p;
        }
    }
    for j in 0..center_col {
        for i in 0..rows {
            raw[i][j] = raw[i][mirror(j)].mirror_x();
        }
    }

    // --- Cuts. -------------------------------------------------------------------------------
    // Eye cut (left eye, columns with phi > 0): the row's vertices whose eye-local azimuth is
    // inside the aperture.
    let eye_alpha = |j: usize| eye_coords(raw[i_eye][j]).1;
    let left_eye_cols: Vec<usize> = (center_col..cols - 1)
        .filter(|&j| eye_alpha(j) > deg(APERTURE_INNER) && eye_alpha(j) < deg(APERTURE_OUTER))
        .collect();
    let (le0, le1) = (left_eye_cols[0], *left_eye_cols.last().unwrap());
    let (eye_in_col, eye_out_col) = (le0 - 1, le1 + 1);
    // Mouth cut: columns within the mouth's half width.
    let mouth_cols: Vec<usize> = (0..cols - 1)
        .filter(|&j| raw[i_mouth][j].x.abs() < MOUTH_HALF_WIDTH && raw[i_mouth][j].z > 0.0)
        .collect();
    let (mc0, mc1) = (mouth_cols[0], *mouth_cols.last().unwrap());

    let is_eye_cut = |j: usize| (le0..=le1).contains(&j) || (le0..=le1).contains(&mirror(j));
    let is_mouth_cut = |j: usize| (mc0..=mc1).contains(&j);

    // --- Vertices. ----------------------------------------------------------------------------
    let mut b = SkinBuilder {
        mesh: MeshData { has_colors: true, ..Default::default() },
        kind: Vec::new(),
        mouth_side: Vec::new(),
    };
    let skin_g = b.mesh.group(Mat::Skin);
    let mouth_g = b.mesh.group(Mat::InnerMouth);
    // above[i][j]: vertex used by faces above row i (and the regular vertex); below[i][j]:
    // the one used by faces below (a separate copy along the cuts).
    let mut above = vec![vec![0u32; cols]; rows];
    let mut below = vec![vec![0u32; cols]; rows];
    for i in 0..rows {
        for j in 0..cols {
            let cut_mouth = i == i_mouth && is_mouth_cut(j);
            let cut_eye = i == i_eye && is_eye_cut(j);
            let side = if cut_mouth { 1 } else { 0 };
            let a = b.push(raw[i][j], Kind::Surface, side);
            above[i][j] = a;
            below[i][j] = if cut_mouth {
                b.push(raw[i][j], Kind::Surface, -1)
            } else if cut_eye {
                b.push(raw[i][j], Kind::Surface, 0)
            } else {
                a
            };
        }
    }
    let mut pole = sample(0.0, 0.0);
    pole.x = 0.0;
    let top_pole = b.push(pole, Kind::Surface, 0);
    let mesh = &mut b.mesh;

    // --- Faces. --------------------------------------------------------------------------------
    for i in 0..rows - 1 {
        for j in 0..cols {
            let j1 = (j + 1) % cols;
            mesh.quad(skin_g, below[i][j], above[i + 1][j], above[i + 1][j1], below[i][j1]);
        }
    }
    for j in 0..cols {
        let j1 = (j + 1) % cols;
        mesh.tri(skin_g, top_pole, above[0][j], above[0][j1]);
    }
    // Neck rim cap with its own vertices (a flat bottom, not smoothed into the neck).
    let rim: Vec<u32> = (0..cols).map(|j| b.push(raw[rows - 1][j], Kind::Cap, 0)).collect();
    let mut rim_center = V3::ZERO;
    for j in 0..cols {
        rim_center += raw[rows - 1][j];
    }
    rim_center = rim_center / cols as f64;
    let c = b.push(rim_center, Kind::Cap, 0);
    for j in 0..cols {
        let j1 = (j + 1) % cols;
        b.mesh.tri(skin_g, c, rim[j1], rim[j]);
    }

    // --- Eyes: lid rigs, remap to the neutral aperture, rims. -----------------------------
    let mut eyes = [EyeRig::default(), EyeRig::default()];
    for (eye, rig) in eyes.iter_mut().enumerate() {
        // Columns of this eye, inner corner first, in left-eye space.
        let col_of = |jl: usize| if eye == 0 { jl } else { mirror(jl) };
        let corner_in = eye_coords(raw[i_eye][eye_in_col]);
        let corner_out = eye_coords(raw[i_eye][eye_out_col]);
        let u_of = |alpha: f64| -1.0 + 2.0 * (alpha - corner_in.1) / (corner_out.1 - corner_in.1);
        // Lid-zone grid vertices (in left-eye space the raw samples are the left eye's).
        for jl in le0..=le1 {
            let j = col_of(jl);
            let (_, alpha_cut, beta_cut) = eye_coords(raw[i_eye][jl]);
            let u = u_of(alpha_cut);
            // Walk up and down from the cut while the skin is near the eyeball.
            for upper in [true, false] {
                let mut zone = Vec::new();
                let mut i = i_eye;
                let limit = loop {
                    i = if upper { i - 1 } else { i + 1 };
                    let p = raw[i][jl];
                    let (r, alpha, beta) = eye_coords(p);
                    let beyond = if upper { beta >= deg(LID_TOP) } else { beta <= deg(LID_BOTTOM) };
                    if beyond || r > EYE_RADIUS + LID_REACH || p.z < EYE_LEFT.z - 0.005 {
                        break beta;
                    }
                    zone.push((i, r, alpha, beta));
                };
                for (i, r_raw, alpha, beta_raw) in zone {
                    let vertex = if upper { above[i][j] } else { below[i][j] };
                    b.kind[vertex as usize] = Kind::Lid(eye);
                    rig.lid_vertices.push(LidVertex {
                        vertex,
                        alpha,
                        u,
                        beta_cut,
                        beta_raw,
                        beta_limit: limit,
                        r_raw,
                        upper,
                    });
                }
            }
        }
        // The margin loop: inner corner, upper margin (inner to outer), outer corner, lower
        // margin (outer to inner).
        let mut loop_ = Vec::new();
        let corner = |jl: usize, c: (f64, f64, f64)| EyeLoopVertex {
            vertex: above[i_eye][col_of(jl)],
            alpha: c.1,
            u: u_of(c.1),
            beta_cut: c.2,
            side: 0,
        };
        loop_.push(corner(eye_in_col, corner_in));
        for jl in le0..=le1 {
            let (_, a, b) = eye_coords(raw[i_eye][jl]);
            loop_.push(EyeLoopVertex { vertex: above[i_eye][col_of(jl)], alpha: a, u: u_of(a), beta_cut: b, side: 1 });
        }
        loop_.push(corner(eye_out_col, corner_out));
        for jl in (le0..=le1).rev() {
            let (_, a, b) = eye_coords(raw[i_eye][jl]);
            loop_.push(EyeLoopVertex { vertex: below[i_eye][col_of(jl)], alpha: a, u: u_of(a), beta_cut: b, side: -1 });
        }
        for m in &loop_ {
            b.kind[m.vertex as usize] = Kind::Rim(eye);
        }
        rig.margin = loop_;
    }
    // Orientation of the margin loops, then rim rings.
    for eye in 0..2 {
        let mut ids: Vec<u32> = eyes[eye].margin.iter().map(|m| m.vertex).collect();
        let first = ids.clone();
        orient_boundary_loop(&b.mesh, &mut ids);
        if ids != first {
            eyes[eye].margin.reverse();
        }
        let (_, rims) = margin_positions(&eyes[eye], &neutral_lids);
        let mut prev: Vec<u32> = eyes[eye].margin.iter().map(|m| m.vertex).collect();
        for ring in rims {
            let ids: Vec<u32> = ring
                .iter()
                .map(|&p| b.push(eye_space(p, eye), Kind::Rim(eye), 0))
                .collect();
            bridge_rings(&mut b.mesh, skin_g, &prev, &ids, true);
            eyes[eye].rims.push(ids.clone());
            prev = ids;
        }
    }
    apply_lids(&mut b.mesh, &eyes, &[&neutral_lids, &neutral_lids]);

    // --- Mouth: pull the lip line in a little, build the bag. -----------------------------
    let mouth_rig = build_mouth(&mut b, skin_g, mouth_g, &above, &below, i_mouth, (mc0, mc1));

    let SkinBuilder { mesh, kind, mouth_side } = b;
    let mut skin = Skin { mesh, kind, mouth_side, eyes, mouth: mouth_rig };
    paint(&mut skin);
    skin
}

/// Moves every lid-rig vertex of both eyes to the given lid edges.
pub fn apply_lids(mesh: &mut MeshData, eyes: &[EyeRig; 2], edges: &[&dyn Fn(f64) -> LidEdges; 2]) {
    for (eye, rig) in eyes.iter().enumerate() {
        for v in &rig.lid_vertices {
            mesh.positions[v.vertex as usize] = eye_space(lid_vertex_position(v, edges[eye]), eye);
        }
        let (margin, rims) = margin_positions(rig, edges[eye]);
        for (m, p) in rig.margin.iter().zip(margin) {
            mesh.positions[m.vertex as usize] = eye_space(p, eye);
        }
        for (ring_ids, ring_pos) in rig.rims.iter().zip(rims) {
            for (&id, p) in ring_ids.iter().zip(ring_pos) {
                mesh.positions[id as usize] = eye_space(p, eye);
            }
        }
    }
}

/// Depths (behind the lip line) and section half-sizes of the mouth bag rings:
/// (depth, half width, half height).
const BAG_RINGS: [(f64, f64, f64); 9] = [
    (0.0018, 0.98, 0.0030),
    (0.0045, 1.02, 0.0080),
    (0.0085, 1.06, 0.0125),
    (0.0140, 1.06, 0.0165),
    (0.0205, 1.02, 0.0185),
    (0.0275, 0.92, 0.0180),
    (0.0345, 0.76, 0.0150),
    (0.0405, 0.54, 0.0105),
    (0.0445, 0.30, 0.0058),
];

/// The skin under construction: mesh plus per-vertex roles.
struct SkinBuilder {
    mesh: MeshData,
    kind: Vec<Kind>,
    mouth_side: Vec<i8>,
}

impl SkinBuilder {
    fn push(&mut self, p: V3, kind: Kind, mouth_side: i8) -> u32 {
        self.kind.push(kind);
        self.mouth_side.push(mouth_side);
        self.mesh.vertex(p)
    }
}

fn build_mouth(
    b: &mut SkinBuilder,
    skin_g: usize,
    mouth_g: usize,
    above: &[Vec<u32>],
    below: &[Vec<u32>],
    i_mouth: usize,
    (mc0, mc1): (usize, usize),
) -> MouthRig {
    let pos = |mesh: &MeshData, v: u32| mesh.positions[v as usize];
    let mesh = &mut b.mesh;
    let corner_r = above[i_mouth][mc0 - 1];
    let corner_l = above[i_mouth][mc1 + 1];
    let corner_x = pos(mesh, corner_l).x;
    let corner_y = pos(mesh, corner_l).y;
    // Loop: left corner, upper lip (left to right), right corner, lower lip (right to left).
    let mut loop_ids = vec![corner_l];
    loop_ids.extend((mc0..=mc1).rev().map(|j| above[i_mouth][j]));
    loop_ids.push(corner_r);
    loop_ids.extend((mc0..=mc1).map(|j| below[i_mouth][j]));
    let mut oriented = loop_ids.clone();
    orient_boundary_loop(mesh, &mut oriented);
    let reversed = oriented != loop_ids;

    // Lips meet slightly recessed: pull the line and its neighbours back a touch.
    for &v in &loop_ids {
        mesh.positions[v as usize].z -= 0.0010;
    }
    for j in mc0 - 1..=mc1 + 1 {
        for v in [above[i_mouth - 1][j], below[i_mouth + 1][j]] {
            mesh.positions[v as usize].z -= 0.0003;
        }
    }

    // Elliptic angle of each loop vertex: x = corner_x * cos(omega).
    let mut rig = MouthRig { corner_x, corner_y, vertices: Vec::new() };
    let omegas: Vec<f64> = loop_ids
        .iter()
        .enumerate()
        .map(|(n, &v)| {
            let c = (pos(mesh, v).x / corner_x).clamp(-1.0, 1.0).acos();
            let upper = n > 0 && n < (loop_ids.len() / 2);
            if n == 0 {
                0.0
            } else if v == corner_r {
                std::f64::consts::PI
            } else if upper {
                c
            } else {
                -c
            }
        })
        .collect();
    for (n, &v) in loop_ids.iter().enumerate() {
        b.kind[v as usize] = Kind::Mouth;
        rig.vertices.push(MouthVertex { vertex: v, omega: omegas[n], depth: 0.0 });
    }
    let front: Vec<V3> = loop_ids.iter().map(|&v| pos(&b.mesh, v)).collect();
    let mut prev = if reversed { oriented.clone() } else { loop_ids.clone() };
    let order = |ids: Vec<u32>| if reversed { ids.into_iter().rev().collect::<Vec<_>>() } else { ids };
    let mut last_ring = Vec::new();
    for (r, &(depth, wscale, h)) in BAG_RINGS.iter().enumerate() {
        let ids: Vec<u32> = loop_ids
            .iter()
            .enumerate()
            .map(|(n, _)| {
                let w = omegas[n];
                let p = front[n];
                let x = corner_x * wscale * w.cos();
                let y = corner_y + (p.y - corner_y) * (1.0 - depth / 0.01).max(0.0) + h * w.sin();
                let z = p.z - depth;
                let id = b.push(v3(x, y, z), Kind::Mouth, 0);
                rig.vertices.push(MouthVertex { vertex: id, omega: w, depth });
                id
            })
            .collect();
        let ids = order(ids);
        let g = if r == 0 { skin_g } else { mouth_g };
        bridge_rings(&mut b.mesh, g, &prev, &ids, true);
        prev = ids.clone();
        last_ring = ids;
    }
    let mut back = V3::ZERO;
    for &v in &last_ring {
        back += pos(&b.mesh, v);
    }
    back = back / last_ring.len() as f64 - v3(0.0, 0.0, 0.003);
    let c = cap_ring(&mut b.mesh, mouth_g, &last_ring, back);
    b.kind.push(Kind::Mouth);
    b.mouth_side.push(0);
    rig.vertices.push(MouthVertex { vertex: c, omega: -std::f64::consts::FRAC_PI_2, depth: 0.048 });
    rig
}

/// The skin's base colour (linear RGB): a warm peach.
pub const SKIN_TONE: V3 = v3(0.80, 0.47, 0.33);

/// Vertex colours: skin tone with blushed cheeks, nose tip and lips; a darker, deeper mouth.
fn paint(skin: &mut Skin) {
    let base = SKIN_TONE;
    let blush = v3(0.88, 0.28, 0.24);
    let lip = v3(0.70, 0.19, 0.20);
    for (i, p) in skin.mesh.positions.iter().enumerate() {
        let q = v3(p.x.abs(), p.y, p.z);
        let mut c = base;
        let cheek = bump3(q, v3(0.047, 0.160, 0.07), v3(0.026, 0.018, 0.03));
        c = c.lerp(blush, 0.9 * cheek);
        let nose = bump3(*p, v3(0.0, 0.162, 0.11), v3(0.01, 0.008, 0.01));
        c = c.lerp(blush, 0.35 * nose);
        match skin.kind[i] {
            Kind::Mouth => {
                c = lip;
            }
            Kind::Rim(_) => c = c.lerp(blush, 0.5),
            _ => {}
        }
        skin.mesh.colors[i] = c;
    }
    // Lips: by distance from the lip line (front projection), with a soft edge.
    let cx = skin.mouth.corner_x;
    let cy = skin.mouth.corner_y;
    for (i, p) in skin.mesh.positions.iter().enumerate() {
        if skin.kind[i] != Kind::Surface || p.z < 0.05 {
            continue;
        }
        let s = (p.x / (cx * 1.05)).abs();
        if s >= 1.0 {
            continue;
        }
        let thickness_up = 0.0075 * (1.0 - s * s).powf(0.5);
        let thickness_lo = 0.0085 * (1.0 - s * s).powf(0.5);
        let dy = p.y - (cy + (MOUTH_Y - cy) * (1.0 - s * s));
        let t = if dy >= 0.0 { dy / thickness_up.max(1e-4) } else { -dy / thickness_lo.max(1e-4) };
        let w = smoothstep(1.0, 0.7, t);
        skin.mesh.colors[i] = skin.mesh.colors[i].lerp(lip, w);
    }
    // A dark lash line along each upper lid margin, softly fading up the lid.
    let lash = v3(0.10, 0.045, 0.035);
    for rig in &skin.eyes {
        let upper: Vec<V3> = rig
            .margin
            .iter()
            .filter(|m| m.side == 1)
            .map(|m| skin.mesh.positions[m.vertex as usize])
            .collect();
        for (k, m) in rig.margin.iter().enumerate() {
            let w = match m.side {
                1 => 1.0,
                0 => 0.6,
                _ => 0.0,
            };
            for id in std::iter::once(m.vertex).chain(rig.rims.iter().map(|r| r[k])) {
                let c = skin.mesh.colors[id as usize];
                skin.mesh.colors[id as usize] = c.lerp(lash, w);
            }
        }
        for v in rig.lid_vertices.iter().filter(|v| v.upper) {
            let p = skin.mesh.positions[v.vertex as usize];
            let d = upper.iter().map(|q| (*q - p).length()).fold(f64::INFINITY, f64::min);
            let c = skin.mesh.colors[v.vertex as usize];
            skin.mesh.colors[v.vertex as usize] = c.lerp(lash, smoothstep(0.0032, 0.0012, d));
        }
    }
    // The bag darkens with depth; the lips' inner edge is a deeper red that marks the mouth.
    for mv in &skin.mouth.vertices {
        if mv.depth == 0.0 {
            skin.mesh.colors[mv.vertex as usize] = v3(0.55, 0.16, 0.17);
        } else {
            let dark = smoothstep(0.0, 0.03, mv.depth);
            skin.mesh.colors[mv.vertex as usize] = v3(1.0, 1.0, 1.0).lerp(v3(0.35, 0.3, 0.3), dark);
        }
    }
}
