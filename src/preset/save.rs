//! Writing values back into a preset file where they take effect: uniform
//! values into its `[uniforms]` table, material values into their
//! `[materials.NAME]` entries ([`PresetValues`]), keeping everything else as
//! the user wrote it.
//!
//! The file is edited with `toml_edit`: comments, blank lines, key order,
//! spacing and the other tables stay byte for byte. For a key that already
//! exists, the new value keeps the old one's surrounding whitespace and
//! trailing comment; an array of the same length keeps each element's
//! spacing (a multi-line array stays multi-line). New keys go at the end of
//! their table, which is created at the end of the file when missing (a grid
//! sphere's own entry, `[materials."grid[2][3]"]`, the first time one of its
//! values is saved).
//!
//! Numbers are written as TOML floats (`1.0`, not `1`), one value as a
//! number and several as an array. The shortest decimal that reads back as
//! the same `f32` is written (`0.03`, not `0.029999999329447746`). A key
//! that holds a boolean keeps being a boolean when the new value is 0 or 1.
//!
//! The new text goes through [`crate::fsutil::replace_file`] (a temporary
//! file beside the preset, renamed over it), so a failed save leaves the old
//! file whole.

use std::path::{Path, PathBuf};

use toml_edit::{Array, DocumentMut, Item, Table, Value};

/// Why the values could not be saved.
#[derive(Debug, thiserror::Error)]
pub enum SaveError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not valid TOML: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    #[error("{}: `{key}` is not a table", path.display())]
    NotATable { path: PathBuf, key: String },
    #[error("`{name}`: {value} cannot be saved (not a finite number)")]
    NotFinite { name: String, value: f32 },
    #[error("`{name}`: no value to save")]
    Empty { name: String },
}

/// What save to preset writes, each value where it takes effect.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PresetValues {
    /// `[uniforms] name = value`.
    pub uniforms: Vec<(String, Vec<f32>)>,
    /// `[materials.MATERIAL] key = value`, as (material, key, value).
    pub materials: Vec<(String, String, Vec<f32>)>,
}

