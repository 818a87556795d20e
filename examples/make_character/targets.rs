//! The 52 ARKit blend shapes, as deformations of Kiko's parts.
//!
//! Each shape follows Apple's `ARFaceAnchor.BlendShapeLocation` description (quoted in the
//! comments below, per shape) in a stylised way. `Left`/`Right` are the character's own sides (+X is left).
//!
//! How the shapes are made:
//! - Eyelids are re-posed through the lid rig of `head.rs`: a shape gives new upper and lower
//!   margin curves and the lid skin is re-sampled along the eyeball, exactly like the neutral
//!   face was built (so a closed lid lies on the eyeball instead of cutting through it).
//! - Eye rotations (`eyeLook*`) turn the eyeball nodes about their centres.
//! - The jaw (`jaw*`) is a rigid motion about the hinge [`JAW_PIVOT`], applied fully to the lower
//!   teeth and tongue and with a smooth weight to the skin (1 on the chin and lower lip, 0 on
//!   the upper lip, about 0.4 at the mouth corners, fading toward the ears and the neck).
//! - Everything else is a smooth displacement field with compact support (see
//!   [`super::math::bump`]), slid back onto the skin surface where the skin should glide.
//! - Region masks make the separation exact: eye, lid and brow shapes are zero below
//!   [`REGION_SPLIT_Y`] and on the other side of the median strip; mouth, jaw, cheek, nose and
//!   tongue shapes are zero above [`REGION_SPLIT_Y`].

use super::head::{self, Kind, LidEdges, Skin, closed_lids, neutral_lids};
use super::layout::*;
use super::math::*;
use super::parts::{self, JawPose};
use super::sdf;

/// Apple's 52 blend shape names, alphabetical (the order of `targetNames` on the head).
pub const ARKIT_NAMES: [&str; 52] = [
    "browDownLeft",
    "browDownRight",
    "browInnerUp",
    "browOuterUpLeft",
    "browOuterUpRight",
    "cheekPuff",
    "cheekSquintLeft",
    "cheekSquintRight",
    "eyeBlinkLeft",
    "eyeBlinkRight",
    "eyeLookDownLeft",
    "eyeLookDownRight",
    "eyeLookInLeft",
    "eyeLookInRight",
    "eyeLookOutLeft",
    "eyeLookOutRight",
    "eyeLookUpLeft",
    "eyeLookUpRight",
    "eyeSquintLeft",
    "eyeSquintRight",
    "eyeWideLeft",
    "eyeWideRight",
    "jawForward",
    "jawLeft",
    "jawOpen",
    "jawRight",
    "mouthClose",
    "mouthDimpleLeft",
    "mouthDimpleRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthFunnel",
    "mouthLeft",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthPucker",
    "mouthRight",
    "mouthRollLower",
    "mouthRollUpper",
    "mouthShrugLower",
    "mouthShrugUpper",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
    "noseSneerLeft",
    "noseSneerRight",
    "tongueOut",
];

/// Jaw opening angle at `jawOpen = 1` (radians).
pub fn jaw_open_angle() -> f64 {
    deg(15.0)
}

/// The jaw pose of a jaw shape, `None` for the others.
pub fn jaw_pose(name: &str) -> Option<JawPose> {
    Some(match name {
        "jawOpen" => JawPose { open: jaw_open_angle(), shift: V3::ZERO },
        "jawForward" => JawPose { open: 0.0, shift: v3(0.0, 0.0, 0.0055) },
        "jawLeft" => JawPose { open: 0.0, shift: v3(0.0065, 0.0, 0.0) },
        "jawRight" => JawPose { open: 0.0, shift: v3(-0.0065, 0.0, 0.0) },
        _ => return None,
    })
}

// ----------------------------------------------------------------------------------------------
// Region masks
// ----------------------------------------------------------------------------------------------

