//! Strict TOML table reading with errors that name the field and its value.
//!
//! serde's derive gives good structs but poor messages for a scientist ("invalid type at line 3");
//! this reader walks a parsed [`toml::Table`], consumes each key it is asked for, converts and
//! checks it, and at the end rejects any key nobody asked for. Every error carries the dotted
//! path of the field (`sphere[1].radius`) and the offending value.

use std::collections::BTreeSet;

use crate::error::ConfigError;

/// A view of one TOML table at a known path, remembering which keys were read.
pub struct TableReader<'a> {
    path: String,
    table: &'a toml::Table,
    seen: BTreeSet<String>,
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

impl<'a> TableReader<'a> {
    /// Start reading `table`, found at `path` (empty for the document root).
    pub fn new(path: impl Into<String>, table: &'a toml::Table) -> Self {
        Self {
            path: path.into(),
            table,
            seen: BTreeSet::new(),
        }
    }

    /// Reject, before anything else is read, every key outside `allowed`: a misspelt key is
    /// then reported as such rather than as the required key it was meant to be.
    pub fn allow_only(self, allowed: &[&str]) -> Result<Self, ConfigError> {
        for (k, v) in self.table {
            if !allowed.contains(&k.as_str()) {
                return Err(ConfigError::new(
                    self.field(k),
                    show(v),
                    format!("is not a known key (known: {})", allowed.join(", ")),
                ));
            }
        }
        Ok(self)
    }

    /// The dotted path of `key` in this table.
    pub fn field(&self, key: &str) -> String {
        join(&self.path, key)
    }