impl PresetValues {
    /// Only `[uniforms]` values.
    pub fn uniforms(values: &[(String, Vec<f32>)]) -> PresetValues {
        PresetValues {
            uniforms: values.to_vec(),
            materials: Vec::new(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.uniforms.is_empty() && self.materials.is_empty()
    }
}

/// Sets each `(name, value)` in the `[uniforms]` table of the preset at
/// `preset_path`, adding the keys (and the table) that are missing.
pub fn save_uniforms(preset_path: &Path, values: &[(String, Vec<f32>)]) -> Result<(), SaveError> {
    save_values(preset_path, &PresetValues::uniforms(values))
}

/// Writes `values` into the preset at `preset_path`, adding the keys and
/// tables that are missing.
pub fn save_values(preset_path: &Path, values: &PresetValues) -> Result<(), SaveError> {
    let io = |source| SaveError::Io {
        path: preset_path.to_path_buf(),
        source,
    };
    let text = std::fs::read_to_string(preset_path).map_err(io)?;
    let updated = update_values(&text, values).map_err(|e| match e {
        UpdateError::Parse(message) => SaveError::Parse {
            path: preset_path.to_path_buf(),
            message,
        },
        UpdateError::NotATable(key) => SaveError::NotATable {
            path: preset_path.to_path_buf(),
            key,
        },
        UpdateError::Value(e) => e,
    })?;
    if updated == text {
        return Ok(());
    }
    crate::fsutil::replace_file(preset_path, updated.as_bytes()).map_err(io)?;
    Ok(())
}

/// Why [`update_values`] failed.
#[derive(Debug)]
pub enum UpdateError {
    Parse(String),
    /// The dotted key that should be a table and is not (`uniforms`).
    NotATable(String),
    Value(SaveError),
}

/// [`save_uniforms`] on text: returns the preset text with the values set.
pub fn update_uniforms(text: &str, values: &[(String, Vec<f32>)]) -> Result<String, UpdateError> {
    update_values(text, &PresetValues::uniforms(values))
}

/// [`save_values`] on text: returns the preset text with the values set.
pub fn update_values(text: &str, values: &PresetValues) -> Result<String, UpdateError> {
    let named = values
        .uniforms
        .iter()
        .map(|(name, v)| (name.clone(), v))
        .chain(
            values
                .materials
                .iter()
                .map(|(m, key, v)| (format!("materials.{m}.{key}"), v)),
        );
    for (name, v) in named {
        if v.is_empty() {
            return Err(UpdateError::Value(SaveError::Empty { name }));
        }
        if let Some(&bad) = v.iter().find(|x| !x.is_finite()) {
            return Err(UpdateError::Value(SaveError::NotFinite {
                name,
                value: bad,
            }));
        }
    }
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| UpdateError::Parse(e.to_string()))?;
    if !values.uniforms.is_empty() {
        let table = table_at(doc.as_table_mut(), "uniforms", "uniforms")?;
        for (name, v) in &values.uniforms {
            set_value(table, name, v);
        }
    }
    for (material, key, v) in &values.materials {
        let materials = table_at(doc.as_table_mut(), "materials", "materials")?;
        let table = table_at(materials, material, &format!("materials.{material}"))?;
        set_value(table, key, v);
    }
    Ok(doc.to_string())
}

/// The table under `key` of `parent`, made (as a `[header]` table) when
/// missing; `path` names it in the error.
fn table_at<'a>(
    parent: &'a mut dyn toml_edit::TableLike,
    key: &str,
    path: &str,
) -> Result<&'a mut dyn toml_edit::TableLike, UpdateError> {
    if !parent.contains_key(key) {
        parent.insert(key, Item::Table(Table::new()));
    }
    parent
        .get_mut(key)
        .and_then(Item::as_table_like_mut)
        .ok_or_else(|| UpdateError::NotATable(path.to_string()))
}

/// `key = v` in `table`, keeping an existing value's decor.
fn set_value(table: &mut dyn toml_edit::TableLike, key: &str, v: &[f32]) {
    match table.get_mut(key) {
        Some(item) if item.is_value() => {
            let old = item.as_value().expect("checked to be a value");
            let new = replace(old, v);
            *item = Item::Value(new);
        }
        _ => {
            table.insert(key, Item::Value(fresh(v)));
        }
    }
}

/// The shortest decimal that reads back as `v`, as an f64 for toml_edit.
fn float(v: f32) -> f64 {
    format!("{v}").parse().unwrap_or(v as f64)
}

/// A new value: a float for one number, an array for several.
fn fresh(v: &[f32]) -> Value {
    match v {
        [one] => Value::from(float(*one)),
        many => {
            let mut a = Array::new();
            for &x in many {
                a.push(float(x));
            }
            Value::Array(a)
        }
    }
}

