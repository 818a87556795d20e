//! Looking at things: eye direction maths, smooth eye-limit clamping, and the look-at stepper
//! [`LookAtGaze`] (saccade to a target, hold it with learned fixation drift, scan a face, turn
//! the head when the eyes cannot reach).
//!
//! # Conventions
//!
//! - **Head frame** (glTF): +Z forward out of the face, +Y up, +X toward the **character's
//!   left** (right-handed). Distances are in the caller's unit (metres in the defaults).
//! - **Angles** are radians with the capture's signs (as in [`super`]): **yaw > 0 turns toward
//!   the subject's (character's) right**, i.e. toward −X; **pitch > 0 looks down**, toward −Y.
//!   Checked on the shared takes: `LeftEyeYaw` rises with `EyeLookInLeft` and `RightEyeYaw`
//!   with `EyeLookOutRight` (both eyes toward the character's right), pitch rises with
//!   `EyeLookDown*`.
//! - **Fick order**: yaw about the head's Y axis first, then pitch about the turned X axis, so
//!   `direction(yaw, pitch) = (−sin yaw·cos pitch, −sin pitch, cos yaw·cos pitch)`, and the
//!   rotation taking +Z to that direction is `Ry(−yaw) · Rx(pitch)` (Bevy:
//!   `Quat::from_rotation_y(-yaw) * Quat::from_rotation_x(pitch)`). The same holds for eye
//!   bones (eye-in-head) and for the [`LookOutput::head`] turn.
//!
//! # Head and eyes
//!
//! [`LookAtGaze`] keeps the head pose internally (position, velocity) and outputs it each step
//! in [`LookOutput::head`] as a turn relative to the head's **rest** orientation. Targets are
//! given in the **head rest frame** (the head frame with that turn at zero, i.e. the head's
//! parent space with the rest rotation removed; it equals "head space" while the head output is
//! zero), and the head turn pivots about the head-frame origin. When the caller applies the head
//! output differently (an animation layer blending it), [`LookAtGaze::step_with_head`] takes the
//! actual head turn instead, and the eyes are solved against that, so the vestibulo-ocular
//! reflex (eyes counter-rotating to hold the target while the head turns) stays exact.
//!
//! # Behaviour of [`LookAtGaze`]
//!
//! - **No target**: the learned [`GazeGenerator`] wanders (its own saccades, drift, vergence
//!   and blink cues); the head eases back to its rest pose.
//! - **Saccades** start on a change of target kind (none / point / face), on a face-scan shift,
//!   and when the target direction jumps faster than [`LookAtParams::pursuit_max_deg_s`] in a
//!   step (catch-up saccade). Duration from the learned main sequence, position profile
//!   [`min_jerk`], as in [`super`]: the eyes follow `goal + residual · (1 − min_jerk(t/T))`, so
//!   a saccade lands on a target that moves meanwhile; a running saccade is never restarted.
//! - **Pursuit and hold**: between saccades the eyes track the target exactly (gain 1, no
//!   latency) plus the learned Ornstein-Uhlenbeck fixation drift, scaled by
//!   [`LookAtParams::drift_scale`]. Vergence is geometric (both eyes solved toward the point);
//!   the capture's own mean vergence (slightly divergent, a tracker bias) is not reproduced.
//! - **Faces** ([`LookTarget::Face`]): at the end of each fixation (durations drawn from the
//!   learned per-mode fixation distribution, so the inter-saccade intervals are the learned
//!   ones) the next feature is drawn from [`LookAtParams::face_proportions`]: one eye / other
//!   eye / mouth = 0.4 / 0.4 / 0.2 talking and idle, 0.35 / 0.35 / 0.3 listening. These are a
//!   priori, not learned (the takes have no gaze target): the eyes-and-mouth triangle of face
//!   scanpaths (Yarbus 1967) with the eyes dominant, and more mouth fixations while listening
//!   to a talker (cf. Vatikiotis-Bateson et al. 1998: perceivers of a talking face fixated its
//!   eyes and mouth, the mouth more as the speech got harder to hear). Drawing the same
//!   feature again is a refixation without saccade, so the share of *time* on each feature
//!   equals the drawn proportion (the share of saccade landings is flatter).
//! - **Head**: the head goal takes whatever part of the gaze direction lies beyond the eyes'
//!   comfortable range (the learned limits inside the soft clamp's knee) plus
//!   [`HeadParams::share`] of the rest, limited to ±[`HeadParams::yaw_limit`] /
//!   ±[`HeadParams::pitch_limit`]. It moves with bounded speed and acceleration (trapezoidal
//!   velocity, exponential landing) after [`HeadParams::latency_s`], so the eyes lead; the eyes
//!   are re-solved against the head each step (vestibulo-ocular reflex) and stay on the target
//!   while the head catches up. Eye angles are always passed through [`soft_clamp`] with the
//!   learned [`EyeLimits`], so a target beyond reach parks the eyes smoothly at the limit.
//! - **Cost**: per step O(1), allocation-free, no libm call on the usual path ([`fast_atan2`],
//!   [`fast_sin_cos`], an Irwin-Hall normal for the drift), both eyes solved in one set of four
//!   SIMD lanes; a still target seen from a resting head reuses last step's solution.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::model::{EyeLimits, GazeGenerator, GazeModel};
use super::{DEG, EyeAngles, GazeError, GazeMode, GazeSource, min_jerk};
use crate::rng::SplitMix64;

// ---------------------------------------------------------------------------------------------
// Direction maths
// ---------------------------------------------------------------------------------------------

/// `(yaw, pitch)` in radians of a look direction in the head frame (module conventions). The
/// direction need not be unit length; errors on a zero-length or non-finite vector.
#[inline]
pub fn yaw_pitch_from_dir(d: [f32; 3]) -> Result<[f32; 2], GazeError> {
    if !d.iter().all(|v| v.is_finite()) {
        return Err(GazeError::NonFinite { field: "direction", index: 0 });
    }
    let h2 = d[0] * d[0] + d[2] * d[2];
    if h2 + d[1] * d[1] <= 1e-20 {
        return Err(GazeError::InvalidParameter { name: "direction", reason: "zero length" });
    }
    Ok([(-d[0]).atan2(d[2]), (-d[1]).atan2(h2.sqrt())])
}

/// Unit look direction in the head frame for `(yaw, pitch)` radians (inverse of
/// [`yaw_pitch_from_dir`] for pitch within ±90°). Non-finite angles give straight ahead.
#[inline]
pub fn dir_from_yaw_pitch(a: [f32; 2]) -> [f32; 3] {
    if !(a[0].is_finite() && a[1].is_finite()) {
        return [0.0, 0.0, 1.0];
    }
    let (sy, cy) = a[0].sin_cos();
    let (sp, cp) = a[1].sin_cos();
    [-sy * cp, -sp, cy * cp]
}

/// Rotates a head-frame vector by the turn `(yaw, pitch)` (`Ry(−yaw)·Rx(pitch)`).
#[inline]
pub fn rotate_by(turn: [f32; 2], v: [f32; 3]) -> [f32; 3] {
    let (sy, cy) = turn[0].sin_cos();
    let (sp, cp) = turn[1].sin_cos();
    rotate_sc([sy, cy, sp, cp], v)
}

/// Inverse of [`rotate_by`]: expresses a rest-frame vector in the turned frame.
#[inline]
pub fn unrotate_by(turn: [f32; 2], v: [f32; 3]) -> [f32; 3] {
    let (sy, cy) = turn[0].sin_cos();
    let (sp, cp) = turn[1].sin_cos();
    unrotate_sc([sy, cy, sp, cp], v)
}

#[inline]
fn rotate_sc([sy, cy, sp, cp]: [f32; 4], v: [f32; 3]) -> [f32; 3] {
    // Rx(pitch): y' = y cp − z sp, z' = y sp + z cp; then Ry(−yaw): x' = x cy − z sy, z' = x sy + z cy.
    let (x, y, z) = (v[0], v[1] * cp - v[2] * sp, v[1] * sp + v[2] * cp);
    [x * cy - z * sy, y, x * sy + z * cy]
}

#[inline]
fn unrotate_sc([sy, cy, sp, cp]: [f32; 4], v: [f32; 3]) -> [f32; 3] {
    let (x, y, z) = (v[0] * cy + v[2] * sy, v[1], -v[0] * sy + v[2] * cy);
    [x, y * cp + z * sp, -y * sp + z * cp]
}

/// `atan2(y, x)` to within 1.2e-5 rad (Abramowitz & Stegun 4.4.49 on the octant), for the
/// per-frame path: branch-free, a fraction of the libm call's cost. `(0, 0)` gives 0.
#[inline]
pub fn fast_atan2(y: f32, x: f32) -> f32 {
    atan2_x4([y, 0.0, 0.0, 0.0], [x, 1.0, 1.0, 1.0])[0]
}

