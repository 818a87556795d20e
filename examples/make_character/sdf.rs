//! Kiko's shape as signed distance fields: the skin (skull, cheeks, jaw, nose, lips, eyelid
//! bulges, neck) and the hair volume, built from smoothly blended ellipsoids and capsules.
//! The fields only define where the surfaces are; the meshes come from sampling them along
//! chosen rays (see `head.rs`), which keeps the mesh topology under our control.

use super::layout::{EYE_LEFT, EYE_RADIUS, LID_GAP};
use super::math::{V3, v3};

/// Approximate distance to an axis-aligned ellipsoid (Quilez's bound, good near the surface).
pub fn ellipsoid(p: V3, center: V3, radii: V3) -> f64 {
    let q = p - center;
    let k0 = v3(q.x / radii.x, q.y / radii.y, q.z / radii.z).length();
    let k1 = v3(q.x / (radii.x * radii.x), q.y / (radii.y * radii.y), q.z / (radii.z * radii.z)).length();
    if k1 == 0.0 {
        return -radii.x.min(radii.y).min(radii.z);
    }
    k0 * (k0 - 1.0) / k1
}

/// Exact distance to a sphere.
pub fn sphere(p: V3, center: V3, radius: f64) -> f64 {
    (p - center).length() - radius
}

/// Exact distance to a capsule (segment `a`-`b` swept by a ball of `radius`).
pub fn capsule(p: V3, a: V3, b: V3, radius: f64) -> f64 {
    let pa = p - a;
    let ba = b - a;
    let h = (pa.dot(ba) / ba.dot(ba)).clamp(0.0, 1.0);
    (pa - ba * h).length() - radius
}

/// Smooth union (polynomial smooth minimum) with blend radius `k`.
pub fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// The skin: negative inside the head and neck.
pub fn skin(p: V3) -> f64 {
    // The face is symmetric: paired features are written for the left side (+X).
    let pm = v3(p.x.abs(), p.y, p.z);
    // A big round head (mascot proportions): almost a ball, slightly flattened at the sides.
    let ball = ellipsoid(p, v3(0.0, 0.202, -0.002), v3(0.091, 0.102, 0.099));
    // Round lower face and full cheeks.
    let lower = ellipsoid(p, v3(0.0, 0.148, 0.03), v3(0.064, 0.054, 0.068));
    let mut d = smin(ball, lower, 0.03);
    let cheek = sphere(pm, v3(0.042, 0.155, 0.058), 0.0345);
    d = smin(d, cheek, 0.025);
    // Small rounded chin.
    let chin = ellipsoid(p, v3(0.0, 0.103, 0.065), v3(0.025, 0.0145, 0.02));
    d = smin(d, chin, 0.018);
    // The muzzle the mouth sits on.
    let muzzle = ellipsoid(p, v3(0.0, 0.133, 0.078), v3(0.03, 0.024, 0.025));
    d = smin(d, muzzle, 0.018);
    // Eyelids: the skin wraps the eyeball at LID_GAP (the aperture is cut in `head.rs`). The
    // eyes sit forward enough that the lid is the outer surface all around the aperture.
    let lid = sphere(pm, EYE_LEFT, EYE_RADIUS + LID_GAP);
    d = smin(d, lid, 0.008);
    // Button nose; the wide blend keeps its underside visible from the head centre.
    let nose = ellipsoid(p, v3(0.0, 0.1585, 0.1025), v3(0.0105, 0.0085, 0.0098));
    d = smin(d, nose, 0.017);
    // Lips: two soft rolls meeting at MOUTH_Y.
    let upper_lip = ellipsoid(p, v3(0.0, 0.1326, 0.0975), v3(0.023, 0.0056, 0.008));
    d = smin(d, upper_lip, 0.006);
    let lower_lip = ellipsoid(p, v3(0.0, 0.1233, 0.0965), v3(0.021, 0.0068, 0.0083));
    d = smin(d, lower_lip, 0.006);
    // Neck.
    let neck = capsule(p, v3(0.0, -0.05, -0.01), v3(0.0, 0.13, -0.016), 0.046);
    smin(d, neck, 0.035)
}

/// Outward unit normal of a field by central differences.
pub fn gradient(field: impl Fn(V3) -> f64, p: V3) -> V3 {
    let e = 1e-5;
    v3(
        field(p + v3(e, 0.0, 0.0)) - field(p - v3(e, 0.0, 0.0)),
        field(p + v3(0.0, e, 0.0)) - field(p - v3(0.0, e, 0.0)),
        field(p + v3(0.0, 0.0, e)) - field(p - v3(0.0, 0.0, e)),
    )
    .normalize()
}

/// The outermost point where the ray `origin + t * dir` (`0 <= t <= t_max`) crosses the
/// surface of `field`, searching inward from `t_max`. `None` when the ray never enters.
pub fn outermost_hit(field: impl Fn(V3) -> f64, origin: V3, dir: V3, t_max: f64) -> Option<V3> {
    let mut t = t_max;
    let mut f = field(origin + dir * t);
    if f <= 0.0 {
        return Some(origin + dir * t);
    }
    loop {
        // Conservative sphere tracing: the blended ellipsoid fields only bound the distance.
        let step = (0.6 * f).clamp(0.0003, 0.01);
        let t_next = t - step;
        if t_next < 0.0 {
            return None;
        }
        let f_next = field(origin + dir * t_next);
        if f_next <= 0.0 {
            // Bisection between outside (t) and inside (t_next).
            let (mut lo, mut hi) = (t_next, t);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if field(origin + dir * mid) <= 0.0 { lo = mid } else { hi = mid }
            }
            return Some(origin + dir * hi);
        }
        t = t_next;
        f = f_next;
    }
}
