//! Texture sampling as OpenGL 4.6 §8.14–8.17 describes it, on decoded
//! RGBA f32 mip levels: wrap modes, nearest and linear filtering, mipmap
//! level selection from derivatives, explicit levels, `texelFetch`,
//! `textureSize` and depth comparison.
//!
//! The images should be the ones the GPU sampled: the workbench reads
//! each level back (`glGetTexImage`), so that mipmap generation, which GL
//! leaves to the implementation, is the driver's. [`Texture::with_box_mipmaps`]
//! builds a chain on the CPU for tests and for data without a GPU.
//!
//! Accuracy: this module filters in f32, as GL's equations read. llvmpipe
//! filters 8-bit images in fixed point with 8-bit results: up to 1.25/255
//! apart on `RGBA8` (tests/probe_gpu.rs).

/// How a texture coordinate outside `[0, 1]` is brought back (GL's `TEXTURE_WRAP_*`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
    ClampToBorder,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filter {
    Nearest,
    Linear,
}

/// GL's `TEXTURE_COMPARE_FUNC` (compare mode on: a shadow sampler).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compare {
    LessEqual,
    GreaterEqual,
    Less,
    Greater,
    Equal,
    NotEqual,
    Always,
    Never,
}

impl Compare {
    fn passes(self, reference: f32, texel: f32) -> bool {
        match self {
            Compare::LessEqual => reference <= texel,
            Compare::GreaterEqual => reference >= texel,
            Compare::Less => reference < texel,
            Compare::Greater => reference > texel,
            Compare::Equal => reference == texel,
            Compare::NotEqual => reference != texel,
            Compare::Always => true,
            Compare::Never => false,
        }
    }
}

/// The sampler state of a texture unit (the texture object's, or a
/// sampler object's when one is bound).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplerState {
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    pub mag_filter: Filter,
    /// The filter within a level when minifying.
    pub min_filter: Filter,
    /// Between levels: `None` for `GL_NEAREST`/`GL_LINEAR` (level 0 only).
    pub mipmap: Option<Filter>,
    pub min_lod: f32,
    pub max_lod: f32,
    /// `TEXTURE_LOD_BIAS`, added to the shader's bias.
    pub lod_bias: f32,
    /// `TEXTURE_BASE_LEVEL` and `TEXTURE_MAX_LEVEL`.
    pub base_level: u32,
    pub max_level: u32,
    pub border: [f32; 4],
    /// `Some` when `TEXTURE_COMPARE_MODE` is `COMPARE_REF_TO_TEXTURE`.
    pub compare: Option<Compare>,
}

impl Default for SamplerState {
    /// GL's defaults, except the filters: a mipmapped linear texture,
    /// what the workbench uploads.
    fn default() -> Self {
        SamplerState {
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            mag_filter: Filter::Linear,
            min_filter: Filter::Linear,
            mipmap: Some(Filter::Linear),
            min_lod: -1000.0,
            max_lod: 1000.0,
            lod_bias: 0.0,
            base_level: 0,
            max_level: 1000,
            border: [0.0; 4],
            compare: None,
        }
    }
}

/// One mip level: RGBA f32, row 0 at t = 0 (the bottom, as GL stores it).
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[f32; 4]>,
}

impl Level {
    fn texel(&self, x: u32, y: u32) -> [f32; 4] {
        self.texels
            .get((y as usize) * (self.width as usize) + x as usize)
            .copied()
            .unwrap_or([0.0; 4])
    }
}

/// A 2D or cube texture (colour or depth, in component 0) with its
/// sampler state.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// A 2D texture's levels; a cube map's +X face (its sizes).
    pub levels: Vec<Level>,
    /// A cube map's faces, +X −X +Y −Y +Z −Z, each with its levels; empty
    /// for a 2D texture.
    pub faces: Vec<Vec<Level>>,
    pub sampler: SamplerState,
    /// A fixed-point depth format (`DEPTH_COMPONENT24`): the reference
    /// is clamped to `[0, 1]` before the comparison, as GL says.
    pub fixed_point_depth: bool,
}

