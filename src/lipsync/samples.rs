//! What a sample the analysis takes may be: the one rule every reader (WAV, the compressed
//! decoders, streams) applies to raw samples. May import nothing of the crate.

/// Largest magnitude a sample keeps (full scale is 1.0); larger ones are clipped.
pub const SAMPLE_LIMIT: f32 = 64.0;

/// A sample the analysis can take: NaN and infinities become 0.0 (counted in `non_finite`),
/// magnitudes beyond [`SAMPLE_LIMIT`] are clipped.
pub fn clean_sample(v: f32, non_finite: &mut u64) -> f32 {
    if v.is_finite() {
        v.clamp(-SAMPLE_LIMIT, SAMPLE_LIMIT)
    } else {
        *non_finite += 1;
        0.0
    }
}