/// 1 well above the split, exactly 0 at and below it.
fn upper_mask(p: V3) -> f64 {
    smoothstep(REGION_SPLIT_Y, REGION_SPLIT_Y + 0.008, p.y)
}
/// 1 well below the split, exactly 0 at and above it.
fn lower_mask(p: V3) -> f64 {
    smoothstep(REGION_SPLIT_Y, REGION_SPLIT_Y - 0.008, p.y)
}
/// 1 on the character's left side away from the median strip, exactly 0 in it and beyond.
fn left_mask(p: V3) -> f64 {
    smoothstep(REGION_MID_HALF_WIDTH, REGION_MID_HALF_WIDTH + 0.006, p.x)
}
/// Only the front of the head takes part in facial shapes.
fn front_mask(p: V3) -> f64 {
    smoothstep(0.02, 0.05, p.z)
}

/// Mirrors a field written for the left side (+X) onto the right side.
fn mirrored(p: V3, right: bool) -> V3 {
    if right { p.mirror_x() } else { p }
}

// ----------------------------------------------------------------------------------------------
// Skin helpers
// ----------------------------------------------------------------------------------------------

/// Moves a surface point by `d` and slides it back onto the skin along the ray from the head
/// centre, so tangential motion stays on the (neutral) surface; `lift` then pushes it out
/// along the surface normal (for bulges).
fn slide(p: V3, d: V3, lift: f64) -> V3 {
    if d == V3::ZERO && lift == 0.0 {
        return p;
    }
    let q = p + d;
    let dir = (q - HEAD_CENTER).normalize();
    let reach = (q - HEAD_CENTER).length() + 0.008;
    let on = sdf::outermost_hit(sdf::skin, HEAD_CENTER, dir, reach).unwrap_or(q);
    if lift == 0.0 { on } else { on + sdf::gradient(sdf::skin, on) * lift }
}

/// Skin positions with the given lid edges for one eye (the other eye stays neutral).
fn with_lids(skin: &Skin, eye: usize, edges: &dyn Fn(f64) -> LidEdges) -> Vec<V3> {
    let mut m = skin.mesh.clone();
    let mut e: [&dyn Fn(f64) -> LidEdges; 2] = [&neutral_lids, &neutral_lids];
    e[eye] = edges;
    head::apply_lids(&mut m, &skin.eyes, &e);
    m.positions
}

/// A displacement field of a point: (displacement, lift along the normal).
type PointField = dyn Fn(V3) -> (V3, f64);
/// A displacement field of a skin vertex (index, neutral position).
type VertexField<'a> = dyn Fn(usize, V3) -> (V3, f64) + 'a;

/// How surface vertices follow a displacement field.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Follow {
    /// Glide along the neutral skin (forehead over the skull, cheek under the eye).
    Slide,
    /// Move freely (lips and cheeks bulge and protrude).
    Free,
}

/// Applies a displacement field to the skin. `field(i, p) -> (displacement, lift)` is
/// evaluated at the neutral position `p` of vertex `i` and added to `base` (which may already be
/// lid-posed); `lift` moves along the skin normal. Lid rims and the mouth always move freely.
fn displace(skin: &Skin, base: &[V3], follow: Follow, field: &VertexField<'_>) -> Vec<V3> {
    base.iter()
        .enumerate()
        .map(|(i, &p)| {
            let (d, lift) = field(i, skin.mesh.positions[i]);
            if d == V3::ZERO && lift == 0.0 {
                return p;
            }
            match (skin.kind[i], follow) {
                (Kind::Cap, _) => p,
                (Kind::Surface | Kind::Lid(_), Follow::Slide) => slide(p, d, lift),
                (Kind::Surface | Kind::Lid(_), Follow::Free) => p + d + sdf::gradient(sdf::skin, p) * lift,
                (Kind::Rim(_) | Kind::Mouth, _) => p + d,
            }
        })
        .collect()
}

// ----------------------------------------------------------------------------------------------
// Eyes and brows
// ----------------------------------------------------------------------------------------------

