//! The values the interpreter computes: GLSL's scalars, vectors, matrices,
//! arrays and structs, plus pointers and opaque resources (naga's IR
//! passes images and samplers around as values).

use std::fmt;

use naga::{Handle, Module, ScalarKind, TypeInner};

/// One component: the four GLSL 3.30 scalar types.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scalar {
    F32(f32),
    I32(i32),
    U32(u32),
    Bool(bool),
}

impl Scalar {
    /// The zero of a naga scalar type; `None` for widths GLSL 3.30 lacks.
    pub fn zero(s: naga::Scalar) -> Option<Scalar> {
        Some(match (s.kind, s.width) {
            (ScalarKind::Float, 4) => Scalar::F32(0.0),
            (ScalarKind::Sint, 4) => Scalar::I32(0),
            (ScalarKind::Uint, 4) => Scalar::U32(0),
            (ScalarKind::Bool, _) => Scalar::Bool(false),
            _ => return None,
        })
    }

    pub fn as_f32(self) -> Option<f32> {
        match self {
            Scalar::F32(x) => Some(x),
            _ => None,
        }
    }

    pub fn as_bool(self) -> Option<bool> {
        match self {
            Scalar::Bool(b) => Some(b),
            _ => None,
        }
    }

    /// The value of an integer scalar as i64 (index arithmetic).
    pub fn as_index(self) -> Option<i64> {
        match self {
            Scalar::I32(i) => Some(i64::from(i)),
            Scalar::U32(u) => Some(i64::from(u)),
            _ => None,
        }
    }

    pub fn is_finite(self) -> bool {
        !matches!(self, Scalar::F32(x) if !x.is_finite())
    }

    fn same_kind(self, other: Scalar) -> bool {
        std::mem::discriminant(&self) == std::mem::discriminant(&other)
    }
}

impl fmt::Display for Scalar {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Scalar::F32(x) => {
                if x.is_finite() && x.fract() == 0.0 && x.abs() < 1e9 {
                    write!(f, "{x:.1}")
                } else {
                    write!(f, "{x}")
                }
            }
            Scalar::I32(i) => write!(f, "{i}"),
            Scalar::U32(u) => write!(f, "{u}u"),
            Scalar::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// A vector of 2 to 4 components of one scalar type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vector {
    len: u8,
    components: [Scalar; 4],
}

impl Vector {
    /// `None` unless there are 2 to 4 components of one kind.
    pub fn new(components: &[Scalar]) -> Option<Vector> {
        let first = *components.first()?;
        if !(2..=4).contains(&components.len()) || components.iter().any(|c| !c.same_kind(first)) {
            return None;
        }
        let mut all = [first; 4];
        all[..components.len()].copy_from_slice(components);
        Some(Vector {
            len: components.len() as u8,
            components: all,
        })
    }

    pub fn of_f32(components: &[f32]) -> Option<Vector> {
        let s: Vec<Scalar> = components.iter().map(|&x| Scalar::F32(x)).collect();
        Vector::new(&s)
    }

    pub fn components(&self) -> &[Scalar] {
        &self.components[..self.len as usize]
    }

    pub fn len(&self) -> usize {
        self.len as usize
    }

    pub fn is_empty(&self) -> bool {
        false
    }

    pub(crate) fn set(&mut self, i: usize, s: Scalar) -> bool {
        if i < self.len() && s.same_kind(self.components[0]) {
            self.components[i] = s;
            true
        } else {
            false
        }
    }
}

/// A column-major matrix of f32 (GLSL 3.30 has no other): `columns[c][r]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Matrix {
    pub columns: u8,
    pub rows: u8,
    pub m: [[f32; 4]; 4],
}

impl Matrix {
    pub fn new(columns: usize, rows: usize) -> Option<Matrix> {
        ((2..=4).contains(&columns) && (2..=4).contains(&rows)).then_some(Matrix {
            columns: columns as u8,
            rows: rows as u8,
            m: [[0.0; 4]; 4],
        })
    }

    /// From columns given as slices, column-major.
    pub fn from_columns(columns: &[&[f32]]) -> Option<Matrix> {
        let rows = columns.first()?.len();
        let mut out = Matrix::new(columns.len(), rows)?;
        for (c, col) in columns.iter().enumerate() {
            if col.len() != rows {
                return None;
            }
            out.m[c][..rows].copy_from_slice(col);
        }
        Some(out)
    }

    pub fn column(&self, c: usize) -> Option<Vector> {
        (c < self.columns as usize)
            .then(|| Vector::of_f32(&self.m[c][..self.rows as usize]).expect("2 to 4 rows"))
    }

    pub fn cols(&self) -> usize {
        self.columns as usize
    }

    pub fn rows(&self) -> usize {
        self.rows as usize
    }
}

