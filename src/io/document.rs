//! [`RonDocument`]: the one shape of the crate's RON files (rig files, speaker calibrations,
//! transition libraries, sketch profiles, cutscenes): parse and check text, write text, load a
//! file, save it atomically, each with the document's own typed error; and
//! [`RonDocumentLoader`], the one Bevy asset loader for the documents that are assets.

use std::path::Path;

/// A document kept as a RON file. Implementors give the text form and the error for an I/O
/// failure; loading and atomic saving are the same for all.
///
/// ```
/// use bevy_sketch_face::io::RonDocument;
/// use bevy_sketch_face::rig::FaceRigFile;
/// # let dir = std::env::temp_dir().join(format!("ron_document_doc_{}", std::process::id()));
/// # std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("hero.facerig.ron");
/// let rig = FaceRigFile { version: bevy_sketch_face::rig::RIG_FILE_VERSION, ..FaceRigFile::default() };
/// rig.save(&path).unwrap();
/// assert_eq!(FaceRigFile::load(&path).unwrap(), rig);
/// assert!(FaceRigFile::from_ron("(version: 99)", &path).is_err());
/// ```
pub trait RonDocument: Sized {
    /// What is wrong with a file, and what to do about it.
    type Error: std::error::Error + Send + Sync + 'static;
    /// The file name ending the asset loader claims, e.g.
    /// `"facerig.ron"`.
    const EXTENSION: &'static str;

    /// Parses and checks RON text (version, values); `path` names the file in errors.
    fn from_ron(text: &str, path: &Path) -> Result<Self, Self::Error>;

    /// The RON text [`RonDocument::save`] writes.
    fn to_ron(&self) -> Result<String, Self::Error>;

    /// The document's error for an I/O failure on `path`.
    fn io_error(path: &Path, source: std::io::Error) -> Self::Error;

    /// Reads and checks a file (text that is not UTF-8 is an `InvalidData` I/O error).
    fn load(path: impl AsRef<Path>) -> Result<Self, Self::Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Self::io_error(path, source))?;
        Self::from_ron(&text, path)
    }

    /// Saves atomically: a temporary file beside `path` (whose folder is created) is written,
    /// flushed and renamed over it, so a crash never leaves a torn file.
    fn save(&self, path: impl AsRef<Path>) -> Result<(), Self::Error> {
        let path = path.as_ref();
        let text = self.to_ron()?;
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|source| Self::io_error(path, source))?;
        super::write_atomic(path, text.as_bytes()).map_err(|source| Self::io_error(path, source))
    }
}

/// Loads `*.{EXTENSION}` files as `T` assets: the one loader of every [`RonDocument`] that is a
/// Bevy asset (rig files, speaker calibrations, transition libraries). Cutscenes have their own
/// loader, which also reads the files a cutscene names and prepares it.
#[cfg(feature = "bevy")]
#[derive(bevy::reflect::TypePath)]
pub struct RonDocumentLoader<T: bevy::reflect::TypePath>(std::marker::PhantomData<fn() -> T>);

#[cfg(feature = "bevy")]
impl<T: bevy::reflect::TypePath> Default for RonDocumentLoader<T> {
    fn default() -> Self {
        RonDocumentLoader(std::marker::PhantomData)
    }
}

#[cfg(feature = "bevy")]
impl<T: RonDocument + bevy::asset::Asset> bevy::asset::AssetLoader for RonDocumentLoader<T> {
    type Asset = T;
    type Settings = ();
    type Error = T::Error;

    async fn load(
        &self,
        reader: &mut dyn bevy::asset::io::Reader,
        _settings: &(),
        load_context: &mut bevy::asset::LoadContext<'_>,
    ) -> Result<T, T::Error> {
        let path = std::path::PathBuf::from(load_context.path().to_string());
        let text = super::read_asset_text(reader).await.map_err(|source| T::io_error(&path, source))?;
        T::from_ron(&text, &path)
    }

    fn extensions(&self) -> &[&str] {
        std::slice::from_ref(&T::EXTENSION)
    }
}
