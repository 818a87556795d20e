//! Speaker calibration (as in uLipSync): a few labelled seconds of one speaker's voice adapt the
//! model to them. The calibration replaces the normaliser's prior cepstral mean with the
//! speaker's own (so the first seconds of every recording start adapted) and learns one bias per
//! phone group and one for the jaw, correcting the model's systematic confusions for that voice.
//! It is a small RON file ([`RonDocument`]), and a Bevy asset: files named
//! `*.calibration.ron` load through [`SpeakerCalibrationLoader`] (registered by `LipSyncPlugin`).

use std::path::Path;

#[cfg(feature = "bevy")]
use bevy::asset::Asset;
#[cfg(feature = "bevy")]
use bevy::reflect::TypePath;
use serde::{Deserialize, Serialize};

use crate::io::RonDocument;

use super::features::extract;
use super::language::{Language, LanguageError};
use super::model::{INPUT_DIM, ModelParams, assemble_input, statics_of};
use super::phones::{PhoneGroup, PhoneInterval, labels_of};

/// One speaker's adaptation of a [`ModelParams`]; a Bevy asset (`*.calibration.ron`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Asset, TypePath))]
pub struct SpeakerCalibration {
    /// Who or what was recorded (free text).
    pub name: String,
    /// The speaker's mean cepstrum `c1..c12` over speech frames.
    pub cepstral_mean: [f32; 12],
    /// The speaker's cepstral variance `c1..c12` over speech frames.
    pub cepstral_var: [f32; 12],
    /// Added to each phone group's logit, indexed by [`PhoneGroup::index`].
    pub group_bias: [f32; PhoneGroup::COUNT],
    /// Added to the jaw logit.
    pub jaw_bias: f32,
    /// Labelled frames the calibration was fitted on.
    pub frames: usize,
    /// The language of the labelled speech, a BCP-47 tag ([`SpeakerCalibration::with_language`];
    /// `None`: not recorded, as in files written before it). It documents the calibration and is
    /// checked on load; a calibration fitted in one language adapts the model to the voice for
    /// lines in any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub language: Option<String>,
}

