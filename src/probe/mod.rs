//! The pixel probe: a naga IR interpreter that recomputes, on the CPU, what
//! a fragment shader computed at one pixel, line by line (docs/PROBE.md).
//!
//! It needs only naga's validated module (no GL): the `probe` feature,
//! which the workbench enables, adds it to the validator alone.
//!
//! The flow an integrator follows for one pixel: find the triangle under
//! it, run [`run_vertex`] on its three vertices, interpolate each varying
//! ([`value::interpolate`], with perspective-correct barycentrics unless
//! the varying is `noperspective`, the provoking vertex's value if `flat`)
//! at the pixel and at its three quad neighbours ([`Quad::around`]), then
//! [`run_fragment`].
//!
//! **Uniforms** are given by the user's names, as reflection
//! (`glsl::reflect`) names them: [`Uniforms::set`]. The bridge carries a
//! loose `uniform vec3 x;` as a uniform block `_sl_u_x { vec3 x; }` (a
//! member of a nameless global), a loose `bool`, `bvec`, `matCx2` or struct
//! uniform as a private global of its own name (GL sets it; in the IR
//! nothing does), a sampler as a texture global of its name plus a sampler
//! global `_sl_s_<name>`, and leaves members of the user's own blocks in
//! their blocks. [`Uniforms`] maps a name to whichever of these holds it.

pub mod interp;
pub mod math;
pub mod text;
pub mod texture;
pub mod trace;
pub mod value;

use std::collections::HashMap;
use std::sync::Arc;

use naga::{AddressSpace, Binding, BuiltIn, Handle, Interpolation, Module, ShaderStage, TypeInner};

pub use interp::{Derivatives, LANES, Stop, StopKind};
pub use text::{expression_text, function_of};
pub use texture::Texture;
pub use trace::{Flag, FlagKind, SpanMap, Trace, TraceEntry};
pub use value::{Scalar, Value};

use crate::glsl::bridge::PREFIX;
use interp::{Machine, Setup};

/// Why a probe could not start: the inputs do not fit the module.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InputError {
    #[error("the module has no {stage:?} entry point `{name}`")]
    NoEntryPoint { name: String, stage: ShaderStage },
    #[error("the shader has no uniform `{0}`")]
    NoSuchUniform(String),
    #[error("`{name}` is a {expected}; the value given does not fit it")]
    WrongType { name: String, expected: String },
    #[error("no value was given for the input `{0}` (lane {1})")]
    MissingInput(String, usize),
    #[error("naga's validator rejected the module: {0}")]
    Invalid(String),
}

/// naga's analysis of a module, which the probe takes beside it
/// (`glsl::validate` keeps the module only).
pub fn analyse(module: &Module) -> Result<naga::valid::ModuleInfo, InputError> {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
    .map_err(|e| InputError::Invalid(e.as_inner().to_string()))
}

/// Where a uniform lives in the module.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    /// A member of a uniform block global.
    Member(Handle<naga::GlobalVariable>, u32),
    /// A whole global (a private one standing for a uniform, or a block).
    Global(Handle<naga::GlobalVariable>),
    /// A texture global.
    Texture(Handle<naga::GlobalVariable>),
}

/// The uniform values and textures of one draw, by the user's names.
#[derive(Debug, Clone)]
pub struct Uniforms<'m> {
    module: &'m Module,
    slots: HashMap<String, Slot>,
    values: HashMap<Handle<naga::GlobalVariable>, Value>,
    textures: HashMap<Handle<naga::GlobalVariable>, Arc<Texture>>,
}

