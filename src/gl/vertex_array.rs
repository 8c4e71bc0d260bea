//! Vertex layouts and owned vertex array objects that draw them.

use std::collections::HashSet;
use std::fmt;
use std::rc::Rc;

use glow::HasContext;

use super::buffer::{Buffer, BufferKind};
use super::error::{GlError, check_error, drain_errors};
use super::state::{StateCache, name, next_object_id};

/// The type of one attribute component in the buffer, and how the shader
/// sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AttributeKind {
    /// `float` data, read as `float`/`vecN`.
    F32,
    /// `uint` data, read as `uint`/`uvecN` (an integer attribute, not
    /// converted to float).
    U32,
    /// `int` data, read as `int`/`ivecN`.
    I32,
    /// Unsigned bytes normalised to `[0, 1]`, read as `float`/`vecN`
    /// (packed colours).
    U8Norm,
}

impl AttributeKind {
    /// Bytes per component.
    pub fn size(self) -> u32 {
        match self {
            AttributeKind::F32 | AttributeKind::U32 | AttributeKind::I32 => 4,
            AttributeKind::U8Norm => 1,
        }
    }
}

/// One vertex attribute: shader `location`, 1 to 4 `components` of `kind`,
/// starting `offset` bytes into each vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct VertexAttribute {
    pub location: u32,
    pub components: u32,
    pub kind: AttributeKind,
    pub offset: u32,
}

/// How the attributes lie in one vertex buffer: `stride` bytes per vertex.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct VertexFormat {
    pub stride: u32,
    pub attributes: Vec<VertexAttribute>,
}

impl VertexFormat {
    /// No attributes, stride 0; grow it with [`with_attribute`](Self::with_attribute).
    pub fn new() -> VertexFormat {
        VertexFormat::default()
    }

    /// Append an attribute right after the previous ones (at the current
    /// stride) and grow the stride by its size.
    pub fn with_attribute(mut self, location: u32, components: u32, kind: AttributeKind) -> Self {
        let size = components.saturating_mul(kind.size());
        self.attributes.push(VertexAttribute {
            location,
            components,
            kind,
            offset: self.stride,
        });
        self.stride = self.stride.saturating_add(size);
        self
    }

    /// Interleaved `f32` attributes, `(location, components)` each, packed
    /// in this order. The mesh layout (position, normal, tangent, bitangent,
    /// uv) is `interleaved(&[(0, 3), (1, 3), (2, 3), (3, 3), (4, 2)])`:
    /// stride 56 bytes.
    pub fn interleaved(attributes: &[(u32, u32)]) -> VertexFormat {
        attributes
            .iter()
            .fold(VertexFormat::new(), |format, &(location, components)| {
                format.with_attribute(location, components, AttributeKind::F32)
            })
    }

    /// Check the layout against itself and the driver's attribute limit.
    fn validate(&self, max_attributes: u32) -> Result<(), GlError> {
        let bad = |reason: String| Err(GlError::invalid("vertex format", reason));
        if self.attributes.is_empty() {
            return Ok(());
        }
        if self.stride == 0 || i32::try_from(self.stride).is_err() {
            return bad(format!("stride {} must be between 1 and 2^31", self.stride));
        }
        let mut seen = HashSet::new();
        for a in &self.attributes {
            if !(1..=4).contains(&a.components) {
                return bad(format!(
                    "location {} has {} components, not 1 to 4",
                    a.location, a.components
                ));
            }
            if a.location >= max_attributes {
                return bad(format!(
                    "location {} is past the driver's {max_attributes} vertex attributes",
                    a.location
                ));
            }
            if !seen.insert(a.location) {
                return bad(format!("location {} appears twice", a.location));
            }
            let end = u64::from(a.offset) + u64::from(a.components * a.kind.size());
            if end > u64::from(self.stride) {
                return bad(format!(
                    "location {} ends at byte {end}, past the stride of {}",
                    a.location, self.stride
                ));
            }
        }
        Ok(())
    }
}

/// The element type of an index buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IndexType {
    U16,
    U32,
}

impl IndexType {
    /// Bytes per index.
    pub fn size(self) -> usize {
        match self {
            IndexType::U16 => 2,
            IndexType::U32 => 4,
        }
    }

    fn gl(self) -> u32 {
        match self {
            IndexType::U16 => glow::UNSIGNED_SHORT,
            IndexType::U32 => glow::UNSIGNED_INT,
        }
    }
}

