//! Materials carrying both Blinn-Phong and metallic-roughness parameters, so
//! one scene can be rendered by either lighting model and compared.
//!
//! Texture slots are optional; an empty slot is bound to a 1x1 texture of
//! [`default_texel`], chosen so that "map * factor" leaves the factor
//! unchanged. Shaders can therefore always sample every map.

use std::path::PathBuf;

use glam::Vec3;

/// A texture file referenced by a material. `srgb` says whether the GL side
/// should upload it as `GL_SRGB8_ALPHA8` (colour data) or as linear data.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TextureRef {
    pub path: PathBuf,
    pub srgb: bool,
}

impl TextureRef {
    /// A reference with the colour space the slot implies.
    pub fn for_slot(path: impl Into<PathBuf>, slot: TextureSlot) -> Self {
        Self {
            path: path.into(),
            srgb: slot.is_srgb(),
        }
    }
}

/// The texture maps a material can have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TextureSlot {
    /// Diffuse colour for Blinn-Phong, albedo for PBR.
    #[default]
    Diffuse,
    Specular,
    /// Tangent-space normal map (+Z out of the surface, +X along T, +Y along B).
    Normal,
    Emissive,
    Metallic,
    Roughness,
    Ao,
}

impl TextureSlot {
    pub const ALL: [TextureSlot; 7] = [
        TextureSlot::Diffuse,
        TextureSlot::Specular,
        TextureSlot::Normal,
        TextureSlot::Emissive,
        TextureSlot::Metallic,
        TextureSlot::Roughness,
        TextureSlot::Ao,
    ];

    /// Lower-case name, stable for UI and config use.
    pub fn name(self) -> &'static str {
        match self {
            TextureSlot::Diffuse => "diffuse",
            TextureSlot::Specular => "specular",
            TextureSlot::Normal => "normal",
            TextureSlot::Emissive => "emissive",
            TextureSlot::Metallic => "metallic",
            TextureSlot::Roughness => "roughness",
            TextureSlot::Ao => "ao",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Colour maps are authored in sRGB; data maps (normal, metallic,
    /// roughness, ao) are linear and must not be decoded.
    pub fn is_srgb(self) -> bool {
        matches!(
            self,
            TextureSlot::Diffuse | TextureSlot::Specular | TextureSlot::Emissive
        )
    }

    pub fn default_texel(self) -> [u8; 4] {
        default_texel(self)
    }
}

/// The RGBA8 value of the 1x1 fallback texture for an empty slot: white for
/// maps that multiply a factor (colour, specular, metallic, roughness, ao),
/// a flat tangent-space normal (0, 0, 1) for normal maps, black for emissive
/// so that a missing emissive map adds nothing.
pub fn default_texel(slot: TextureSlot) -> [u8; 4] {
    match slot {
        TextureSlot::Normal => [128, 128, 255, 255],
        TextureSlot::Emissive => [0, 0, 0, 255],
        _ => [255, 255, 255, 255],
    }
}

/// Optional texture per slot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TextureSlots {
    pub diffuse: Option<TextureRef>,
    pub specular: Option<TextureRef>,
    pub normal: Option<TextureRef>,
    pub emissive: Option<TextureRef>,
    pub metallic: Option<TextureRef>,
    pub roughness: Option<TextureRef>,
    pub ao: Option<TextureRef>,
}

impl TextureSlots {
    pub fn get(&self, slot: TextureSlot) -> Option<&TextureRef> {
        match slot {
            TextureSlot::Diffuse => self.diffuse.as_ref(),
            TextureSlot::Specular => self.specular.as_ref(),
            TextureSlot::Normal => self.normal.as_ref(),
            TextureSlot::Emissive => self.emissive.as_ref(),
            TextureSlot::Metallic => self.metallic.as_ref(),
            TextureSlot::Roughness => self.roughness.as_ref(),
            TextureSlot::Ao => self.ao.as_ref(),
        }
    }

