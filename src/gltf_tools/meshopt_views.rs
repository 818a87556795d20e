//! `EXT_meshopt_compression` / `KHR_meshopt_compression` buffer views: the compressed bytes
//! decoded with the `meshopt` crate (meshoptimizer's own codec), then the view's filter undone
//! (OCTAHEDRAL, QUATERNION, EXPONENTIAL, and COLOR for the KHR extension).
//!
//! meshoptimizer checks its arguments with C `assert`s, which abort the process; every stride,
//! count and mode is validated here first so a malformed file is an error, never an abort.

use serde::Deserialize;

/// The extension object of one buffer view.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
pub(crate) struct MeshoptView {
    /// Buffer holding the compressed bytes.
    pub buffer: usize,
    /// Offset of the compressed bytes in it.
    #[serde(default)]
    pub byte_offset: u64,
    /// Length of the compressed bytes.
    pub byte_length: u64,
    /// Size of one decoded element.
    pub byte_stride: u64,
    /// Number of decoded elements.
    pub count: u64,
    /// `ATTRIBUTES`, `TRIANGLES` or `INDICES`.
    pub mode: String,
    /// `NONE`, `OCTAHEDRAL`, `QUATERNION`, `EXPONENTIAL` (or `COLOR`, KHR only).
    #[serde(default)]
    pub filter: Option<String>,
}

impl MeshoptView {
    /// Bytes of the decoded view.
    pub(crate) fn decoded_len(&self) -> u64 {
        self.count.saturating_mul(self.byte_stride)
    }

    /// The filter's name, `NONE` when absent.
    pub(crate) fn filter_name(&self) -> &str {
        self.filter.as_deref().unwrap_or("NONE")
    }
}

/// One vertex of `N` bytes, for meshopt's typed decoder.
#[derive(Clone, Copy)]
#[repr(transparent)]
struct Element<const N: usize>([u8; N]);

impl<const N: usize> Default for Element<N> {
    fn default() -> Self {
        Element([0; N])
    }
}

fn decode_vertices<const N: usize>(data: &[u8], count: usize) -> meshopt::Result<Vec<u8>> {
    let elements = meshopt::decode_vertex_buffer::<Element<N>>(data, count)?;
    Ok(elements.iter().flat_map(|e| e.0).collect())
}

/// `decode_vertices::<stride>`, for every stride the codec allows (4..=256, multiples of 4).
macro_rules! decode_by_stride {
    ($stride:expr, $data:expr, $count:expr; $($n:literal)*) => {
        match $stride {
            $($n => decode_vertices::<$n>($data, $count),)*
            other => return Err(format!("byteStride {other} is not a multiple of 4 between 4 and 256")),
        }
    };
}

fn decode_attributes(data: &[u8], count: usize, stride: usize) -> Result<Vec<u8>, String> {
    let decoded = decode_by_stride!(stride, data, count;
        4 8 12 16 20 24 28 32 36 40 44 48 52 56 60 64 68 72 76 80 84 88 92 96 100 104 108 112 116 120 124 128
        132 136 140 144 148 152 156 160 164 168 172 176 180 184 188 192 196 200 204 208 212 216 220 224 228
        232 236 240 244 248 252 256);
    decoded.map_err(|e| format!("the vertex data does not decode ({e})"))
}