/// Where a pointer leads: a variable and a path of indices into it.
#[derive(Debug, Clone, PartialEq)]
pub struct Pointer {
    pub root: Root,
    /// Member, element, column or component indices, outermost first.
    pub path: Vec<u32>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Root {
    /// A local of the function running at call depth `frame` (0 = the entry point).
    Local {
        frame: u32,
        var: Handle<naga::LocalVariable>,
    },
    Global(Handle<naga::GlobalVariable>),
}

/// A value the interpreter computes.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Scalar(Scalar),
    Vector(Vector),
    Matrix(Matrix),
    /// An array's elements or a struct's members, in order.
    Composite(Vec<Value>),
    Pointer(Pointer),
    /// An image or a sampler: the global that holds it.
    Resource(Handle<naga::GlobalVariable>),
}

impl From<f32> for Value {
    fn from(x: f32) -> Self {
        Value::Scalar(Scalar::F32(x))
    }
}
impl From<i32> for Value {
    fn from(x: i32) -> Self {
        Value::Scalar(Scalar::I32(x))
    }
}
impl From<u32> for Value {
    fn from(x: u32) -> Self {
        Value::Scalar(Scalar::U32(x))
    }
}
impl From<bool> for Value {
    fn from(x: bool) -> Self {
        Value::Scalar(Scalar::Bool(x))
    }
}

impl Value {
    /// A float vector (`vec2`..`vec4`) or a float scalar for one component.
    pub fn floats(components: &[f32]) -> Value {
        match components {
            [x] => Value::from(*x),
            _ => Vector::of_f32(components).map_or(Value::Composite(Vec::new()), Value::Vector),
        }
    }

    /// A matrix from its columns (column-major, as GLSL's constructors).
    pub fn matrix(columns: &[&[f32]]) -> Option<Value> {
        Matrix::from_columns(columns).map(Value::Matrix)
    }

    /// The zero value of a naga type (GLSL's default for private
    /// variables and naga's for locals without an initialiser).
    pub fn zero(module: &Module, ty: Handle<naga::Type>) -> Option<Value> {
        Some(match &module.types[ty].inner {
            TypeInner::Scalar(s) => Value::Scalar(Scalar::zero(*s)?),
            TypeInner::Vector { size, scalar } => {
                let z = Scalar::zero(*scalar)?;
                Value::Vector(Vector::new(&vec![z; *size as usize])?)
            }
            TypeInner::Matrix { columns, rows, .. } => {
                Value::Matrix(Matrix::new(*columns as usize, *rows as usize)?)
            }
            TypeInner::Array {
                base,
                size: naga::ArraySize::Constant(n),
                ..
            } => {
                let element = Value::zero(module, *base)?;
                Value::Composite(vec![element; n.get() as usize])
            }
            TypeInner::Struct { members, .. } => Value::Composite(
                members
                    .iter()
                    .map(|m| Value::zero(module, m.ty))
                    .collect::<Option<_>>()?,
            ),
            _ => return None,
        })
    }

    /// The components of a scalar or vector.
    pub fn scalars(&self) -> Option<&[Scalar]> {
        match self {
            Value::Scalar(s) => Some(std::slice::from_ref(s)),
            Value::Vector(v) => Some(v.components()),
            _ => None,
        }
    }

    /// Every float of a scalar, vector or matrix, column by column.
    pub fn to_f32s(&self) -> Option<Vec<f32>> {
        match self {
            Value::Matrix(m) => Some(
                (0..m.cols())
                    .flat_map(|c| m.m[c][..m.rows()].iter().copied())
                    .collect(),
            ),
            _ => self.scalars()?.iter().map(|s| s.as_f32()).collect(),
        }
    }

    pub fn as_scalar(&self) -> Option<Scalar> {
        match self {
            Value::Scalar(s) => Some(*s),
            _ => None,
        }
    }

