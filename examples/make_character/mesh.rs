//! Mesh building blocks: an indexed triangle mesh with per-vertex colours split into material
//! groups (one glTF primitive each), smooth normals, quad grids, boundary-loop extrusion and
//! swept tubes.
//!
//! Winding follows glTF: triangles are counter-clockwise seen from the side their normal points
//! to (the outside of a closed part).

use super::math::{V3, v3};

/// The materials of the character; the discriminant is the glTF material index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Mat {
    Skin = 0,
    InnerMouth = 1,
    Sclera = 2,
    Iris = 3,
    Pupil = 4,
    Teeth = 5,
    Tongue = 6,
    Hair = 7,
    Brow = 8,
    /// The painted catch-light on each eye (unlit).
    Highlight = 9,
}

/// Triangles drawn with one material (one glTF primitive).
#[derive(Clone, Debug)]
pub struct Group {
    pub material: Mat,
    pub triangles: Vec<[u32; 3]>,
}

/// An indexed triangle mesh under construction. One vertex set is shared by all groups while
/// building (so normals are smooth across material borders); the writer splits it per group.
#[derive(Clone, Debug, Default)]
pub struct MeshData {
    pub positions: Vec<V3>,
    /// Linear RGB multiplied with the material's base colour (all white when unused).
    pub colors: Vec<V3>,
    /// Whether `colors` carries information worth writing as `COLOR_0`.
    pub has_colors: bool,
    pub groups: Vec<Group>,
}

impl MeshData {
    /// Adds a vertex and returns its index.
    pub fn vertex(&mut self, p: V3) -> u32 {
        self.positions.push(p);
        self.colors.push(v3(1.0, 1.0, 1.0));
        (self.positions.len() - 1) as u32
    }

    /// Index of the group drawn with `material`, created on first use.
    pub fn group(&mut self, material: Mat) -> usize {
        if let Some(i) = self.groups.iter().position(|g| g.material == material) {
            return i;
        }
        self.groups.push(Group { material, triangles: Vec::new() });
        self.groups.len() - 1
    }

    /// Adds a triangle (counter-clockwise seen from outside).
    pub fn tri(&mut self, group: usize, a: u32, b: u32, c: u32) {
        if a != b && b != c && a != c {
            self.groups[group].triangles.push([a, b, c]);
        }
    }

    /// Adds the quad `a b c d` (counter-clockwise seen from outside), split along its shorter
    /// diagonal so that thin quads do not produce long slivers.
    pub fn quad(&mut self, group: usize, a: u32, b: u32, c: u32, d: u32) {
        let p = |i: u32| self.positions[i as usize];
        if (p(a) - p(c)).length() <= (p(b) - p(d)).length() {
            self.tri(group, a, b, c);
            self.tri(group, a, c, d);
        } else {
            self.tri(group, a, b, d);
            self.tri(group, b, c, d);
        }
    }

    /// All triangles of all groups.
    pub fn all_triangles(&self) -> impl Iterator<Item = &[u32; 3]> {
        self.groups.iter().flat_map(|g| g.triangles.iter())
    }

    /// Appends another mesh (its groups merge with ours by material).
    pub fn append(&mut self, other: &MeshData) -> u32 {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.colors.extend_from_slice(&other.colors);
        self.has_colors |= other.has_colors;
        for g in &other.groups {
            let gi = self.group(g.material);
            for t in &g.triangles {
                self.groups[gi].triangles.push([t[0] + base, t[1] + base, t[2] + base]);
            }
        }
        base
    }

    /// Smooth normals for the current positions.
    pub fn normals(&self) -> Vec<V3> {
        smooth_normals(&self.positions, self.all_triangles())
    }
}

/// Angle-weighted vertex normals (robust for the uneven triangle sizes of a warped grid).
pub fn smooth_normals<'a>(positions: &[V3], triangles: impl Iterator<Item = &'a [u32; 3]>) -> Vec<V3> {
    let mut acc = vec![V3::ZERO; positions.len()];
    for t in triangles {
        let p = [positions[t[0] as usize], positions[t[1] as usize], positions[t[2] as usize]];
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        for k in 0..3 {
            let e1 = (p[(k + 1) % 3] - p[k]).normalize();
            let e2 = (p[(k + 2) % 3] - p[k]).normalize();
            let angle = e1.dot(e2).clamp(-1.0, 1.0).acos();
            acc[t[k] as usize] += n * angle;
        }
    }
    acc.into_iter()
        .map(|n| {
            let u = n.normalize();
            if u == V3::ZERO { V3::Y } else { u }
        })
        .collect()
}