/// `v` in place of `old`, keeping `old`'s decor (and an array's layout
/// when the length is unchanged, a boolean when `v` is 0 or 1).
fn replace(old: &Value, v: &[f32]) -> Value {
    let mut new = match (old, v) {
        (Value::Boolean(_), [b]) if *b == 0.0 || *b == 1.0 => Value::from(*b == 1.0),
        (Value::Array(a), many) if many.len() > 1 && a.len() == many.len() => {
            let mut out = a.clone();
            for (i, &x) in many.iter().enumerate() {
                let slot = out.get_mut(i).expect("same length");
                let decor = slot.decor().clone();
                let mut n = Value::from(float(x));
                *n.decor_mut() = decor;
                *slot = n;
            }
            Value::Array(out)
        }
        _ => fresh(v),
    };
    *new.decor_mut() = old.decor().clone();
    new
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vals(list: &[(&str, &[f32])]) -> Vec<(String, Vec<f32>)> {
        list.iter()
            .map(|(k, v)| (k.to_string(), v.to_vec()))
            .collect()
    }

    const PRESET: &str = "# A preset with comments.\n\
name   =   \"odd spacing\"   # the name\n\
\n\
[[pass]]\n\
kind = \"forward\"\n\
fragment = \"f.frag\"\n\
\n\
[uniforms]\n\
# the ambient term\n\
ambientLevel =    0.03   # keep me\n\
tint = [ 1, 0.5,   0.25 ]  # linear\n\
mirror = false\n\
count = 3\n\
\n\
[camera]   # after uniforms\n\
distance = 4\n";

    #[test]
    fn updates_keep_comments_and_spacing() {
        let out = update_uniforms(
            PRESET,
            &vals(&[
                ("ambientLevel", &[0.25]),
                ("tint", &[0.9, 0.1, 0.05]),
                ("mirror", &[1.0]),
                ("count", &[4.0]),
                ("envIntensity", &[2.0]),
                ("lightColor", &[1.0, 1.0, 1.0]),
            ]),
        )
        .unwrap();
        let expected = "# A preset with comments.\n\
name   =   \"odd spacing\"   # the name\n\
\n\
[[pass]]\n\
kind = \"forward\"\n\
fragment = \"f.frag\"\n\
\n\
[uniforms]\n\
# the ambient term\n\
ambientLevel =    0.25   # keep me\n\
tint = [ 0.9, 0.1,   0.05 ]  # linear\n\
mirror = true\n\
count = 4.0\n\
envIntensity = 2.0\n\
lightColor = [1.0, 1.0, 1.0]\n\
\n\
[camera]   # after uniforms\n\
distance = 4\n";
        assert_eq!(out, expected);
    }

    #[test]
    fn a_missing_table_is_added_at_the_end() {
        let text = "name = \"t\"  # n\n\n[[pass]]\nkind = \"sky\"\n";
        let out = update_uniforms(text, &vals(&[("k", &[0.1]), ("v", &[1.0, 2.0])])).unwrap();
        assert_eq!(
            out,
            "name = \"t\"  # n\n\n[[pass]]\nkind = \"sky\"\n\n[uniforms]\nk = 0.1\nv = [1.0, 2.0]\n"
        );
    }

    #[test]
    fn array_length_changes_and_scalars_become_arrays() {
        let text = "[uniforms]\na = [1, 2]   # two\nb = 0.5\nc = [\n  1,\n  2,\n]\n";
        let out = update_uniforms(
            text,
            &vals(&[
                ("a", &[1.0, 2.0, 3.0]),
                ("b", &[0.5, 0.5]),
                ("c", &[3.0, 4.0]),
            ]),
        )
        .unwrap();
        assert_eq!(
            out,
            "[uniforms]\na = [1.0, 2.0, 3.0]   # two\nb = [0.5, 0.5]\nc = [\n  3.0,\n  4.0,\n]\n"
        );
    }

    #[test]
    fn dotted_and_inline_uniforms() {
        let text = "uniforms.k = 1 # d\nname = \"x\"\n";
        let out = update_uniforms(text, &vals(&[("k", &[2.0])])).unwrap();
        assert_eq!(out, "uniforms.k = 2.0 # d\nname = \"x\"\n");
        let text = "uniforms = { k = 1, j = 2 }\n";
        let out = update_uniforms(text, &vals(&[("k", &[0.5])])).unwrap();
        assert_eq!(out, "uniforms = { k = 0.5, j = 2 }\n");
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(matches!(
            update_uniforms("uniforms = 3\n", &vals(&[("k", &[1.0])])),
            Err(UpdateError::NotATable(_))
        ));
        assert!(matches!(
            update_uniforms("a = = 1\n", &vals(&[("k", &[1.0])])),
            Err(UpdateError::Parse(_))
        ));
        assert!(matches!(
            update_uniforms("", &vals(&[("k", &[f32::NAN])])),
            Err(UpdateError::Value(SaveError::NotFinite { .. }))
        ));
        assert!(matches!(
            update_uniforms("", &vals(&[("k", &[])])),
            Err(UpdateError::Value(SaveError::Empty { .. }))
        ));
    }

    #[test]
    fn a_shipped_preset_reads_back_with_the_new_values() {
        use crate::preset::{Preset, UniformValue};
        let text = include_str!("../../presets/pbr.toml");
        let out = update_uniforms(
            text,
            &vals(&[("ambientLevel", &[0.05]), ("albedo", &[0.9, 0.1, 0.05])]),
        )
        .unwrap();
        // Only the [uniforms] lines changed.
        let changed: Vec<(&str, &str)> = text
            .lines()
            .zip(out.lines())
            .filter(|(a, b)| a != b)
            .collect();
        assert_eq!(changed, [("ambientLevel = 0.03", "ambientLevel = 0.05")]);
        assert_eq!(out.lines().last(), Some("albedo = [0.9, 0.1, 0.05]"));
        let p = Preset::parse_unchecked(&out, "pbr.toml", "/w/presets").unwrap();
        assert_eq!(p.uniforms["ambientLevel"], UniformValue::Float(0.05));
        assert_eq!(
            p.uniforms["albedo"],
            UniformValue::Vector(vec![0.9, 0.1, 0.05])
        );
        assert_eq!(p.uniforms["envIntensity"], UniformValue::Float(1.0));
    }

    #[test]
    fn material_values_go_to_their_entries() {
        let text = include_str!("../../presets/pbr.toml");
        let values = PresetValues {
            uniforms: vals(&[("ambientLevel", &[0.05])]),
            materials: vec![
                ("base".into(), "albedo".into(), vec![0.2, 0.3, 0.4]),
                ("grid[2][3]".into(), "metallic".into(), vec![0.25]),
            ],
        };
        let out = update_values(text, &values).unwrap();
        assert!(
            out.contains("albedo = [0.2, 0.3, 0.4]   # linear RGB\n"),
            "{out}"
        );
        // The new entry sits with the other materials.
        assert!(
            out.contains("ao = 1\n\n[materials.\"grid[2][3]\"]\nmetallic = 0.25\n\n[grid]"),
            "{out}"
        );
        assert!(out.contains("ambientLevel = 0.05\n"));
        // Nothing material-fed lands in [uniforms].
        let p = crate::preset::Preset::parse_unchecked(&out, "pbr.toml", "/w/presets").unwrap();
        assert!(!p.uniforms.contains_key("metallic"));
        assert!(p.materials.contains_key("base"));
        let cell = &p.materials["grid[2][3]"];
        assert_eq!((cell.metallic, cell.roughness), (0.25, 2.0 / 6.0));
        assert_eq!(cell.albedo, glam::Vec3::new(0.2, 0.3, 0.4));
        // Inline tables take inline entries.
        let out = update_values(
            "materials = { a = { ao = 1 } }\n",
            &PresetValues {
                materials: vec![("b".into(), "ao".into(), vec![0.5])],
                ..PresetValues::default()
            },
        )
        .unwrap();
        assert_eq!(out, "materials = { a = { ao = 1 } , b = { ao = 0.5 } }\n");
        assert!(matches!(
            update_values(
                "materials = 3\n",
                &PresetValues {
                    materials: vec![("b".into(), "ao".into(), vec![0.5])],
                    ..PresetValues::default()
                }
            ),
            Err(UpdateError::NotATable(key)) if key == "materials"
        ));
    }

    #[test]
    fn saves_a_file_in_place() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.toml");
        std::fs::write(&path, PRESET).unwrap();
        save_uniforms(&path, &vals(&[("ambientLevel", &[0.5])])).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("ambientLevel =    0.5   # keep me\n"),
            "{text}"
        );
        assert!(text.starts_with("# A preset with comments.\n"));
        // No temporary file is left beside it.
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
        let err = save_uniforms(&dir.path().join("missing.toml"), &[]).unwrap_err();
        assert!(matches!(err, SaveError::Io { .. }), "{err}");
    }
}
