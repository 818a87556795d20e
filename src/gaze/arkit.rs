//! Eye angles → the eight ARKit look blendshape weights, for rigs driven by ARKit-style
//! `EyeLook*` morph targets instead of (or as well as) eye bones.
//!
//! [`ArkitLookMap`] holds the rectified linear coefficients of [`LookWeightFit`]: per weight,
//! `w = c0 + c1·yaw⁺ + c2·yaw⁻ + c3·pitch⁺ + c4·pitch⁻` on that eye's `(yaw, pitch)` in radians
//! (capture signs: yaw > 0 toward the subject's right, pitch > 0 looks down), clamped to 0..1.
//!
//! Output order is fixed and equal to [`LOOK_WEIGHT_NAMES`]: `EyeLookDownLeft`,
//! `EyeLookInLeft`, `EyeLookOutLeft`, `EyeLookUpLeft`, `EyeLookDownRight`, `EyeLookInRight`,
//! `EyeLookOutRight`, `EyeLookUpRight`.
//!
//! **Intercepts.** Fitted on the four shared takes, the intercepts `c0` are not zero:
//! `EyeLookIn*` +0.064 / +0.066, `EyeLookUp*` +0.007 / +0.008, `EyeLookOut*` −0.047 / −0.046,
//! `EyeLookDown*` −0.0001. The positive ones mean the tracker reports some look weight while it
//! reads the angles as straight ahead: a weight-versus-angle bias of the capture (it also reads
//! a mean vergence of about +3.6°, i.e. slightly divergent, on neutral gaze), not something a
//! rig's neutral pose should show.
//! The map therefore **drops positive intercepts** (neutral gaze `(0, 0)` gives weight 0
//! exactly) and keeps negative ones, which are a real dead zone (the weight only starts after
//! the eye has turned a little) and already give 0 at neutral. The fitted values are kept in
//! [`ArkitLookMap::fitted_intercept`] for reference. See `ArkitLookMap::default` for the
//! learned numbers.

use serde::{Deserialize, Serialize};

use super::model::{LookWeightFit, fit_look_weights};
use super::{EyeTrack, GazeError};
use crate::rig::{LEARNED_COEF, LEARNED_FITTED_INTERCEPT, LOOK_WEIGHT_NAMES};

/// Number of look weights.
pub const LOOK_WEIGHTS: usize = 8;

/// Eye angles → ARKit look weights (see the module docs for the formula, order and intercepts).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArkitLookMap {
    /// Per weight `[c0, yaw⁺, yaw⁻, pitch⁺, pitch⁻]` in [`LOOK_WEIGHT_NAMES`] order; `c0` is the
    /// intercept actually used (never positive for a map built by [`ArkitLookMap::from_fit`]).
    pub coef: [[f32; 5]; LOOK_WEIGHTS],
    /// The fitted intercepts before positive ones were dropped (reference only; unused).
    pub fitted_intercept: [f32; LOOK_WEIGHTS],
}

impl Default for ArkitLookMap {
    /// The map learned from the four shared takes ([`LEARNED_COEF`]).
    fn default() -> Self {
        ArkitLookMap { coef: LEARNED_COEF, fitted_intercept: LEARNED_FITTED_INTERCEPT }
    }
}

impl ArkitLookMap {
    /// Builds the map from a [`LookWeightFit`], dropping positive intercepts (module docs).
    /// Errors when the fit does not have eight finite coefficient rows.
    pub fn from_fit(fit: &LookWeightFit) -> Result<ArkitLookMap, GazeError> {
        if fit.coef.len() != LOOK_WEIGHTS {
            return Err(GazeError::LengthMismatch { field: "coef", expected: LOOK_WEIGHTS, found: fit.coef.len() });
        }
        let mut coef = [[0.0f32; 5]; LOOK_WEIGHTS];
        let mut fitted_intercept = [0.0f32; LOOK_WEIGHTS];
        for (k, row) in fit.coef.iter().enumerate() {
            if !row.iter().all(|v| v.is_finite()) {
                return Err(GazeError::NonFinite { field: "coef", index: k });
            }
            coef[k] = *row;
            fitted_intercept[k] = row[0];
            coef[k][0] = row[0].min(0.0);
        }
        Ok(ArkitLookMap { coef, fitted_intercept })
    }

    /// Learns the map from the valid frames of the takes that carry look weights
    /// (`fit_look_weights` then [`ArkitLookMap::from_fit`]); errors when none do.
    pub fn learned_from(tracks: &[EyeTrack]) -> Result<ArkitLookMap, GazeError> {
        let fit = fit_look_weights(tracks)
            .ok_or(GazeError::TooFewEvents { what: "look-weight frame", found: 0, needed: 10 })?;
        ArkitLookMap::from_fit(&fit)
    }

    /// The eight weights, each clamped to 0..1, for per-eye `[yaw, pitch]` in radians, in
    /// [`LOOK_WEIGHT_NAMES`] order. Non-finite angles count as 0 (neutral). Allocation-free.
    #[inline]
    pub fn weights(&self, left: [f32; 2], right: [f32; 2]) -> [f32; 8] {
        let mut out = [0.0f32; 8];
        for (e, a) in [left, right].into_iter().enumerate() {
            let fin = |v: f32| if v.is_finite() { v } else { 0.0 };
            let (y, p) = (fin(a[0]), fin(a[1]));
            let f = [1.0, y.max(0.0), (-y).max(0.0), p.max(0.0), (-p).max(0.0)];
            for k in 0..4 {
                let c = &self.coef[4 * e + k];
                let w = c[0] * f[0] + c[1] * f[1] + c[2] * f[2] + c[3] * f[3] + c[4] * f[4];
                // A non-finite coefficient (hand-edited asset) gives 0, never NaN.
                out[4 * e + k] = if w.is_finite() { w.clamp(0.0, 1.0) } else { 0.0 };
            }
        }
        out
    }

    /// Largest absolute difference between two maps' coefficients (used and fitted intercepts).
    pub fn max_abs_diff(&self, other: &ArkitLookMap) -> f32 {
        let mut d = 0.0f32;
        for k in 0..LOOK_WEIGHTS {
            for j in 0..5 {
                d = d.max((self.coef[k][j] - other.coef[k][j]).abs());
            }
            d = d.max((self.fitted_intercept[k] - other.fitted_intercept[k]).abs());
        }
        d
    }

    /// Rust source of [`LEARNED_COEF`] and [`LEARNED_FITTED_INTERCEPT`] for this map, to paste
    /// into this file after relearning.
    pub fn to_rust_source(&self) -> String {
        let mut s = String::from("pub const LEARNED_COEF: [[f32; 5]; 8] = [\n");
        // Six decimals, printed as the shortest literal of that f32 (no excess precision).
        let lit = |v: f32| format!("{:?}", (v * 1e6).round() / 1e6);
        for (k, row) in self.coef.iter().enumerate() {
            let cells: Vec<String> = row.iter().map(|&v| lit(v)).collect();
            s += &format!("    [{}], // {}\n", cells.join(", "), LOOK_WEIGHT_NAMES[k]);
        }
        s += "];\npub const LEARNED_FITTED_INTERCEPT: [f32; 8] = [";
        s += &self.fitted_intercept.iter().map(|&v| lit(v)).collect::<Vec<_>>().join(", ");
        s += "];\n";
        s
    }
}