impl<'m> Uniforms<'m> {
    /// Every uniform of `module` at GL's initial value, zero. `renames` are
    /// the bridge's `(bridged, user)` spellings (`Bridged::renames`), which
    /// name split sampler arrays and struct members (`tex[1]`,
    /// `material.diffuse`); pass `&[]` when there are none.
    pub fn new(module: &'m Module, renames: &[(String, String)]) -> Uniforms<'m> {
        let mut slots = HashMap::new();
        let user = |name: &str| -> String {
            renames
                .iter()
                .find(|(b, _)| b == name)
                .map_or_else(|| name.to_string(), |(_, u)| u.clone())
        };
        let interface = interface_names(module);
        for (h, g) in module.global_variables.iter() {
            match g.space {
                AddressSpace::Uniform => {
                    if let TypeInner::Struct { members, .. } = &module.types[g.ty].inner {
                        for (i, m) in members.iter().enumerate() {
                            if let Some(name) = &m.name {
                                slots
                                    .entry(name.clone())
                                    .or_insert(Slot::Member(h, i as u32));
                            }
                        }
                    }
                    if let Some(name) = &g.name {
                        slots.insert(name.clone(), Slot::Global(h));
                    }
                }
                AddressSpace::Private => {
                    // The stage's `in`s and `out`s are private globals too.
                    if let Some(name) = g.name.as_deref().filter(|n| {
                        !n.starts_with(PREFIX) && !n.starts_with("gl_") && !interface.contains(*n)
                    }) {
                        slots.entry(name.to_string()).or_insert(Slot::Global(h));
                    }
                }
                AddressSpace::Handle => {
                    if let (Some(name), TypeInner::Image { .. }) =
                        (&g.name, &module.types[g.ty].inner)
                    {
                        let name = user(name);
                        // A sampler array's element 0 goes by the array's name too.
                        if let Some(array) = name.strip_suffix("[0]") {
                            slots.insert(array.to_string(), Slot::Texture(h));
                        }
                        slots.insert(name, Slot::Texture(h));
                    }
                }
                _ => {}
            }
        }
        Uniforms {
            module,
            slots,
            values: HashMap::new(),
            textures: HashMap::new(),
        }
    }

    /// The names a value can be given for.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.slots.keys().map(String::as_str)
    }

    fn type_of(&self, slot: Slot) -> Option<Handle<naga::Type>> {
        let m = self.module;
        Some(match slot {
            Slot::Member(g, i) => match &m.types[m.global_variables[g].ty].inner {
                TypeInner::Struct { members, .. } => members.get(i as usize)?.ty,
                _ => return None,
            },
            Slot::Global(g) | Slot::Texture(g) => m.global_variables[g].ty,
        })
    }

    /// How many floats [`Uniforms::set_f32s`] takes for `name`.
    pub fn component_count(&self, name: &str) -> Option<usize> {
        match self.resolve(name)? {
            (Slot::Texture(_), ..) => None,
            (_, _, ty) => Some(count_components(self.module, ty)),
        }
    }

    /// Whether `name` is a sampler (set with [`Uniforms::set_texture`]).
    pub fn is_texture(&self, name: &str) -> bool {
        matches!(self.slots.get(name), Some(Slot::Texture(_)))
    }

    /// Whether the texture `name` is a depth texture (a shadow sampler in GLSL).
    pub fn is_depth_texture(&self, name: &str) -> bool {
        match self.slots.get(name) {
            Some(Slot::Texture(g)) => matches!(
                self.module.types[self.module.global_variables[*g].ty].inner,
                TypeInner::Image {
                    class: naga::ImageClass::Depth { .. },
                    ..
                }
            ),
            _ => false,
        }
    }

