//! Tools that rewrite glTF files so Bevy's loader takes them, free of ECS types (the
//! `sketch-face decompress` command and the Bevy layer call the same functions).
//!
//! - `decompress`: decodes `EXT_meshopt_compression` (and `KHR_meshopt_compression`), turns
//!   `KHR_mesh_quantization` attributes into float32, converts `EXT_texture_webp` textures to
//!   PNG, and writes one self-contained GLB with everything else kept.
//! - `meshopt_views` / `dequantize` / `webp`: the three decoders behind it, one extension each.
//!
//! May import `io` only.

pub(crate) mod decompress;
mod dequantize;
mod meshopt_views;
mod webp;

pub use decompress::{
    DECODED_EXTENSIONS, DecompressError, DecompressReport, DecompressedGltf, decompress_gltf, decompress_gltf_file,
};