/// `min` as a plain select (one `minss`; no NaN handling, no panic path): for the per-frame
/// path, whose inputs are finite.
#[inline(always)]
fn fmin(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// `max` as a plain select (see [`fmin`]).
#[inline(always)]
fn fmax(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// Four `f32` lanes for the per-frame maths: SSE2 on x86_64 (part of its baseline), arrays
/// elsewhere. Each operation is the same IEEE operation lane by lane on every target (min and max
/// are the selects [`fmin`] / [`fmax`]), so results do not depend on the target. Spelled out
/// because the compiler leaves the array form mostly scalar inside [`LookAtGaze::step`].
mod f4 {
    #[cfg(target_arch = "x86_64")]
    use std::arch::x86_64::*;

    /// Four lanes.
    #[cfg(target_arch = "x86_64")]
    #[derive(Clone, Copy)]
    pub struct F4(__m128);

    /// Four lanes.
    #[cfg(not(target_arch = "x86_64"))]
    #[derive(Clone, Copy)]
    pub struct F4([f32; 4]);

    // SAFETY (every `unsafe` below): SSE and SSE2 are enabled on every x86_64 target, and
    // `__m128` and `[f32; 4]` have the same size, any bits being valid for either.
    #[cfg(target_arch = "x86_64")]
    impl F4 {
        #[inline(always)]
        pub fn new(a: [f32; 4]) -> F4 {
            F4(unsafe { std::mem::transmute::<[f32; 4], __m128>(a) })
        }
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4(unsafe { _mm_set1_ps(x) })
        }
        #[inline(always)]
        pub fn get(self) -> [f32; 4] {
            unsafe { std::mem::transmute::<__m128, [f32; 4]>(self.0) }
        }
        #[inline(always)]
        pub fn add(self, b: F4) -> F4 {
            F4(unsafe { _mm_add_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn sub(self, b: F4) -> F4 {
            F4(unsafe { _mm_sub_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn mul(self, b: F4) -> F4 {
            F4(unsafe { _mm_mul_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn div(self, b: F4) -> F4 {
            F4(unsafe { _mm_div_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn sqrt(self) -> F4 {
            F4(unsafe { _mm_sqrt_ps(self.0) })
        }
        /// `if a < b { a } else { b }` per lane (`minps` is exactly that select).
        #[inline(always)]
        pub fn min(self, b: F4) -> F4 {
            F4(unsafe { _mm_min_ps(self.0, b.0) })
        }
        /// `if a > b { a } else { b }` per lane.
        #[inline(always)]
        pub fn max(self, b: F4) -> F4 {
            F4(unsafe { _mm_max_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn abs(self) -> F4 {
            F4(unsafe { _mm_andnot_ps(_mm_set1_ps(-0.0), self.0) })
        }
        #[inline(always)]
        pub fn neg(self) -> F4 {
            F4(unsafe { _mm_xor_ps(_mm_set1_ps(-0.0), self.0) })
        }
        /// Magnitude of `self`, sign of `sign`.
        #[inline(always)]
        pub fn copysign(self, sign: F4) -> F4 {
            unsafe {
                let m = _mm_set1_ps(-0.0);
                F4(_mm_or_ps(_mm_andnot_ps(m, self.0), _mm_and_ps(m, sign.0)))
            }
        }
        /// Lane mask of `self < b`.
        #[inline(always)]
        pub fn lt(self, b: F4) -> M4 {
            M4(unsafe { _mm_cmplt_ps(self.0, b.0) })
        }
        /// Lane mask of `self <= b`.
        #[inline(always)]
        pub fn le(self, b: F4) -> M4 {
            M4(unsafe { _mm_cmple_ps(self.0, b.0) })
        }
        /// Lane mask of `self == b`.
        #[inline(always)]
        pub fn eq(self, b: F4) -> M4 {
            M4(unsafe { _mm_cmpeq_ps(self.0, b.0) })
        }
        /// Lane `i` of the result is lane `(M >> 2i) & 3` of `self`.
        #[inline(always)]
        pub fn shuffle<const M: i32>(self) -> F4 {
            F4(unsafe { _mm_shuffle_ps::<M>(self.0, self.0) })
        }
        /// `[a0, b0, a1, b1]`.
        #[inline(always)]
        pub fn unpack_lo(self, b: F4) -> F4 {
            F4(unsafe { _mm_unpacklo_ps(self.0, b.0) })
        }
    }

    /// Lane mask of a comparison.
    #[cfg(target_arch = "x86_64")]
    #[derive(Clone, Copy)]
    pub struct M4(__m128);

    #[cfg(target_arch = "x86_64")]
    impl M4 {
        #[inline(always)]
        pub fn and(self, b: M4) -> M4 {
            M4(unsafe { _mm_and_ps(self.0, b.0) })
        }
        /// True when every lane is set.
        #[inline(always)]
        pub fn all(self) -> bool {
            unsafe { _mm_movemask_ps(self.0) == 0b1111 }
        }
        /// `if mask { a } else { b }` per lane.
        #[inline(always)]
        pub fn select(self, a: F4, b: F4) -> F4 {
            unsafe { F4(_mm_or_ps(_mm_and_ps(self.0, a.0), _mm_andnot_ps(self.0, b.0))) }
        }
    }

    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn lanes(f: impl Fn(usize) -> f32) -> F4 {
        F4([f(0), f(1), f(2), f(3)])
    }

    #[cfg(not(target_arch = "x86_64"))]
    impl F4 {
        #[inline(always)]
        pub fn new(a: [f32; 4]) -> F4 {
            F4(a)
        }
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4([x; 4])
        }
        #[inline(always)]
        pub fn get(self) -> [f32; 4] {
            self.0
        }
        #[inline(always)]
        pub fn add(self, b: F4) -> F4 {
            lanes(|i| self.0[i] + b.0[i])
        }
        #[inline(always)]
        pub fn sub(self, b: F4) -> F4 {
            lanes(|i| self.0[i] - b.0[i])
        }
        #[inline(always)]
        pub fn mul(self, b: F4) -> F4 {
            lanes(|i| self.0[i] * b.0[i])
        }
        #[inline(always)]
        pub fn div(self, b: F4) -> F4 {
            lanes(|i| self.0[i] / b.0[i])
        }
        #[inline(always)]
        pub fn sqrt(self) -> F4 {
            lanes(|i| self.0[i].sqrt())
        }
        #[inline(always)]
        pub fn min(self, b: F4) -> F4 {
            lanes(|i| super::fmin(self.0[i], b.0[i]))
        }
        #[inline(always)]
        pub fn max(self, b: F4) -> F4 {
            lanes(|i| super::fmax(self.0[i], b.0[i]))
        }
        #[inline(always)]
        pub fn abs(self) -> F4 {
            lanes(|i| self.0[i].abs())
        }
        #[inline(always)]
        pub fn neg(self) -> F4 {
            lanes(|i| -self.0[i])
        }
        #[inline(always)]
        pub fn copysign(self, sign: F4) -> F4 {
            lanes(|i| self.0[i].copysign(sign.0[i]))
        }
        #[inline(always)]
        pub fn lt(self, b: F4) -> M4 {
            M4([0, 1, 2, 3].map(|i| self.0[i] < b.0[i]))
        }
        #[inline(always)]
        pub fn le(self, b: F4) -> M4 {
            M4([0, 1, 2, 3].map(|i| self.0[i] <= b.0[i]))
        }
        #[inline(always)]
        pub fn eq(self, b: F4) -> M4 {
            M4([0, 1, 2, 3].map(|i| self.0[i] == b.0[i]))
        }
        #[inline(always)]
        pub fn shuffle<const M: i32>(self) -> F4 {
            lanes(|i| self.0[((M >> (2 * i)) & 3) as usize])
        }
        #[inline(always)]
        pub fn unpack_lo(self, b: F4) -> F4 {
            F4([self.0[0], b.0[0], self.0[1], b.0[1]])
        }
    }

    /// Lane mask of a comparison.
    #[cfg(not(target_arch = "x86_64"))]
    #[derive(Clone, Copy)]
    pub struct M4([bool; 4]);

    #[cfg(not(target_arch = "x86_64"))]
    impl M4 {
        #[inline(always)]
        pub fn and(self, b: M4) -> M4 {
            M4([0, 1, 2, 3].map(|i| self.0[i] & b.0[i]))
        }
        #[inline(always)]
        pub fn all(self) -> bool {
            self.0 == [true; 4]
        }
        #[inline(always)]
        pub fn select(self, a: F4, b: F4) -> F4 {
            lanes(|i| if self.0[i] { a.0[i] } else { b.0[i] })
        }
    }
}

use f4::F4;

/// Four [`fast_atan2`] at once, branch-free.
#[inline(always)]
fn atan2_v(y: F4, x: F4) -> F4 {
    let c = F4::splat;
    let (ax, ay) = (x.abs(), y.abs());
    let a = ax.min(ay).div(ax.max(ay).max(c(1e-30)));
    let s = a.mul(a);
    let s2 = s.mul(s);
    let s4 = s2.mul(s2);
    // Estrin grouping of 0.999866 − 0.3302995 s + 0.180141 s² − 0.085133 s³ + 0.0208351 s⁴:
    // a shorter dependency chain than Horner's.
    let p0 = c(0.999_866).sub(c(0.330_299_5).mul(s));
    let p1 = c(0.180_141).sub(c(0.085_133).mul(s));
    let t = a.mul(p0.add(s2.mul(p1)).add(s4.mul(c(0.020_835_1))));
    let t = ax.lt(ay).select(c(std::f32::consts::FRAC_PI_2).sub(t), t);
    let t = x.lt(c(0.0)).select(c(std::f32::consts::PI).sub(t), t);
    t.copysign(y)
}

/// Four [`fast_atan2`] at once.
#[inline]
fn atan2_x4(y: [f32; 4], x: [f32; 4]) -> [f32; 4] {
    atan2_v(F4::new(y), F4::new(x)).get()
}

/// Both eyes' `[yaw, pitch]` toward `p` with [`atan2_v`] (per-frame path of [`LookAtGaze`]);
/// `None` when `p` sits on an eye or is not finite. (The step uses [`eyes_toward_v`].)
#[cfg(test)]
fn eyes_toward_fast(p: [f32; 3], le: [f32; 3], re: [f32; 3]) -> Option<[[f32; 2]; 2]> {
    let (pxy, pz) = (F4::new([p[0], p[1], p[0], p[1]]), F4::splat(p[2]));
    Some(pairs(eyes_toward_v(pxy, pz, le, re)?.get()))
}

/// [`eyes_toward_fast`] for `p` given as `[x, y, x, y]` and `[z; 4]`, in lanes
/// `[left yaw, left pitch, right yaw, right pitch]`.
#[inline(always)]
fn eyes_toward_v(pxy: F4, pz: F4, le: [f32; 3], re: [f32; 3]) -> Option<F4> {
    // Lanes [left x, left y, right x, right y], and each eye's z offset in both of its lanes.
    let d = pxy.sub(F4::new([le[0], le[1], re[0], re[1]]));
    let z = pz.sub(F4::new([le[2], le[2], re[2], re[2]]));
    let d2 = d.mul(d);
    // Squared horizontal and full lengths, each eye's in both of its lanes.
    let h = d2.shuffle::<0b10_10_00_00>().add(z.mul(z));
    let n = h.add(d2.shuffle::<0b11_11_01_01>());
    if !(F4::splat(1e-20).lt(n).and(n.lt(F4::splat(f32::INFINITY))).all()) {
        return None;
    }
    // Lanes 0 and 2 (yaw) take z, 1 and 3 (pitch) the horizontal length.
    let x = F4::new([0.0, 1.0, 0.0, 1.0]).lt(F4::splat(0.5)).select(z, h.sqrt());
    Some(atan2_v(d.neg(), x))
}

/// [`unrotate_sc`] in lanes, from `sc = [sin yaw, cos yaw, sin pitch, cos pitch]`: the turned
/// point as `[x, y, x, y]` and `[z; 4]` (what [`eyes_toward_v`] takes). The same products and
/// sums as [`unrotate_sc`], so the same values.
#[inline(always)]
fn unrotate_v(sc: F4, v: [f32; 3]) -> (F4, F4) {
    // Yaw: [x, z] = [v0, −v0]·[cos, sin] + v2·[sin, cos], the pair repeated.
    let (cos_sin, sin_cos) = (sc.shuffle::<0b00_01_00_01>(), sc.shuffle::<0b01_00_01_00>());
    let xz = F4::new([v[0], -v[0], v[0], -v[0]]).mul(cos_sin).add(F4::splat(v[2]).mul(sin_cos));
    // Pitch: [y, z] = [v1, −v1]·[cos, sin] + z·[sin, cos].
    let (cos_sin, sin_cos) = (sc.shuffle::<0b10_11_10_11>(), sc.shuffle::<0b11_10_11_10>());
    let z = xz.shuffle::<0b01_01_01_01>();
    let yz = F4::new([v[1], -v[1], v[1], -v[1]]).mul(cos_sin).add(z.mul(sin_cos));
    (xz.unpack_lo(yz).shuffle::<0b01_00_01_00>(), yz.shuffle::<0b01_01_01_01>())
}

/// Precomputed branch-free [`soft_clamp`] of the four eye angles `[Lyaw, Lpitch, Ryaw, Rpitch]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SoftClamp4 {
    inner_lo: [f32; 4],
    inner_hi: [f32; 4],
    knee: [f32; 4],
    inv_knee: [f32; 4],
}

impl SoftClamp4 {
    #[allow(clippy::needless_range_loop)] // four parallel lanes
    fn new(limits: &EyeLimits, knee: f32) -> SoftClamp4 {
        let lim = [limits.left_yaw, limits.left_pitch, limits.right_yaw, limits.right_pitch];
        let mut c = SoftClamp4 { inner_lo: [0.0; 4], inner_hi: [0.0; 4], knee: [0.0; 4], inv_knee: [0.0; 4] };
        for i in 0..4 {
            let (lo, hi) = (lim[i][0].min(lim[i][1]), lim[i][0].max(lim[i][1]));
            let k = knee.max(0.0).min(0.5 * (hi - lo));
            c.inner_lo[i] = lo + k;
            c.inner_hi[i] = hi - k;
            c.knee[i] = k;
            c.inv_knee[i] = if k > 0.0 { 1.0 / k } else { 0.0 };
        }
        c
    }

    /// Same values as [`soft_clamp`] for finite `x`.
    #[inline(always)]
    fn apply(&self, x: F4) -> F4 {
        let (lo, hi, k) = (F4::new(self.inner_lo), F4::new(self.inner_hi), F4::new(self.knee));
        let zero = F4::splat(0.0);
        // Signed excess past the inner range in knees (at most one side is non-zero).
        let u = x.sub(hi).max(zero).sub(lo.sub(x).max(zero)).mul(F4::new(self.inv_knee));
        let u = u.max(F4::splat(-1e12)).min(F4::splat(1e12));
        let (inner, ku) = (x.max(lo).min(hi), k.mul(u));
        // Inside the inner range (u = 0 in every lane, the usual case) the knee term is
        // k·u / 1 = k·u exactly: no division.
        if u.eq(F4::splat(0.0)).all() { inner.add(ku) } else { inner.add(ku.div(F4::splat(1.0).add(u.abs()))) }
    }
}

/// `(sin x, cos x)` by Taylor polynomials (degree 7 and 8) within ±1.25 rad (error below 2.1e-5;
/// the head stays within ±70°), libm outside.
#[inline]
pub fn fast_sin_cos(x: f32) -> (f32, f32) {
    if x.is_nan() || x.abs() > 1.25 {
        return x.sin_cos();
    }
    let s = x * x;
    let s2 = s * s;
    // Estrin-style grouping: shorter dependency chains than Horner.
    let sin = x * ((1.0 - s * (1.0 / 6.0)) + s2 * ((1.0 / 120.0) - s * (1.0 / 5040.0)));
    let cos = (1.0 - 0.5 * s) + s2 * ((1.0 / 24.0 - s * (1.0 / 720.0)) + s2 * (1.0 / 40_320.0));
    (sin, cos)
}

/// `[sin yaw, cos yaw, sin pitch, cos pitch]` of a head turn: the values of [`fast_sin_cos`],
/// both angles in one pass of the polynomials.
#[inline(always)]
fn head_sin_cos(h: [f32; 2]) -> F4 {
    let x = F4::new([h[0], h[0], h[1], h[1]]);
    if !x.abs().le(F4::splat(1.25)).all() {
        return F4::new(head_sin_cos_libm(h));
    }
    let (s, k) = (x.mul(x), |sin: f32, cos: f32| F4::new([sin, cos, sin, cos]));
    let s2 = s.mul(s);
    // Lanes [sin, cos, sin, cos] share one polynomial shape: sine's missing s⁴ term is a zero
    // coefficient (adding +0 is exact), and its factor x is 1 for cosine.
    let inner = k(1.0 / 120.0, 1.0 / 24.0).sub(s.mul(k(1.0 / 5040.0, 1.0 / 720.0))).add(s2.mul(k(0.0, 1.0 / 40_320.0)));
    let q = k(1.0, 1.0).sub(s.mul(k(1.0 / 6.0, 0.5))).add(s2.mul(inner));
    q.mul(F4::new([h[0], 1.0, h[1], 1.0]))
}

/// [`head_sin_cos`] beyond the polynomials' range (libm), out of the per-frame path.
#[cold]
#[inline(never)]
fn head_sin_cos_libm(h: [f32; 2]) -> [f32; 4] {
    let ((sy, cy), (sp, cp)) = (fast_sin_cos(h[0]), fast_sin_cos(h[1]));
    [sy, cy, sp, cp]
}

/// Both eyes' `[yaw, pitch]` pairs as one four-lane row, and back.
#[inline(always)]
fn flat(a: [[f32; 2]; 2]) -> [f32; 4] {
    [a[0][0], a[0][1], a[1][0], a[1][1]]
}

#[inline(always)]
fn pairs(a: [f32; 4]) -> [[f32; 2]; 2] {
    [[a[0], a[1]], [a[2], a[3]]]
}

/// `x.sqrt()` out of line, for a rarely taken branch.
#[cold]
#[inline(never)]
fn cold_sqrt(x: f32) -> f32 {
    x.sqrt()
}

#[inline]
fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Per-eye `(yaw, pitch)` for both eyes fixating `target` (vergence): eye positions and target
/// in the head frame. Errors when an input is non-finite or the target sits on an eye.
#[inline]
pub fn vergence_angles(
    left_eye: [f32; 3],
    right_eye: [f32; 3],
    target: [f32; 3],
) -> Result<([f32; 2], [f32; 2]), GazeError> {
    Ok((yaw_pitch_from_dir(sub(target, left_eye))?, yaw_pitch_from_dir(sub(target, right_eye))?))
}

/// Smooth clamp of `x` into `[lo, hi]`: the identity inside `[lo + knee, hi − knee]`, then a
/// rational approach to the limit (`knee · u / (1 + u)`) that is continuous with a continuous
/// first derivative (no kink, so drift near a limit does not jitter against a hard edge),
/// monotone, and never reaches past the limit.
/// The knee is capped at half the range; NaN gives the middle of the range; a range with
/// `lo > hi` is used swapped.
#[inline]
pub fn soft_clamp(x: f32, lo: f32, hi: f32, knee: f32) -> f32 {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if x.is_nan() {
        return 0.5 * (lo + hi);
    }
    let k = knee.max(0.0).min(0.5 * (hi - lo));
    if k <= 0.0 {
        return x.clamp(lo, hi);
    }
    let (a, b) = (lo + k, hi - k);
    // Knee: b + k·u / (1 + u) with u = (x − b) / k: slope 1 at the knee's start, tends to hi.
    if x > b {
        let u = (x - b) / k;
        if u.is_finite() { b + k * u / (1.0 + u) } else { hi }
    } else if x < a {
        let u = (a - x) / k;
        if u.is_finite() { a - k * u / (1.0 + u) } else { lo }
    } else {
        x
    }
}

/// [`soft_clamp`] of both eyes' `[yaw, pitch]` into their [`EyeLimits`] with a `knee` (radians).
#[inline]
pub fn soft_clamp_eyes(limits: &EyeLimits, left: [f32; 2], right: [f32; 2], knee: f32) -> ([f32; 2], [f32; 2]) {
    (
        [
            soft_clamp(left[0], limits.left_yaw[0], limits.left_yaw[1], knee),
            soft_clamp(left[1], limits.left_pitch[0], limits.left_pitch[1], knee),
        ],
        [
            soft_clamp(right[0], limits.right_yaw[0], limits.right_yaw[1], knee),
            soft_clamp(right[1], limits.right_pitch[0], limits.right_pitch[1], knee),
        ],
    )
}

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// Head motion limits and how a gaze shift is split between head and eyes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeadParams {
    /// Largest head yaw either way, radians (default 70°).
    pub yaw_limit: f32,
    /// Largest head pitch either way, radians (default 40°).
    pub pitch_limit: f32,
    /// Largest angular speed of the head (norm over yaw and pitch), rad/s (default 300°/s).
    pub max_speed: f32,
    /// Largest angular acceleration, rad/s² (default 2000°/s²: full speed after 0.15 s).
    pub max_accel: f32,
    /// Gain of the final approach, 1/s: near the goal the head speed is at most
    /// `settle_gain · error`, so it lands exponentially without overshoot (default 8/s).
    pub settle_gain: f32,
    /// Share of the within-range part of a gaze shift the head takes as well (0 = the head only
    /// takes what the eyes cannot reach; default 0.25).
    pub share: f32,
    /// Delay of the head after the eyes start a gaze shift, seconds (default 0.04): the eyes lead.
    pub latency_s: f32,
}

impl Default for HeadParams {
    fn default() -> Self {
        HeadParams {
            yaw_limit: 70.0 / DEG,
            pitch_limit: 40.0 / DEG,
            max_speed: 300.0 / DEG,
            max_accel: 2000.0 / DEG,
            settle_gain: 8.0,
            share: 0.25,
            latency_s: 0.04,
        }
    }
}

/// Parameters of [`LookAtGaze`] that are not learned.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LookAtParams {
    /// Left eye centre in the head frame (default `[0.032, 0.06, 0.09]` m: +X is the
    /// character's left).
    pub left_eye: [f32; 3],
    /// Right eye centre in the head frame (default `[-0.032, 0.06, 0.09]` m).
    pub right_eye: [f32; 3],
    /// Head motion.
    pub head: HeadParams,
    /// Knee of the soft eye-limit clamp, radians (default 4°).
    pub knee: f32,
    /// Scale on the learned fixation drift's spread while holding a target (the correlation
    /// time stays learned; 0 = no drift). Default 0.25: on the shared takes the drift inside
    /// detected fixations is 1.6° sd (τ 1.55 s) of *eye-in-head* motion, which includes the eyes
    /// counter-rotating against the subject's own head motion and tracker noise; here the
    /// counter-rotation is modelled explicitly, so the full spread would wander off the target
    /// (worst 4° in the data test). 1 reproduces the capture's eye-in-head statistics.
    pub drift_scale: f32,
    /// Scan a face target between its eyes and mouth (false: hold its eye midpoint).
    pub face_scan: bool,
    /// Proportion of face fixations on `[one eye, the other eye, mouth]`, per mode in
    /// [`GazeMode::index`] order (talking, listening, idle); normalised on use.
    pub face_proportions: [[f32; 3]; 3],
    /// Mouth below the eye midpoint, in eye separations (default 1.1).
    pub mouth_drop: f32,
    /// Fastest target motion followed by smooth pursuit, deg/s; a faster jump of the target
    /// direction in one step triggers a (catch-up) saccade (default 40°/s).
    pub pursuit_max_deg_s: f32,
    /// Target direction jumps below this, degrees, are always pursued (default 0.5°).
    pub min_saccade_deg: f32,
}

impl Default for LookAtParams {
    fn default() -> Self {
        LookAtParams {
            left_eye: [0.032, 0.06, 0.09],
            right_eye: [-0.032, 0.06, 0.09],
            head: HeadParams::default(),
            knee: 4.0 / DEG,
            drift_scale: 0.25,
            face_scan: true,
            // A priori, not learned (the shared takes have no gaze target): eyes dominate face
            // scanning, the mouth gets more fixations while listening to (lip-reading) a talker.
            face_proportions: [[0.4, 0.4, 0.2], [0.35, 0.35, 0.3], [0.4, 0.4, 0.2]],
            mouth_drop: 1.1,
            pursuit_max_deg_s: 40.0,
            min_saccade_deg: 0.5,
        }
    }
}

impl LookAtParams {
    /// Checks every field is finite and in range.
    pub fn validate(&self) -> Result<(), GazeError> {
        let bad = |name: &'static str, reason: &'static str| Err(GazeError::InvalidParameter { name, reason });
        let h = &self.head;
        let finite = self.left_eye.iter().chain(&self.right_eye).all(|v| v.is_finite())
            && [h.yaw_limit, h.pitch_limit, h.max_speed, h.max_accel, h.settle_gain, h.share, h.latency_s]
                .iter()
                .all(|v| v.is_finite())
            && [self.knee, self.drift_scale, self.mouth_drop, self.pursuit_max_deg_s, self.min_saccade_deg]
                .iter()
                .all(|v| v.is_finite())
            && self.face_proportions.iter().flatten().all(|v| v.is_finite());
        if !finite {
            return bad("LookAtParams", "non-finite field");
        }
        if h.yaw_limit < 0.0 || h.pitch_limit < 0.0 {
            return bad("head limits", "must be non-negative");
        }
        if h.max_speed <= 0.0 || h.max_accel <= 0.0 || h.settle_gain <= 0.0 {
            return bad("head speed/accel/gain", "must be positive");
        }
        if !(0.0..=1.0).contains(&h.share) || h.latency_s < 0.0 {
            return bad("head share/latency", "share in 0..1, latency >= 0");
        }
        if self.knee < 0.0 || self.drift_scale < 0.0 || self.pursuit_max_deg_s < 0.0 || self.min_saccade_deg < 0.0 {
            return bad("LookAtParams", "knee, drift_scale and thresholds must be >= 0");
        }
        if self.face_proportions.iter().any(|p| p.iter().any(|v| *v < 0.0) || p.iter().sum::<f32>() <= 0.0) {
            return bad("face_proportions", "non-negative with a positive sum per mode");
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Targets and output
// ---------------------------------------------------------------------------------------------

/// What to look at, in the head rest frame (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LookTarget {
    /// A point.
    Point([f32; 3]),
    /// A face: the midpoint between its eyes and the eye separation (same unit). The face is
    /// assumed upright (its up = head-frame +Y) and turned toward the character; the eyes are
    /// placed across the line of sight, the mouth [`LookAtParams::mouth_drop`] separations
    /// below.
    Face {
        /// Midpoint between the face's eyes.
        center: [f32; 3],
        /// Distance between the face's eyes.
        eye_separation: f32,
    },
}

impl LookTarget {
    #[inline]
    fn validate(&self) -> Result<(), GazeError> {
        let ok = match *self {
            LookTarget::Point(p) => p.iter().all(|v| v.is_finite()),
            LookTarget::Face { center, eye_separation } => {
                center.iter().all(|v| v.is_finite()) && eye_separation.is_finite() && eye_separation >= 0.0
            }
        };
        if ok { Ok(()) } else { Err(GazeError::NonFinite { field: "target", index: 0 }) }
    }
}

/// One step of [`LookAtGaze`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LookOutput {
    /// Eye-in-head angles (soft-clamped to the learned limits), saccade onset and blink cue.
    pub eyes: EyeAngles,
    /// Head turn `[yaw, pitch]`, radians, relative to the head's rest orientation (module docs).
    pub head: [f32; 2],
    /// Head angular velocity `[yaw, pitch]`, rad/s.
    pub head_velocity: [f32; 2],
}

// ---------------------------------------------------------------------------------------------
// Stepper
// ---------------------------------------------------------------------------------------------

/// A standard normal approximated by the sum of the four 16-bit quarters of `bits` as uniforms
/// (Irwin-Hall, rescaled to unit variance; tails end at ±3.46): one generator draw and no
/// transcendental per normal, which matters at 1,000 characters.
#[inline]
fn approx_normal(bits: u64) -> f32 {
    let sum = (bits & 0xFFFF) + ((bits >> 16) & 0xFFFF) + ((bits >> 32) & 0xFFFF) + (bits >> 48);
    // Each quarter is uniform on 0..65535 with mean 32767.5 and variance (65536² − 1) / 12.
    (sum as f32 - 131_070.0) * (3.0f32.sqrt() / 65_536.0)
}

/// Face feature fixated: 0 and 1 the face's eyes, 2 its mouth.
type Feature = usize;

/// Look-at gaze stepper: idle wander from the learned [`GazeGenerator`] without a target;
/// with one, a main-sequence minimum-jerk saccade to it, smooth pursuit while it moves, the
/// learned fixation drift while holding it, face scanning with the learned fixation durations,
/// and a speed- and acceleration-limited head turn when the eyes cannot reach. O(1) and
/// allocation-free per step, deterministic for a seed.
#[derive(Clone, Debug)]
pub struct LookAtGaze {
    model: Arc<GazeModel>,
    params: LookAtParams,
    idle: GazeGenerator,
    rng: SplitMix64,
    mode: GazeMode,
    target: Option<LookTarget>,
    /// A saccade must start at the next step (target kind changed, face feature switched).
    retarget: bool,
    feature: Feature,
    /// Eye goal per eye (before residual, drift and clamp) of the last step.
    goal: [[f32; 2]; 2],
    /// Eyes output last step without drift, before the clamp.
    out: [[f32; 2]; 2],
    /// Rest-frame cyclopean gaze goal of the last step, radians (head planning, jump test).
    gaze: [f32; 2],
    gaze_valid: bool,
    /// Saccade residual per eye: output = goal + residual · (1 − min_jerk(t / len)).
    residual: [[f32; 2]; 2],
    sac_t: f32,
    sac_len: f32,
    saccading: bool,
    /// Time into the current fixation and its drawn length (face scanning).
    fix_t: f32,
    fix_len: f32,
    drift: [f32; 2],
    /// Drift spread, degrees (learned sd times `drift_scale`; both fixed).
    drift_sd: f32,
    drift_dt: f32,
    /// For `drift_dt`: decay per step and the innovation's sd in radians.
    drift_decay: [f32; 2],
    head: [f32; 2],
    head_vel: [f32; 2],
    head_goal: [f32; 2],
    /// The head goal planned from `gaze` when it was set, ready for the next step's head.
    head_plan: [f32; 2],
    head_hold: f32,
    /// Cyclopean eye range the head planning keeps the eyes in, `[lo, hi]` yaw and pitch.
    comfort: [[f32; 2]; 2],
    /// `[dt, squared catch-up saccade threshold (deg²)]` of the last `dt` seen by the jump test.
    jump_thr: [f32; 2],
    /// Squared head error (rad²) below which the head's desired speed is surely on the settle
    /// cap (`gain·|e|`, under the speed limit and the braking curve, with a 1 % margin) while
    /// `(gain·|e|)/|e|` is exactly the gain (a power of two, like the default 8); −1 otherwise.
    settle_e2: f32,
    clamp: SoftClamp4,
    /// `[sin yaw, cos yaw, sin pitch, cos pitch]` of `head_sc_of` (cached while the head rests).
    head_sc: [f32; 4],
    head_sc_of: [f32; 2],
    /// Aim point (rest frame) behind `goal`, for the still-target shortcut.
    aim_of: [f32; 3],
}

impl LookAtGaze {
    /// A stepper for `model` (shared, e.g. one `Arc` for every character) with `params`, seeded.
    pub fn new(model: Arc<GazeModel>, params: LookAtParams, seed: u64) -> Result<LookAtGaze, GazeError> {
        params.validate()?;
        if model.modes.len() < 3 {
            return Err(GazeError::LengthMismatch { field: "modes", expected: 3, found: model.modes.len() });
        }
        let l = &model.limits;
        let lim = [l.left_yaw, l.left_pitch, l.right_yaw, l.right_pitch];
        if !lim.iter().flatten().all(|v| v.is_finite()) {
            return Err(GazeError::NonFinite { field: "limits", index: 0 });
        }
        // Cyclopean comfort range: mean of the two eyes' limits, inside the soft clamp's knee.
        let range = |a: [f32; 2], b: [f32; 2]| {
            let (lo, hi) = (0.5 * (a[0].min(a[1]) + b[0].min(b[1])), 0.5 * (a[0].max(a[1]) + b[0].max(b[1])));
            let k = params.knee.min(0.25 * (hi - lo));
            [lo + k, hi - k]
        };
        let comfort = [range(l.left_yaw, l.right_yaw), range(l.left_pitch, l.right_pitch)];
        let model_limits = model.limits;
        let drift_sd = model.drift.sd_deg * params.drift_scale;
        let settle_e2 = {
            let (h, g) = (params.head, params.head.settle_gain);
            let en = 0.99 * (h.max_speed / g).min(2.0 * h.max_accel / (g * g));
            let pow2 = g.to_bits() & 0x007F_FFFF == 0 && (1e-12..=1e12).contains(&g);
            if pow2 && en.is_finite() { en * en } else { -1.0 }
        };
        let mut rng = SplitMix64::new(seed ^ 0x4C4F_4F4B_4154); // "LOOKAT": apart from the idle stream
        let fix_len = model.modes[GazeMode::Idle.index()].fixation_s.sample(&mut rng);
        Ok(LookAtGaze {
            idle: GazeGenerator::new(model.clone(), seed),
            model,
            params,
            rng,
            mode: GazeMode::Idle,
            target: None,
            retarget: false,
            feature: 0,
            goal: [[0.0; 2]; 2],
            out: [[0.0; 2]; 2],
            gaze: [0.0; 2],
            gaze_valid: false,
            residual: [[0.0; 2]; 2],
            sac_t: 0.0,
            sac_len: 1.0,
            saccading: false,
            fix_t: 0.0,
            fix_len,
            drift: [0.0; 2],
            drift_sd,
            drift_dt: -1.0,
            drift_decay: [0.0; 2],
            head: [0.0; 2],
            head_vel: [0.0; 2],
            head_goal: [0.0; 2],
            head_plan: [0.0; 2],
            head_hold: 0.0,
            comfort,
            jump_thr: [-1.0, 0.0],
            settle_e2,
            clamp: SoftClamp4::new(&model_limits, params.knee),
            head_sc: [0.0, 1.0, 0.0, 1.0],
            head_sc_of: [0.0; 2],
            aim_of: [f32::NAN; 3],
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &LookAtParams {
        &self.params
    }

    /// The current target.
    pub fn target(&self) -> Option<LookTarget> {
        self.target
    }

    /// Sets a point target in the head rest frame (`None`: idle wander). Calling it every frame
    /// with a moving point is the intended use: motion is pursued, jumps faster than
    /// [`LookAtParams::pursuit_max_deg_s`] trigger a saccade. A non-finite point is refused
    /// (the previous target is kept).
    #[inline]
    pub fn set_target(&mut self, target: Option<[f32; 3]>) -> Result<(), GazeError> {
        self.set_look_target(target.map(LookTarget::Point))
    }

    /// Sets a face target (see [`LookTarget::Face`]).
    #[inline]
    pub fn set_target_face(&mut self, center: [f32; 3], eye_separation: f32) -> Result<(), GazeError> {
        self.set_look_target(Some(LookTarget::Face { center, eye_separation }))
    }

    /// Sets any target; a change of kind (none, point, face) starts a saccade at the next step.
    #[inline]
    pub fn set_look_target(&mut self, target: Option<LookTarget>) -> Result<(), GazeError> {
        if let Some(t) = &target {
            t.validate()?;
        }
        let kind = |t: &Option<LookTarget>| match t {
            None => 0,
            Some(LookTarget::Point(_)) => 1,
            Some(LookTarget::Face { .. }) => 2,
        };
        if kind(&target) != kind(&self.target) {
            self.retarget = true;
            if matches!(target, Some(LookTarget::Face { .. })) {
                self.feature = self.draw_feature();
                self.fix_t = 0.0;
            }
        }
        self.target = target;
        Ok(())
    }

    /// Switches the conversational mode (fixation durations and face-scan proportions; the idle
    /// wander's statistics).
    pub fn set_mode(&mut self, mode: GazeMode) {
        self.mode = mode;
        self.idle.set_mode(mode);
    }

    /// Current internal head turn `[yaw, pitch]`, radians.
    pub fn head(&self) -> [f32; 2] {
        self.head
    }

    /// Advances by `dt` seconds (non-finite or negative counts as 0) with the internal head.
    pub fn step(&mut self, dt: f32) -> LookOutput {
        self.step_inner(dt, None)
    }

    /// Like [`LookAtGaze::step`], but the head turn actually applied by the caller is reported
    /// (`[yaw, pitch]`, radians, head rest frame); it replaces the internal head position (the
    /// internal velocity is kept), and the eyes are solved against it. Non-finite values are
    /// ignored.
    pub fn step_with_head(&mut self, dt: f32, head: [f32; 2]) -> LookOutput {
        self.step_inner(dt, Some(head))
    }

    fn draw_feature(&mut self) -> Feature {
        let p = self.params.face_proportions[self.mode.index()];
        let u = self.rng.uniform() * (p[0] + p[1] + p[2]);
        if u < p[0] {
            0
        } else if u < p[0] + p[1] {
            1
        } else {
            2
        }
    }

    /// Fixated point in the rest frame for the current target and feature.
    fn aim_point(&self, t: &LookTarget) -> [f32; 3] {
        match *t {
            LookTarget::Point(p) => p,
            LookTarget::Face { center, eye_separation } => {
                if !self.params.face_scan {
                    return center;
                }
                match self.feature {
                    2 => [center[0], center[1] - self.params.mouth_drop * eye_separation, center[2]],
                    f => {
                        // Across the line of sight from the head: up × to_center = (z, 0, −x).
                        let (x, z) = (center[0], center[2]);
                        let n = (x * x + z * z).sqrt();
                        if n <= 1e-9 {
                            return center;
                        }
                        let s = if f == 0 { 0.5 } else { -0.5 } * eye_separation / n;
                        [center[0] + s * z, center[1], center[2] - s * x]
                    }
                }
            }
        }
    }

    /// Starts a saccade; returns its amplitude (degrees) and whether a blink is cued (returned,
    /// not written through a reference, so the step's output can stay in registers).
    fn start_saccade(&mut self) -> (f32, bool) {
        let (o, g) = (self.out, self.goal);
        let r = [[o[0][0] - g[0][0], o[0][1] - g[0][1]], [o[1][0] - g[1][0], o[1][1] - g[1][1]]];
        self.residual = r;
        let ry = 0.5 * (r[0][0] + r[1][0]) * DEG;
        let rp = 0.5 * (r[0][1] + r[1][1]) * DEG;
        let amp = (ry * ry + rp * rp).sqrt();
        self.sac_t = 0.0;
        self.sac_len = self.model.main_sequence.duration(amp);
        self.saccading = true;
        self.head_hold = self.params.head.latency_s;
        (amp, self.rng.uniform() < self.model.blink.probability_at(amp))
    }

    /// Moves the internal head; returns its new position and velocity (the step goes on with
    /// these values, not with reads of the fields just written: those would stall on x86).
    #[inline(always)]
    fn update_head(&mut self, dt: f32) -> ([f32; 2], [f32; 2]) {
        let h = self.params.head;
        let goal = if self.head_hold > 0.0 {
            self.head_hold -= dt;
            self.head_goal
        } else if self.target.is_some() && self.gaze_valid {
            self.head_plan
        } else {
            [0.0; 2]
        };
        self.head_goal = goal;
        if dt <= 0.0 {
            return (self.head, self.head_vel);
        }
        let head = self.head;
        let e = [goal[0] - head[0], goal[1] - head[1]];
        let e2 = e[0] * e[0] + e[1] * e[1];
        let v0 = self.head_vel;
        if e2 < 1e-14 && v0[0] * v0[0] + v0[1] * v0[1] < 1e-12 {
            // Settled: no motion, no arithmetic.
            self.head = goal;
            self.head_vel = [0.0; 2];
            return (goal, [0.0; 2]);
        }
        // Desired velocity: the fastest that can still stop at the goal, sqrt(2·a·|e|), capped
        // by the speed limit and the settle gain (k·|e|); the velocity moves toward it at most
        // max_accel·dt. Square roots only where a cap is active.
        let vd = if e2 > 1e-14 {
            // k = speed / |e|; near the goal exactly the gain (`settle_e2`), with no root or
            // division for the rest of the step to wait on.
            let k = if e2 <= self.settle_e2 {
                h.settle_gain
            } else {
                let en = e2.sqrt();
                let brake2 = 2.0 * h.max_accel * en;
                let cap = fmin(h.max_speed, h.settle_gain * en);
                // (The braking curve lies above the caps for the default parameters: its
                // root is out of line.)
                if brake2 < cap * cap { cold_sqrt(brake2) / en } else { cap / en }
            };
            [e[0] * k, e[1] * k]
        } else {
            [0.0; 2]
        };
        let dv = [vd[0] - v0[0], vd[1] - v0[1]];
        let dv2 = dv[0] * dv[0] + dv[1] * dv[1];
        let amax = h.max_accel * dt;
        // (v0 + dv·1 is v0 + dv exactly: no multiply on the usual path.)
        let mut v = if dv2 > amax * amax {
            let k = amax / dv2.sqrt();
            [v0[0] + dv[0] * k, v0[1] + dv[1] * k]
        } else {
            [v0[0] + dv[0], v0[1] + dv[1]]
        };
        let v2 = v[0] * v[0] + v[1] * v[1];
        if v2 > h.max_speed * h.max_speed {
            let k = h.max_speed / v2.sqrt();
            v = [v[0] * k, v[1] * k];
        }
        let mut p = [head[0] + v[0] * dt, head[1] + v[1] * dt];
        for (a, lim) in [h.yaw_limit, h.pitch_limit].into_iter().enumerate() {
            if p[a].abs() > lim {
                p[a] = p[a].clamp(-lim, lim);
                v[a] = 0.0;
            }
        }
        self.head = p;
        self.head_vel = v;
        (p, v)
    }

    /// Head goal for the rest-frame gaze `g`: what the eyes cannot reach plus `share` of the
    /// rest. (Planned when the gaze is set, so the next step's head does not wait on it.)
    #[inline(always)]
    fn plan_head(&self, g: [f32; 2]) -> [f32; 2] {
        let (h, c) = (self.params.head, self.comfort);
        let cy = fmin(fmax(g[0], c[0][0]), c[0][1]);
        let cp = fmin(fmax(g[1], c[1][0]), c[1][1]);
        [
            fmin(fmax(g[0] - cy + h.share * cy, -h.yaw_limit), h.yaw_limit),
            fmin(fmax(g[1] - cp + h.share * cp, -h.pitch_limit), h.pitch_limit),
        ]
    }

    #[inline(always)]
    fn update_drift(&mut self, dt: f32) {
        let sd = self.drift_sd;
        if dt <= 0.0 || sd <= 0.0 {
            return;
        }
        if dt != self.drift_dt {
            let a = (-dt / self.model.drift.tau_s.max(1e-3)).exp();
            let s = (1.0 - a * a).sqrt();
            self.drift_dt = dt;
            self.drift_decay = [a, s * sd / DEG];
        }
        let [a, r] = self.drift_decay;
        let d = self.drift;
        let (n0, n1) = (approx_normal(self.rng.next_u64()), approx_normal(self.rng.next_u64()));
        self.drift = [a * d[0] + r * n0, a * d[1] + r * n1];
    }

    #[inline(always)] // one copy each for `step` and `step_with_head`
    fn step_inner(&mut self, dt: f32, head_in: Option<[f32; 2]>) -> LookOutput {
        let dt = if dt > 0.0 && dt < f32::INFINITY { dt } else { 0.0 };
        let mut eyes = EyeAngles::default();
        // 1. Head (planned from last step's gaze goal), or the caller's actual head.
        let (mut head, head_vel) = self.update_head(dt);
        if let Some(h) = head_in
            && h[0].is_finite()
            && h[1].is_finite()
        {
            self.head = h;
            head = h;
        }
        // 2. Eye goals against this step's head.
        let prev_gaze = self.gaze;
        let had_gaze = self.gaze_valid;
        match self.target {
            None => {
                let g = self.idle.step(dt);
                self.goal = [g.left, g.right];
                eyes.saccade_onset_deg = g.saccade_onset_deg;
                eyes.blink_cue = g.blink_cue;
                self.gaze_valid = false;
                self.drift = [0.0; 2];
            }
            Some(t) => {
                let aim = self.aim_point(&t);
                // (Non-short-circuit tests: one branch, not five.)
                let (o, a) = (self.head_sc_of, self.aim_of);
                let head_moved = (head[0] != o[0]) | (head[1] != o[1]);
                // A still target seen from a resting head keeps last step's goal (no maths).
                let g = if head_moved | (aim[0] != a[0]) | (aim[1] != a[1]) | (aim[2] != a[2]) {
                    let sc = if head_moved { head_sin_cos(head) } else { F4::new(self.head_sc) };
                    (self.head_sc, self.head_sc_of, self.aim_of) = (sc.get(), head, aim);
                    let (pxy, pz) = unrotate_v(sc, aim);
                    // A target on an eye keeps the previous goal.
                    match eyes_toward_v(pxy, pz, self.params.left_eye, self.params.right_eye) {
                        Some(g) => g,
                        None => F4::new(flat(self.goal)),
                    }
                } else {
                    F4::new(flat(self.goal))
                };
                self.goal = pairs(g.get());
                // Rest-frame gaze goal (angle sum: exact in yaw, close enough for planning):
                // lanes 0 and 1 of the sum with the halves swapped are the two eyes' sums.
                let m = g.add(g.shuffle::<0b01_00_11_10>()).mul(F4::splat(0.5)).get();
                self.gaze = [m[0] + head[0], m[1] + head[1]];
                self.head_plan = self.plan_head(self.gaze);
                self.gaze_valid = true;
                self.update_drift(dt);
            }
        }
        // 3. Saccades: on a change of target kind or face feature, or a target jump too fast to
        // pursue. A running saccade is never restarted (it lands on the moving goal anyway).
        let mut start = self.retarget;
        if !start && !self.saccading && had_gaze && self.gaze_valid {
            let (dy, dp) = ((self.gaze[0] - prev_gaze[0]) * DEG, (self.gaze[1] - prev_gaze[1]) * DEG);
            if dt != self.jump_thr[0] {
                let thr = self.params.min_saccade_deg.max(self.params.pursuit_max_deg_s * dt);
                self.jump_thr = [dt, thr * thr];
            }
            start = dy * dy + dp * dp > self.jump_thr[1];
        }
        if start && (!self.saccading || self.retarget) {
            self.retarget = false;
            (eyes.saccade_onset_deg, eyes.blink_cue) = self.start_saccade();
        }
        let fade = if self.saccading {
            self.sac_t += dt;
            if self.sac_t >= self.sac_len {
                self.saccading = false;
                self.fix_t = 0.0;
                self.fix_len = self.model.modes[self.mode.index()].fixation_s.sample(&mut self.rng);
                0.0
            } else {
                1.0 - min_jerk(self.sac_t / self.sac_len)
            }
        } else {
            0.0
        };
        // 4. Face scanning: at the end of each fixation draw the next feature.
        if !self.saccading && self.params.face_scan && matches!(self.target, Some(LookTarget::Face { .. })) {
            self.fix_t += dt;
            if self.fix_t >= self.fix_len {
                self.fix_t = 0.0;
                self.fix_len = self.model.modes[self.mode.index()].fixation_s.sample(&mut self.rng);
                let f = self.draw_feature();
                if f != self.feature {
                    self.feature = f;
                    self.retarget = true;
                }
            }
        }
        // 5. Output: goal + fading residual (+ drift), soft-clamped to the eye limits.
        let (g, r, d) = (F4::new(flat(self.goal)), F4::new(flat(self.residual)), self.drift);
        let dr = F4::new([d[0], d[1], d[0], d[1]]);
        let c = self.clamp.apply(g.add(r.mul(F4::splat(fade))).add(dr));
        let e = pairs(c.get());
        (eyes.left, eyes.right) = (e[0], e[1]);
        // The next saccade starts from where the eyes are (the clamp included, drift excluded,
        // since the drift goes on across it).
        self.out = pairs(c.sub(dr).get());
        LookOutput { eyes, head, head_velocity: head_vel }
    }
}

impl GazeSource for LookAtGaze {
    fn set_mode(&mut self, mode: GazeMode) {
        LookAtGaze::set_mode(self, mode);
    }

    /// The eyes of [`LookAtGaze::step`] (the head output is dropped).
    fn step(&mut self, dt: f32) -> EyeAngles {
        LookAtGaze::step(self, dt).eyes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaze::arkit::ArkitLookMap;

    fn close(a: f32, b: f32, tol: f32) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn directions_follow_the_conventions_and_round_trip() {
        // +Z straight ahead; toward -X (character's right) is yaw +90 deg; down (-Y) is pitch > 0.
        assert_eq!(yaw_pitch_from_dir([0.0, 0.0, 1.0]).unwrap(), [0.0, 0.0]);
        assert!(close(yaw_pitch_from_dir([-1.0, 0.0, 0.0]).unwrap()[0], std::f32::consts::FRAC_PI_2, 1e-6));
        assert!(close(yaw_pitch_from_dir([0.0, -1.0, 1.0]).unwrap()[1], std::f32::consts::FRAC_PI_4, 1e-6));
        for iy in -8..=8 {
            for ip in -8..=8 {
                let a = [iy as f32 * 10.0 / DEG, ip as f32 * 10.0 / DEG];
                let d = dir_from_yaw_pitch(a);
                assert!(close(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 1.0, 1e-5));
                let b = yaw_pitch_from_dir([3.0 * d[0], 3.0 * d[1], 3.0 * d[2]]).unwrap();
                assert!(close(a[0], b[0], 1e-5) && close(a[1], b[1], 1e-5), "{a:?} {b:?}");
                // The rotation of a turn takes +Z to its direction; unrotate undoes it.
                let r = rotate_by(a, [0.0, 0.0, 1.0]);
                assert!((0..3).all(|k| close(r[k], d[k], 1e-6)));
                let v = [0.3, -0.2, 0.9];
                let w = unrotate_by(a, rotate_by(a, v));
                assert!((0..3).all(|k| close(w[k], v[k], 1e-5)));
            }
        }
        assert!(yaw_pitch_from_dir([0.0; 3]).is_err());
        assert!(yaw_pitch_from_dir([f32::NAN, 0.0, 1.0]).is_err());
        assert_eq!(dir_from_yaw_pitch([f32::NAN, 0.0]), [0.0, 0.0, 1.0]);
    }

    #[test]
    fn fast_maths_match_libm() {
        let mut worst = 0.0f32;
        for iy in -50..=50 {
            for ix in -50..=50 {
                let (y, x) = (iy as f32 * 0.37, ix as f32 * 0.29);
                worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 1.5e-5, "atan2 error {worst}");
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
        let mut worst = 0.0f32;
        for i in -2000..=2000 {
            let x = i as f32 * 0.002;
            let (s, c) = fast_sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 2.5e-5, "sin_cos error {worst}");
        let p = LookAtParams::default();
        let (l, r) = vergence_angles(p.left_eye, p.right_eye, [0.4, -0.3, 0.7]).unwrap();
        let f = eyes_toward_fast([0.4, -0.3, 0.7], p.left_eye, p.right_eye).unwrap();
        assert!((0..2).all(|k| close(f[0][k], l[k], 2e-5) && close(f[1][k], r[k], 2e-5)));
        assert!(eyes_toward_fast(p.left_eye, p.left_eye, p.right_eye).is_none());
        let lim = crate::gaze::model::EyeLimits { left_yaw: [-0.3, 0.2], left_pitch: [-0.1, 0.1], right_yaw: [0.2, -0.3], right_pitch: [0.0, 0.0] };
        for knee in [0.0, 0.05, 1.0] {
            let c = SoftClamp4::new(&lim, knee);
            for i in -100..=100 {
                let x = i as f32 * 0.01;
                let y = c.apply(F4::splat(x)).get();
                let (sl, sr) = soft_clamp_eyes(&lim, [x, x], [x, x], knee);
                for (a, b) in y.iter().zip([sl[0], sl[1], sr[0], sr[1]]) {
                    assert!(close(*a, b, 1e-6), "knee {knee} x {x}: {a} vs {b}");
                }
            }
        }
        // The normal approximation has zero mean and unit variance.
        let mut r = SplitMix64::new(4);
        let (mut m, mut v) = (0.0f64, 0.0f64);
        for _ in 0..100_000 {
            let z = approx_normal(r.next_u64()) as f64;
            m += z;
            v += z * z;
        }
        assert!((m / 1e5).abs() < 0.02 && (v / 1e5 - 1.0).abs() < 0.02, "{} {}", m / 1e5, v / 1e5);
    }

    #[test]
    fn vergence_turns_both_eyes_inward_on_a_near_target() {
        let p = LookAtParams::default();
        let (l, r) = vergence_angles(p.left_eye, p.right_eye, [0.0, 0.06, 0.09 + 0.3]).unwrap();
        // The left eye sits at +X (character's left): looking in is toward the right, yaw > 0.
        assert!(l[0] > 0.0 && r[0] < 0.0 && close(l[0], -r[0], 1e-6), "{l:?} {r:?}");
        assert!(close(l[0], (0.032f32 / 0.3).atan(), 1e-6));
        assert!(close(l[1], 0.0, 1e-6) && close(r[1], 0.0, 1e-6));
        assert!(vergence_angles(p.left_eye, p.right_eye, p.left_eye).is_err());
        assert!(vergence_angles(p.left_eye, p.right_eye, [f32::INFINITY, 0.0, 1.0]).is_err());
    }

    #[test]
    fn soft_clamp_is_smooth_monotone_and_bounded() {
        let (lo, hi, k) = (-0.3, 0.5, 0.07);
        let mut prev = f32::NEG_INFINITY;
        let h = 1e-3;
        let mut x = -1.0f32;
        let mut prev_slope = (soft_clamp(x + h, lo, hi, k) - soft_clamp(x, lo, hi, k)) / h;
        while x < 1.0 {
            let y = soft_clamp(x, lo, hi, k);
            assert!((lo..=hi).contains(&y) && y >= prev);
            let slope = (soft_clamp(x + h, lo, hi, k) - y) / h;
            assert!((slope - prev_slope).abs() < 0.05, "slope jumps at {x}: {prev_slope} -> {slope}");
            if (lo + k..=hi - k).contains(&x) {
                assert!(close(y, x, 1e-6));
            }
            prev = y;
            prev_slope = slope;
            x += h;
        }
        assert!(close(soft_clamp(f32::NAN, lo, hi, k), 0.1, 1e-6));
        assert_eq!(soft_clamp(9.0, lo, hi, 0.0), hi);
        assert!(soft_clamp(f32::INFINITY, lo, hi, k) <= hi);
    }

    #[test]
    fn arkit_map_order_neutral_and_bad_input() {
        let m = ArkitLookMap::default();
        assert_eq!(m.weights([0.0; 2], [0.0; 2]), [0.0; 8]);
        // Both eyes toward the character's right (yaw > 0): left eye In, right eye Out.
        let w = m.weights([0.3, 0.0], [0.3, 0.0]);
        let idx = |n: &str| LOOK_NAMES.iter().position(|s| *s == n).unwrap();
        assert!(w[idx("EyeLookInLeft")] > 0.3 && w[idx("EyeLookOutRight")] > 0.3, "{w:?}");
        assert!(w[idx("EyeLookOutLeft")] < 0.1 && w[idx("EyeLookInRight")] < 0.1, "{w:?}");
        // Down is pitch > 0.
        let w = m.weights([0.0, 0.2], [0.0, 0.2]);
        assert!(w[idx("EyeLookDownLeft")] > 0.3 && w[idx("EyeLookDownRight")] > 0.3 && w[idx("EyeLookUpLeft")] == 0.0);
        for a in [[f32::NAN, 1.0], [f32::INFINITY, -9.0], [5.0, 5.0]] {
            assert!(m.weights(a, a).iter().all(|v| (0.0..=1.0).contains(v)));
        }
        let mut fit = crate::gaze::model::LookWeightFit { coef: vec![[0.1, 1.0, 0.0, 0.0, 0.0]; 8], rmse: vec![], rmse_plain: vec![], r2: vec![] };
        let m = ArkitLookMap::from_fit(&fit).unwrap();
        assert_eq!(m.coef[0][0], 0.0);
        assert_eq!(m.fitted_intercept[0], 0.1);
        fit.coef[3][2] = f32::NAN;
        assert!(ArkitLookMap::from_fit(&fit).is_err());
        fit.coef.pop();
        assert!(ArkitLookMap::from_fit(&fit).is_err());
    }

    use crate::rig::LOOK_WEIGHT_NAMES as LOOK_NAMES;

    /// Angle (degrees) between each eye's line of sight and the eye-to-target line, in the
    /// rest frame, for an output.
    fn eye_errors(p: &LookAtParams, o: &LookOutput, target: [f32; 3]) -> [f32; 2] {
        let mut err = [0.0; 2];
        for (e, (pos, ang)) in [(p.left_eye, o.eyes.left), (p.right_eye, o.eyes.right)].into_iter().enumerate() {
            let at = rotate_by(o.head, pos);
            let sight = rotate_by(o.head, dir_from_yaw_pitch(ang));
            let to = sub(target, at);
            let n = (to[0] * to[0] + to[1] * to[1] + to[2] * to[2]).sqrt();
            let c = (sight[0] * to[0] + sight[1] * to[1] + sight[2] * to[2]) / n;
            err[e] = c.clamp(-1.0, 1.0).acos() * DEG;
        }
        err
    }

    fn model() -> Arc<GazeModel> {
        crate::gaze::tests::trained()
    }

    fn point_at(p: &LookAtParams, yaw_deg: f32, pitch_deg: f32, dist: f32) -> [f32; 3] {
        let c = [0.5 * (p.left_eye[0] + p.right_eye[0]), 0.5 * (p.left_eye[1] + p.right_eye[1]), 0.5 * (p.left_eye[2] + p.right_eye[2])];
        let d = dir_from_yaw_pitch([yaw_deg / DEG, pitch_deg / DEG]);
        [c[0] + dist * d[0], c[1] + dist * d[1], c[2] + dist * d[2]]
    }

    #[test]
    fn pursues_a_moving_target_within_one_degree() {
        let m = model();
        let l = m.limits;
        println!("limits deg: left yaw {:?} pitch {:?}", l.left_yaw.map(|v| v * DEG), l.left_pitch.map(|v| v * DEG));
        for drift_scale in [0.0, 1.0] {
            let params = LookAtParams { drift_scale, face_scan: false, ..Default::default() };
            let mut g = LookAtGaze::new(m.clone(), params, 7).unwrap();
            let dt = 1.0 / 60.0;
            let (mut worst, mut sum, mut n) = (0.0f32, 0.0f32, 0);
            for i in 0..240 {
                let t = i as f32 * dt;
                // 10 deg/s in yaw, with a slow pitch sway, at 1 m.
                let target = point_at(&params, -12.0 + 10.0 * t, 4.0 * (0.8 * t).sin(), 1.0);
                g.set_target(Some(target)).unwrap();
                let o = g.step(dt);
                if t > 0.5 {
                    let e = eye_errors(&params, &o, target);
                    worst = worst.max(e[0]).max(e[1]);
                    sum += e[0] + e[1];
                    n += 2;
                }
            }
            println!("pursuit drift_scale {drift_scale}: worst eye error {worst:.3} deg, mean {:.3} deg", sum / n as f32);
            if drift_scale == 0.0 {
                assert!(worst < 1.0, "worst {worst}");
            } else {
                assert!(worst < 1.0 + 4.0 * m.drift.sd_deg, "worst {worst} drift sd {}", m.drift.sd_deg);
            }
        }
    }

    #[test]
    fn head_turns_for_a_target_beyond_the_eyes_within_its_speed_limit() {
        let m = model();
        let params = LookAtParams { drift_scale: 0.0, face_scan: false, ..Default::default() };
        let hp = params.head;
        let mut g = LookAtGaze::new(m.clone(), params, 3).unwrap();
        let target = point_at(&params, 50.0, -10.0, 2.0);
        g.set_target(Some(target)).unwrap();
        let dt = 1.0 / 60.0;
        let (mut prev, mut top_speed) = ([0.0f32; 2], 0.0f32);
        let (mut eyes_at_limit_t, mut head_half_t) = (None, None);
        let mut last = LookOutput::default();
        for i in 0..180 {
            let o = g.step(dt);
            let v = (((o.head[0] - prev[0]).powi(2) + (o.head[1] - prev[1]).powi(2)).sqrt()) / dt;
            top_speed = top_speed.max(v);
            assert!(v <= hp.max_speed * 1.0001, "head speed {} deg/s", v * DEG);
            assert!(o.head[0].abs() <= hp.yaw_limit && o.head[1].abs() <= hp.pitch_limit);
            prev = o.head;
            let t = (i + 1) as f32 * dt;
            if eyes_at_limit_t.is_none() && o.eyes.left[0] > m.limits.left_yaw[1] - 2.0 / DEG {
                eyes_at_limit_t = Some(t);
            }
            if head_half_t.is_none() && o.head[0] > 0.5 * g.head_goal[0] {
                head_half_t = Some(t);
            }
            last = o;
        }
        let e = eye_errors(&params, &last, target);
        let goal = g.head_goal;
        println!(
            "beyond limits: head {:?} deg (goal {:?}), eyes L {:?} deg, error {e:?} deg, top head speed {:.1} deg/s, eyes near limit at {eyes_at_limit_t:?} s, head half way at {head_half_t:?} s",
            last.head.map(|v| v * DEG), goal.map(|v| v * DEG), last.eyes.left.map(|v| v * DEG), top_speed * DEG
        );
        assert!(e[0] < 1.0 && e[1] < 1.0);
        // Eyes lead: near their limit before the head is half way.
        assert!(eyes_at_limit_t.unwrap() < head_half_t.unwrap());
        // Back within the limits, off the soft clamp's knee.
        let l = m.limits;
        for (a, lim) in [(last.eyes.left[0], l.left_yaw), (last.eyes.right[0], l.right_yaw), (last.eyes.left[1], l.left_pitch)] {
            assert!(a > lim[0] + 0.5 * params.knee && a < lim[1] - 0.5 * params.knee, "{} in {:?}", a * DEG, lim.map(|v| v * DEG));
        }
        // Unreachable target: head at its limit, eyes at theirs, all finite.
        g.set_target(Some(point_at(&params, 150.0, 80.0, 1.0))).unwrap();
        for _ in 0..200 {
            let o = g.step(dt);
            assert!(o.eyes.left.iter().chain(&o.eyes.right).chain(&o.head).all(|v| v.is_finite()));
        }
        assert!(close(g.head()[0], hp.yaw_limit, 1e-4) || close(g.head()[0], -hp.yaw_limit, 1e-4));
    }

    #[test]
    fn vor_holds_the_target_when_the_caller_turns_the_head() {
        let m = model();
        let params = LookAtParams { drift_scale: 0.0, face_scan: false, ..Default::default() };
        let mut g = LookAtGaze::new(m, params, 5).unwrap();
        let target = point_at(&params, 0.0, 2.0, 1.5);
        g.set_target(Some(target)).unwrap();
        let dt = 1.0 / 60.0;
        for i in 0..120 {
            let h = [0.1 * (i as f32 * dt * 3.0).sin(), 0.05 * (i as f32 * dt * 2.0).sin()];
            let mut o = g.step_with_head(dt, h);
            o.head = h;
            if i > 30 {
                let e = eye_errors(&params, &o, target);
                assert!(e[0] < 0.5 && e[1] < 0.5, "{e:?}");
            }
        }
    }

    #[test]
    fn face_scan_visits_eyes_and_mouth_in_proportion() {
        let m = model();
        let params = LookAtParams { drift_scale: 0.0, ..Default::default() };
        let mut g = LookAtGaze::new(m, params, 11).unwrap();
        g.set_mode(GazeMode::Listening);
        g.set_target_face([0.0, 0.06, 1.2], 0.063).unwrap();
        let mut counts = [0usize; 3];
        let mut frames = [0usize; 3];
        let (mut amps, mut onsets) = (0.0f32, 0usize);
        for i in 0..60 * 600 {
            let o = g.step(1.0 / 60.0);
            frames[g.feature] += 1;
            if i > 60 && o.eyes.saccade_onset_deg > 0.0 {
                counts[g.feature] += 1;
                amps += o.eyes.saccade_onset_deg;
                onsets += 1;
            }
        }
        let time_share = frames.map(|c| c as f32 / (60 * 600) as f32);
        println!("face scan: time shares {time_share:?} (drawn 0.35 / 0.35 / 0.3)");
        for (t, p) in time_share.iter().zip([0.35, 0.35, 0.3]) {
            assert!((t - p).abs() < 0.08, "{time_share:?}");
        }
        let total = counts.iter().sum::<usize>() as f32;
        let share = counts.map(|c| c as f32 / total);
        println!("face scan: {onsets} shifts in 600 s, mean amplitude {:.2} deg, landing shares {share:?}", amps / onsets as f32);
        // Landings exclude refixations of the same feature, so shares differ from the drawn
        // proportions; check each feature gets a fair share and amplitudes are a few degrees.
        assert!(share.iter().all(|s| *s > 0.2), "{share:?}");
        assert!((1.0..6.0).contains(&(amps / onsets as f32)));
    }

    #[test]
    fn deterministic_and_robust_to_bad_input() {
        let m = model();
        let run = |seed: u64| {
            let mut g = LookAtGaze::new(m.clone(), LookAtParams::default(), seed).unwrap();
            let mut v = Vec::new();
            for i in 0..600 {
                match i {
                    100 => g.set_target(Some([0.3, 0.0, 1.0])).unwrap(),
                    300 => g.set_target_face([-0.2, 0.1, 0.8], 0.06).unwrap(),
                    500 => g.set_target(None).unwrap(),
                    _ => {}
                }
                v.push(g.step(1.0 / 30.0));
            }
            v
        };
        assert_eq!(run(1), run(1));
        assert_ne!(run(1), run(2));
        let mut g = LookAtGaze::new(m.clone(), LookAtParams::default(), 1).unwrap();
        assert!(g.set_target(Some([f32::NAN, 0.0, 1.0])).is_err());
        assert!(g.set_target_face([0.0, 0.0, 1.0], f32::INFINITY).is_err());
        assert!(g.target().is_none());
        // A target on an eye, at the head origin, and bad steps: finite output.
        for t in [LookAtParams::default().left_eye, [0.0; 3]] {
            g.set_target(Some(t)).unwrap();
            for dt in [f32::NAN, -1.0, 1e9, 0.0, 1.0 / 60.0] {
                let o = g.step_with_head(dt, [f32::NAN, 0.0]);
                assert!(o.eyes.left.iter().chain(&o.eyes.right).chain(&o.head).all(|v| v.is_finite()));
            }
        }
        let bad = LookAtParams { knee: f32::NAN, ..Default::default() };
        assert!(LookAtGaze::new(m.clone(), bad, 1).is_err());
        let bad = LookAtParams { head: HeadParams { max_speed: 0.0, ..Default::default() }, ..Default::default() };
        assert!(LookAtGaze::new(m, bad, 1).is_err());
    }

    #[test]
    fn idle_without_target_wanders_and_the_head_returns() {
        let m = model();
        let mut g = LookAtGaze::new(m.clone(), LookAtParams::default(), 2).unwrap();
        g.set_target(Some(point_at(g.params(), 40.0, 0.0, 1.0))).unwrap();
        for _ in 0..120 {
            g.step(1.0 / 60.0);
        }
        assert!(g.head()[0] > 10.0 / DEG);
        g.set_target(None).unwrap();
        let mut sacc = 0;
        for _ in 0..600 {
            let o = g.step(1.0 / 60.0);
            sacc += (o.eyes.saccade_onset_deg > 0.0) as usize;
        }
        assert!(g.head()[0].abs() < 0.2 / DEG, "{}", g.head()[0] * DEG);
        assert!(sacc > 5, "{sacc}");
    }
}