    /// The slot, path into it and type of a GL uniform name: a name
    /// [`Uniforms::names`] lists, or a part of one as GL names it
    /// (`material.albedo`, `lights[1].color`, `weights[2]`).
    fn resolve(&self, name: &str) -> Option<(Slot, Vec<u32>, Handle<naga::Type>)> {
        if let Some(slot) = self.slots.get(name) {
            return Some((*slot, Vec::new(), self.type_of(*slot)?));
        }
        let cut = name.find(['.', '['])?;
        let (root, mut rest) = name.split_at(cut);
        let slot = *self.slots.get(root)?;
        if matches!(slot, Slot::Texture(_)) {
            return None;
        }
        let types = &self.module.types;
        let mut ty = self.type_of(slot)?;
        let mut path = Vec::new();
        while !rest.is_empty() {
            if let Some(r) = rest.strip_prefix('[') {
                let close = r.find(']')?;
                let i: u32 = r[..close].trim().parse().ok()?;
                match types[ty].inner {
                    TypeInner::Array {
                        base,
                        size: naga::ArraySize::Constant(n),
                        ..
                    } if i < n.get() => {
                        path.push(i);
                        ty = base;
                    }
                    _ => return None,
                }
                rest = &r[close + 1..];
            } else {
                let r = rest.strip_prefix('.')?;
                let end = r.find(['.', '[']).unwrap_or(r.len());
                let TypeInner::Struct { members, .. } = &types[ty].inner else {
                    return None;
                };
                let i = members
                    .iter()
                    .position(|m| m.name.as_deref() == Some(&r[..end]))?;
                path.push(i as u32);
                ty = members[i].ty;
                rest = &r[end..];
            }
        }
        Some((slot, path, ty))
    }

    /// Sets a uniform (or a part of one, by its GL name) to a value of its type.
    pub fn set(&mut self, name: &str, value: Value) -> Result<(), InputError> {
        let (slot, path, ty) = self
            .resolve(name)
            .ok_or_else(|| InputError::NoSuchUniform(name.to_string()))?;
        let wrong = || InputError::WrongType {
            name: name.to_string(),
            expected: describe_type(self.module, ty),
        };
        let zero = Value::zero(self.module, ty).ok_or_else(wrong)?;
        if !same_shape(&zero, &value) {
            return Err(wrong());
        }
        let (g, full_path) = match slot {
            Slot::Member(g, i) => (g, std::iter::once(i).chain(path).collect::<Vec<u32>>()),
            Slot::Global(g) => (g, path),
            Slot::Texture(_) => return Err(wrong()),
        };
        let mut whole = match self.values.remove(&g) {
            Some(v) => v,
            None => match Value::zero(self.module, self.module.global_variables[g].ty) {
                Some(z) => z,
                None => return Err(wrong()),
            },
        };
        let ok = whole.set_path(&full_path, value);
        self.values.insert(g, whole);
        if ok { Ok(()) } else { Err(wrong()) }
    }

    /// Sets a uniform from its components as floats, in GLSL's order
    /// (matrices column by column, arrays element by element, struct
    /// members in order): bools are `!= 0`, integers are rounded. What the
    /// workbench keeps for a control.
    pub fn set_f32s(&mut self, name: &str, components: &[f32]) -> Result<(), InputError> {
        let (_, _, ty) = self
            .resolve(name)
            .ok_or_else(|| InputError::NoSuchUniform(name.to_string()))?;
        let mut rest = components;
        let value = from_f32s(self.module, ty, &mut rest).filter(|_| rest.is_empty());
        match value {
            Some(v) => self.set(name, v),
            None => Err(InputError::WrongType {
                name: name.to_string(),
                expected: format!(
                    "{} ({} components)",
                    describe_type(self.module, ty),
                    count_components(self.module, ty)
                ),
            }),
        }
    }

    /// Binds a texture (with its sampler state) to a sampler uniform; an
    /// `Arc` lets one decoded image serve every probe.
    pub fn set_texture(
        &mut self,
        name: &str,
        texture: impl Into<Arc<Texture>>,
    ) -> Result<(), InputError> {
        match self.slots.get(name) {
            Some(Slot::Texture(g)) => {
                self.textures.insert(*g, texture.into());
                Ok(())
            }
            Some(_) => Err(InputError::WrongType {
                name: name.to_string(),
                expected: "value, not a sampler".into(),
            }),
            None => Err(InputError::NoSuchUniform(name.to_string())),
        }
    }
}