    pub fn get_mut(&mut self, slot: TextureSlot) -> &mut Option<TextureRef> {
        match slot {
            TextureSlot::Diffuse => &mut self.diffuse,
            TextureSlot::Specular => &mut self.specular,
            TextureSlot::Normal => &mut self.normal,
            TextureSlot::Emissive => &mut self.emissive,
            TextureSlot::Metallic => &mut self.metallic,
            TextureSlot::Roughness => &mut self.roughness,
            TextureSlot::Ao => &mut self.ao,
        }
    }

    pub fn set(&mut self, slot: TextureSlot, tex: Option<TextureRef>) {
        *self.get_mut(slot) = tex;
    }

    /// The filled slots, in [`TextureSlot::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (TextureSlot, &TextureRef)> + '_ {
        TextureSlot::ALL
            .into_iter()
            .filter_map(move |s| self.get(s).map(|t| (s, t)))
    }
}

/// Surface parameters. `ambient`/`diffuse`/`specular`/`shininess` feed
/// Blinn-Phong; `albedo`/`metallic`/`roughness`/`ao` feed PBR; `emissive`
/// is added by both. Colours are linear.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    /// Blinn-Phong exponent.
    pub shininess: f32,
    pub albedo: Vec3,
    pub metallic: f32,
    /// Perceptual roughness (the shader squares it for GGX alpha).
    pub roughness: f32,
    pub ao: f32,
    pub emissive: Vec3,
    pub textures: TextureSlots,
}

impl Default for Material {
    /// A mid-grey dielectric, so an unmaterialed mesh is clearly lit but
    /// neither black nor blown out.
    fn default() -> Self {
        let grey = Vec3::splat(0.8);
        Self {
            name: "default".into(),
            ambient: Vec3::splat(0.1),
            diffuse: grey,
            specular: Vec3::splat(0.5),
            shininess: 32.0,
            albedo: grey,
            metallic: 0.0,
            roughness: 0.5,
            ao: 1.0,
            emissive: Vec3::ZERO,
            textures: TextureSlots::default(),
        }
    }
}

impl Material {
    pub fn named(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_texels() {
        assert_eq!(default_texel(TextureSlot::Normal), [128, 128, 255, 255]);
        assert_eq!(default_texel(TextureSlot::Emissive), [0, 0, 0, 255]);
        for s in [
            TextureSlot::Diffuse,
            TextureSlot::Specular,
            TextureSlot::Metallic,
            TextureSlot::Roughness,
            TextureSlot::Ao,
        ] {
            assert_eq!(s.default_texel(), [255; 4]);
        }
    }

    #[test]
    fn slot_names_round_trip_and_colour_spaces() {
        for s in TextureSlot::ALL {
            assert_eq!(TextureSlot::from_name(s.name()), Some(s));
        }
        let srgb: Vec<_> = TextureSlot::ALL
            .into_iter()
            .filter(|s| s.is_srgb())
            .collect();
        assert_eq!(
            srgb,
            [
                TextureSlot::Diffuse,
                TextureSlot::Specular,
                TextureSlot::Emissive
            ]
        );
    }

    #[test]
    fn slots_get_set_iter() {
        let mut t = TextureSlots::default();
        assert_eq!(t.iter().count(), 0);
        t.set(
            TextureSlot::Normal,
            Some(TextureRef::for_slot("n.png", TextureSlot::Normal)),
        );
        t.set(
            TextureSlot::Diffuse,
            Some(TextureRef::for_slot("d.png", TextureSlot::Diffuse)),
        );
        let v: Vec<_> = t.iter().map(|(s, r)| (s, r.srgb)).collect();
        assert_eq!(
            v,
            [(TextureSlot::Diffuse, true), (TextureSlot::Normal, false)]
        );
    }

    #[test]
    fn default_material() {
        let m = Material::default();
        assert_eq!(
            (m.metallic, m.roughness, m.ao, m.shininess),
            (0.0, 0.5, 1.0, 32.0)
        );
        assert_eq!(m.emissive, Vec3::ZERO);
    }
}