/// A vertex array object that owns its vertex buffer and optional index
/// buffer, and draws them as triangles. Deleted on drop, buffers with it;
/// the context must be current then.
pub struct VertexArray {
    gl: Rc<glow::Context>,
    raw: glow::VertexArray,
    id: u64,
    vertices: Buffer,
    indices: Option<(Buffer, IndexType, u32)>,
    vertex_count: u32,
}

impl fmt::Debug for VertexArray {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("VertexArray")
            .field("raw", &self.raw)
            .field("vertices", &self.vertices)
            .field("indices", &self.indices)
            .field("vertex_count", &self.vertex_count)
            .finish()
    }
}

impl Drop for VertexArray {
    fn drop(&mut self) {
        // SAFETY: `raw` was created on this context and is deleted only here;
        // the buffers are deleted after it, when the fields drop.
        unsafe { self.gl.delete_vertex_array(self.raw) }
    }
}

impl VertexArray {
    /// Describe `vertices` (a [`BufferKind::Vertex`] buffer of
    /// `vertex_count` vertices laid out as `format`) and, when given, an
    /// index buffer holding `count` indices of the given type.
    ///
    /// The buffers must be large enough for the counts; index *values* are
    /// not checked against `vertex_count` (that would need reading them
    /// back). The previously bound vertex array and `GL_ARRAY_BUFFER` are
    /// bound again before returning.
    pub fn new(
        gl: &Rc<glow::Context>,
        vertices: Buffer,
        indices: Option<(Buffer, IndexType, u32)>,
        format: &VertexFormat,
        vertex_count: u32,
    ) -> Result<VertexArray, GlError> {
        // SAFETY: the context is current; this is a plain state query.
        let max_attributes = unsafe { gl.get_parameter_i32(glow::MAX_VERTEX_ATTRIBS) };
        format.validate(u32::try_from(max_attributes).unwrap_or(0))?;
        check_buffers(&vertices, indices.as_ref(), format, vertex_count)?;

        drain_errors(gl, "glVertexAttribPointer");
        // SAFETY: the context is current; the new array is owned by
        // `VertexArray` from its creation on, so every exit path deletes it;
        // the buffers are live and stay owned by it.
        unsafe {
            let previous_vao = gl.get_parameter_i32(glow::VERTEX_ARRAY_BINDING);
            let previous_array_buffer = gl.get_parameter_i32(glow::ARRAY_BUFFER_BINDING);
            let raw = gl
                .create_vertex_array()
                .map_err(|e| GlError::create("vertex array", e))?;
            let vao = VertexArray {
                gl: Rc::clone(gl),
                raw,
                id: next_object_id(),
                vertices,
                indices,
                vertex_count,
            };
            gl.bind_vertex_array(Some(raw));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vao.vertices.raw()));
            // Validated above: stride and offsets fit in i32.
            let stride = format.stride as i32;
            for a in &format.attributes {
                gl.enable_vertex_attrib_array(a.location);
                let (size, offset) = (a.components as i32, a.offset as i32);
                match a.kind {
                    AttributeKind::F32 => gl.vertex_attrib_pointer_f32(
                        a.location,
                        size,
                        glow::FLOAT,
                        false,
                        stride,
                        offset,
                    ),
                    AttributeKind::U8Norm => gl.vertex_attrib_pointer_f32(
                        a.location,
                        size,
                        glow::UNSIGNED_BYTE,
                        true,
                        stride,
                        offset,
                    ),
                    AttributeKind::U32 => gl.vertex_attrib_pointer_i32(
                        a.location,
                        size,
                        glow::UNSIGNED_INT,
                        stride,
                        offset,
                    ),
                    AttributeKind::I32 => {
                        gl.vertex_attrib_pointer_i32(a.location, size, glow::INT, stride, offset)
                    }
                }
            }
            // Element-array binding is vertex-array state: it stays with `raw`.
            if let Some((buffer, _, _)) = &vao.indices {
                gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(buffer.raw()));
            }
            gl.bind_vertex_array(name(previous_vao).map(glow::NativeVertexArray));
            gl.bind_buffer(
                glow::ARRAY_BUFFER,
                name(previous_array_buffer).map(glow::NativeBuffer),
            );
            check_error(gl, "vertex array setup")?;
            Ok(vao)
        }
    }

    /// Draw all vertices (or all indices) as triangles with whatever program
    /// is current, binding this array through `state`.
    pub fn draw(&self, state: &mut StateCache) {
        state.bind_vertex_array(Some(self));
        // SAFETY: the context is current; the counts were checked against
        // the buffer sizes in `new` and fit in i32.
        unsafe {
            match &self.indices {
                Some((_, kind, count)) if *count > 0 => {
                    self.gl
                        .draw_elements(glow::TRIANGLES, *count as i32, kind.gl(), 0)
                }
                Some(_) => {}
                None if self.vertex_count > 0 => {
                    self.gl
                        .draw_arrays(glow::TRIANGLES, 0, self.vertex_count as i32)
                }
                None => {}
            }
        }
    }

    /// The number of indices drawn; 0 when there is no index buffer.
    pub fn index_count(&self) -> u32 {
        self.indices.as_ref().map_or(0, |(_, _, count)| *count)
    }

    pub fn index_type(&self) -> Option<IndexType> {
        self.indices.as_ref().map(|(_, kind, _)| *kind)
    }

    pub fn vertex_count(&self) -> u32 {
        self.vertex_count
    }

    /// The vertex buffer, e.g. to [update](Buffer::update) a dynamic one.
    pub fn vertex_buffer(&self) -> &Buffer {
        &self.vertices
    }

    pub fn index_buffer(&self) -> Option<&Buffer> {
        self.indices.as_ref().map(|(buffer, _, _)| buffer)
    }

    /// The GL name, for calls these wrappers do not cover.
    pub fn raw(&self) -> glow::VertexArray {
        self.raw
    }

    pub(crate) fn object_id(&self) -> u64 {
        self.id
    }
}