/// The names of every entry point's inputs and outputs (and of the
/// matrices the bridge split into `_sl_<name>_c<i>` columns).
fn interface_names(module: &Module) -> std::collections::HashSet<String> {
    let mut names = std::collections::HashSet::new();
    for ep in &module.entry_points {
        let f = &ep.function;
        names.extend(f.arguments.iter().filter_map(|a| a.name.clone()));
        if let Some(r) = &f.result
            && let TypeInner::Struct { members, .. } = &module.types[r.ty].inner
        {
            names.extend(members.iter().filter_map(|m| m.name.clone()));
        }
    }
    let columns: Vec<String> = names
        .iter()
        .filter_map(|n| Some(n.strip_prefix(PREFIX)?.rsplit_once("_c")?.0.to_string()))
        .collect();
    names.extend(columns);
    names
}

fn same_shape(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Scalar(x), Value::Scalar(y)) => {
            std::mem::discriminant(x) == std::mem::discriminant(y)
        }
        (Value::Vector(x), Value::Vector(y)) => {
            x.len() == y.len()
                && std::mem::discriminant(&x.components()[0])
                    == std::mem::discriminant(&y.components()[0])
        }
        (Value::Matrix(x), Value::Matrix(y)) => x.columns == y.columns && x.rows == y.rows,
        (Value::Composite(x), Value::Composite(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same_shape(p, q))
        }
        _ => false,
    }
}

fn describe_type(module: &Module, ty: Handle<naga::Type>) -> String {
    match Value::zero(module, ty).as_ref().and_then(interp::type_name) {
        Some(n) => n,
        None => match &module.types[ty].inner {
            TypeInner::Array { .. } => "array".into(),
            TypeInner::Struct { .. } => module.types[ty]
                .name
                .clone()
                .unwrap_or_else(|| "struct".into()),
            TypeInner::Image { .. } => "sampler".into(),
            _ => "value the probe does not hold".into(),
        },
    }
}

fn count_components(module: &Module, ty: Handle<naga::Type>) -> usize {
    Value::zero(module, ty).map_or(0, |z| flatten_count(&z))
}

fn flatten_count(v: &Value) -> usize {
    match v {
        Value::Scalar(_) => 1,
        Value::Vector(x) => x.len(),
        Value::Matrix(m) => m.cols() * m.rows(),
        Value::Composite(items) => items.iter().map(flatten_count).sum(),
        _ => 0,
    }
}

/// A value of type `ty` from the front of `rest`, which it consumes.
pub fn from_f32s(module: &Module, ty: Handle<naga::Type>, rest: &mut &[f32]) -> Option<Value> {
    let zero = Value::zero(module, ty)?;
    fill(&zero, rest)
}

fn fill(shape: &Value, rest: &mut &[f32]) -> Option<Value> {
    let mut take = || -> Option<f32> {
        let (first, tail) = rest.split_first()?;
        *rest = tail;
        Some(*first)
    };
    let scalar = |s: Scalar, x: f32| match s {
        Scalar::F32(_) => Scalar::F32(x),
        Scalar::I32(_) => Scalar::I32(x.round() as i32),
        Scalar::U32(_) => Scalar::U32(x.round().max(0.0) as u32),
        Scalar::Bool(_) => Scalar::Bool(x != 0.0),
    };
    Some(match shape {
        Value::Scalar(s) => Value::Scalar(scalar(*s, take()?)),
        Value::Vector(v) => {
            let c: Option<Vec<Scalar>> = v
                .components()
                .iter()
                .map(|s| Some(scalar(*s, take()?)))
                .collect();
            Value::Vector(value::Vector::new(&c?)?)
        }
        Value::Matrix(m) => {
            let mut out = *m;
            for c in 0..m.cols() {
                for r in 0..m.rows() {
                    out.m[c][r] = take()?;
                }
            }
            Value::Matrix(out)
        }
        Value::Composite(items) => {
            Value::Composite(items.iter().map(|i| fill(i, rest)).collect::<Option<_>>()?)
        }
        _ => return None,
    })
}

