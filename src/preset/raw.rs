//! The preset as written: serde structs that mirror the TOML one to one,
//! with no defaults applied. `build` turns them into the public types.

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Unexpected, Visitor};
use toml::Spanned;

use super::types::{GridKind, PassKind, UniformValue};

/// A finite number; an integer is accepted where a float is expected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Num(pub f32);

/// Exactly three numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct V3(pub [f32; 3]);

/// A number (all three axes) or three numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scale(pub [f32; 3]);

/// A non-negative integer that fits in `u32`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Count(pub u32);

fn finite<E: de::Error>(v: f64, exp: &dyn de::Expected) -> Result<f32, E> {
    let f = v as f32;
    if f.is_finite() {
        Ok(f)
    } else {
        Err(E::invalid_value(Unexpected::Float(v), exp))
    }
}

struct NumVisitor;

impl<'de> Visitor<'de> for NumVisitor {
    type Value = f32;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number")
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f32, E> {
        Ok(v as f32)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f32, E> {
        Ok(v as f32)
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f32, E> {
        finite(v, &"a finite number")
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumVisitor).map(Num)
    }
}

/// Reads a sequence that must hold exactly three numbers.
fn three<'de, A: SeqAccess<'de>>(mut seq: A, exp: &dyn de::Expected) -> Result<[f32; 3], A::Error> {
    let mut out = [0.0; 3];
    let mut n = 0usize;
    while let Some(Num(v)) = seq.next_element::<Num>()? {
        if n < 3 {
            out[n] = v;
        }
        n += 1;
    }
    if n == 3 {
        Ok(out)
    } else {
        Err(de::Error::invalid_length(n, exp))
    }
}

struct V3Visitor;

impl<'de> Visitor<'de> for V3Visitor {
    type Value = [f32; 3];
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of 3 numbers")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<[f32; 3], A::Error> {
        three(seq, &self)
    }
}

impl<'de> Deserialize<'de> for V3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(V3Visitor).map(V3)
    }
}

struct ScaleVisitor;

impl<'de> Visitor<'de> for ScaleVisitor {
    type Value = [f32; 3];
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number or an array of 3 numbers")
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<[f32; 3], E> {
        Ok([v as f32; 3])
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<[f32; 3], E> {
        Ok([v as f32; 3])
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<[f32; 3], E> {
        finite(v, &"a finite number").map(|f| [f; 3])
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<[f32; 3], A::Error> {
        three(seq, &"an array of 3 numbers")
    }
}

impl<'de> Deserialize<'de> for Scale {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ScaleVisitor).map(Scale)
    }
}

struct CountVisitor;

impl<'de> Visitor<'de> for CountVisitor {
    type Value = u32;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a whole number")
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<u32, E> {
        u32::try_from(v).map_err(|_| E::invalid_value(Unexpected::Signed(v), &"a whole number ≥ 0"))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<u32, E> {
        u32::try_from(v).map_err(|_| E::invalid_value(Unexpected::Unsigned(v), &"a smaller number"))
    }
}

impl<'de> Deserialize<'de> for Count {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(CountVisitor).map(Count)
    }
}

struct UniformVisitor;

/// Most numbers a uniform default may hold (a mat4).
pub(crate) const MAX_UNIFORM_LEN: usize = 16;

impl<'de> Visitor<'de> for UniformVisitor {
    type Value = UniformValue;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number, a boolean or an array of numbers")
    }
    fn visit_bool<E: de::Error>(self, v: bool) -> Result<UniformValue, E> {
        Ok(UniformValue::Bool(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<UniformValue, E> {
        Ok(UniformValue::Int(v))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<UniformValue, E> {
        i64::try_from(v)
            .map(UniformValue::Int)
            .map_err(|_| E::invalid_value(Unexpected::Unsigned(v), &"a smaller number"))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<UniformValue, E> {
        finite(v, &"a finite number").map(UniformValue::Float)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<UniformValue, A::Error> {
        let mut out = Vec::new();
        while let Some(Num(v)) = seq.next_element::<Num>()? {
            out.push(v);
        }
        if out.is_empty() || out.len() > MAX_UNIFORM_LEN {
            return Err(de::Error::invalid_length(
                out.len(),
                &"an array of 1 to 16 numbers",
            ));
        }
        Ok(UniformValue::Vector(out))
    }
}

impl<'de> Deserialize<'de> for UniformValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UniformVisitor)
    }
}

/// A string that keeps where it was written (file paths, material names).
pub(crate) type Text = Spanned<String>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawPreset {
    pub name: String,
    pub description: Option<String>,
    pub shader_dir: Option<Text>,
    pub pass: Vec<RawPass>,
    pub camera: Option<RawCamera>,
    pub light: Option<RawLight>,
    pub environment: Option<RawEnvironment>,
    #[serde(default)]
    pub materials: BTreeMap<String, RawMaterial>,
    #[serde(default)]
    pub object: Vec<RawObject>,
    pub grid: Option<RawGrid>,
    #[serde(default)]
    pub uniforms: BTreeMap<String, UniformValue>,
    pub shadow: Option<RawShadow>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawPass {
    pub kind: PassKind,
    pub vertex: Option<Text>,
    pub fragment: Option<Text>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawCamera {
    pub target: Option<V3>,
    pub distance: Option<Num>,
    pub yaw: Option<Num>,
    pub pitch: Option<Num>,
    pub fov: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawLight {
    pub direction: Option<V3>,
    pub azimuth: Option<Num>,
    pub elevation: Option<Num>,
    pub color: Option<V3>,
    pub intensity: Option<Num>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case", expecting = "an environment kind string")]
pub(crate) enum EnvKind {
    Procedural,
    File,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawEnvironment {
    pub kind: Option<EnvKind>,
    pub path: Option<Text>,
    pub sun_direction: Option<V3>,
    pub intensity: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawMaterial {
    pub ambient: Option<V3>,
    pub diffuse: Option<V3>,
    pub specular: Option<V3>,
    pub shininess: Option<Num>,
    pub albedo: Option<V3>,
    pub metallic: Option<Num>,
    pub roughness: Option<Num>,
    pub ao: Option<Num>,
    pub emissive: Option<V3>,
    pub diffuse_map: Option<Text>,
    pub specular_map: Option<Text>,
    pub normal_map: Option<Text>,
    pub emissive_map: Option<Text>,
    pub metallic_map: Option<Text>,
    pub roughness_map: Option<Text>,
    pub ao_map: Option<Text>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case", expecting = "a shape string")]
pub(crate) enum ShapeKind {
    Sphere,
    Plane,
    Cube,
    Model,
}

impl ShapeKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ShapeKind::Sphere => "sphere",
            ShapeKind::Plane => "plane",
            ShapeKind::Cube => "cube",
            ShapeKind::Model => "model",
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawObject {
    pub name: Option<String>,
    pub shape: ShapeKind,
    pub material: Option<Text>,
    pub position: Option<V3>,
    pub rotation: Option<V3>,
    pub scale: Option<Scale>,
    pub model: Option<Text>,
    pub radius: Option<Num>,
    pub segments: Option<Count>,
    pub rings: Option<Count>,
    pub size: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawGrid {
    pub kind: Option<GridKind>,
    pub rows: Option<Count>,
    pub cols: Option<Count>,
    pub spacing: Option<Num>,
    pub radius: Option<Num>,
    pub center: Option<V3>,
    pub material: Option<Text>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub(crate) struct RawShadow {
    pub map_size: Option<Count>,
    pub bias_max: Option<Num>,
    pub bias_min: Option<Num>,
    pub pcf: Option<bool>,
    pub cull_front: Option<bool>,
}