/// Why a texture cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TextureError {
    #[error("a {width}x{height} image needs {expected} values, got {got}")]
    Size {
        width: u32,
        height: u32,
        expected: usize,
        got: usize,
    },
    #[error("a texture needs at least one level of at least 1x1 texels")]
    Empty,
    #[error(
        "a cube map needs six faces of the same square sizes (got {0} faces, or sizes that differ)"
    )]
    Faces(usize),
}

/// A direction's cube face (0..6: +X −X +Y −Y +Z −Z) and its (s, t) there
/// (GL 4.6 Table 8.19); ties go to X, then Y.
pub fn cube_face(d: [f32; 3]) -> (usize, [f32; 2]) {
    let [x, y, z] = d;
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    let face = if ax >= ay && ax >= az {
        if x >= 0.0 { 0 } else { 1 }
    } else if ay >= az {
        if y >= 0.0 { 2 } else { 3 }
    } else if z >= 0.0 {
        4
    } else {
        5
    };
    (face, on_face(face, d))
}

/// (s, t) of direction `d` projected on `face` (for the quad's
/// neighbours, which must be differentiated on the same face).
pub fn on_face(face: usize, d: [f32; 3]) -> [f32; 2] {
    let [x, y, z] = d;
    let (sc, tc, ma) = match face {
        0 => (-z, -y, x),
        1 => (z, -y, x),
        2 => (x, z, y),
        3 => (x, -z, y),
        4 => (x, -y, z),
        _ => (-x, -y, z),
    };
    let ma = ma.abs();
    [0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0)]
}