/// Settings of a run.
#[derive(Debug, Clone, Copy)]
pub struct Options<'s> {
    /// Maps spans to the user's lines; without it, entries carry spans only.
    pub spans: Option<&'s SpanMap>,
    pub derivatives: Derivatives,
    /// The derivatives an implicit level of detail takes (GL lets them
    /// differ from `dFdx`'s).
    pub lod_derivatives: Derivatives,
    /// How λ comes from them.
    pub lod: texture::LodFormula,
    /// Loop iterations allowed in all, before the run stops ([`StopKind::Limit`]).
    pub loop_budget: u64,
}

impl Default for Options<'_> {
    /// GL's formulas: fine `dFdx`, a level of detail per quad from coarse
    /// derivatives with GL's exact λ.
    fn default() -> Self {
        Options {
            spans: None,
            derivatives: Derivatives::Fine,
            lod_derivatives: Derivatives::Coarse,
            lod: texture::LodFormula::Exact,
            loop_budget: 100_000,
        }
    }
}

impl<'s> Options<'s> {
    /// What Mesa's llvmpipe does (tests/probe_gpu.rs reproduces its
    /// derivatives exactly and its λ within 3·10⁻⁶): fine `dFdx`, coarse
    /// derivatives for the level of detail, its approximate λ. For CI and
    /// headless renders; pick by `GL_RENDERER`.
    pub fn llvmpipe() -> Options<'s> {
        Options {
            lod: texture::LodFormula::Llvmpipe,
            ..Options::default()
        }
    }
}

/// One invocation's fragment inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct FragmentLane {
    /// Varyings by the name the module gives the entry point's arguments
    /// (the vertex stage's [`Varying::name`]). A `mat3 TBN` the bridge
    /// split into `_sl_TBN_c0..2` may be given whole, as `TBN`.
    pub varyings: HashMap<String, Value>,
    /// `gl_FragCoord`: window x, y of the pixel centre (x + 0.5, y + 0.5,
    /// y up from the bottom), depth, and 1/w_clip.
    pub frag_coord: [f32; 4],
    pub front_facing: bool,
    pub primitive_id: u32,
}

impl FragmentLane {
    pub fn at(x: u32, y: u32) -> FragmentLane {
        FragmentLane {
            varyings: HashMap::new(),
            frag_coord: [x as f32 + 0.5, y as f32 + 0.5, 0.5, 1.0],
            front_facing: true,
            primitive_id: 0,
        }
    }
}

/// A 2×2 quad of fragments. Lane `i` is the pixel `(qx + (i & 1), qy + (i >> 1))`
/// of the quad whose lower-left pixel `(qx, qy)` has even coordinates (GL
/// window coordinates, y up), as a GPU groups them.
#[derive(Debug, Clone, PartialEq)]
pub struct Quad {
    pub lanes: [FragmentLane; LANES],
    /// The lane of the pixel asked about.
    pub probed: usize,
}

impl Quad {
    /// The quad holding pixel `(x, y)` (y up), each lane made by `lane`
    /// from its pixel.
    pub fn around(x: u32, y: u32, mut lane: impl FnMut(u32, u32) -> FragmentLane) -> Quad {
        let (qx, qy) = (x & !1, y & !1);
        Quad {
            lanes: std::array::from_fn(|i| lane(qx | (i as u32 & 1), qy | (i as u32 >> 1))),
            probed: ((x & 1) + 2 * (y & 1)) as usize,
        }
    }
}

impl Quad {
    /// Four copies of one fragment: every derivative is zero, which is
    /// right only where the shader takes none (or for a first look
    /// without the neighbours' inputs).
    pub fn uniform(lane: FragmentLane) -> Quad {
        Quad {
            lanes: std::array::from_fn(|_| lane.clone()),
            probed: 0,
        }
    }
}