/// Lid edges of an eye shape (for the left eye; the rig mirrors the right one).
fn lid_shape(base: &str) -> Option<Box<dyn Fn(f64) -> LidEdges>> {
    let t = |u: f64| (1.0 - u * u).max(0.0);
    Some(match base {
        // "closure of the eyelids over the eye"
        "eyeBlink" => Box::new(closed_lids),
        // "contraction of the face around the eye": the lower lid rises, the upper lowers a bit.
        "eyeSquint" => Box::new(move |u| {
            let n = neutral_lids(u);
            LidEdges { upper: n.upper - 9.0 * t(u).powf(0.6), lower: n.lower + 20.0 * t(u).powf(0.8) }
        }),
        // "a widening of the eyelids around the eye"
        "eyeWide" => Box::new(move |u| {
            let n = neutral_lids(u);
            LidEdges { upper: n.upper + 14.0 * t(u).powf(0.5), lower: n.lower - 5.0 * t(u).powf(0.8) }
        }),
        // Lids consistent with the gaze: they follow the eyeball a little.
        "eyeLookUp" => Box::new(move |u| {
            let n = neutral_lids(u);
            LidEdges { upper: n.upper + 6.0 * t(u).powf(0.5), lower: n.lower + 5.0 * t(u).powf(0.8) }
        }),
        "eyeLookDown" => Box::new(move |u| {
            let n = neutral_lids(u);
            LidEdges { upper: n.upper - 15.0 * t(u).powf(0.5), lower: n.lower - 4.0 * t(u).powf(0.8) }
        }),
        // Sideways gaze: the highest point of the lid moves with the iris.
        "eyeLookIn" => Box::new(move |u| neutral_lids(u - 0.16 * t(u))),
        "eyeLookOut" => Box::new(move |u| neutral_lids(u + 0.16 * t(u))),
        // The cheek pushes the lower lid up a little.
        "cheekSquint" => Box::new(move |u| {
            let n = neutral_lids(u);
            LidEdges { upper: n.upper, lower: n.lower + 12.0 * t(u).powf(0.8) }
        }),
        _ => return None,
    })
}

/// Eyeball rotation of an eye shape (left eye): (axis, angle).
fn eye_rotation(base: &str) -> Option<(V3, f64)> {
    // Rotating about +X by a positive angle turns +Z toward -Y; about +Y, +Z toward +X.
    Some(match base {
        "eyeLookUp" => (V3::X, -deg(22.0)),
        "eyeLookDown" => (V3::X, deg(26.0)),
        // The left eye looks in toward the nose (-X) and out toward +X.
        "eyeLookIn" => (V3::Y, -deg(28.0)),
        "eyeLookOut" => (V3::Y, deg(30.0)),
        _ => return None,
    })
}

/// Splits "eyeBlinkLeft" into ("eyeBlink", Some(false)); `Some(true)` = right side, `None` for
/// names without a side.
fn side_of(name: &str) -> (&str, Option<bool>) {
    if let Some(b) = name.strip_suffix("Left") {
        (b, Some(false))
    } else if let Some(b) = name.strip_suffix("Right") {
        (b, Some(true))
    } else {
        (name, None)
    }
}

/// Brow motion (left brow): displacements of its inner end, middle and outer end.
#[derive(Clone, Copy, Debug)]
struct BrowMotion {
    inner: V3,
    middle: V3,
    outer: V3,
}

fn brow_motion(base: &str) -> Option<BrowMotion> {
    Some(match base {
        // "downward movement of the outer portion of the brow": stylised as the whole brow
        // lowering and knitting toward the nose, most at the inner end (a frown).
        "browDown" => BrowMotion {
            inner: v3(-0.0024, -0.0070, 0.0),
            middle: v3(-0.0011, -0.0052, 0.0),
            outer: v3(0.0, -0.0024, 0.0),
        },
        // "upward movement of the inner portion of both eyebrows" (worry).
        "browInnerUp" => BrowMotion {
            inner: v3(0.0002, 0.0095, 0.0),
            middle: v3(0.0, 0.0036, 0.0),
            outer: v3(0.0, 0.0, 0.0),
        },
        // "upward movement of the outer portion of the eyebrow"
        "browOuterUp" => BrowMotion {
            inner: v3(0.0, 0.0004, 0.0),
            middle: v3(0.0, 0.0044, 0.0),
            outer: v3(0.0005, 0.0090, 0.0),
        },
        _ => return None,
    })
}

/// Brow extent along x (left side), matching `parts::brow_line`.
fn brow_t(x: f64) -> f64 {
    let (x0, x1) = parts::BROW_X;
    ((x - x0) / (x1 - x0)).clamp(0.0, 1.0)
}

