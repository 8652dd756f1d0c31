//! The one override path: dotted-key patches merged onto any serde configuration.
//!
//! A scenario file, a `--set key=value` on the command line, and the Python binding's
//! `overrides` / `LanderConfig(dict)` all become a list of `(dotted key, TOML value)`
//! patches applied by [`apply`] to a base configuration:
//!
//! - the base is serialised to a TOML tree, each patch is merged at its key, and the tree
//!   is deserialised back into the configuration type;
//! - a table value is merged key by key (so `lander = { limits = { v_max = 1.0 } }` changes
//!   one field), except a table that carries the variant tag [`TAG`] (`kind`), which selects
//!   an enum variant and so replaces the old table whole;
//! - anything else (a number, a string, an array) replaces the old value;
//! - every key a patch names must exist in the result (a key the type would silently
//!   ignore is still an error), and errors name the full dotted key.
//!
//! Inside an internally tagged enum serde buffers the table, so an unknown or mistyped key
//! there is named by the enum's key and the field (`platform.x` for
//! `platform.components.0.x`).
//!
//! Bounds are not checked here: that is the caller's `validate()`, which names the field
//! and its bound. An error leaves nothing changed (the base is borrowed, the result is new).
//!
//! ```
//! use quadland_sim::overrides::{apply, parse_value};
//! use quadland_core::LanderConfig;
//!
//! let base = LanderConfig::<f64>::default();
//! let patches = vec![("limits.v_max".to_string(), parse_value("1.0"))];
//! let cfg = apply(&base, &patches).unwrap();
//! assert_eq!(cfg.limits.v_max, 1.0);
//!
//! let bad = vec![("limits.bogus".to_string(), parse_value("1"))];
//! assert_eq!(apply(&base, &bad).unwrap_err().key(), "limits.bogus");
//! ```

use serde::Serialize;
use serde::de::DeserializeOwned;

/// The key that selects the variant of an internally tagged enum (`#[serde(tag = "kind")]`),
/// e.g. `platform.kind = "jonswap"`. A patch table that contains it replaces the old table
/// whole, as the variant decides which other keys exist.
pub const TAG: &str = "kind";

/// Why a patch could not be applied. Every variant names the full dotted key.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum OverrideError {
    /// A key the configuration does not have (or a key with an empty segment, `a..b`).
    #[error("unknown key `{key}`")]
    UnknownKey {
        /// Full dotted key.
        key: String,
    },
    /// A value of the wrong type (`"abc"` where a number is expected, ...).
    #[error("`{key}`: {message}")]
    WrongType {
        /// Full dotted key (the innermost one serde reports).
        key: String,
        /// What serde expected and got, e.g. `invalid type: string "abc", expected f64`.
        message: String,
    },
    /// The base configuration cannot be written as TOML (for example a map with non-string
    /// keys): a defect of the configuration type, not of the patch.
    #[error("configuration is not representable as TOML: {message}")]
    Unrepresentable {
        /// The serialiser's message.
        message: String,
    },
}

impl OverrideError {
    /// The full dotted key the error is about (empty for [`OverrideError::Unrepresentable`]).
    pub fn key(&self) -> &str {
        match self {
            Self::UnknownKey { key } | Self::WrongType { key, .. } => key,
            Self::Unrepresentable { .. } => "",
        }
    }
}

/// Parses the value of a `--set key=value`: a TOML value (`1.5`, `-3`, `true`, `"x"`,
/// `[1, 2]`, `{ amplitude = 0.1, freq_hz = 0.3 }`), or, if the text is not one, the text
/// itself as a string (so `--set controller=divergence` needs no quotes).
pub fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .filter(|t| t.len() == 1)
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// Merges `patches` (dotted key, value) onto `base`, in order, and returns the result (see
/// the module docs for the rules). Bounds are left to the caller's `validate()`.
pub fn apply<C: Serialize + DeserializeOwned>(
    base: &C,
    patches: &[(String, toml::Value)],
) -> Result<C, OverrideError> {
    let mut doc = toml::Value::try_from(base).map_err(|e| OverrideError::Unrepresentable {
        message: e.to_string(),
    })?;
    // Keys the base did not have: each must exist after the round trip (a struct without
    // `deny_unknown_fields` would otherwise drop it silently).
    let mut added: Vec<Vec<String>> = Vec::new();
    for (key, value) in patches {
        let parts: Vec<String> = key.split('.').map(str::to_string).collect();
        if parts.iter().any(String::is_empty) {
            return Err(OverrideError::UnknownKey { key: key.clone() });
        }
        patch(&mut doc, &parts, value, &mut added)?;
    }
    let out: C = serde_path_to_error::deserialize(doc).map_err(|e| {
        let path = dotted(e.path());
        let message = e.into_inner().message().to_string();
        match unknown_field(&message) {
            Some(field) => {
                // The innermost key serde saw; a patch that went deeper (`nope.x`) names
                // its own full key.
                let key = if path == field || path.ends_with(&format!(".{field}")) {
                    path
                } else {
                    join(&path, field)
                };
                let deeper = format!("{key}.");
                let key = added
                    .iter()
                    .map(|p| p.join("."))
                    .find(|p| p.starts_with(&deeper))
                    .unwrap_or(key);
                OverrideError::UnknownKey { key }
            }
            None => OverrideError::WrongType { key: path, message },
        }
    })?;
    let back = toml::Value::try_from(&out).map_err(|e| OverrideError::Unrepresentable {
        message: e.to_string(),
    })?;
    for path in &added {
        if !exists(&back, path) {
            return Err(OverrideError::UnknownKey {
                key: path.join("."),
            });
        }
    }
    Ok(out)
}