/// An input of a stage's entry point, as an integrator interpolates it.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The argument's name in the module (`worldPos`, `_sl_TBN_c0`).
    pub name: String,
    pub location: Option<u32>,
    pub builtin: Option<BuiltIn>,
    /// `Flat`, `Linear` (`noperspective`) or `Perspective` (GLSL's default).
    pub interpolation: Option<Interpolation>,
    pub ty: Handle<naga::Type>,
}

/// The inputs of an entry point (a fragment shader's varyings, a vertex
/// shader's attributes): what [`FragmentLane::varyings`] and
/// [`VertexInput::attributes`] must hold.
pub fn inputs(
    module: &Module,
    entry_point: &str,
    stage: ShaderStage,
) -> Result<Vec<Input>, InputError> {
    let index = entry_index(module, entry_point, stage)?;
    Ok(module.entry_points[index]
        .function
        .arguments
        .iter()
        .map(|a| {
            let (location, builtin, interpolation) = binding_parts(a.binding.as_ref());
            Input {
                name: a.name.clone().unwrap_or_default(),
                location,
                builtin,
                interpolation,
                ty: a.ty,
            }
        })
        .collect())
}

/// One output of the entry point, at the probed lane.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// The member's name in the module (`fragColor`, `_sl_TBN_c0`).
    pub name: String,
    pub location: Option<u32>,
    pub builtin: Option<BuiltIn>,
    pub interpolation: Option<Interpolation>,
    pub value: Value,
}

/// What a fragment probe found.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeResult {
    /// The entry point's index in the module (for [`function_of`]).
    pub entry_point: usize,
    /// The outputs at the probed lane; empty when the run stopped or the
    /// fragment was discarded.
    pub outputs: Vec<Output>,
    /// The fragment was discarded at the probed lane.
    pub discarded: bool,
    pub trace: Trace,
    pub flags: Vec<Flag>,
    /// Why the run stopped, if it did (then `outputs` is empty and the
    /// trace ends where it stopped).
    pub not_modelled: Vec<Stop>,
}

impl ProbeResult {
    /// The colour output at `location`, as RGBA (missing components 0, alpha 1).
    pub fn color(&self, location: u32) -> Option<[f32; 4]> {
        let o = self.outputs.iter().find(|o| o.location == Some(location))?;
        let f = o.value.to_f32s()?;
        let mut c = [0.0, 0.0, 0.0, 1.0];
        for (slot, x) in c.iter_mut().zip(f) {
            *slot = x;
        }
        Some(c)
    }
}

fn entry_index(module: &Module, name: &str, stage: ShaderStage) -> Result<usize, InputError> {
    module
        .entry_points
        .iter()
        .position(|e| e.name == name && e.stage == stage)
        .ok_or_else(|| InputError::NoEntryPoint {
            name: name.to_string(),
            stage,
        })
}

/// An input argument's value from what the caller gave.
fn argument(name: Option<&str>, given: &HashMap<String, Value>) -> Option<Value> {
    let name = name?;
    if let Some(v) = given.get(name) {
        return Some(v.clone());
    }
    // `_sl_TBN_c1`: column 1 of the matrix varying `TBN`.
    let rest = name.strip_prefix(PREFIX)?;
    let (matrix, column) = rest.rsplit_once("_c")?;
    given.get(matrix)?.component(column.parse().ok()?)
}

fn setup<'a>(
    module: &'a Module,
    info: &'a naga::valid::ModuleInfo,
    stage: ShaderStage,
    uniforms: &'a Uniforms<'_>,
    options: &Options<'a>,
    probed_lane: usize,
    entry_index: usize,
) -> Setup<'a> {
    Setup {
        module,
        info,
        stage,
        textures: uniforms
            .textures
            .iter()
            .map(|(h, t)| (*h, t.as_ref()))
            .collect(),
        derivatives: options.derivatives,
        lod_derivatives: options.lod_derivatives,
        lod: options.lod,
        probed_lane,
        entry_index,
        spans: options.spans,
        loop_budget: options.loop_budget,
    }
}

