//! Typed reading of a parsed TOML table with one-line errors naming key, value and what is allowed.

use crate::error::SceneError;
use toml::{Table, Value};

/// Reads typed values from one section of the scene, tracking which keys were used.
pub struct Section<'a> {
    name: &'a str,
    table: Option<&'a Table>,
}

/// Renders a TOML value the way the user wrote it (strings quoted).
pub fn show(v: &Value) -> String {
    match v {
        Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

impl<'a> Section<'a> {
    /// Opens section `name` of `root`, checking that it holds only `allowed` keys.
    pub fn open(root: &'a Table, name: &'a str, allowed: &[&str]) -> Result<Self, SceneError> {
        let table = match root.get(name) {
            None => None,
            Some(Value::Table(t)) => Some(t),
            Some(v) => {
                return Err(SceneError::BadValue {
                    key: name.to_string(),
                    value: show(v),
                    allowed: format!("must be a table [{name}]"),
                });
            }
        };
        if let Some(t) = table {
            for k in t.keys() {
                if !allowed.contains(&k.as_str()) {
                    return Err(SceneError::UnknownKey { key: format!("{name}.{k}"), allowed: allowed.join(", ") });
                }
            }
        }
        Ok(Section { name, table })
    }

    /// Whether the section exists at all.
    pub fn present(&self) -> bool {
        self.table.is_some()
    }

    /// Dotted key for messages.
    pub fn key(&self, k: &str) -> String {
        format!("{}.{}", self.name, k)
    }

    /// Raw value of a key.
    pub fn raw(&self, k: &str) -> Option<&'a Value> {
        self.table.and_then(|t| t.get(k))
    }

    /// Error for a bad value of key `k`.
    pub fn bad(&self, k: &str, allowed: impl Into<String>) -> SceneError {
        SceneError::BadValue {
            key: self.key(k),
            value: self.raw(k).map(show).unwrap_or_else(|| "(missing)".into()),
            allowed: allowed.into(),
        }
    }

    /// Error for a missing key `k`.
    pub fn missing(&self, k: &str, allowed: impl Into<String>) -> SceneError {
        SceneError::Missing { key: self.key(k), allowed: allowed.into() }
    }

    /// An optional finite float (integers accepted).
    pub fn f64_opt(&self, k: &str) -> Result<Option<f64>, SceneError> {
        match self.raw(k) {
            None => Ok(None),
            Some(Value::Float(x)) if x.is_finite() => Ok(Some(*x)),
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(_) => Err(self.bad(k, "must be a finite number")),
        }
    }

    /// A float that must be > 0 (or ≥ 0 with `allow_zero`), with a default.
    pub fn positive(&self, k: &str, default: Option<f64>, allow_zero: bool) -> Result<f64, SceneError> {
        let what = if allow_zero { "must be a finite number >= 0" } else { "must be a finite number > 0" };
        let x = match self.f64_opt(k).map_err(|_| self.bad(k, what))? {
            Some(x) => x,
            None => return default.ok_or_else(|| self.missing(k, what)),
        };
        if x > 0.0 || (allow_zero && x == 0.0) { Ok(x) } else { Err(self.bad(k, what)) }
    }

    /// A non-negative integer with a default. A float that is exactly an integer (`1e3`,
    /// `2761.0`) is accepted: TOML has no integer exponent notation.
    pub fn u64(&self, k: &str, default: Option<u64>, min: u64) -> Result<u64, SceneError> {
        let what = format!("must be an integer >= {min}");
        match self.raw(k) {
            None => default.ok_or_else(|| self.missing(k, what)),
            Some(Value::Integer(i)) if *i >= 0 && (*i as u64) >= min => Ok(*i as u64),
            // Below 2^53 every integer is exact in f64, so the conversion loses nothing.
            Some(Value::Float(x)) if x.fract() == 0.0 && *x >= min as f64 && *x < 9007199254740992.0 => Ok(*x as u64),
            Some(_) => Err(self.bad(k, what)),
        }
    }

    /// A boolean with a default.
    pub fn bool(&self, k: &str, default: bool) -> Result<bool, SceneError> {
        match self.raw(k) {
            None => Ok(default),
            Some(Value::Boolean(b)) => Ok(*b),
            Some(_) => Err(self.bad(k, "must be true or false")),
        }
    }

    /// A string that must be one of `choices`, with a default.
    pub fn choice(&self, k: &str, choices: &[&str], default: Option<&str>) -> Result<String, SceneError> {
        let what = format!("must be one of {}", quote_list(choices));
        match self.raw(k) {
            None => default.map(str::to_string).ok_or_else(|| self.missing(k, what)),
            Some(Value::String(s)) if choices.contains(&s.as_str()) => Ok(s.clone()),
            Some(_) => Err(self.bad(k, what)),
        }
    }

    /// An optional string.
    pub fn string_opt(&self, k: &str) -> Result<Option<String>, SceneError> {
        match self.raw(k) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.clone())),
            Some(_) => Err(self.bad(k, "must be a string")),
        }
    }
}

