//! Uniform values as plain numbers, set through GL by the uniform's type.
//!
//! Presets, annotations, materials and the UI all speak numbers; the type
//! comes from the program (`glGetActiveUniform`), so one representation
//! serves every source and a value survives a relink when (name, type) match.

use glow::HasContext;

use super::semantic::{BlockFeed, BlockSlot, Slot};

/// A value for one uniform: its components, in GLSL order (column-major for matrices).
#[derive(Debug, Clone, PartialEq)]
pub struct UniformValue {
    pub components: Vec<f32>,
}

impl UniformValue {
    pub fn new(components: impl Into<Vec<f32>>) -> Self {
        UniformValue {
            components: components.into(),
        }
    }

    pub fn scalar(v: f32) -> Self {
        UniformValue::new(vec![v])
    }

    /// Fits numbers to a GLSL type: a single number splats across a vector
    /// (`vec3(0.5)` semantics); too few components are an error.
    pub fn for_type(type_name: &str, size: i32, numbers: &[f32]) -> Result<Self, String> {
        let n = component_count(type_name)
            .ok_or_else(|| format!("`{type_name}` cannot take a numeric value"))?;
        let total = n * size.max(1) as usize;
        let components = if numbers.len() == total {
            numbers.to_vec()
        } else if numbers.len() == 1 && type_name.starts_with("mat") {
            // A number for a matrix is a multiple of the identity, as in GLSL.
            let dim = (n as f64).sqrt() as usize;
            let mut m = vec![0.0; total];
            for i in 0..dim {
                m[i * dim + i] = numbers[0];
            }
            m
        } else if numbers.len() == 1 {
            vec![numbers[0]; total]
        } else {
            return Err(format!(
                "`{type_name}{}` takes {total} numbers, got {}",
                if size > 1 {
                    format!("[{size}]")
                } else {
                    String::new()
                },
                numbers.len()
            ));
        };
        Ok(UniformValue { components })
    }

    /// Sets the value on the current program: through `glUniform*` at a
    /// location, or into the bytes of an exported program's block.
    ///
    /// # Safety
    /// A GL context must be current with the uniform's program in use.
    pub unsafe fn apply(
        &self,
        gl: &glow::Context,
        type_name: &str,
        slot: &Slot,
        blocks: &[std::rc::Rc<BlockFeed>],
    ) {
        match slot {
            // SAFETY: as the caller guarantees.
            Slot::Location(location) => unsafe { self.apply_at(gl, type_name, location) },
            Slot::Block(slot) => {
                if let Some(block) = blocks.get(slot.block) {
                    self.write_block(block, type_name, slot);
                }
            }
        }
    }

    /// Lays the components out as the block's member is laid out: element
    /// by element, column by column, 4 bytes a component (`bool` as a `uint`).
    fn write_block(&self, block: &BlockFeed, type_name: &str, slot: &BlockSlot) {
        let Some(per_element) = component_count(type_name) else {
            return;
        };
        let rows = match type_name.strip_prefix("mat") {
            Some(shape) => match shape.split_once('x') {
                Some((_, r)) => r.parse().unwrap_or(4),
                None => shape.parse().unwrap_or(4),
            },
            None => per_element,
        };
        let word = |v: f32| -> [u8; 4] {
            if slot.bool_as_uint {
                u32::from(v != 0.0).to_le_bytes()
            } else if type_name.starts_with('i') || type_name == "int" {
                (v.round() as i32).to_le_bytes()
            } else if type_name.starts_with('u') {
                (v.max(0.0).round() as u32).to_le_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        for (k, &v) in self.components.iter().enumerate() {
            let (element, within) = (k / per_element, k % per_element);
            let (column, row) = (within / rows, within % rows);
            let offset = slot.offset
                + element as u32 * slot.array_stride
                + column as u32 * slot.column_stride
                + row as u32 * 4;
            block.write(offset, &[word(v)]);
        }
    }

    /// # Safety
    /// A GL context must be current with the uniform's program in use.
    unsafe fn apply_at(
        &self,
        gl: &glow::Context,
        type_name: &str,
        location: &glow::UniformLocation,
    ) {
        let c = &self.components;
        let loc = Some(location);
        let ints: Vec<i32> = c.iter().map(|&v| v.round() as i32).collect();
        // SAFETY: the caller guarantees a current context and program.
        unsafe {
            match type_name {
                "float" => gl.uniform_1_f32_slice(loc, c),
                "vec2" => gl.uniform_2_f32_slice(loc, c),
                "vec3" => gl.uniform_3_f32_slice(loc, c),
                "vec4" => gl.uniform_4_f32_slice(loc, c),
                "int" | "bool" => gl.uniform_1_i32_slice(loc, &ints),
                "ivec2" | "bvec2" => gl.uniform_2_i32_slice(loc, &ints),
                "ivec3" | "bvec3" => gl.uniform_3_i32_slice(loc, &ints),
                "ivec4" | "bvec4" => gl.uniform_4_i32_slice(loc, &ints),
                "uint" => gl.uniform_1_u32_slice(loc, &to_u32(c)),
                "uvec2" => gl.uniform_2_u32_slice(loc, &to_u32(c)),
                "uvec3" => gl.uniform_3_u32_slice(loc, &to_u32(c)),
                "uvec4" => gl.uniform_4_u32_slice(loc, &to_u32(c)),
                "mat2" => gl.uniform_matrix_2_f32_slice(loc, false, c),
                "mat3" => gl.uniform_matrix_3_f32_slice(loc, false, c),
                "mat4" => gl.uniform_matrix_4_f32_slice(loc, false, c),
                _ => log::debug!("no numeric setter for a `{type_name}` uniform"),
            }
        }
    }
}

fn to_u32(c: &[f32]) -> Vec<u32> {
    c.iter().map(|&v| v.max(0.0).round() as u32).collect()
}

/// How many numbers one element of a GLSL type holds; `None` for samplers.
pub fn component_count(type_name: &str) -> Option<usize> {
    Some(match type_name {
        "float" | "int" | "uint" | "bool" => 1,
        "vec2" | "ivec2" | "uvec2" | "bvec2" => 2,
        "vec3" | "ivec3" | "uvec3" | "bvec3" => 3,
        "vec4" | "ivec4" | "uvec4" | "bvec4" | "mat2" => 4,
        "mat3" => 9,
        "mat4" => 16,
        "mat2x3" | "mat3x2" => 6,
        "mat2x4" | "mat4x2" => 8,
        "mat3x4" | "mat4x3" => 12,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_fit_types() {
        assert_eq!(
            UniformValue::for_type("vec3", 1, &[0.5])
                .unwrap()
                .components,
            vec![0.5; 3]
        );
        assert_eq!(
            UniformValue::for_type("mat2", 1, &[2.0])
                .unwrap()
                .components,
            vec![2.0, 0.0, 0.0, 2.0]
        );
        assert_eq!(
            UniformValue::for_type("float", 3, &[1.0, 2.0, 3.0])
                .unwrap()
                .components
                .len(),
            3
        );
        assert!(UniformValue::for_type("vec3", 1, &[1.0, 2.0]).is_err());
        assert!(UniformValue::for_type("sampler2D", 1, &[1.0]).is_err());
    }
}
