//! Typed reading of a [`Node`] table: every key must be known, every value of the right kind;
//! errors say `<file> line <n>: ...`.

use super::doc::{Node, Value};

/// Where errors point: the file name as the user gave it.
#[derive(Clone, Copy)]
pub struct Origin<'a>(pub &'a str);

impl Origin<'_> {
    pub fn error(self, line: usize, message: impl std::fmt::Display) -> String {
        format!("{} line {line}: {message}", self.0)
    }
}

/// The entries of one table, with the keys read so far.
pub struct Fields<'a> {
    origin: Origin<'a>,
    /// The line of the table itself.
    pub line: usize,
    what: String,
    entries: &'a [(String, usize, Node)],
    used: Vec<bool>,
}

impl<'a> Fields<'a> {
    /// `what` names the table in messages (`[objective]`, `design variable 2`).
    pub fn new(origin: Origin<'a>, node: &'a Node, what: &str) -> Result<Self, String> {
        match &node.value {
            Value::Table(entries) => Ok(Self {
                origin,
                line: node.line,
                what: what.to_string(),
                entries,
                used: vec![false; entries.len()],
            }),
            other => Err(origin.error(
                node.line,
                format!("{what} must be a table, found {}", other.kind()),
            )),
        }
    }

    pub fn origin(&self) -> Origin<'a> {
        self.origin
    }

    pub fn error(&self, line: usize, message: impl std::fmt::Display) -> String {
        self.origin.error(line, message)
    }

    pub fn take(&mut self, key: &str) -> Option<&'a Node> {
        let index = self.entries.iter().position(|(k, _, _)| k == key)?;
        self.used[index] = true;
        Some(&self.entries[index].2)
    }

    /// Every entry not taken yet, in file order (for tables of names).
    pub fn rest(&mut self) -> Vec<(&'a str, &'a Node)> {
        let mut out = Vec::new();
        for (index, (key, _, node)) in self.entries.iter().enumerate() {
            if !self.used[index] {
                self.used[index] = true;
                out.push((key.as_str(), node));
            }
        }
        out
    }

    fn wrong(&self, key: &str, node: &Node, expected: &str) -> String {
        self.error(
            node.line,
            format!(
                "{} `{key}` must be {expected}, found {}",
                self.what,
                node.value.kind()
            ),
        )
    }

    pub fn number(&mut self, key: &str) -> Result<Option<f64>, String> {
        match self.take(key) {
            None => Ok(None),
            Some(node) => number(self.origin, node, &format!("{} `{key}`", self.what)).map(Some),
        }
    }

    /// A number that must be finite and positive.
    pub fn positive(&mut self, key: &str) -> Result<Option<f64>, String> {
        let line = self.take_line(key);
        match self.number(key)? {
            Some(v) if !(v > 0.0 && v.is_finite()) => Err(self.error(
                line,
                format!("{} `{key}` must be positive, found {v}", self.what),
            )),
            other => Ok(other),
        }
    }

    /// A whole number >= `min`.
    pub fn count(&mut self, key: &str, min: usize) -> Result<Option<usize>, String> {
        let line = self.take_line(key);
        match self.number(key)? {
            None => Ok(None),
            Some(v) if v.fract() == 0.0 && v >= min as f64 && v < 1e15 => Ok(Some(v as usize)),
            Some(v) => Err(self.error(
                line,
                format!(
                    "{} `{key}` must be a whole number >= {min}, found {v}",
                    self.what
                ),
            )),
        }
    }

    pub fn string(&mut self, key: &str) -> Result<Option<&'a str>, String> {
        match self.take(key) {
            None => Ok(None),
            Some(node) => match &node.value {
                Value::Str(s) => Ok(Some(s)),
                _ => Err(self.wrong(key, node, "a string")),
            },
        }
    }

    pub fn boolean(&mut self, key: &str) -> Result<Option<bool>, String> {
        match self.take(key) {
            None => Ok(None),
            Some(node) => match node.value {
                Value::Bool(b) => Ok(Some(b)),
                _ => Err(self.wrong(key, node, "true or false")),
            },
        }
    }

    pub fn array(&mut self, key: &str) -> Result<Option<&'a [Node]>, String> {
        match self.take(key) {
            None => Ok(None),
            Some(node) => match &node.value {
                Value::Array(items) => Ok(Some(items)),
                _ => Err(self.wrong(key, node, "an array")),
            },
        }
    }

    /// The line of a key's value (the table's line if absent); does not mark it read.
    pub fn take_line(&self, key: &str) -> usize {
        self.entries
            .iter()
            .find(|(k, _, _)| k == key)
            .map_or(self.line, |(_, _, node)| node.line)
    }

    /// Fails on the first key nobody read.
    pub fn finish(self) -> Result<(), String> {
        match self
            .entries
            .iter()
            .zip(&self.used)
            .find(|(_, used)| !**used)
        {
            None => Ok(()),
            Some(((key, line, _), _)) => Err(self
                .origin
                .error(*line, format!("unknown key `{key}` in {}", self.what))),
        }
    }
}

/// A number (booleans count as 0/1 for FMU start values of Boolean variables).
pub fn number(origin: Origin, node: &Node, what: &str) -> Result<f64, String> {
    match node.value {
        Value::Number(v) => Ok(v),
        Value::Bool(b) => Ok(f64::from(u8::from(b))),
        ref other => Err(origin.error(
            node.line,
            format!("{what} must be a number, found {}", other.kind()),
        )),
    }
}