/// A binding's location, built-in and interpolation (what [`Input`] and
/// [`Output`] show of it).
fn binding_parts(
    binding: Option<&Binding>,
) -> (Option<u32>, Option<BuiltIn>, Option<Interpolation>) {
    match binding {
        Some(Binding::Location {
            location,
            interpolation,
            ..
        }) => (Some(*location), None, *interpolation),
        Some(Binding::BuiltIn(b)) => (None, Some(*b), None),
        None => (None, None, None),
    }
}

fn outputs(
    module: &Module,
    result: Option<&naga::FunctionResult>,
    value: Option<&Value>,
) -> Vec<Output> {
    let (Some(result), Some(value)) = (result, value) else {
        return Vec::new();
    };
    match &module.types[result.ty].inner {
        TypeInner::Struct { members, .. } => members
            .iter()
            .enumerate()
            .filter_map(|(i, m)| {
                let (location, builtin, interpolation) = binding_parts(m.binding.as_ref());
                Some(Output {
                    name: m.name.clone().unwrap_or_default(),
                    location,
                    builtin,
                    interpolation,
                    value: value.component(i)?,
                })
            })
            .collect(),
        _ => {
            let (location, builtin, interpolation) = binding_parts(result.binding.as_ref());
            vec![Output {
                name: String::new(),
                location,
                builtin,
                interpolation,
                value: value.clone(),
            }]
        }
    }
}

/// Runs the fragment entry point `entry_point` on a quad and reports the
/// probed lane. `info` must be naga's analysis of this very module
/// ([`analyse`]), as naga's back ends require.
pub fn run_fragment(
    module: &Module,
    info: &naga::valid::ModuleInfo,
    entry_point: &str,
    quad: &Quad,
    uniforms: &Uniforms<'_>,
    options: &Options<'_>,
) -> Result<ProbeResult, InputError> {
    let index = entry_index(module, entry_point, ShaderStage::Fragment)?;
    let function = &module.entry_points[index].function;
    let mut args = Vec::with_capacity(function.arguments.len());
    for a in &function.arguments {
        let mut per_lane: [Option<Value>; LANES] = Default::default();
        for (lane, input) in quad.lanes.iter().enumerate() {
            per_lane[lane] = match &a.binding {
                Some(Binding::BuiltIn(BuiltIn::Position { .. })) => {
                    Some(Value::floats(&input.frag_coord))
                }
                Some(Binding::BuiltIn(BuiltIn::FrontFacing)) => {
                    Some(Value::from(input.front_facing))
                }
                Some(Binding::BuiltIn(BuiltIn::PrimitiveIndex)) => {
                    Some(Value::from(input.primitive_id))
                }
                _ => argument(a.name.as_deref(), &input.varyings),
            };
            if per_lane[lane].is_none() {
                let name = a.name.clone().unwrap_or_default();
                return Err(InputError::MissingInput(name, lane));
            }
        }
        args.push(per_lane);
    }
    let probed = quad.probed.min(LANES - 1);
    let s = setup(
        module,
        info,
        ShaderStage::Fragment,
        uniforms,
        options,
        probed,
        index,
    );
    Ok(finish(
        s,
        &uniforms.values,
        index,
        args,
        0b1111,
        |result, killed| {
            let discarded = killed & (1 << probed) != 0;
            let outputs = if discarded {
                Vec::new()
            } else {
                outputs(module, function.result.as_ref(), result[probed].as_ref())
            };
            (outputs, discarded)
        },
    ))
}