/// Orders the vertex `loop_` so that the mesh's triangles contain the directed edges
/// `loop_[i] -> loop_[i+1]` (the orientation a boundary has), reversing it if needed.
pub fn orient_boundary_loop(mesh: &MeshData, loop_: &mut [u32]) {
    let (a, b) = (loop_[0], loop_[1]);
    let forward = mesh.all_triangles().any(|t| {
        (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b)
    });
    if !forward {
        loop_.reverse();
    }
}

/// Joins two rings of equal length with quads. `outer` must be a boundary loop oriented with
/// [`orient_boundary_loop`]; the strip continues the surface across that boundary.
pub fn bridge_rings(mesh: &mut MeshData, group: usize, outer: &[u32], inner: &[u32], closed: bool) {
    let n = outer.len();
    let count = if closed { n } else { n - 1 };
    for i in 0..count {
        let j = (i + 1) % n;
        // The existing faces hold outer[i] -> outer[j]; the new quad walks it backwards.
        mesh.quad(group, outer[j], outer[i], inner[i], inner[j]);
    }
}

/// Closes a ring with a fan to a new centre vertex, continuing the orientation of a boundary
/// loop oriented with [`orient_boundary_loop`].
pub fn cap_ring(mesh: &mut MeshData, group: usize, ring: &[u32], center: V3) -> u32 {
    let c = mesh.vertex(center);
    let n = ring.len();
    for i in 0..n {
        let j = (i + 1) % n;
        mesh.tri(group, ring[j], ring[i], c);
    }
    c
}

/// One station of a swept tube: centre, local frame (`side`, `up` span the cross-section,
/// `side x up` points along the path) and the section's half sizes.
#[derive(Clone, Copy, Debug)]
pub struct TubeStation {
    pub center: V3,
    pub side: V3,
    pub up: V3,
    pub half_width: f64,
    pub half_height: f64,
}

/// Sweeps a rounded section (superellipse with exponent `squareness`, 2 = ellipse) along the
/// stations and closes both ends with a pole vertex. The stations must be ordered so that
/// `side x up` points from the first station to the last (outward winding follows from that).
/// Returns the vertex indices, station by station (`segments` per station) then the two poles.
pub fn sweep_tube(
    mesh: &mut MeshData,
    group: usize,
    stations: &[TubeStation],
    segments: usize,
    squareness: f64,
) -> Vec<u32> {
    let mut rings: Vec<Vec<u32>> = Vec::new();
    for s in stations {
        let ring = (0..segments)
            .map(|k| {
                let a = k as f64 / segments as f64 * std::f64::consts::TAU;
                let (sn, cs) = a.sin_cos();
                let e = 2.0 / squareness;
                let cx = cs.signum() * cs.abs().powf(e);
                let sy = sn.signum() * sn.abs().powf(e);
                mesh.vertex(s.center + s.side * (cx * s.half_width) + s.up * (sy * s.half_height))
            })
            .collect::<Vec<_>>();
        rings.push(ring);
    }
    // Ring vertices turn counter-clockwise about the path direction `side x up`, so seen from
    // outside the quad (r, k) -> (r, k+1) -> (r+1, k+1) -> (r+1, k) is counter-clockwise.
    for r in 0..rings.len() - 1 {
        for k in 0..segments {
            let k1 = (k + 1) % segments;
            mesh.quad(group, rings[r][k], rings[r][k1], rings[r + 1][k1], rings[r + 1][k]);
        }
    }
    let first = stations[0].center;
    let last = stations[stations.len() - 1].center;
    let p0 = mesh.vertex(first);
    let p1 = mesh.vertex(last);
    for k in 0..segments {
        let k1 = (k + 1) % segments;
        mesh.tri(group, p0, rings[0][k1], rings[0][k]);
        let l = rings.len() - 1;
        mesh.tri(group, p1, rings[l][k], rings[l][k1]);
    }
    let mut all: Vec<u32> = rings.into_iter().flatten().collect();
    all.push(p0);
    all.push(p1);
    all
}