/// Merges `value` at `parts` into `doc`.
fn patch(
    doc: &mut toml::Value,
    parts: &[String],
    value: &toml::Value,
    added: &mut Vec<Vec<String>>,
) -> Result<(), OverrideError> {
    let mut cur = doc;
    for (i, part) in parts.iter().enumerate() {
        let toml::Value::Table(t) = cur else {
            // `duration.x`: the parent is a value, not a table.
            return Err(OverrideError::UnknownKey {
                key: parts.join("."),
            });
        };
        if i + 1 == parts.len() {
            match t.get_mut(part) {
                Some(slot) => merge(slot, value, parts, added),
                None => {
                    record_leaves(value, parts.to_vec(), added);
                    t.insert(part.clone(), value.clone());
                }
            }
            return Ok(());
        }
        if !t.contains_key(part) {
            // Possibly an `Option<struct>` that was `None`; the round trip decides.
            t.insert(part.clone(), toml::Value::Table(toml::Table::new()));
        }
        cur = match t.get_mut(part) {
            Some(v) => v,
            None => {
                return Err(OverrideError::UnknownKey {
                    key: parts.join("."),
                });
            }
        };
    }
    Ok(())
}

/// Deep merge: tables key by key unless the patch carries [`TAG`]; else replace.
fn merge(
    slot: &mut toml::Value,
    value: &toml::Value,
    path: &[String],
    added: &mut Vec<Vec<String>>,
) {
    match (slot, value) {
        (toml::Value::Table(old), toml::Value::Table(new)) if !new.contains_key(TAG) => {
            for (k, v) in new {
                let mut p = path.to_vec();
                p.push(k.clone());
                match old.get_mut(k) {
                    Some(s) => merge(s, v, &p, added),
                    None => {
                        record_leaves(v, p, added);
                        old.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (slot, value) => {
            record_leaves(value, path.to_vec(), added);
            *slot = value.clone();
        }
    }
}

/// Records `path` and, for a table, every key path below it.
fn record_leaves(value: &toml::Value, path: Vec<String>, added: &mut Vec<Vec<String>>) {
    if let toml::Value::Table(t) = value {
        for (k, v) in t {
            let mut p = path.clone();
            p.push(k.clone());
            record_leaves(v, p, added);
        }
    }
    added.push(path);
}

fn exists(doc: &toml::Value, path: &[String]) -> bool {
    let mut cur = doc;
    for p in path {
        match cur.get(p.as_str()) {
            Some(v) => cur = v,
            None => return false,
        }
    }
    true
}

/// serde's path as a dotted key (`lander.limits.v_max`; array elements as `components.0`).
fn dotted(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let parts: Vec<String> = path
        .iter()
        .filter_map(|s| match s {
            Segment::Map { key } => Some(key.clone()),
            Segment::Seq { index } => Some(index.to_string()),
            Segment::Enum { variant } => Some(variant.clone()),
            Segment::Unknown => None,
        })
        .collect();
    parts.join(".")
}

fn join(path: &str, field: &str) -> String {
    if path.is_empty() {
        field.to_string()
    } else {
        format!("{path}.{field}")
    }
}

/// The field name in serde's "unknown field `x`, expected ..." message.
fn unknown_field(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("unknown field `")?;
    rest.split('`').next()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Strict {
        a: f64,
        #[serde(default)]
        opt: Option<f64>,
    }

    /// Not `deny_unknown_fields`: serde would drop an unknown key silently.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Lax {
        b: bool,
        n: u32,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    enum Shape {
        Circle { r: f64 },
        Rect { w: f64, h: f64 },
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Top {
        name: String,
        strict: Strict,
        lax: Lax,
        shape: Shape,
        list: Vec<f64>,
    }

    fn base() -> Top {
        Top {
            name: "x".into(),
            strict: Strict { a: 1.0, opt: None },
            lax: Lax { b: false, n: 3 },
            shape: Shape::Circle { r: 2.0 },
            list: vec![1.0, 2.0],
        }
    }

    fn p(k: &str, v: &str) -> (String, toml::Value) {
        (k.to_string(), parse_value(v))
    }

    #[test]
    fn parse_value_syntax() {
        assert_eq!(parse_value("1.5"), toml::Value::Float(1.5));
        assert_eq!(parse_value("-3"), toml::Value::Integer(-3));
        assert_eq!(parse_value("true"), toml::Value::Boolean(true));
        assert_eq!(parse_value("\"a b\""), toml::Value::String("a b".into()));
        assert_eq!(
            parse_value("divergence"),
            toml::Value::String("divergence".into())
        );
        assert_eq!(parse_value(""), toml::Value::String(String::new()));
        assert_eq!(
            parse_value("[1, 2]"),
            toml::Value::Array(vec![toml::Value::Integer(1), toml::Value::Integer(2)])
        );
        let t = parse_value("{ r = 1.0 }");
        assert_eq!(t.get("r"), Some(&toml::Value::Float(1.0)));
        // A second line is not a second key: the whole text is the string.
        assert_eq!(
            parse_value("1\nw = 2"),
            toml::Value::String("1\nw = 2".into())
        );
    }

    #[test]
    fn leaves_tables_and_integers_for_floats() {
        let b = base();
        let out = apply(
            &b,
            &[
                p("strict.a", "5"),
                p("lax", "{ n = 7 }"),
                p("list", "[3.0]"),
                p("strict.opt", "0.5"),
                p("name", "y"),
            ],
        )
        .unwrap();
        assert_eq!(
            out.strict,
            Strict {
                a: 5.0,
                opt: Some(0.5)
            }
        );
        assert_eq!(out.lax, Lax { b: false, n: 7 }, "table merged key by key");
        assert_eq!(out.list, vec![3.0], "array replaced");
        assert_eq!(out.name, "y");
        assert_eq!(b, base(), "the base is untouched");
        // Later patches win.
        let out = apply(&b, &[p("strict.a", "2"), p("strict.a", "4")]).unwrap();
        assert_eq!(out.strict.a, 4.0);
    }

    #[test]
    fn tag_selects_variant_and_replaces_whole() {
        let b = base();
        let out = apply(&b, &[p("shape", "{ kind = \"rect\", w = 1, h = 2 }")]).unwrap();
        assert_eq!(out.shape, Shape::Rect { w: 1.0, h: 2.0 });
        // Without the tag, the table merges into the current variant.
        let out = apply(&b, &[p("shape.r", "4")]).unwrap();
        assert_eq!(out.shape, Shape::Circle { r: 4.0 });
        let out = apply(&b, &[p("shape", "{ r = 5 }")]).unwrap();
        assert_eq!(out.shape, Shape::Circle { r: 5.0 });
    }

    #[test]
    fn unknown_keys_name_the_full_key() {
        let b = base();
        for (k, want) in [
            ("strict.bogus", "strict.bogus"),
            ("lax.bogus", "lax.bogus"),
            ("nope.x", "nope.x"),
            ("nope", "nope"),
            ("name.x", "name.x"),
            ("strict..a", "strict..a"),
            ("", ""),
        ] {
            let e = apply(&b, &[p(k, "1")]).unwrap_err();
            assert!(matches!(e, OverrideError::UnknownKey { .. }), "{k}: {e:?}");
            assert_eq!(e.key(), want, "{k}");
            assert!(e.to_string().contains(want), "{e}");
        }
        // Inside a table value, and inside a replaced tagged table.
        let e = apply(&b, &[p("lax", "{ n = 1, zz = 2 }")]).unwrap_err();
        assert_eq!(e.key(), "lax.zz", "{e:?}");
        let e = apply(&b, &[p("shape", "{ kind = \"circle\", r = 1, zz = 2 }")]).unwrap_err();
        assert!(
            e.key().starts_with("shape") && e.to_string().contains("zz"),
            "{e:?}"
        );
    }

    #[test]
    fn wrong_types_name_the_key() {
        let b = base();
        for (k, v) in [
            ("strict.a", "abc"),
            ("lax.b", "1"),
            ("lax.n", "-1"),
            ("lax.n", "1.5"),
            ("list", "3"),
        ] {
            let e = apply(&b, &[p(k, v)]).unwrap_err();
            assert!(
                matches!(e, OverrideError::WrongType { .. }),
                "{k} = {v}: {e:?}"
            );
            assert_eq!(e.key(), k, "{e}");
        }
        // A table where a value belongs.
        let e = apply(&b, &[p("strict.a", "{ x = 1 }")]).unwrap_err();
        assert_eq!(e.key(), "strict.a", "{e:?}");
    }
}