/// Calibration failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// Too little labelled speech.
    #[error("calibration needs at least {needed} labelled speech frames (10 ms each), got {got}; record a few more seconds")]
    TooShort {
        /// Frames required.
        needed: usize,
        /// Frames supplied.
        got: usize,
    },
    /// The RON text does not describe a calibration.
    #[error("calibration RON is malformed: {0}")]
    Ron(#[from] ron::error::SpannedError),
    /// Serialising failed.
    #[error("calibration could not be written as RON: {0}")]
    RonWrite(#[from] ron::Error),
    /// Reading or writing the file failed.
    #[error("calibration file {path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Its `language` is not a supported BCP-47 tag.
    #[error("calibration's language: {0}")]
    Language(#[from] LanguageError),
}

/// Minimum labelled speech frames for a calibration (two seconds).
pub const MIN_FRAMES: usize = 200;

impl SpeakerCalibration {
    /// No adaptation: `model`'s own prior.
    pub fn neutral(model: &ModelParams) -> SpeakerCalibration {
        SpeakerCalibration {
            name: String::new(),
            cepstral_mean: model.cepstral_mean,
            cepstral_var: model.cepstral_var,
            group_bias: [0.0; PhoneGroup::COUNT],
            jaw_bias: 0.0,
            frames: 0,
            language: None,
        }
    }

    /// Records the language of the labelled speech (checked: an unsupported tag is an error
    /// naming the supported ones).
    pub fn with_language(mut self, tag: &str) -> Result<SpeakerCalibration, LanguageError> {
        Language::from_tag(tag)?;
        self.language = Some(tag.trim().to_string());
        Ok(self)
    }

    /// Fits a calibration from 16 kHz mono `samples` and their phone alignment.
    pub fn fit(
        model: &ModelParams,
        name: &str,
        samples: &[f32],
        phones: &[PhoneInterval],
    ) -> Result<SpeakerCalibration, CalibrationError> {
        let raw = extract(samples);
        let (groups, jaw) = labels_of(phones, raw.len());
        let speech = groups.iter().filter(|&&g| g != PhoneGroup::Silence.index() as u8).count();
        if speech < MIN_FRAMES {
            return Err(CalibrationError::TooShort { needed: MIN_FRAMES, got: speech });
        }
        // the speaker's cepstral mean over labelled speech frames
        let mut mean = [0.0f64; 12];
        let mut square = [0.0f64; 12];
        for (f, &g) in raw.iter().zip(&groups) {
            if g != PhoneGroup::Silence.index() as u8 {
                for k in 0..12 {
                    mean[k] += f.mfcc[k + 1] as f64;
                    square[k] += (f.mfcc[k + 1] as f64).powi(2);
                }
            }
        }
        let n = speech as f64;
        let cepstral_mean = mean.map(|m| (m / n) as f32);
        let mut cepstral_var = [0.0f32; 12];
        for k in 0..12 {
            cepstral_var[k] = (square[k] / n - (mean[k] / n).powi(2)).max(1e-4) as f32;
        }
        let statics = statics_of(samples, cepstral_mean, cepstral_var);
        let mut adapted = model.clone();
        adapted.cepstral_mean = cepstral_mean;
        adapted.cepstral_var = cepstral_var;
        // log-probabilities of every frame under the adapted normaliser
        let mut input = vec![0.0; INPUT_DIM];
        let mut hidden = vec![0.0; model.hidden()];
        let mut log_probs = Vec::with_capacity(statics.len());
        let mut jaw_logits = Vec::with_capacity(statics.len());
        for i in 0..statics.len() {
            assemble_input(i, statics.len() - 1, |j| &statics[j], &mut input);
            let mut p = [0.0; PhoneGroup::COUNT];
            let j = adapted.classify(&mut input, &mut hidden, &mut p);
            log_probs.push(p.map(|v| v.max(1e-9).ln()));
            jaw_logits.push((j.clamp(1e-6, 1.0 - 1e-6) / (1.0 - j.clamp(1e-6, 1.0 - 1e-6))).ln());
        }
        // gradient descent on the biases (cross-entropy plus a pull towards zero)
        let mut bias = [0.0f32; PhoneGroup::COUNT];
        let mut jaw_bias = 0.0f32;
        let n = statics.len() as f32;
        for _ in 0..200 {
            let mut grad = [0.0f32; PhoneGroup::COUNT];
            let mut jaw_grad = 0.0f32;
            for i in 0..statics.len() {
                let mut logits = [0.0f32; PhoneGroup::COUNT];
                for g in 0..PhoneGroup::COUNT {
                    logits[g] = log_probs[i][g] + bias[g];
                }
                let mut p = [0.0f32; PhoneGroup::COUNT];
                super::model::softmax_into(&logits, &mut p);
                for g in 0..PhoneGroup::COUNT {
                    grad[g] += p[g] - (g == groups[i] as usize) as u8 as f32;
                }
                jaw_grad += super::model::sigmoid(jaw_logits[i] + jaw_bias) - jaw[i];
            }
            for g in 0..PhoneGroup::COUNT {
                bias[g] -= 0.5 * (grad[g] / n + 0.01 * bias[g]);
            }
            jaw_bias -= 0.5 * (jaw_grad / n + 0.01 * jaw_bias);
        }
        Ok(SpeakerCalibration { name: name.to_string(), cepstral_mean, cepstral_var, group_bias: bias, jaw_bias, frames: statics.len(), language: None })
    }

    /// The model adapted by this calibration.
    pub fn apply(&self, model: &ModelParams) -> ModelParams {
        let mut adapted = model.clone();
        adapted.cepstral_mean = self.cepstral_mean;
        adapted.cepstral_var = self.cepstral_var;
        for g in 0..PhoneGroup::COUNT {
            adapted.b2[g] += self.group_bias[g];
        }
        adapted.b2[PhoneGroup::COUNT] += self.jaw_bias;
        adapted
    }

}

/// Calibrations are RON documents (`*.calibration.ron`; see [`RonDocument`]).
impl RonDocument for SpeakerCalibration {
    type Error = CalibrationError;
    const EXTENSION: &'static str = "calibration.ron";

    /// Parses RON text (and checks its language tag, when it has one).
    fn from_ron(text: &str, _path: &Path) -> Result<SpeakerCalibration, CalibrationError> {
        let calibration: SpeakerCalibration = ron::from_str(text)?;
        if let Some(tag) = &calibration.language {
            Language::from_tag(tag)?;
        }
        Ok(calibration)
    }

    /// RON text of this calibration.
    fn to_ron(&self) -> Result<String, CalibrationError> {
        Ok(ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())?)
    }

    fn io_error(path: &Path, source: std::io::Error) -> CalibrationError {
        CalibrationError::Io { path: path.to_path_buf(), source }
    }
}

/// Loads `*.calibration.ron` files as [`SpeakerCalibration`] assets (registered by `LipSyncPlugin`).
#[cfg(feature = "bevy")]
pub type SpeakerCalibrationLoader = crate::io::RonDocumentLoader<SpeakerCalibration>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::model::test_signals;

    fn labelled_vowel() -> (Vec<f32>, Vec<PhoneInterval>) {
        let signal = test_signals::vowel(3.0, 0.5, test_signals::AA);
        let p = |start: f64, end: f64, phone: &str| PhoneInterval { start, end, phone: phone.into() };
        (signal, vec![p(0.0, 0.5, "sil"), p(0.5, 3.5, "AA"), p(3.5, 4.0, "sil")])
    }

    #[test]
    fn calibration_learns_the_labelled_sound_and_round_trips_as_ron() {
        let model = ModelParams::builtin();
        let (signal, phones) = labelled_vowel();
        let calibration = SpeakerCalibration::fit(&model, "test voice", &signal, &phones).unwrap();
        assert!(calibration.group_bias.iter().all(|b| b.is_finite()));
        // the labelled group becomes more likely than before
        let before = crate::lipsync::LipSyncTrack::from_samples(&model, &signal);
        let after = crate::lipsync::LipSyncTrack::from_samples(&calibration.apply(&model), &signal);
        let open = PhoneGroup::Open.index();
        let mean = |t: &crate::lipsync::LipSyncTrack| t.frames[100..300].iter().map(|f| f.groups[open]).sum::<f32>() / 200.0;
        assert!(mean(&after) >= mean(&before), "{} -> {}", mean(&before), mean(&after));
        let text = calibration.to_ron().unwrap();
        assert_eq!(SpeakerCalibration::from_ron(&text, std::path::Path::new("-")).unwrap(), calibration);
        assert!(matches!(SpeakerCalibration::from_ron("(name: 3)", std::path::Path::new("-")), Err(CalibrationError::Ron(_))));
        // the language of the labelled speech round-trips and is checked; files without it load
        assert!(!text.contains("language"), "no language, no field: {text}");
        let french = calibration.clone().with_language("fr-CA").unwrap();
        let text = french.to_ron().unwrap();
        assert_eq!(SpeakerCalibration::from_ron(&text, std::path::Path::new("-")).unwrap().language.as_deref(), Some("fr-CA"));
        assert!(calibration.clone().with_language("nl").is_err());
        let dutch = text.replace("fr-CA", "nl");
        assert!(matches!(SpeakerCalibration::from_ron(&dutch, std::path::Path::new("-")), Err(CalibrationError::Language(_))));
    }

    #[test]
    fn too_little_speech_is_a_typed_error() {
        let model = ModelParams::builtin();
        let (signal, phones) = labelled_vowel();
        let err = SpeakerCalibration::fit(&model, "short", &signal[..16000], &phones[..1]).unwrap_err();
        assert!(matches!(err, CalibrationError::TooShort { .. }), "{err}");
    }

    #[test]
    fn the_neutral_calibration_changes_nothing() {
        let model = ModelParams::builtin();
        assert_eq!(SpeakerCalibration::neutral(&model).apply(&model), model);
    }
}