    fn take(&mut self, key: &str) -> Option<&'a toml::Value> {
        self.seen.insert(key.to_string());
        self.table.get(key)
    }

    /// Whether `key` holds a table (does not mark it as read).
    pub fn is_table(&self, key: &str) -> bool {
        matches!(self.table.get(key), Some(toml::Value::Table(_)))
    }

    /// The value of `key` as written, if present (does not mark it as read).
    pub fn raw(&self, key: &str) -> Option<String> {
        self.table.get(key).map(show)
    }

    /// Whether `key` is present (does not mark it as read).
    pub fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    fn missing(&self, key: &str) -> ConfigError {
        ConfigError::new(self.field(key), "<missing>", "is required")
    }

    /// A finite real number (integers are accepted and converted).
    pub fn f64_opt(&mut self, key: &str) -> Result<Option<f64>, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(None),
            Some(v) => to_f64(&field, v).map(Some),
        }
    }

    /// A finite real number with a default.
    pub fn f64_or(&mut self, key: &str, default: f64) -> Result<f64, ConfigError> {
        Ok(self.f64_opt(key)?.unwrap_or(default))
    }

    /// A required finite real number.
    pub fn f64_req(&mut self, key: &str) -> Result<f64, ConfigError> {
        self.f64_opt(key)?.ok_or_else(|| self.missing(key))
    }

    /// An integer.
    pub fn i64_opt(&mut self, key: &str) -> Result<Option<i64>, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(None),
            Some(toml::Value::Integer(i)) => Ok(Some(*i)),
            Some(v) => Err(ConfigError::new(field, show(v), "must be an integer")),
        }
    }

    /// An integer with a default.
    pub fn i64_or(&mut self, key: &str, default: i64) -> Result<i64, ConfigError> {
        Ok(self.i64_opt(key)?.unwrap_or(default))
    }

    /// A required integer.
    pub fn i64_req(&mut self, key: &str) -> Result<i64, ConfigError> {
        self.i64_opt(key)?.ok_or_else(|| self.missing(key))
    }

    /// A boolean with a default.
    pub fn bool_or(&mut self, key: &str, default: bool) -> Result<bool, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(default),
            Some(toml::Value::Boolean(b)) => Ok(*b),
            Some(v) => Err(ConfigError::new(field, show(v), "must be true or false")),
        }
    }

    /// A string.
    pub fn str_opt(&mut self, key: &str) -> Result<Option<String>, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.clone())),
            Some(v) => Err(ConfigError::new(field, show(v), "must be a string")),
        }
    }

    /// A list of finite reals.
    pub fn vec_f64_opt(&mut self, key: &str) -> Result<Option<Vec<f64>>, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(None),
            Some(toml::Value::Array(xs)) => xs
                .iter()
                .enumerate()
                .map(|(i, x)| to_f64(&format!("{field}[{i}]"), x))
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
            Some(v) => Err(ConfigError::new(
                field,
                show(v),
                "must be a list of numbers",
            )),
        }
    }

    /// A vector of three finite reals.
    pub fn vec3_opt(&mut self, key: &str) -> Result<Option<[f64; 3]>, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(None),
            Some(v) => to_vec3(&field, v).map(Some),
        }
    }

    /// A required vector of three finite reals.
    pub fn vec3_req(&mut self, key: &str) -> Result<[f64; 3], ConfigError> {
        self.vec3_opt(key)?.ok_or_else(|| self.missing(key))
    }

    /// A list of `n` vectors of three reals (`[[x,y,z], …]`).
    pub fn vec3_list_opt(
        &mut self,
        key: &str,
        n: usize,
    ) -> Result<Option<Vec<[f64; 3]>>, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(None),
            Some(toml::Value::Array(rows)) if rows.len() == n => rows
                .iter()
                .enumerate()
                .map(|(i, r)| to_vec3(&format!("{field}[{i}]"), r))
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
            Some(v) => Err(ConfigError::new(
                field,
                show(v),
                format!("must be a list of {n} vectors [x, y, z]"),
            )),
        }
    }

    /// A 3×3 matrix given as three rows.
    pub fn mat3_opt(&mut self, key: &str) -> Result<Option<[[f64; 3]; 3]>, ConfigError> {
        Ok(self
            .vec3_list_opt(key, 3)?
            .map(|rows| [rows[0], rows[1], rows[2]]))
    }

    /// A sub-table.
    pub fn table_opt(&mut self, key: &str) -> Result<Option<TableReader<'a>>, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(None),
            Some(toml::Value::Table(t)) => Ok(Some(TableReader::new(field, t))),
            Some(v) => Err(ConfigError::new(field, show(v), "must be a table")),
        }
    }

    /// A required sub-table.
    pub fn table_req(&mut self, key: &str) -> Result<TableReader<'a>, ConfigError> {
        let missing = self.missing(key);
        self.table_opt(key)?.ok_or(missing)
    }

    /// An array of tables (`[[key]]`), each as a reader at `key[i]`.
    pub fn table_array(&mut self, key: &str) -> Result<Vec<TableReader<'a>>, ConfigError> {
        let field = self.field(key);
        match self.take(key) {
            None => Ok(Vec::new()),
            Some(toml::Value::Array(items)) => items
                .iter()
                .enumerate()
                .map(|(i, item)| match item {
                    toml::Value::Table(t) => Ok(TableReader::new(format!("{field}[{i}]"), t)),
                    v => Err(ConfigError::new(
                        format!("{field}[{i}]"),
                        show(v),
                        "must be a table",
                    )),
                })
                .collect(),
            Some(v) => Err(ConfigError::new(
                field,
                show(v),
                format!("must be an array of tables [[{key}]]"),
            )),
        }
    }

    /// Reject every key that was not read.
    pub fn finish(self) -> Result<(), ConfigError> {
        for (k, v) in self.table {
            if !self.seen.contains(k) {
                return Err(ConfigError::new(
                    self.field(k),
                    show(v),
                    "is not a known key",
                ));
            }
        }
        Ok(())
    }
}

fn to_f64(field: &str, v: &toml::Value) -> Result<f64, ConfigError> {
    let x = match v {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        _ => return Err(ConfigError::new(field, show(v), "must be a number")),
    };
    if !x.is_finite() {
        return Err(ConfigError::new(field, show(v), "must be finite"));
    }
    Ok(x)
}

fn to_vec3(field: &str, v: &toml::Value) -> Result<[f64; 3], ConfigError> {
    match v {
        toml::Value::Array(xs) if xs.len() == 3 => Ok([
            to_f64(&format!("{field}[0]"), &xs[0])?,
            to_f64(&format!("{field}[1]"), &xs[1])?,
            to_f64(&format!("{field}[2]"), &xs[2])?,
        ]),
        _ => Err(ConfigError::new(
            field,
            show(v),
            "must be a vector [x, y, z]",
        )),
    }
}

/// Parse TOML text, turning a syntax error into a one-line [`ConfigError`].
pub fn parse_toml(text: &str) -> Result<toml::Table, ConfigError> {
    text.parse::<toml::Table>().map_err(|e| {
        let where_ = e
            .span()
            .map(|s| {
                let line = text[..s.start].matches('\n').count() + 1;
                format!("line {line}")
            })
            .unwrap_or_else(|| "file".to_string());
        ConfigError::new(where_, "<syntax>", e.message().replace('\n', " "))
    })
}
