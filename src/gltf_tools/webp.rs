//! `EXT_texture_webp` images converted to PNG: decoded with `image-webp` (the image-rs project's
//! WebP codec), encoded with `png` 0.18 (the version Bevy's `image` already builds); `image`'s
//! `webp` feature stays off, since turning it on would rebuild Bevy. Lossless WebP becomes
//! pixel-identical PNG; lossy WebP keeps its decoded pixels.

use std::io::Cursor;

/// Whether `bytes` is a WebP file (RIFF container of type `WEBP`).
pub(crate) fn is_webp(bytes: &[u8]) -> bool {
    bytes.len() >= 12 && &bytes[..4] == b"RIFF" && &bytes[8..12] == b"WEBP"
}

/// Most pixels a texture may have (16384 x 16384, the largest texture GPUs take): the WebP header
/// states the size, and the decoded buffer must not be sized from a lie.
const MAX_PIXELS: u64 = 16_384 * 16_384;

/// A WebP image as PNG bytes (RGB or RGBA, 8-bit). Animated WebP is refused.
pub(crate) fn webp_to_png(webp: &[u8]) -> Result<Vec<u8>, String> {
    let mut decoder = image_webp::WebPDecoder::new(Cursor::new(webp)).map_err(|e| format!("not a readable WebP ({e})"))?;
    if decoder.is_animated() {
        return Err("an animated WebP cannot be a glTF texture".into());
    }
    let (width, height) = decoder.dimensions();
    if width as u64 * height as u64 > MAX_PIXELS {
        return Err(format!("{width} x {height} pixels is larger than any GPU texture"));
    }
    let size = decoder.output_buffer_size().ok_or("the image size overflows")?;
    let mut pixels = vec![0; size];
    decoder.read_image(&mut pixels).map_err(|e| format!("the WebP data does not decode ({e})"))?;
    let color = if decoder.has_alpha() { png::ColorType::Rgba } else { png::ColorType::Rgb };
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(color);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(&pixels).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lossless_webp_becomes_the_same_pixels_in_png() {
        let (w, h) = (13u32, 7u32);
        let rgba: Vec<u8> = (0..w * h * 4).map(|i| (i * 37 % 251) as u8).collect();
        let mut webp = Vec::new();
        image_webp::WebPEncoder::new(&mut webp).encode(&rgba, w, h, image_webp::ColorType::Rgba8).unwrap();
        assert!(is_webp(&webp));
        let png_bytes = webp_to_png(&webp).unwrap();
        let mut reader = png::Decoder::new(Cursor::new(png_bytes)).read_info().unwrap();
        let mut back = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut back).unwrap();
        assert_eq!((info.width, info.height, info.color_type), (w, h, png::ColorType::Rgba));
        assert_eq!(&back[..info.buffer_size()], &rgba[..]);
    }

    #[test]
    fn broken_webp_is_an_error() {
        let mut webp = Vec::new();
        image_webp::WebPEncoder::new(&mut webp).encode(&[9; 4 * 16], 4, 4, image_webp::ColorType::Rgba8).unwrap();
        for cut in [5, 12, 20, webp.len() - 3] {
            assert!(webp_to_png(&webp[..cut]).is_err(), "cut at {cut}");
        }
    }
}