/// Displacement of a brow motion at parameter `t` along the brow (quadratic through the three
/// control displacements, in a smoothed parameter).
fn brow_at(m: &BrowMotion, t: f64) -> V3 {
    // Flat at both ends, so the field has no kink where `t` is clamped beyond the brow.
    let t = smoothstep(0.0, 1.0, t);
    let a = (1.0 - t) * (1.0 - 2.0 * t);
    let b = 4.0 * t * (1.0 - t);
    let c = t * (2.0 * t - 1.0);
    m.inner * a + m.middle * b + m.outer * c
}

/// Weight of the brow field at a skin point (left side): 1 on the brow line, fading over the
/// forehead above and the upper lid below, and toward both ends.
fn brow_weight(p: V3, bilateral: bool) -> f64 {
    // The brow line projected onto the skin, computed once.
    static ON_SKIN: std::sync::OnceLock<Vec<V3>> = std::sync::OnceLock::new();
    let on = ON_SKIN.get_or_init(|| parts::brow_line().into_iter().map(parts::onto_skin).collect());
    let (x0, x1) = (on[0].x, on[on.len() - 1].x);
    let inner = if bilateral { 1.0 } else { smoothstep(x0 - 0.010, x0, p.x) };
    let outer = smoothstep(x1 + 0.016, x1, p.x);
    if inner * outer == 0.0 {
        return 0.0;
    }
    // Height of the brow at this x (linear between stations).
    let f = brow_t(p.x) * (on.len() - 1) as f64;
    let k = (f.floor() as usize).min(on.len() - 2);
    let brow_y = mix(on[k].y, on[k + 1].y, f - k as f64);
    let dy = p.y - brow_y;
    // Gentle below the brow (into the upper lid) so a lowered brow does not crease the skin.
    let vertical = if dy >= 0.0 { bump(dy, 0.022) } else { bump(-dy, 0.021) };
    vertical * inner * outer * front_mask(p) * upper_mask(p)
}

/// Brow centre lines (left, right mirrored to +X) for a shape.
pub fn brow_lines(name: &str) -> Option<(Vec<V3>, Vec<V3>)> {
    let (base, side) = side_of(name);
    let motion = brow_motion(base)?;
    let line = parts::brow_line();
    let moved: Vec<V3> = line
        .iter()
        .enumerate()
        .map(|(k, &p)| p + brow_at(&motion, k as f64 / (line.len() - 1) as f64))
        .collect();
    Some(match side {
        None => (moved.clone(), moved),
        Some(false) => (moved, line),
        Some(true) => (line, moved),
    })
}

// ----------------------------------------------------------------------------------------------
// Mouth
// ----------------------------------------------------------------------------------------------

/// Mouth coordinates of a skin vertex: elliptic coordinates (mu, nu) whose foci are the mouth
/// corners, so the slit between the lips is mu = 0; nu in (0, pi) above it, (-pi, 0) below,
/// 0 at the left corner and pi at the right one.
#[derive(Clone, Copy, Debug)]
struct MouthCoords {
    mu: f64,
    nu: f64,
    /// Depth behind the lip line for the mouth bag (0 elsewhere).
    depth: f64,
}

impl MouthCoords {
    /// `nu` folded to [-pi/2, pi/2]: +pi/2 straight above the mouth, -pi/2 below, 0 sideways.
    fn nu_folded(&self) -> f64 {
        let h = std::f64::consts::FRAC_PI_2;
        if self.nu > h {
            std::f64::consts::PI - self.nu
        } else if self.nu < -h {
            -std::f64::consts::PI - self.nu
        } else {
            self.nu
        }
    }
    /// Position along the mouth, -1 (right corner) .. 1 (left corner), for points near it.
    fn along(&self) -> f64 {
        self.nu.cos() * self.mu.cosh().min(1.5)
    }
    fn upper(&self) -> bool {
        self.nu > 0.0
    }
}

