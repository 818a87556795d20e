//! The eight ARKit look targets and the gains that turn eye angles into them, learned from
//! capture by the gaze module ([`ArkitLookMap`](crate::gaze::ArkitLookMap)) and kept here, with
//! the rig that drives the targets, so the rig needs nothing of the gaze code.

/// Order of the eight ARKit look weights in [`EyeTrack::look_weights`](crate::gaze::EyeTrack::look_weights) and
/// [`LookWeightFit`](crate::gaze::LookWeightFit): per eye Down, In, Out, Up; left eye first.
pub const LOOK_WEIGHT_NAMES: [&str; 8] = [
    "EyeLookDownLeft",
    "EyeLookInLeft",
    "EyeLookOutLeft",
    "EyeLookUpLeft",
    "EyeLookDownRight",
    "EyeLookInRight",
    "EyeLookOutRight",
    "EyeLookUpRight",
];

/// Coefficients of the map learned from the four shared takes (`S07-001`, `S88-001`,
/// `alex_rom_3`, `apfel`) by [`ArkitLookMap::learned_from`](crate::gaze::ArkitLookMap::learned_from), positive intercepts dropped; pasted
/// from the output of the data test `arkit_default_matches_what_the_data_teaches` (which fails
/// if they drift by more than 1e-3). Rows in [`LOOK_WEIGHT_NAMES`] order, columns
/// `[c0, yaw⁺, yaw⁻, pitch⁺, pitch⁻]`.
pub const LEARNED_COEF: [[f32; 5]; 8] = [
    [-0.000131, -0.001290, -0.000267, 1.635346, 0.001296], // EyeLookDownLeft
    [0.000000, 1.731375, -0.262842, 0.084366, 0.003835], // EyeLookInLeft
    [-0.047055, 0.136640, 1.428022, 0.094343, 0.017000], // EyeLookOutLeft
    [0.000000, -0.115809, -0.049992, -0.025318, 2.25901], // EyeLookUpLeft
    [-0.000164, -0.000304, -0.000889, 1.636696, 0.001627], // EyeLookDownRight
    [0.000000, -0.276940, 1.764025, -0.098838, 0.053928], // EyeLookInRight
    [-0.045754, 1.437509, 0.159232, -0.087151, 0.071003], // EyeLookOutRight
    [0.000000, -0.081692, -0.087590, -0.017335, 2.25271], // EyeLookUpRight
];

/// The intercepts the fit gave before positive ones were dropped (same source as
/// [`LEARNED_COEF`]).
pub const LEARNED_FITTED_INTERCEPT: [f32; 8] =
    [-0.000131, 0.063609, -0.047055, 0.007443, -0.000164, 0.066234, -0.045754, 0.008466];
