//! Reading one TOML table field by field, each error located by its dotted path.

use std::path::Path as FsPath;

use toml::{Table, Value};

use super::ScenarioError;

/// A table being read, with its dotted location for messages.
pub(super) struct Fields<'a> {
    pub file: &'a FsPath,
    pub at: String,
    pub table: &'a Table,
}

impl<'a> Fields<'a> {
    fn path(&self, key: &str) -> String {
        if self.at.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.at)
        }
    }

    pub fn error(&self, key: &str, problem: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.to_path_buf(),
            field: self.path(key),
            problem: problem.into(),
        }
    }

    pub fn only(&self, allowed: &[&str]) -> Result<(), ScenarioError> {
        match self.table.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(k) => Err(self.error(
                k,
                format!("unknown field (expected one of: {})", allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }

    pub fn sub(&self, key: &str) -> Result<Option<Fields<'a>>, ScenarioError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::Table(t)) => Ok(Some(Fields {
                file: self.file,
                at: self.path(key),
                table: t,
            })),
            Some(v) => Err(self.error(key, format!("expected a table, got {}", v.type_str()))),
        }
    }

    pub fn required_sub(&self, key: &str) -> Result<Fields<'a>, ScenarioError> {
        self.sub(key)?
            .ok_or_else(|| self.error(key, "missing (a required table)"))
    }

    pub fn number(&self, key: &str) -> Result<Option<f64>, ScenarioError> {
        let value = match self.table.get(key) {
            None => return Ok(None),
            Some(Value::Float(f)) => *f,
            Some(Value::Integer(i)) => *i as f64,
            Some(v) => {
                return Err(self.error(key, format!("expected a number, got {}", v.type_str())));
            }
        };
        if !value.is_finite() {
            return Err(self.error(key, format!("must be a finite number, got {value}")));
        }
        self.in_range(key, value)?;
        Ok(Some(value))
    }

    /// Checks `value` against the field's range ([`super::ranges`]).
    fn in_range(&self, key: &str, value: f64) -> Result<(), ScenarioError> {
        let path = self.path(key);
        let range = super::ranges::of(&path)
            .ok_or_else(|| self.error(key, "has no range (a diffbot bug: please report it)"))?;
        range
            .check(value)
            .map_err(|problem| self.error(key, problem))
    }

    pub fn required(&self, key: &str) -> Result<f64, ScenarioError> {
        self.number(key)?
            .ok_or_else(|| self.error(key, "missing (a required number)"))
    }

    pub fn positive(&self, key: &str, default: Option<f64>) -> Result<f64, ScenarioError> {
        let v = match default {
            Some(d) => self.number(key)?.unwrap_or(d),
            None => self.required(key)?,
        };
        // A value from the file was range-checked by `number`; this guards the defaults.
        if v <= 0.0 {
            return Err(self.error(key, format!("must be positive, got {v}")));
        }
        Ok(v)
    }

    pub fn integer(&self, key: &str, default: u64, min: u64) -> Result<u64, ScenarioError> {
        match self.table.get(key) {
            None => Ok(default),
            Some(Value::Integer(i)) if *i >= min as i64 => {
                self.in_range(key, *i as f64)?;
                Ok(*i as u64)
            }
            Some(Value::Integer(i)) => {
                Err(self.error(key, format!("must be at least {min}, got {i}")))
            }
            Some(v) => Err(self.error(key, format!("expected an integer, got {}", v.type_str()))),
        }
    }

    /// The tables of the array `[[key]]`, at most `max`, each named `key[i]`; none when
    /// the key is absent.
    pub fn tables(&self, key: &str, max: usize) -> Result<Vec<Fields<'a>>, ScenarioError> {
        let list = match self.table.get(key) {
            None => return Ok(Vec::new()),
            Some(Value::Array(a)) => a,
            Some(v) => {
                return Err(self.error(
                    key,
                    format!(
                        "expected an array of tables [[{key}]], got {}",
                        v.type_str()
                    ),
                ));
            }
        };
        if list.len() > max {
            return Err(self.error(
                key,
                format!(
                    "{} {key}, more than the {max} a scenario may hold",
                    list.len()
                ),
            ));
        }
        list.iter()
            .enumerate()
            .map(|(i, item)| {
                let at = format!("{key}[{i}]");
                match item {
                    Value::Table(table) => Ok(Fields {
                        file: self.file,
                        at,
                        table,
                    }),
                    _ => Err(self.error(&at, format!("expected a table, got {}", item.type_str()))),
                }
            })
            .collect()
    }

    pub fn boolean(&self, key: &str) -> Result<Option<bool>, ScenarioError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::Boolean(b)) => Ok(Some(*b)),
            Some(v) => {
                Err(self.error(key, format!("expected true or false, got {}", v.type_str())))
            }
        }
    }

    pub fn string(&self, key: &str) -> Result<Option<&'a str>, ScenarioError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.error(key, format!("expected a string, got {}", v.type_str()))),
        }
    }

    pub fn point(&self, key: &str, value: &Value) -> Result<[f64; 2], ScenarioError> {
        let bad = || {
            self.error(
                key,
                format!("expected [x, y], two finite numbers, got {value}"),
            )
        };
        let Value::Array(a) = value else {
            return Err(bad());
        };
        let num = |v: &Value| match v {
            Value::Float(f) if f.is_finite() => Some(*f),
            Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        let p = match a.as_slice() {
            [x, y] => [num(x).ok_or_else(bad)?, num(y).ok_or_else(bad)?],
            _ => return Err(bad()),
        };
        for v in p {
            self.in_range(key, v)?;
        }
        Ok(p)
    }

    pub fn required_point(&self, key: &str) -> Result<[f64; 2], ScenarioError> {
        let v = self
            .table
            .get(key)
            .ok_or_else(|| self.error(key, "missing (expected [x, y])"))?;
        self.point(key, v)
    }
}