/// Complex inverse hyperbolic cosine (principal branch), as (re, im).
fn acosh_c(x: f64, y: f64) -> (f64, f64) {
    // acosh(z) = ln(z + sqrt(z - 1) sqrt(z + 1))
    let sqrt_c = |a: f64, b: f64| {
        let r = (a * a + b * b).sqrt();
        let re = ((r + a) * 0.5).max(0.0).sqrt();
        let im = ((r - a) * 0.5).max(0.0).sqrt() * if b < 0.0 { -1.0 } else { 1.0 };
        (re, im)
    };
    let (a1, b1) = sqrt_c(x - 1.0, y);
    let (a2, b2) = sqrt_c(x + 1.0, y);
    let (pr, pi) = (a1 * a2 - b1 * b2, a1 * b2 + b1 * a2);
    let (sr, si) = (x + pr, y + pi);
    (0.5 * (sr * sr + si * si).ln(), si.atan2(sr))
}

fn mouth_coords(skin: &Skin) -> Vec<MouthCoords> {
    let cx = skin.mouth.corner_x;
    let cy = skin.mouth.corner_y;
    let mut out: Vec<MouthCoords> = skin
        .mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // Height above the lip line (a parabola through the corners and the middle).
            let s = (p.x / cx).clamp(-1.0, 1.0);
            let line = cy + (MOUTH_Y - cy) * (1.0 - s * s);
            let mut y = (p.y - line) / cx;
            if skin.mouth_side[i] != 0 || y == 0.0 {
                y = 1e-9 * if skin.mouth_side[i] >= 0 { 1.0 } else { -1.0 };
            }
            let (mu, nu) = acosh_c(p.x / cx, y);
            MouthCoords { mu, nu, depth: 0.0 }
        })
        .collect();
    for v in &skin.mouth.vertices {
        out[v.vertex as usize] = MouthCoords { mu: 0.0, nu: v.omega, depth: v.depth };
    }
    out
}

/// Jaw weight from the folded mouth angle: 1 below the mouth, 0 above, ~0.4 at the corners.
fn jaw_weight_nu(nu_folded: f64) -> f64 {
    smoothstep(deg(40.0), deg(-70.0), nu_folded)
}

/// Jaw weight of a skin vertex (see the module docs).
fn jaw_weight(p: V3, c: &MouthCoords, kind: Kind) -> f64 {
    let w = jaw_weight_nu(c.nu_folded());
    if kind == Kind::Mouth {
        return w; // lips and mouth bag: no masks, they are all in the lower face
    }
    // Not the neck below the chin, not the back of the head.
    let neck = smoothstep(0.062, 0.088, p.y);
    let back = smoothstep(-0.02, 0.03, p.z);
    // Below 2% the motion is invisible: drop it (keeps the sparse shape small).
    ((w * neck * back * lower_mask(p) - 0.02) / 0.98).max(0.0)
}

/// Lips: 1 on the lips, fading over ~1 cm; the mouth bag takes part near its front.
fn lip_weight(c: &MouthCoords, reach: f64) -> f64 {
    bump(c.mu, reach) * if c.depth > 0.0 { bump(c.depth, 0.009) } else { 1.0 }
}

/// Compact bump around the left mouth corner (front projection).
fn corner_weight(skin: &Skin, p: V3, radius: f64) -> f64 {
    let corner = v3(skin.mouth.corner_x, skin.mouth.corner_y, 0.0);
    let d = v3(p.x - corner.x, p.y - corner.y, 0.0).length();
    bump(d, radius) * front_mask(p)
}

// ----------------------------------------------------------------------------------------------
// The skin's shapes
// ----------------------------------------------------------------------------------------------