fn check_buffers(
    vertices: &Buffer,
    indices: Option<&(Buffer, IndexType, u32)>,
    format: &VertexFormat,
    vertex_count: u32,
) -> Result<(), GlError> {
    let bad = |reason: String| Err(GlError::invalid("vertex array", reason));
    if vertices.kind() != BufferKind::Vertex {
        return bad("the vertex buffer was made as an index buffer".into());
    }
    if i32::try_from(vertex_count).is_err() {
        return bad(format!("{vertex_count} vertices is more than GL can draw"));
    }
    if !format.attributes.is_empty() {
        let needed = u64::from(vertex_count) * u64::from(format.stride);
        if needed > vertices.len_bytes() as u64 {
            return bad(format!(
                "{vertex_count} vertices of {} bytes need {needed} bytes, the vertex buffer holds {}",
                format.stride,
                vertices.len_bytes()
            ));
        }
    }
    if let Some((buffer, kind, count)) = indices {
        if buffer.kind() != BufferKind::Index {
            return bad("the index buffer was made as a vertex buffer".into());
        }
        if i32::try_from(*count).is_err() {
            return bad(format!("{count} indices is more than GL can draw"));
        }
        let needed = u64::from(*count) * kind.size() as u64;
        if needed > buffer.len_bytes() as u64 {
            return bad(format!(
                "{count} {kind:?} indices need {needed} bytes, the index buffer holds {}",
                buffer.len_bytes()
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaved_mesh_layout() {
        let format = VertexFormat::interleaved(&[(0, 3), (1, 3), (2, 3), (3, 3), (4, 2)]);
        assert_eq!(format.stride, 56);
        let offsets: Vec<u32> = format.attributes.iter().map(|a| a.offset).collect();
        assert_eq!(offsets, [0, 12, 24, 36, 48]);
        assert!(format.validate(16).is_ok());
    }

    #[test]
    fn mixed_layout_and_validation() {
        let format = VertexFormat::new()
            .with_attribute(0, 3, AttributeKind::F32)
            .with_attribute(1, 4, AttributeKind::U8Norm)
            .with_attribute(2, 1, AttributeKind::U32);
        assert_eq!(format.stride, 12 + 4 + 4);
        assert_eq!(format.attributes[2].offset, 16);

        let five = VertexFormat::interleaved(&[(0, 5)]);
        assert!(matches!(five.validate(16), Err(GlError::Invalid { .. })));
        let twice = VertexFormat::interleaved(&[(0, 3), (0, 2)]);
        assert!(twice.validate(16).is_err());
        let far = VertexFormat::interleaved(&[(16, 2)]);
        assert!(far.validate(16).is_err());
        let mut overrun = VertexFormat::interleaved(&[(0, 3)]);
        overrun.stride = 8;
        assert!(overrun.validate(16).is_err());
        let mut zero = VertexFormat::interleaved(&[(0, 3)]);
        zero.stride = 0;
        assert!(zero.validate(16).is_err());
    }
}