fn finish(
    s: Setup<'_>,
    values: &HashMap<Handle<naga::GlobalVariable>, Value>,
    index: usize,
    args: Vec<[Option<Value>; LANES]>,
    mask: interp::Mask,
    outputs: impl FnOnce(&[Option<Value>; LANES], interp::Mask) -> (Vec<Output>, bool),
) -> ProbeResult {
    let mut machine = match Machine::new(s, values) {
        Ok(m) => m,
        Err(stop) => {
            return ProbeResult {
                entry_point: index,
                outputs: Vec::new(),
                discarded: false,
                trace: Trace::default(),
                flags: Vec::new(),
                not_modelled: vec![stop],
            };
        }
    };
    let run = machine.run_entry(index, args, mask);
    let (outputs, discarded, stops) = match run {
        Ok(done) => {
            let (o, d) = outputs(&done.result, done.killed);
            (o, d, Vec::new())
        }
        Err(stop) => (Vec::new(), false, vec![stop]),
    };
    ProbeResult {
        entry_point: index,
        outputs,
        discarded,
        trace: std::mem::take(&mut machine.trace),
        flags: std::mem::take(&mut machine.flags),
        not_modelled: stops,
    }
}

/// One vertex's inputs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VertexInput {
    /// Attributes by name (`position`, `normal`, …), as the module names
    /// the entry point's arguments.
    pub attributes: HashMap<String, Value>,
    pub vertex_index: u32,
    pub instance_index: u32,
}

/// A varying the vertex stage wrote, for interpolation.
pub type Varying = Output;

/// What a vertex probe found: [`ProbeResult`] with the outputs of lane 0,
/// `gl_Position` among them ([`VertexResult::position`]).
pub type VertexResult = ProbeResult;

impl ProbeResult {
    /// `gl_Position` of a vertex probe.
    pub fn position(&self) -> Option<[f32; 4]> {
        let o = self
            .outputs
            .iter()
            .find(|o| matches!(o.builtin, Some(BuiltIn::Position { .. })))?;
        match o.value.to_f32s()?.as_slice() {
            [x, y, z, w] => Some([*x, *y, *z, *w]),
            _ => None,
        }
    }

    /// The fragment inputs these outputs give, by name (the varyings alone).
    pub fn varyings(&self) -> HashMap<String, Value> {
        self.outputs
            .iter()
            .filter(|o| o.location.is_some())
            .map(|o| (o.name.clone(), o.value.clone()))
            .collect()
    }
}

/// Runs the vertex entry point `entry_point` on one vertex.
pub fn run_vertex(
    module: &Module,
    info: &naga::valid::ModuleInfo,
    entry_point: &str,
    input: &VertexInput,
    uniforms: &Uniforms<'_>,
    options: &Options<'_>,
) -> Result<VertexResult, InputError> {
    let index = entry_index(module, entry_point, ShaderStage::Vertex)?;
    let function = &module.entry_points[index].function;
    let mut args = Vec::with_capacity(function.arguments.len());
    for a in &function.arguments {
        let v = match &a.binding {
            Some(Binding::BuiltIn(BuiltIn::VertexIndex)) => Some(Value::from(input.vertex_index)),
            Some(Binding::BuiltIn(BuiltIn::InstanceIndex)) => {
                Some(Value::from(input.instance_index))
            }
            _ => argument(a.name.as_deref(), &input.attributes),
        };
        if v.is_none() {
            let name = a.name.clone().unwrap_or_default();
            return Err(InputError::MissingInput(name, 0));
        }
        let mut per_lane: [Option<Value>; LANES] = Default::default();
        per_lane[0] = v;
        args.push(per_lane);
    }
    let s = setup(
        module,
        info,
        ShaderStage::Vertex,
        uniforms,
        options,
        0,
        index,
    );
    Ok(finish(
        s,
        &uniforms.values,
        index,
        args,
        0b0001,
        |result, _| {
            (
                outputs(module, function.result.as_ref(), result[0].as_ref()),
                false,
            )
        },
    ))
}