/// The skin deformed by shape `name` at weight 1, or `None` if the skin does not carry it.
pub fn skin_shape(skin: &Skin, name: &str) -> Option<Vec<V3>> {
    let (base, side) = side_of(name);
    let right = side == Some(true);
    let eye = if right { 1 } else { 0 };
    let neutral = &skin.mesh.positions;
    let mc = mouth_coords(skin);
    // The side mask of a left/right shape (evaluated at the mirrored point for the right).
    let side_ok = |p: V3| match side {
        Some(r) => left_mask(mirrored(p, r)),
        None => 1.0,
    };

    // Eye-area shapes: lids first, then fields.
    if base.starts_with("eye") || base == "cheekSquint" {
        let lids = lid_shape(base)?;
        let posed = with_lids(skin, eye, &*lids);
        let extra: Option<Box<PointField>> = match base {
            // The lower lid area and the cheek under the eye bunch up; crow's feet at the outer
            // corner.
            "eyeSquint" => Some(Box::new(|q: V3| {
                let under = bump3(q, v3(0.043, 0.176, 0.085), v3(0.024, 0.011, 0.03));
                let crow = bump3(q, v3(0.061, 0.193, 0.075), v3(0.012, 0.012, 0.02));
                (v3(-0.0012 * crow, 0.0022 * under, 0.0), 0.0006 * under)
            })),
            // "upward movement of the cheek around and below the eye"
            "cheekSquint" => Some(Box::new(|q: V3| {
                let under = bump3(q, v3(0.045, 0.178, 0.08), v3(0.028, 0.012, 0.035));
                (v3(0.0, 0.0035 * under, 0.0), 0.0012 * under)
            })),
            _ => None,
        };
        let Some(extra) = extra else { return Some(posed) };
        return Some(displace(skin, &posed, Follow::Slide, &|_, p| {
            let q = mirrored(p, right);
            let m = side_ok(p) * upper_mask(p) * front_mask(p);
            let (d, lift) = extra(q);
            (mirrored(d, right) * m, lift * m)
        }));
    }
    if let Some(motion) = brow_motion(base) {
        // The forehead skin follows the brow (the brow mesh gets the same motion).
        let bilateral = side.is_none();
        // A lowered brow pushes the upper lid down a little (the heavy-lidded frown).
        let start = if base == "browDown" {
            with_lids(skin, eye, &|u| {
                let n = neutral_lids(u);
                LidEdges { upper: n.upper - 7.0 * (1.0 - u * u).max(0.0).sqrt(), lower: n.lower }
            })
        } else {
            neutral.clone()
        };
        return Some(displace(skin, &start, Follow::Slide, &|_, p| {
            let d = if bilateral {
                // browInnerUp: one field for both halves, symmetric about x = 0.
                let q = v3(p.x.abs(), p.y, p.z);
                let mut d = brow_at(&motion, brow_t(q.x)) * brow_weight(q, true);
                d.x *= p.x.signum() * if p.x == 0.0 { 0.0 } else { 1.0 };
                d
            } else {
                let q = mirrored(p, right);
                mirrored(brow_at(&motion, brow_t(q.x)) * (brow_weight(q, false) * left_mask(q)), right)
            };
            (d, 0.0)
        }));
    }

    // Lower-face shapes.
    let lower = |p: V3| lower_mask(p) * front_mask(p);
    let jaw = |i: usize, pose: &JawPose| {
        let p = neutral[i];
        let w = jaw_weight(p, &mc[i], skin.kind[i]);
        let partial = JawPose { open: pose.open * w, shift: pose.shift * w };
        partial.apply(p) - p
    };
    if let Some(pose) = jaw_pose(name) {
        // Rigid (partial) jaw motion: no sliding, the skin is carried by the bone.
        return Some((0..neutral.len()).map(|i| neutral[i] + jaw(i, &pose)).collect());
    }
    let field: Box<VertexField<'_>> = match base {
        // "closure of the lips independent of jaw position": the lips meet even with the jaw
        // open. At weight 1 together with jawOpen the lip line closes: the upper lip comes down
        // 45% of the jaw's opening and the lower lip up the other 55%.
        "mouthClose" => {
            let open = JawPose { open: jaw_open_angle(), shift: V3::ZERO };
            Box::new(move |i, p| {
                let c = mc[i];
                let s = c.nu.cos();
                let nu_slit = s.clamp(-1.0, 1.0).acos();
                let fold = |nu: f64| MouthCoords { mu: 0.0, nu, depth: 0.0 }.nu_folded();
                let w_low = jaw_weight_nu(fold(-nu_slit));
                let w_up = jaw_weight_nu(fold(nu_slit));
                let carry = |w: f64| JawPose { open: open.open * w, shift: V3::ZERO }.apply(p) - p;
                let gap = carry(w_low) - carry(w_up);
                let share = if c.upper() { 0.45 } else { -0.55 };
                (gap * (share * lip_weight(&c, 0.5) * lower(p).max(mouth_only(skin, i))), 0.0)
            })
        }
        // "contraction of both lips into an open shape": lips flare forward into an O.
        "mouthFunnel" => Box::new(move |i, p| {
            let c = mc[i];
            let s = c.along().clamp(-1.0, 1.0);
            let w = lip_weight(&c, 0.75);
            let open = if c.upper() { 1.0 } else { -1.0 } * 0.0032 * (1.0 - s * s).sqrt();
            let d = v3(-0.28 * p.x, open, 0.0045 + 0.002 * bump(c.mu, 0.3));
            (d * (w * lower(p)), 0.0)
        }),
        // "contraction and compression of both closed lips": a kiss.
        "mouthPucker" => Box::new(move |i, p| {
            let c = mc[i];
            let w = lip_weight(&c, 1.0);
            let d = v3(-0.42 * p.x * bump(c.mu, 1.3), 0.0, 0.0075 * w);
            (d * (smoothstep(0.0, 0.3, w) * lower(p)), 0.0)
        }),
        // "sideways movement of both lips together"
        "mouth" => {
            let dir = if right { -1.0 } else { 1.0 };
            Box::new(move |i, p| {
                let c = mc[i];
                let w = bump(c.mu, 1.1) * lower(p).max(mouth_only(skin, i));
                (v3(0.0068 * dir, 0.0, -0.001 * c.along().abs()) * w, 0.0)
            })
        }
        // "upward movement of the corner of the mouth": corner up and back, cheek bunches up.
        "mouthSmile" => Box::new(move |i, p| {
            let q = mirrored(p, right);
            let k = corner_weight(skin, q, 0.024);
            let cheek = bump3(q, v3(0.040, 0.150, 0.08), v3(0.022, 0.017, 0.035));
            let lip = lip_weight(&mc[i], 0.6) * smoothstep(-0.2, 0.8, q.x / skin.mouth.corner_x);
            let d = v3(0.0044 * k, 0.0074 * k + 0.0028 * cheek + 0.0009 * lip, -0.0032 * k);
            (mirrored(d, right) * (side_ok(p) * lower(p)), 0.0022 * cheek * lower(p))
        }),
        // "downward movement of the corner of the mouth"
        "mouthFrown" => Box::new(move |_, p| {
            let q = mirrored(p, right);
            let k = corner_weight(skin, q, 0.024);
            let d = v3(-0.0010 * k, -0.0080 * k, -0.0005 * k);
            (mirrored(d, right) * (side_ok(p) * lower(p)), 0.0)
        }),
        // "backward movement of the corner of the mouth"
        "mouthDimple" => Box::new(move |_, p| {
            let q = mirrored(p, right);
            let k = corner_weight(skin, q, 0.02);
            let d = v3(0.0016 * k, 0.0004 * k, -0.0036 * k);
            (mirrored(d, right) * (side_ok(p) * lower(p)), 0.0)
        }),
        // "leftward movement of the left corner of the mouth": wide, slightly down.
        "mouthStretch" => Box::new(move |_, p| {
            let q = mirrored(p, right);
            let k = corner_weight(skin, q, 0.027);
            let d = v3(0.0070 * k, -0.0022 * k, -0.0026 * k);
            (mirrored(d, right) * (side_ok(p) * lower(p)), 0.0)
        }),
        // "upward compression of the lower lip" on one side: the lips press and thin.
        "mouthPress" => Box::new(move |i, p| {
            let q = mirrored(p, right);
            let c = mc[i];
            let w = lip_weight(&c, 0.55) * smoothstep(-0.35, 0.45, q.x / skin.mouth.corner_x);
            let toward = if c.upper() { -0.0014 } else { 0.0020 };
            let d = v3(0.0, toward, -0.0018);
            (mirrored(d, right) * (w * side_ok(p) * lower(p).max(mouth_only(skin, i))), 0.0)
        }),
        // "downward movement of the lower lip" on one side.
        "mouthLowerDown" => Box::new(move |i, p| {
            let q = mirrored(p, right);
            let c = mc[i];
            if c.upper() {
                return (V3::ZERO, 0.0);
            }
            let w = lip_weight(&c, 0.95) * bump((q.x / skin.mouth.corner_x - 0.35).abs(), 1.0);
            let d = v3(0.0004, -0.0068, 0.0010);
            (mirrored(d, right) * (w * side_ok(p) * lower(p).max(mouth_only(skin, i))), 0.0)
        }),
        // "upward movement of the upper lip" on one side.
        "mouthUpperUp" => Box::new(move |i, p| {
            let q = mirrored(p, right);
            let c = mc[i];
            if !c.upper() {
                return (V3::ZERO, 0.0);
            }
            let w = lip_weight(&c, 0.85) * bump((q.x / skin.mouth.corner_x - 0.35).abs(), 1.0);
            let d = v3(0.0003, 0.0060, 0.0007);
            (mirrored(d, right) * (w * side_ok(p) * lower(p).max(mouth_only(skin, i))), 0.0)
        }),
        // "movement of the lower/upper lip toward the inside of the mouth"
        "mouthRollLower" | "mouthRollUpper" => {
            let upper_lip = base == "mouthRollUpper";
            Box::new(move |i, p| {
                let c = mc[i];
                if c.upper() != upper_lip {
                    return (V3::ZERO, 0.0);
                }
                let w = lip_weight(&c, 0.5);
                let d = v3(0.0, if upper_lip { -0.0022 } else { 0.0024 }, -0.0036);
                (d * (w * lower(p).max(mouth_only(skin, i))), 0.0)
            })
        }
        // "outward movement of the lower/upper lip" (a shrug pushes the lip up and out; the
        // lower one brings the chin along).
        "mouthShrugLower" => Box::new(move |i, p| {
            let c = mc[i];
            if c.upper() {
                return (V3::ZERO, 0.0);
            }
            let w = bump(c.mu, 1.25) * if c.depth > 0.0 { bump(c.depth, 0.01) } else { 1.0 };
            (v3(0.0, 0.0032, 0.0016) * (w * lower(p).max(mouth_only(skin, i))), 0.0)
        }),
        "mouthShrugUpper" => Box::new(move |i, p| {
            let c = mc[i];
            if !c.upper() {
                return (V3::ZERO, 0.0);
            }
            let w = lip_weight(&c, 0.7);
            (v3(0.0, 0.0021, 0.0017) * (w * lower(p).max(mouth_only(skin, i))), 0.0)
        }),
        // "outward movement of both cheeks"
        "cheekPuff" => Box::new(move |i, p| {
            let q = v3(p.x.abs(), p.y, p.z);
            let cheek = bump3(q, v3(0.046, 0.142, 0.062), v3(0.03, 0.026, 0.04));
            let lips = lip_weight(&mc[i], 0.6);
            (v3(0.0, 0.0, 0.001 * lips) * lower(p), 0.0062 * cheek * lower(p))
        }),
        // "a raising of the side of the nose around the nostril"
        "noseSneer" => Box::new(move |i, p| {
            let q = mirrored(p, right);
            let wing = bump3(q, v3(0.011, 0.156, 0.098), v3(0.013, 0.011, 0.02));
            let lip = lip_weight(&mc[i], 1.0) * bump3(q, v3(0.01, 0.14, 0.1), v3(0.014, 0.012, 0.03));
            let d = v3(0.0003 * wing, 0.0035 * wing + 0.0016 * lip, -0.0005 * wing);
            (mirrored(d, right) * (side_ok(p) * lower(p)), 0.0004 * wing * lower(p))
        }),
        _ => return None,
    };
    Some(displace(skin, neutral, Follow::Free, &*field))
}

/// 1 for mouth-rig vertices (lip line and bag), which are all in the lower face.
fn mouth_only(skin: &Skin, i: usize) -> f64 {
    if skin.kind[i] == Kind::Mouth { 1.0 } else { 0.0 }
}

// ----------------------------------------------------------------------------------------------
// Other parts
// ----------------------------------------------------------------------------------------------

/// Eye node shape: rotation of eyeball `eye` (0 left, 1 right) for `name`, if it rotates it.
pub fn eye_shape(eye: usize, name: &str) -> Option<(V3, f64)> {
    let (base, side) = side_of(name);
    if side != Some(eye == 1) {
        return None;
    }
    let (axis, angle) = eye_rotation(base)?;
    // The right eye mirrors the left: a turn about Y flips sign, a turn about X does not.
    Some(if eye == 1 && axis == V3::Y { (axis, -angle) } else { (axis, angle) })
}
