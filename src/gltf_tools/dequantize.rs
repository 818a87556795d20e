//! `KHR_mesh_quantization` accessors (integer positions, normals, tangents, texture coordinates
//! and morph deltas) turned into float32: each component read per its type and normalization with
//! the glTF 2.0 formulas, written tightly packed, `min` / `max` converted the same way. The values
//! are not rescaled: a quantizer's dequantizing node transform stays, so the geometry is identical.

use gltf::json::accessor::{ComponentType, Type};
use serde_json::Value;

/// Bytes of one component.
pub(crate) fn component_size(component: ComponentType) -> usize {
    match component {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

/// Components per element (matrices are refused by [`to_f32_elements`]).
pub(crate) fn multiplicity(ty: Type) -> usize {
    match ty {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

/// One component as a float: the spec's normalization (`max(c / 127, -1)` for signed bytes,
/// `c / 255` for unsigned bytes, likewise for shorts) or the integer's value.
pub(crate) fn to_f32(component: ComponentType, normalized: bool, value: f64) -> f32 {
    let v = value as f32;
    if !normalized {
        return v;
    }
    match component {
        ComponentType::I8 => (v / 127.0).max(-1.0),
        ComponentType::U8 => v / 255.0,
        ComponentType::I16 => (v / 32767.0).max(-1.0),
        ComponentType::U16 => v / 65535.0,
        ComponentType::U32 | ComponentType::F32 => v,
    }
}

fn read_component(component: ComponentType, b: &[u8]) -> f64 {
    match component {
        ComponentType::I8 => b[0] as i8 as f64,
        ComponentType::U8 => b[0] as f64,
        ComponentType::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
        ComponentType::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
        ComponentType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ComponentType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
    }
}

/// `count` elements starting at `offset` in `data`, `stride` bytes apart (tightly packed when
/// `None`), as tightly packed little-endian float32.
pub(crate) fn to_f32_elements(
    data: &[u8],
    offset: usize,
    stride: Option<usize>,
    count: usize,
    component: ComponentType,
    ty: Type,
    normalized: bool,
) -> Result<Vec<u8>, String> {
    if matches!(ty, Type::Mat2 | Type::Mat3 | Type::Mat4) {
        return Err("integer matrices are not converted (no attribute or animation output is one)".into());
    }
    if normalized && component == ComponentType::U32 {
        return Err("normalized unsigned int is not a glTF component type".into());
    }
    let width = component_size(component);
    let n = multiplicity(ty);
    let element = width * n;
    let stride = stride.unwrap_or(element);
    if stride < element {
        return Err(format!("byteStride {stride} is shorter than one element ({element} bytes)"));
    }
    if count > 0 {
        let end = (count - 1).checked_mul(stride).and_then(|x| x.checked_add(offset + element));
        if end.is_none_or(|end| end > data.len()) {
            return Err(format!(
                "{count} elements of {element} bytes every {stride} from byte {offset} run past the bufferView's {} bytes",
                data.len()
            ));
        }
    }
    let mut out = Vec::with_capacity(count * n * 4);
    for i in 0..count {
        let start = offset + i * stride;
        for c in 0..n {
            let at = start + c * width;
            let value = to_f32(component, normalized, read_component(component, &data[at..at + width]));
            out.extend_from_slice(&value.to_le_bytes());
        }
    }
    Ok(out)
}

/// An accessor's `min` / `max`, converted like its components (left alone when malformed).
pub(crate) fn convert_bound(bound: &Value, component: ComponentType, normalized: bool) -> Value {
    match bound {
        Value::Array(values) if values.iter().all(Value::is_number) => Value::Array(
            values
                .iter()
                .map(|v| {
                    let f = to_f32(component, normalized, v.as_f64().unwrap_or(0.0));
                    serde_json::Number::from_f64(f as f64).map_or(Value::Null, Value::Number)
                })
                .collect(),
        ),
        other => other.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalization_follows_the_spec() {
        assert_eq!(to_f32(ComponentType::I8, true, -128.0), -1.0);
        assert_eq!(to_f32(ComponentType::I8, true, 127.0), 1.0);
        assert_eq!(to_f32(ComponentType::U8, true, 255.0), 1.0);
        assert_eq!(to_f32(ComponentType::I16, true, -32768.0), -1.0);
        assert_eq!(to_f32(ComponentType::U16, true, 65535.0), 1.0);
        assert_eq!(to_f32(ComponentType::I16, false, -300.0), -300.0);
    }

    #[test]
    fn strided_elements_are_read_and_packed() {
        // VEC3 i16 padded to 8 bytes, two elements
        let data: Vec<u8> = [1i16, -2, 3, 99, -4, 5, -6, 99].iter().flat_map(|v| v.to_le_bytes()).collect();
        let out = to_f32_elements(&data, 0, Some(8), 2, ComponentType::I16, Type::Vec3, false).unwrap();
        let floats: Vec<f32> = out.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        assert_eq!(floats, [1.0, -2.0, 3.0, -4.0, 5.0, -6.0]);
        assert!(to_f32_elements(&data, 4, Some(8), 2, ComponentType::I16, Type::Vec3, false).is_err(), "runs past the end");
        assert!(to_f32_elements(&data, 0, Some(4), 2, ComponentType::I16, Type::Vec3, false).is_err(), "stride too short");
        let bound = convert_bound(&serde_json::json!([-32767, 0, 32767]), ComponentType::I16, true);
        assert_eq!(bound, serde_json::json!([-1.0, 0.0, 1.0]));
    }
}