/// The sRGB decode of an 8-bit value (IEC 61966-2-1, as GL specifies it
/// for `SRGB8_ALPHA8`).
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl Texture {
    /// A texture from levels already decoded (level 0 first).
    pub fn from_levels(levels: Vec<Level>, sampler: SamplerState) -> Result<Texture, TextureError> {
        if levels.is_empty() {
            return Err(TextureError::Empty);
        }
        for l in &levels {
            let expected = l.width as usize * l.height as usize;
            if expected == 0 {
                return Err(TextureError::Empty);
            }
            if l.texels.len() != expected {
                return Err(TextureError::Size {
                    width: l.width,
                    height: l.height,
                    expected,
                    got: l.texels.len(),
                });
            }
        }
        Ok(Texture {
            levels,
            faces: Vec::new(),
            sampler,
            fixed_point_depth: true,
        })
    }

    /// A cube map from its six faces (+X −X +Y −Y +Z −Z, as GL numbers
    /// `TEXTURE_CUBE_MAP_POSITIVE_X` on), each with the same square levels.
    /// Sampled without `TEXTURE_CUBE_MAP_SEAMLESS` (GL 3.3's default):
    /// each face alone, with the sampler's wrap modes.
    pub fn cube(faces: Vec<Vec<Level>>, sampler: SamplerState) -> Result<Texture, TextureError> {
        if faces.len() != 6 {
            return Err(TextureError::Faces(faces.len()));
        }
        let first = Texture::from_levels(faces[0].clone(), sampler)?;
        for face in &faces[1..] {
            let t = Texture::from_levels(face.clone(), sampler)?;
            let sizes = |levels: &[Level]| {
                levels
                    .iter()
                    .map(|l| (l.width, l.height))
                    .collect::<Vec<_>>()
            };
            if sizes(&t.levels) != sizes(&first.levels) {
                return Err(TextureError::Faces(6));
            }
        }
        Ok(Texture { faces, ..first })
    }

    /// A cube lookup in direction `d` (GL 4.6 §8.13): the face, then a 2D
    /// lookup on it; λ as [`Texture::sample`] takes it.
    pub fn sample_cube(
        &self,
        d: [f32; 3],
        lambda_base: f32,
        shader_bias: f32,
        reference: Option<f32>,
    ) -> [f32; 4] {
        let (face, st) = cube_face(d);
        match self.faces.get(face) {
            Some(levels) => {
                self.sample_levels(levels, st, lambda_base, shader_bias, [0, 0], reference)
            }
            None => [0.0; 4],
        }
    }

    /// Level 0 from 8-bit RGBA (bottom row first), decoded from sRGB
    /// (colour channels only) when `srgb`.
    pub fn from_rgba8(
        width: u32,
        height: u32,
        rgba: &[u8],
        srgb: bool,
        sampler: SamplerState,
    ) -> Result<Texture, TextureError> {
        let expected = width as usize * height as usize * 4;
        if rgba.len() != expected {
            return Err(TextureError::Size {
                width,
                height,
                expected,
                got: rgba.len(),
            });
        }
        let decode = |c: u8| {
            if srgb {
                srgb_to_linear(c)
            } else {
                f32::from(c) / 255.0
            }
        };
        let texels = rgba
            .chunks_exact(4)
            .map(|p| {
                [
                    decode(p[0]),
                    decode(p[1]),
                    decode(p[2]),
                    f32::from(p[3]) / 255.0,
                ]
            })
            .collect();
        Texture::from_levels(
            vec![Level {
                width,
                height,
                texels,
            }],
            sampler,
        )
    }

    /// A depth texture (values in `[0, 1]`, bottom row first) compared
    /// with `compare`, filtered linearly without mipmaps, clamped to its
    /// edges: the shadow map's state.
    pub fn depth(
        width: u32,
        height: u32,
        depth: &[f32],
        compare: Compare,
    ) -> Result<Texture, TextureError> {
        let texels = depth.iter().map(|&d| [d, 0.0, 0.0, 1.0]).collect();
        Texture::from_levels(
            vec![Level {
                width,
                height,
                texels,
            }],
            SamplerState {
                wrap_s: Wrap::ClampToEdge,
                wrap_t: Wrap::ClampToEdge,
                mipmap: None,
                compare: Some(compare),
                ..SamplerState::default()
            },
        )
    }

    /// Replaces the levels below 0 by 2×2 box averages down to 1×1 (odd
    /// sizes repeat their last row or column), in linear space.
    pub fn with_box_mipmaps(mut self) -> Texture {
        self.levels.truncate(1);
        while let Some(last) = self.levels.last() {
            if last.width == 1 && last.height == 1 {
                break;
            }
            let (w, h) = ((last.width / 2).max(1), (last.height / 2).max(1));
            let mut texels = Vec::with_capacity((w * h) as usize);
            for y in 0..h {
                for x in 0..w {
                    let (x0, y0) = ((2 * x).min(last.width - 1), (2 * y).min(last.height - 1));
                    let (x1, y1) = (
                        (2 * x + 1).min(last.width - 1),
                        (2 * y + 1).min(last.height - 1),
                    );
                    let p = [
                        last.texel(x0, y0),
                        last.texel(x1, y0),
                        last.texel(x0, y1),
                        last.texel(x1, y1),
                    ];
                    let mut out = [0.0; 4];
                    for (c, o) in out.iter_mut().enumerate() {
                        *o = (p[0][c] + p[1][c] + p[2][c] + p[3][c]) * 0.25;
                    }
                    texels.push(out);
                }
            }
            self.levels.push(Level {
                width: w,
                height: h,
                texels,
            });
        }
        self
    }

    fn base(&self) -> usize {
        (self.sampler.base_level as usize).min(self.levels.len().saturating_sub(1))
    }

    /// The last level sampling may reach (GL's q).
    fn last_level(&self) -> usize {
        (self.sampler.max_level as usize)
            .min(self.levels.len().saturating_sub(1))
            .max(self.base())
    }

    /// `textureSize(sampler, lod)`: the size of level base + lod; `None`
    /// past the levels (undefined in GL).
    pub fn size(&self, lod: i64) -> Option<[u32; 2]> {
        let level = self
            .levels
            .get(usize::try_from(lod).ok()?.checked_add(self.base())?)?;
        Some([level.width, level.height])
    }

    /// `textureQueryLevels`.
    pub fn level_count(&self) -> u32 {
        (self.last_level() - self.base() + 1) as u32
    }

    /// `texelFetch`: one texel of level base + lod, no filtering; `None`
    /// out of range (undefined in GL 3.3).
    pub fn fetch(&self, x: i64, y: i64, lod: i64) -> Option<[f32; 4]> {
        let level = self
            .levels
            .get(usize::try_from(lod).ok()?.checked_add(self.base())?)?;
        let (x, y) = (u32::try_from(x).ok()?, u32::try_from(y).ok()?);
        (x < level.width && y < level.height).then(|| level.texel(x, y))
    }

    /// Whether a lookup's result depends on its level of detail at all: a
    /// single level with the same filter for magnification and
    /// minification does not need derivatives.
    pub fn needs_lod(&self) -> bool {
        self.sampler.mipmap.is_some() && self.last_level() > self.base()
            || self.sampler.mag_filter != self.sampler.min_filter
    }

    /// λ from the derivatives of (s, t), in the base level's texels
    /// (GL's scale factor ρ, the larger of the two axes' lengths).
    pub fn lod_from_derivatives(&self, ddx: [f32; 2], ddy: [f32; 2], formula: LodFormula) -> f32 {
        let Some(base) = self.levels.get(self.base()) else {
            return 0.0;
        };
        let (w, h) = (base.width as f32, base.height as f32);
        let (dx, dy) = ([ddx[0] * w, ddx[1] * h], [ddy[0] * w, ddy[1] * h]);
        match formula {
            LodFormula::Exact => dx[0].hypot(dx[1]).max(dy[0].hypot(dy[1])).log2(),
            LodFormula::Llvmpipe => {
                let rho2 = (dx[0] * dx[0] + dx[1] * dx[1]).max(dy[0] * dy[0] + dy[1] * dy[1]);
                0.5 * fast_log2(rho2)
            }
        }
    }

    /// One filtered lookup at (s, t), λ before the biases and clamps; with
    /// `reference`, the comparison result (0 or 1 per texel, then filtered).
    pub fn sample(
        &self,
        st: [f32; 2],
        lambda_base: f32,
        shader_bias: f32,
        offset: [i32; 2],
        reference: Option<f32>,
    ) -> [f32; 4] {
        self.sample_levels(
            &self.levels,
            st,
            lambda_base,
            shader_bias,
            offset,
            reference,
        )
    }

    fn sample_levels(
        &self,
        levels: &[Level],
        st: [f32; 2],
        lambda_base: f32,
        shader_bias: f32,
        offset: [i32; 2],
        reference: Option<f32>,
    ) -> [f32; 4] {
        let s = &self.sampler;
        // max then min: no panic on a state with min_lod > max_lod.
        #[allow(clippy::manual_clamp)]
        let lambda = (lambda_base + s.lod_bias + shader_bias)
            .max(s.min_lod)
            .min(s.max_lod);
        let lambda = if lambda.is_nan() {
            s.min_lod.max(0.0)
        } else {
            lambda
        };
        // The switch-over point c: 0.5 only for a linear magnification with
        // a nearest-mipmapped minification (GL 4.6 §8.15).
        let c = if s.mag_filter == Filter::Linear
            && s.mipmap == Some(Filter::Nearest)
            && s.min_filter == Filter::Nearest
        {
            0.5
        } else {
            0.0
        };
        let (base, last) = (self.base(), self.last_level());
        if lambda <= c {
            return self.filtered(levels, base, s.mag_filter, st, offset, reference);
        }
        match s.mipmap {
            None => self.filtered(levels, base, s.min_filter, st, offset, reference),
            Some(Filter::Nearest) => {
                let d = if lambda <= 0.5 {
                    base
                } else {
                    (base as f32 + (lambda + 0.5).ceil() - 1.0).min(last as f32) as usize
                };
                self.filtered(levels, d, s.min_filter, st, offset, reference)
            }
            Some(Filter::Linear) => {
                let q = last as f32;
                if base as f32 + lambda >= q {
                    return self.filtered(levels, last, s.min_filter, st, offset, reference);
                }
                let d1 = base + lambda.floor() as usize;
                let d2 = (d1 + 1).min(last);
                let f = lambda.fract();
                let a = self.filtered(levels, d1, s.min_filter, st, offset, reference);
                let b = self.filtered(levels, d2, s.min_filter, st, offset, reference);
                std::array::from_fn(|i| (1.0 - f) * a[i] + f * b[i])
            }
        }
    }

    /// Within one level: nearest or bilinear.
    fn filtered(
        &self,
        levels: &[Level],
        level: usize,
        filter: Filter,
        st: [f32; 2],
        offset: [i32; 2],
        reference: Option<f32>,
    ) -> [f32; 4] {
        let Some(l) = levels.get(level).filter(|l| l.width > 0 && l.height > 0) else {
            return [0.0; 4];
        };
        let (w, h) = (l.width as i64, l.height as i64);
        let u = st[0] * l.width as f32;
        let v = st[1] * l.height as f32;
        let reference = reference.map(|r| {
            if self.fixed_point_depth {
                r.clamp(0.0, 1.0)
            } else {
                r
            }
        });
        let texel = |i: i64, j: i64| -> [f32; 4] {
            let (i, j) = (i + i64::from(offset[0]), j + i64::from(offset[1]));
            let wrapped = (
                wrap(self.sampler.wrap_s, i, w),
                wrap(self.sampler.wrap_t, j, h),
            );
            let t = match wrapped {
                (Some(x), Some(y)) => l.texel(x as u32, y as u32),
                _ => self.sampler.border,
            };
            match (reference, self.sampler.compare) {
                (Some(r), Some(cmp)) => {
                    let lit = if cmp.passes(r, t[0]) { 1.0 } else { 0.0 };
                    [lit, lit, lit, 1.0]
                }
                _ => t,
            }
        };
        match filter {
            Filter::Nearest => texel(u.floor() as i64, v.floor() as i64),
            Filter::Linear => {
                let (x, y) = (u - 0.5, v - 0.5);
                let (i0, j0) = (x.floor() as i64, y.floor() as i64);
                let (a, b) = (x - x.floor(), y - y.floor());
                let (t00, t10, t01, t11) = (
                    texel(i0, j0),
                    texel(i0 + 1, j0),
                    texel(i0, j0 + 1),
                    texel(i0 + 1, j0 + 1),
                );
                std::array::from_fn(|c| {
                    (1.0 - a) * (1.0 - b) * t00[c]
                        + a * (1.0 - b) * t10[c]
                        + (1.0 - a) * b * t01[c]
                        + a * b * t11[c]
                })
            }
        }
    }
}

