//! Per-user sketch profiles in the studio: the built-in default profile plus every profile the
//! users registered, stored as `<data dir>/profiles/<name>.sketch.ron` (saved atomically by
//! [`SketchProfile::save`]); the active one and the recognition mode (paper or best) decide how
//! strokes are read.

use std::path::{Path, PathBuf};

use crate::io::RonDocument;
use crate::sketch::{ProfileError, RecognitionMode, SketchProfile, SketchRecognizer};

use super::history::ProfileState;

/// Name of the built-in profile (never a file).
pub const DEFAULT_PROFILE: &str = "default";
/// File name ending of a profile.
pub const PROFILE_EXTENSION: &str = ".sketch.ron";

/// The profiles on disk and the one in use.
#[derive(Clone, Debug)]
pub struct Profiles {
    dir: PathBuf,
    active: SketchProfile,
    active_name: String,
    mode: RecognitionMode,
    recognizer: SketchRecognizer,
    available: Vec<String>,
}

/// Whether `name` can be a profile's file name (letters, digits, `-`, `_`, spaces).
pub fn valid_profile_name(name: &str) -> bool {
    let name = name.trim();
    !name.is_empty()
        && name.len() <= 64
        && name != DEFAULT_PROFILE
        && name.chars().all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
}

impl Profiles {
    /// The profiles in `dir` (created when first saved), with the built-in default active in
    /// `mode`.
    pub fn new(dir: PathBuf, mode: RecognitionMode) -> Profiles {
        let active = SketchProfile::default_profile();
        let recognizer = SketchRecognizer::new(&active, mode).expect("the default profile's strokes are valid");
        let mut profiles =
            Profiles { dir, active, active_name: DEFAULT_PROFILE.to_string(), mode, recognizer, available: Vec::new() };
        profiles.rescan();
        profiles
    }

    /// The folder of the profile files.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where the profile `name` is stored.
    pub fn path_of(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{}{PROFILE_EXTENSION}", name.trim()))
    }

    /// Lists the profile files again.
    pub fn rescan(&mut self) {
        let mut names: Vec<String> = std::fs::read_dir(&self.dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|e| e.file_name().to_str().and_then(|n| n.strip_suffix(PROFILE_EXTENSION)).map(str::to_string))
            .collect();
        names.sort();
        self.available = names;
    }

    /// The built-in profile, then every profile on disk.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        std::iter::once(DEFAULT_PROFILE).chain(self.available.iter().map(String::as_str))
    }

    /// The profile in use.
    pub fn active(&self) -> &SketchProfile {
        &self.active
    }

    /// Its name.
    pub fn active_name(&self) -> &str {
        &self.active_name
    }

    /// The recognition mode.
    pub fn mode(&self) -> RecognitionMode {
        self.mode
    }

    /// The recognizer of the active profile in the current mode.
    pub fn recognizer(&self) -> &SketchRecognizer {
        &self.recognizer
    }

    /// Switches to the profile `name` (the built-in one or a file). A profile that cannot be
    /// read leaves the active one in use and returns the error.
    pub fn switch(&mut self, name: &str) -> Result<(), ProfileError> {
        let profile = if name == DEFAULT_PROFILE { SketchProfile::default_profile() } else { SketchProfile::load(self.path_of(name))? };
        self.use_profile(name, profile)
    }

    /// Makes `profile` the active one under `name` (not saved).
    pub fn use_profile(&mut self, name: &str, profile: SketchProfile) -> Result<(), ProfileError> {
        self.recognizer = SketchRecognizer::new(&profile, self.mode)?;
        self.active = profile;
        self.active_name = name.to_string();
        Ok(())
    }

    /// Sets the recognition mode.
    pub fn set_mode(&mut self, mode: RecognitionMode) -> Result<(), ProfileError> {
        self.recognizer = SketchRecognizer::new(&self.active, mode)?;
        self.mode = mode;
        Ok(())
    }

    /// Saves `profile` as `name` (atomically), lists it and makes it active.
    pub fn save_as_active(&mut self, name: &str, profile: SketchProfile) -> Result<PathBuf, ProfileError> {
        let path = self.path_of(name);
        std::fs::create_dir_all(&self.dir).map_err(|source| ProfileError::Io { path: self.dir.clone(), source })?;
        profile.save(&path)?;
        self.use_profile(name.trim(), profile)?;
        self.rescan();
        Ok(path)
    }

    /// The profile file `file` and the active profile as they are now (for undo).
    pub fn state_of(&self, file: &str) -> ProfileState {
        let contents = if file == self.active_name && file != DEFAULT_PROFILE {
            Some(self.active.clone())
        } else {
            SketchProfile::load(self.path_of(file)).ok()
        };
        ProfileState { active: self.active_name.clone(), file: file.to_string(), contents }
    }

    /// Puts `state` back: the file gets its contents (atomically; removed when it had none) and
    /// its active profile is used again. Returns the state it replaced.
    pub fn restore(&mut self, state: ProfileState) -> Result<ProfileState, ProfileError> {
        let replaced = self.state_of(&state.file);
        let path = self.path_of(&state.file);
        match &state.contents {
            Some(profile) => {
                std::fs::create_dir_all(&self.dir).map_err(|source| ProfileError::Io { path: self.dir.clone(), source })?;
                profile.save(&path)?;
            }
            None => match std::fs::remove_file(&path) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(source) => return Err(ProfileError::Io { path, source }),
            },
        }
        self.rescan();
        self.switch(&state.active)?;
        Ok(replaced)
    }

    /// A name for a new profile that no file has yet: `base`, else `base 2`, `base 3`, ...
    pub fn unused_name(&self, base: &str) -> String {
        let taken = |n: &str| self.available.iter().any(|a| a == n);
        if !taken(base) {
            return base.to_string();
        }
        (2..).map(|i| format!("{base} {i}")).find(|n| !taken(n)).expect("an unused name")
    }
}