    /// Whether every float in it, however deep, is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            Value::Scalar(s) => s.is_finite(),
            Value::Vector(v) => v.components().iter().all(|s| s.is_finite()),
            Value::Matrix(m) => {
                (0..m.cols()).all(|c| m.m[c][..m.rows()].iter().all(|x| x.is_finite()))
            }
            Value::Composite(items) => items.iter().all(Value::is_finite),
            Value::Pointer(_) | Value::Resource(_) => true,
        }
    }

    /// Whether some float in it is NaN (else, when not finite, an infinity).
    pub fn has_nan(&self) -> bool {
        match self {
            Value::Scalar(Scalar::F32(x)) => x.is_nan(),
            Value::Scalar(_) | Value::Pointer(_) | Value::Resource(_) => false,
            Value::Vector(v) => v
                .components()
                .iter()
                .any(|s| matches!(s, Scalar::F32(x) if x.is_nan())),
            Value::Matrix(m) => {
                (0..m.cols()).any(|c| m.m[c][..m.rows()].iter().any(|x| x.is_nan()))
            }
            Value::Composite(items) => items.iter().any(Value::has_nan),
        }
    }

    /// The part of a value at `index` (an element, member, column or
    /// component); `None` past its end.
    pub fn component(&self, index: usize) -> Option<Value> {
        match self {
            Value::Vector(v) => v.components().get(index).map(|s| Value::Scalar(*s)),
            Value::Matrix(m) => m.column(index).map(Value::Vector),
            Value::Composite(items) => items.get(index).cloned(),
            _ => None,
        }
    }

    /// A mutable reach into a composite (vectors and matrices are set
    /// through [`Value::set_component`]).
    pub(crate) fn set_component(&mut self, index: usize, part: Value) -> bool {
        match (self, part) {
            (Value::Vector(v), Value::Scalar(s)) => v.set(index, s),
            (Value::Matrix(m), Value::Vector(col)) => {
                if index >= m.cols() || col.len() != m.rows() {
                    return false;
                }
                for (r, s) in col.components().iter().enumerate() {
                    match s {
                        Scalar::F32(x) => m.m[index][r] = *x,
                        _ => return false,
                    }
                }
                true
            }
            (Value::Composite(items), part) => match items.get_mut(index) {
                Some(slot) => {
                    *slot = part;
                    true
                }
                None => false,
            },
            _ => false,
        }
    }

    /// The value at a path of indices.
    pub fn at_path(&self, path: &[u32]) -> Option<Value> {
        let mut v = self;
        let mut owned;
        for (k, &i) in path.iter().enumerate() {
            match v {
                Value::Composite(items) => v = items.get(i as usize)?,
                _ => {
                    owned = v.component(i as usize)?;
                    return if k + 1 == path.len() {
                        Some(owned)
                    } else {
                        owned = owned.at_path(&path[k + 1..])?;
                        Some(owned)
                    };
                }
            }
        }
        Some(v.clone())
    }

    /// Replaces the value at a path of indices; `false` when the path or
    /// the type does not fit.
    pub fn set_path(&mut self, path: &[u32], new: Value) -> bool {
        let Some((&first, rest)) = path.split_first() else {
            if std::mem::discriminant(self) != std::mem::discriminant(&new) {
                return false;
            }
            *self = new;
            return true;
        };
        match self {
            Value::Composite(items) => match items.get_mut(first as usize) {
                Some(item) => item.set_path(rest, new),
                None => false,
            },
            _ => {
                let Some(mut part) = self.component(first as usize) else {
                    return false;
                };
                part.set_path(rest, new) && self.set_component(first as usize, part)
            }
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let list = |f: &mut fmt::Formatter<'_>, items: &mut dyn Iterator<Item = String>| {
            let items: Vec<String> = items.collect();
            write!(f, "{}", items.join(", "))
        };
        match self {
            Value::Scalar(s) => write!(f, "{s}"),
            Value::Vector(v) => {
                let prefix = match v.components()[0] {
                    Scalar::F32(_) => "",
                    Scalar::I32(_) => "i",
                    Scalar::U32(_) => "u",
                    Scalar::Bool(_) => "b",
                };
                write!(f, "{prefix}vec{}(", v.len())?;
                list(f, &mut v.components().iter().map(|s| s.to_string()))?;
                write!(f, ")")
            }
            Value::Matrix(m) => {
                if m.columns == m.rows {
                    write!(f, "mat{}(", m.columns)?;
                } else {
                    write!(f, "mat{}x{}(", m.columns, m.rows)?;
                }
                list(
                    f,
                    &mut (0..m.cols()).map(|c| {
                        m.column(c)
                            .map_or_else(String::new, |v| Value::Vector(v).to_string())
                    }),
                )?;
                write!(f, ")")
            }
            Value::Composite(items) => {
                write!(f, "{{")?;
                list(f, &mut items.iter().map(|v| v.to_string()))?;
                write!(f, "}}")
            }
            Value::Pointer(p) => write!(f, "&{:?}{:?}", p.root, p.path),
            Value::Resource(h) => write!(f, "resource {}", h.index()),
        }
    }
}

/// Interpolates a varying from a triangle's three vertex values with
/// barycentric weights (already perspective-corrected by the caller, or
/// not, for `noperspective`): component by component, in f32. Integers and
/// bools (always `flat` in GLSL) take the provoking vertex's value, which
/// the caller passes first.
pub fn interpolate(values: [&Value; 3], weights: [f32; 3]) -> Option<Value> {
    match values[0].to_f32s() {
        Some(_) => {
            let floats: Vec<Vec<f32>> =
                values.iter().map(|v| v.to_f32s()).collect::<Option<_>>()?;
            if floats.iter().any(|f| f.len() != floats[0].len()) {
                return None;
            }
            let mixed: Vec<f32> = (0..floats[0].len())
                .map(|i| {
                    floats[0][i] * weights[0]
                        + floats[1][i] * weights[1]
                        + floats[2][i] * weights[2]
                })
                .collect();
            match values[0] {
                Value::Matrix(m) => {
                    let rows = m.rows();
                    let cols: Vec<&[f32]> = mixed.chunks(rows).collect();
                    Value::matrix(&cols)
                }
                _ => Some(Value::floats(&mixed)),
            }
        }
        None => Some(values[0].clone()),
    }
}
