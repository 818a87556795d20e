//! Small, deterministic geometry helpers for the generator: a `f64` 3-vector, smooth
//! interpolation functions, compact falloff kernels and rotations.
//!
//! Everything is computed in `f64` and only rounded to `f32` when the file is written, so
//! that the result does not depend on the order of floating point accumulation anywhere else.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A point or direction in metres (glTF axes: +X the character's left, +Y up, +Z forward).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct V3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// Shorthand constructor.
pub const fn v3(x: f64, y: f64, z: f64) -> V3 {
    V3 { x, y, z }
}

impl V3 {
    pub const ZERO: V3 = v3(0.0, 0.0, 0.0);
    pub const X: V3 = v3(1.0, 0.0, 0.0);
    pub const Y: V3 = v3(0.0, 1.0, 0.0);

    pub fn dot(self, o: V3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    pub fn cross(self, o: V3) -> V3 {
        v3(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    pub fn length(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// Unit vector in the same direction; the zero vector stays zero.
    pub fn normalize(self) -> V3 {
        let l = self.length();
        if l > 0.0 { self * (1.0 / l) } else { V3::ZERO }
    }
    pub fn lerp(self, o: V3, t: f64) -> V3 {
        self + (o - self) * t
    }
    /// Component-wise product.
    pub fn mul_elem(self, o: V3) -> V3 {
        v3(self.x * o.x, self.y * o.y, self.z * o.z)
    }
    /// The mirror image through the character's median plane (x -> -x).
    pub fn mirror_x(self) -> V3 {
        v3(-self.x, self.y, self.z)
    }
    pub fn to_f32(self) -> [f32; 3] {
        [self.x as f32, self.y as f32, self.z as f32]
    }
}

impl Add for V3 {
    type Output = V3;
    fn add(self, o: V3) -> V3 {
        v3(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl AddAssign for V3 {
    fn add_assign(&mut self, o: V3) {
        *self = *self + o;
    }
}
impl Sub for V3 {
    type Output = V3;
    fn sub(self, o: V3) -> V3 {
        v3(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Mul<f64> for V3 {
    type Output = V3;
    fn mul(self, s: f64) -> V3 {
        v3(self.x * s, self.y * s, self.z * s)
    }
}
impl Div<f64> for V3 {
    type Output = V3;
    fn div(self, s: f64) -> V3 {
        v3(self.x / s, self.y / s, self.z / s)
    }
}
impl Neg for V3 {
    type Output = V3;
    fn neg(self) -> V3 {
        v3(-self.x, -self.y, -self.z)
    }
}

/// Hermite smoothstep from 0 at `e0` to 1 at `e1` (works for `e0 > e1` too).
pub fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Linear interpolation of scalars.
pub fn mix(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// Compact bump: 1 at distance 0, falling smoothly (C2) to exactly 0 at `radius` and beyond.
/// Exactly zero outside is what keeps each blend shape inside its part of the face.
pub fn bump(distance: f64, radius: f64) -> f64 {
    let t = distance / radius;
    if t >= 1.0 {
        0.0
    } else {
        let s = 1.0 - t * t;
        s * s * s
    }
}

/// Compact anisotropic bump around `center` with per-axis radii.
pub fn bump3(p: V3, center: V3, radii: V3) -> f64 {
    let d = p - center;
    let q = v3(d.x / radii.x, d.y / radii.y, d.z / radii.z);
    bump(q.length(), 1.0)
}

/// Rotates `p` by `angle` radians about the axis `axis` (unit) through `pivot` (Rodrigues).
pub fn rotate_about(p: V3, pivot: V3, axis: V3, angle: f64) -> V3 {
    let v = p - pivot;
    let (s, c) = angle.sin_cos();
    let rotated = v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c));
    pivot + rotated
}

/// Rotates a direction (no pivot).
pub fn rotate_dir(d: V3, axis: V3, angle: f64) -> V3 {
    rotate_about(d, V3::ZERO, axis, angle)
}

/// Degrees to radians.
pub fn deg(d: f64) -> f64 {
    d * std::f64::consts::PI / 180.0
}

/// Unit direction for polar angle `theta` (from +Y) and azimuth `phi` (from +Z toward +X).
pub fn polar_dir(theta: f64, phi: f64) -> V3 {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    v3(st * sp, ct, st * cp)
}