/// How λ comes from the derivatives. GL allows approximations of its
/// formula; a probe matches a driver only with the driver's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LodFormula {
    /// GL's: log2 of the larger of the two axes' Euclidean lengths.
    #[default]
    Exact,
    /// Mesa's llvmpipe (measured, tests/probe_gpu.rs): ½·log2 of the larger
    /// squared length, with log2 taken piecewise linearly between powers
    /// of two (exponent + mantissa − 1). Up to 0.043 below `Exact`.
    Llvmpipe,
}

/// log2 as exponent + (mantissa − 1): exact at powers of two, linear
/// between them.
fn fast_log2(x: f32) -> f32 {
    if x.is_nan() || x <= 0.0 || x.is_infinite() {
        return x.log2();
    }
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    if exponent == -127 {
        // Subnormal: far below any level's switch-over.
        return x.log2();
    }
    let mantissa = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    exponent as f32 + mantissa - 1.0
}

/// An integer texel index brought into `0..size`; `None` for the border.
fn wrap(mode: Wrap, i: i64, size: i64) -> Option<i64> {
    Some(match mode {
        Wrap::Repeat => i.rem_euclid(size),
        Wrap::ClampToEdge => i.clamp(0, size - 1),
        Wrap::ClampToBorder => {
            if !(0..size).contains(&i) {
                return None;
            }
            i
        }
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * size);
            if m < size { m } else { 2 * size - 1 - m }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(values: &[f32], sampler: SamplerState) -> Texture {
        let texels = values.iter().map(|&v| [v, 0.0, 0.0, 1.0]).collect();
        Texture::from_levels(
            vec![Level {
                width: values.len() as u32,
                height: 1,
                texels,
            }],
            sampler,
        )
        .unwrap()
    }

    #[test]
    fn wrap_modes_fold_indices_as_gl_says() {
        assert_eq!(wrap(Wrap::Repeat, -1, 4), Some(3));
        assert_eq!(wrap(Wrap::Repeat, 9, 4), Some(1));
        assert_eq!(wrap(Wrap::ClampToEdge, -3, 4), Some(0));
        assert_eq!(wrap(Wrap::ClampToEdge, 7, 4), Some(3));
        assert_eq!(wrap(Wrap::ClampToBorder, 4, 4), None);
        // Mirrored: 0 1 2 3 | 3 2 1 0 | 0 1 …
        let mirrored: Vec<i64> = (-2..10)
            .filter_map(|i| wrap(Wrap::MirroredRepeat, i, 4))
            .collect();
        assert_eq!(mirrored, vec![1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0, 1]);
    }

    #[test]
    fn nearest_and_border_lookups() {
        let nearest = SamplerState {
            mag_filter: Filter::Nearest,
            min_filter: Filter::Nearest,
            mipmap: None,
            wrap_s: Wrap::ClampToBorder,
            border: [9.0, 9.0, 9.0, 9.0],
            ..SamplerState::default()
        };
        let t = row(&[1.0, 2.0, 3.0, 4.0], nearest);
        assert_eq!(t.sample([0.6, 0.5], 0.0, 0.0, [0, 0], None)[0], 3.0);
        assert_eq!(t.sample([1.1, 0.5], 0.0, 0.0, [0, 0], None)[0], 9.0);
        assert!(!t.needs_lod());
    }

    #[test]
    fn levels_blend_linearly_between_mips_and_clamp_at_the_last() {
        let t = Texture::from_levels(
            vec![
                Level {
                    width: 2,
                    height: 2,
                    texels: vec![[0.0; 4]; 4],
                },
                Level {
                    width: 1,
                    height: 1,
                    texels: vec![[1.0; 4]],
                },
            ],
            SamplerState::default(),
        )
        .unwrap();
        assert!(t.needs_lod());
        assert_eq!(t.sample([0.5, 0.5], 0.25, 0.0, [0, 0], None)[0], 0.25);
        assert_eq!(t.sample([0.5, 0.5], 5.0, 0.0, [0, 0], None)[0], 1.0);
        assert_eq!(t.sample([0.5, 0.5], 0.0, 0.5, [0, 0], None)[0], 0.5);
        assert_eq!(t.sample([0.5, 0.5], -3.0, 0.0, [0, 0], None)[0], 0.0);
        // ρ = 2 texels across: λ = 1.
        assert_eq!(
            t.lod_from_derivatives([1.0, 0.0], [0.0, 0.5], LodFormula::Exact),
            1.0
        );
        assert_eq!(
            t.lod_from_derivatives([1.0, 0.0], [0.0, 0.5], LodFormula::Llvmpipe),
            1.0
        );
        // ρ = 1.344 texels: log2 gives 0.4265; llvmpipe ½·(1.806 − 1) = 0.4032.
        let l = t.lod_from_derivatives([0.672, 0.0], [0.0, 0.0], LodFormula::Llvmpipe);
        assert!((l - 0.403_17).abs() < 1e-4, "{l}");
        let bad = SamplerState {
            min_lod: 3.0,
            max_lod: 1.0,
            ..SamplerState::default()
        };
        let t = Texture { sampler: bad, ..t };
        // min_lod > max_lod: no panic; λ = max_lod.
        assert_eq!(t.sample([0.5, 0.5], 0.0, 0.0, [0, 0], None)[0], 1.0);
    }

    #[test]
    fn box_mipmaps_average_down_to_one_texel() {
        let t = row(&[0.0, 1.0, 2.0, 3.0], SamplerState::default()).with_box_mipmaps();
        let sizes: Vec<(u32, u32)> = t.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, vec![(4, 1), (2, 1), (1, 1)]);
        assert_eq!(t.levels[1].texels[1][0], 2.5);
        assert_eq!(t.levels[2].texels[0][0], 1.5);
        assert_eq!(t.size(1), Some([2, 1]));
        assert_eq!(t.size(3), None);
        assert_eq!(t.fetch(1, 0, 1).map(|x| x[0]), Some(2.5));
        assert_eq!(t.fetch(-1, 0, 0), None);
    }
}