fn to_le_bytes_u16(values: &[u16]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn to_le_bytes_u32(values: &[u32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Undoes a filter in place on decoded elements of `stride` bytes.
fn unfilter(filter: &str, khr: bool, stride: usize, bytes: &mut [u8]) -> Result<(), String> {
    fn chunks4<T: Copy, const W: usize>(bytes: &[u8], read: impl Fn(&[u8]) -> T) -> Vec<[T; 4]> {
        bytes.chunks_exact(4 * W).map(|e| [read(&e[..W]), read(&e[W..2 * W]), read(&e[2 * W..3 * W]), read(&e[3 * W..])]).collect()
    }
    let i8s = |b: &[u8]| b[0] as i8;
    let u8s = |b: &[u8]| b[0];
    let i16s = |b: &[u8]| i16::from_le_bytes([b[0], b[1]]);
    let u16s = |b: &[u8]| u16::from_le_bytes([b[0], b[1]]);
    let write_back = |bytes: &mut [u8], values: Vec<u8>| bytes.copy_from_slice(&values);
    match (filter, stride) {
        ("NONE", _) => {}
        ("OCTAHEDRAL", 4) => {
            let mut v = chunks4::<i8, 1>(bytes, i8s);
            meshopt::decode_filter_oct(&mut v);
            write_back(bytes, v.iter().flatten().map(|&x| x as u8).collect());
        }
        ("OCTAHEDRAL", 8) => {
            let mut v = chunks4::<i16, 2>(bytes, i16s);
            meshopt::decode_filter_oct(&mut v);
            write_back(bytes, v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect());
        }
        ("QUATERNION", 8) => {
            let mut v = chunks4::<i16, 2>(bytes, i16s);
            meshopt::decode_filter_quat(&mut v);
            write_back(bytes, v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect());
        }
        ("EXPONENTIAL", s) if s % 4 == 0 => {
            // Each 32-bit value decodes on its own, so a flat list is the same as any stride.
            let mut v: Vec<[u32; 1]> = bytes.chunks_exact(4).map(|b| [u32::from_le_bytes([b[0], b[1], b[2], b[3]])]).collect();
            meshopt::decode_filter_exp(&mut v);
            write_back(bytes, v.iter().flat_map(|x| x[0].to_le_bytes()).collect());
        }
        ("COLOR", 4) if khr => {
            let mut v = chunks4::<u8, 1>(bytes, u8s);
            meshopt::decode_filter_color(&mut v);
            write_back(bytes, v.iter().flatten().copied().collect());
        }
        ("COLOR", 8) if khr => {
            let mut v = chunks4::<u16, 2>(bytes, u16s);
            meshopt::decode_filter_color(&mut v);
            write_back(bytes, v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect());
        }
        ("OCTAHEDRAL" | "QUATERNION" | "EXPONENTIAL" | "COLOR", _) if filter != "COLOR" || khr => {
            return Err(format!("filter {filter} cannot apply to byteStride {stride}"));
        }
        _ => return Err(format!("unknown filter {filter}")),
    }
    Ok(())
}

/// Decodes `compressed` (the bytes the extension points at) into `count * byteStride` bytes.
/// `khr` allows what only `KHR_meshopt_compression` defines (the COLOR filter).
pub(crate) fn decode(view: &MeshoptView, compressed: &[u8], khr: bool) -> Result<Vec<u8>, String> {
    let stride = usize::try_from(view.byte_stride).map_err(|_| format!("byteStride {} is too large", view.byte_stride))?;
    let count = usize::try_from(view.count).map_err(|_| format!("count {} is too large", view.count))?;
    let filter = view.filter_name();
    match view.mode.as_str() {
        "ATTRIBUTES" => {
            let mut bytes = decode_attributes(compressed, count, stride)?;
            unfilter(filter, khr, stride, &mut bytes)?;
            Ok(bytes)
        }
        "TRIANGLES" | "INDICES" if filter != "NONE" => Err(format!("mode {} takes no filter, found {filter}", view.mode)),
        "TRIANGLES" if count % 3 != 0 => Err(format!("mode TRIANGLES needs a count divisible by 3, found {count}")),
        "TRIANGLES" => match stride {
            2 => meshopt::decode_index_buffer::<u16>(compressed, count).map(|v| to_le_bytes_u16(&v)),
            4 => meshopt::decode_index_buffer::<u32>(compressed, count).map(|v| to_le_bytes_u32(&v)),
            other => return Err(format!("index byteStride must be 2 or 4, found {other}")),
        }
        .map_err(|e| format!("the triangle indices do not decode ({e})")),
        "INDICES" => match stride {
            2 => meshopt::decode_index_sequence::<u16>(compressed, count).map(|v| to_le_bytes_u16(&v)),
            4 => meshopt::decode_index_sequence::<u32>(compressed, count).map(|v| to_le_bytes_u32(&v)),
            other => return Err(format!("index byteStride must be 2 or 4, found {other}")),
        }
        .map_err(|e| format!("the index sequence does not decode ({e})")),
        other => Err(format!("unknown mode {other} (ATTRIBUTES, TRIANGLES or INDICES)")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(mode: &str, stride: u64, count: u64, filter: Option<&str>) -> MeshoptView {
        MeshoptView {
            buffer: 0,
            byte_offset: 0,
            byte_length: 0,
            byte_stride: stride,
            count,
            mode: mode.into(),
            filter: filter.map(str::to_string),
        }
    }

    /// Each triangle as its smallest rotation (winding kept).
    fn rotated_to_smallest(indices: &[u32]) -> Vec<[u32; 3]> {
        indices.chunks_exact(3).map(|t| (0..3).map(|k| [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]).min().unwrap()).collect()
    }

    #[test]
    fn every_mode_round_trips() {
        let vertices: Vec<[f32; 3]> = (0..300).map(|i| [i as f32 * 0.5, (i % 7) as f32, -(i as f32)]).collect();
        let encoded = meshopt::encode_vertex_buffer(&vertices).unwrap();
        let decoded = decode(&view("ATTRIBUTES", 12, 300, None), &encoded, false).unwrap();
        let expected: Vec<u8> = vertices.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(decoded, expected);
        let triangles: Vec<u32> = (0..99).map(|i| (i * 7 % 50) as u32).collect();
        let encoded = meshopt::encode_index_buffer(&triangles, 50).unwrap();
        for stride in [2u64, 4] {
            let decoded = decode(&view("TRIANGLES", stride, 99, None), &encoded, false).unwrap();
            let values: Vec<u32> = if stride == 2 {
                decoded.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]]) as u32).collect()
            } else {
                decoded.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
            };
            // The codec may rotate a triangle's corners (keeping its winding), as meshoptimizer documents.
            assert_eq!(rotated_to_smallest(&values), rotated_to_smallest(&triangles));
        }
        let sequence: Vec<u32> = vec![5, 1, 900, 3, 3, 70_000];
        let encoded = meshopt::encode_index_sequence(&sequence, 70_001).unwrap();
        let decoded = decode(&view("INDICES", 4, 6, None), &encoded, false).unwrap();
        assert_eq!(to_le_bytes_u32(&sequence), decoded);
    }

    #[test]
    fn filters_decode_what_meshopt_encodes() {
        let normals: Vec<[f32; 4]> = (0..64)
            .map(|i| {
                let (a, b) = (i as f32 * 0.3, i as f32 * 0.17);
                [a.cos() * b.sin(), a.sin() * b.sin(), b.cos(), 1.0]
            })
            .collect();
        let oct: Vec<[i8; 4]> = meshopt::encode_filter_oct(&normals, 8);
        let raw: Vec<[u8; 4]> = oct.iter().map(|e| e.map(|x| x as u8)).collect();
        let encoded = meshopt::encode_vertex_buffer(&raw).unwrap();
        let decoded = decode(&view("ATTRIBUTES", 4, 64, Some("OCTAHEDRAL")), &encoded, false).unwrap();
        for (n, d) in normals.iter().zip(decoded.chunks_exact(4)) {
            for k in 0..3 {
                assert!((n[k] - (d[k] as i8) as f32 / 127.0).abs() < 0.03, "{n:?} vs {d:?}");
            }
        }
        let exp = meshopt::encode_filter_exp(&[[1.5f32, -0.003, 12345.0]], 20, meshopt::EncodeExpMode::Separate);
        let encoded = meshopt::encode_vertex_buffer(&exp).unwrap();
        let decoded = decode(&view("ATTRIBUTES", 12, 1, Some("EXPONENTIAL")), &encoded, false).unwrap();
        let values: Vec<f32> = decoded.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        for (v, e) in values.iter().zip([1.5f32, -0.003, 12345.0]) {
            assert!((v - e).abs() <= e.abs() * 1e-5, "{v} vs {e}");
        }
    }

    #[test]
    fn malformed_arguments_are_errors_not_aborts() {
        let junk = [0xA0u8, 1, 2, 3, 4, 5, 6, 7];
        for (v, khr) in [
            (view("ATTRIBUTES", 6, 1, None), false),
            (view("ATTRIBUTES", 0, 1, None), false),
            (view("ATTRIBUTES", 260, 1, None), false),
            (view("TRIANGLES", 4, 4, None), false),
            (view("TRIANGLES", 3, 3, None), false),
            (view("INDICES", 8, 3, None), false),
            (view("ATTRIBUTES", 12, 1, Some("OCTAHEDRAL")), false),
            (view("ATTRIBUTES", 4, 1, Some("COLOR")), false),
            (view("ATTRIBUTES", 4, 1, Some("SHRINK")), true),
            (view("SOMETHING", 4, 1, None), false),
            (view("ATTRIBUTES", 4, 1000, None), false),
        ] {
            assert!(decode(&v, &junk, khr).is_err(), "{v:?}");
        }
    }
}