fn quote_list(choices: &[&str]) -> String {
    choices.iter().map(|c| format!("\"{c}\"")).collect::<Vec<_>>().join(", ")
}

/// Checks that the root holds only the known sections.
pub fn check_sections(root: &Table, allowed: &[&str]) -> Result<(), SceneError> {
    for k in root.keys() {
        if !allowed.contains(&k.as_str()) {
            return Err(SceneError::UnknownKey { key: k.clone(), allowed: allowed.join(", ") });
        }
    }
    Ok(())
}

/// Applies one `key=value` override (value parsed as a TOML value, else taken as a string);
/// returns the dotted key.
pub fn apply_override(root: &mut Table, assignment: &str) -> Result<String, SceneError> {
    let (key, raw) = assignment.split_once('=').ok_or_else(|| SceneError::BadOverride(assignment.to_string()))?;
    let key = key.trim();
    let raw = raw.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
        return Err(SceneError::BadOverride(assignment.to_string()));
    }
    let value = match format!("v = {raw}").parse::<Table>() {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| Value::String(raw.to_string())),
        Err(_) => Value::String(raw.to_string()),
    };
    let mut table = root;
    for (depth, part) in parts[..parts.len() - 1].iter().enumerate() {
        let entry = table.entry(part.to_string()).or_insert_with(|| Value::Table(Table::new()));
        table = match entry {
            Value::Table(t) => t,
            _ => {
                return Err(SceneError::BadValue {
                    key: parts[..=depth].join("."),
                    value: show(entry),
                    allowed: "is not a table, so it has no sub-keys".into(),
                });
            }
        };
    }
    table.insert(parts[parts.len() - 1].to_string(), value);
    Ok(key.to_string())
}

/// After overrides that switch a kind (`container.kind`, `wall.kind`, `particles.placement`),
/// drops the keys of the scene text that belong only to the kind switched away from, so every
/// variant is one `--set` from the default scene. Keys the overrides set themselves are kept
/// (a contradiction the user typed is refused by validation). Returns one note per drop.
pub fn drop_inapplicable(root: &mut Table, overridden: &[String]) -> Vec<String> {
    let set = |k: &str| overridden.iter().any(|o| o == k);
    let set_under = |s: &str| overridden.iter().any(|o| o.split('.').next() == Some(s));
    let text = |root: &Table, s: &str, k: &str| -> Option<String> {
        root.get(s)?.as_table()?.get(k)?.as_str().map(str::to_string)
    };
    let mut notes = vec![];
    let drop = |root: &mut Table, notes: &mut Vec<String>, section: &str, key: &str, why: &str| {
        if let Some(t) = root.get_mut(section).and_then(|v| v.as_table_mut())
            && let Some(v) = t.remove(key)
        {
            notes.push(format!("scene key `{section}.{key}` = {} dropped: {why}", show(&v)));
        }
    };
    if set("container.kind") {
        match text(root, "container", "kind").as_deref() {
            Some("periodic") => {
                if !set("container.radius") {
                    drop(root, &mut notes, "container", "radius", "a periodic box has a side, not a radius");
                }
                if !set_under("wall") && root.remove("wall").is_some() {
                    notes.push("scene section [wall] dropped: a periodic box has no wall".into());
                }
            }
            Some("circle") if !set("container.side") => {
                drop(root, &mut notes, "container", "side", "a circle has a radius, not a side");
            }
            _ => {}
        }
    }
    if set("wall.kind") && text(root, "wall", "kind").as_deref() == Some("elastic") && !set("wall.temperature") {
        drop(root, &mut notes, "wall", "temperature", "an elastic wall has no temperature");
    }
    if set("particles.placement")
        && text(root, "particles", "placement").as_deref() != Some("file")
        && !set("particles.state")
    {
        drop(root, &mut notes, "particles", "state", "only placement = \"file\" reads a state");
    }
    notes
}
