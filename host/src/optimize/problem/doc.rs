//! The problem file as a tree whose every value knows its line, read from TOML or JSON, so that
//! an error about a value (an unknown variable, inverted bounds) names the line it is on.
//!
//! TOML goes through the `toml` crate's spanned parser; JSON through the small recursive
//! descent reader below (RFC 8259: objects, arrays, strings with escapes, numbers, literals),
//! because serde_json keeps no positions.

/// A value and the 1-based line it starts on.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub line: usize,
    pub value: Value,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Bool(bool),
    Number(f64),
    Str(String),
    Array(Vec<Node>),
    /// Keys in file order, each with the line of the key.
    Table(Vec<(String, usize, Node)>),
}

impl Value {
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::Str(_) => "a string",
            Value::Array(_) => "an array",
            Value::Table(_) => "a table",
        }
    }
}

/// 1-based line of a byte offset.
pub fn line_of(text: &str, offset: usize) -> usize {
    1 + text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// Parses TOML or JSON (JSON if the first non-blank character is `{`).
pub fn parse(text: &str) -> Result<Node, String> {
    if text.trim_start().starts_with('{') {
        Json { text, pos: 0 }.document()
    } else {
        parse_toml(text)
    }
}

fn parse_toml(text: &str) -> Result<Node, String> {
    use toml::de::{DeTable, DeValue};
    fn convert(text: &str, value: &toml::Spanned<DeValue>) -> Result<Node, String> {
        let line = line_of(text, value.span().start);
        let number = |s: &str| -> Result<f64, String> {
            s.replace('_', "")
                .parse::<f64>()
                .map_err(|_| format!("line {line}: `{s}` is not a number"))
        };
        let value = match value.get_ref() {
            DeValue::Boolean(b) => Value::Bool(*b),
            DeValue::Integer(i) if i.radix() == 10 => Value::Number(number(i.as_str())?),
            DeValue::Integer(i) => Value::Number(
                i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                    .map_err(|e| format!("line {line}: {e}"))? as f64,
            ),
            DeValue::Float(f) => Value::Number(match f.as_str() {
                "inf" | "+inf" => f64::INFINITY,
                "-inf" => f64::NEG_INFINITY,
                s => number(s)?,
            }),
            DeValue::String(s) => Value::Str(s.to_string()),
            DeValue::Datetime(_) => return Err(format!("line {line}: dates are not used here")),
            DeValue::Array(items) => Value::Array(
                items
                    .iter()
                    .map(|item| convert(text, item))
                    .collect::<Result<_, _>>()?,
            ),
            DeValue::Table(table) => table_value(text, table)?,
        };
        Ok(Node { line, value })
    }
    fn table_value(text: &str, table: &DeTable) -> Result<Value, String> {
        table
            .iter()
            .map(|(key, value)| {
                Ok((
                    key.get_ref().to_string(),
                    line_of(text, key.span().start),
                    convert(text, value)?,
                ))
            })
            .collect::<Result<_, String>>()
            .map(Value::Table)
    }
    let table = DeTable::parse(text).map_err(|e| {
        let line = e.span().map_or(0, |s| line_of(text, s.start));
        format!("line {line}: {}", e.message().trim())
    })?;
    Ok(Node {
        line: 1,
        value: table_value(text, table.get_ref())?,
    })
}

/// JSON reader with positions.
struct Json<'a> {
    text: &'a str,
    pos: usize,
}

impl Json<'_> {
    fn error(&self, message: &str) -> String {
        format!("line {}: {message}", line_of(self.text, self.pos))
    }

    fn skip_blank(&mut self) {
        let rest = &self.text[self.pos..];
        self.pos += rest.len() - rest.trim_start_matches([' ', '\t', '\n', '\r']).len();
    }

    fn peek(&self) -> Option<u8> {
        self.text.as_bytes().get(self.pos).copied()
    }

    fn expect(&mut self, byte: u8) -> Result<(), String> {
        self.skip_blank();
        if self.peek() == Some(byte) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.error(&format!("expected `{}`", byte as char)))
        }
    }

    fn document(mut self) -> Result<Node, String> {
        let node = self.value()?;
        self.skip_blank();
        if self.pos < self.text.len() {
            return Err(self.error("text after the end of the document"));
        }
        Ok(node)
    }

    fn value(&mut self) -> Result<Node, String> {
        self.skip_blank();
        let line = line_of(self.text, self.pos);
        let value = match self.peek() {
            Some(b'{') => self.object()?,
            Some(b'[') => {
                self.pos += 1;
                let mut items = Vec::new();
                self.skip_blank();
                if self.peek() == Some(b']') {
                    self.pos += 1;
                } else {
                    loop {
                        items.push(self.value()?);
                        if self.separator(b']')? {
                            break;
                        }
                    }
                }
                Value::Array(items)
            }
            Some(b'"') => Value::Str(self.string()?),
            Some(b't' | b'f' | b'n') => {
                let rest = &self.text[self.pos..];
                let (word, value) = [("true", Value::Bool(true)), ("false", Value::Bool(false))]
                    .into_iter()
                    .find(|(w, _)| rest.starts_with(w))
                    .ok_or_else(|| self.error("expected a value (null is not used here)"))?;
                self.pos += word.len();
                value
            }
            Some(_) => {
                let rest = &self.text[self.pos..];
                let len = rest
                    .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
                    .unwrap_or(rest.len());
                let number = rest[..len]
                    .parse::<f64>()
                    .map_err(|_| self.error("expected a value"))?;
                self.pos += len;
                Value::Number(number)
            }
            None => return Err(self.error("unexpected end of the document")),
        };
        Ok(Node { line, value })
    }

    /// After an item: `,` (more follow) or the closing byte (true).
    fn separator(&mut self, close: u8) -> Result<bool, String> {
        self.skip_blank();
        match self.peek() {
            Some(b',') => {
                self.pos += 1;
                Ok(false)
            }
            Some(b) if b == close => {
                self.pos += 1;
                Ok(true)
            }
            _ => Err(self.error(&format!("expected `,` or `{}`", close as char))),
        }
    }

    fn object(&mut self) -> Result<Value, String> {
        self.pos += 1;
        let mut entries = Vec::new();
        self.skip_blank();
        if self.peek() == Some(b'}') {
            self.pos += 1;
            return Ok(Value::Table(entries));
        }
        loop {
            self.skip_blank();
            let line = line_of(self.text, self.pos);
            if self.peek() != Some(b'"') {
                return Err(self.error("expected a key in double quotes"));
            }
            let key = self.string()?;
            if entries.iter().any(|(k, _, _)| *k == key) {
                return Err(format!("line {line}: duplicate key `{key}`"));
            }
            self.expect(b':')?;
            entries.push((key, line, self.value()?));
            if self.separator(b'}')? {
                return Ok(Value::Table(entries));
            }
        }
    }

    fn string(&mut self) -> Result<String, String> {
        self.pos += 1;
        let mut out = String::new();
        let mut chars = self.text[self.pos..].char_indices();
        while let Some((i, c)) = chars.next() {
            match c {
                '"' => {
                    self.pos += i + 1;
                    return Ok(out);
                }
                '\\' => {
                    let (_, e) = chars
                        .next()
                        .ok_or_else(|| self.error("unfinished string"))?;
                    out.push(match e {
                        'n' => '\n',
                        't' => '\t',
                        'r' => '\r',
                        'b' => '\u{8}',
                        'f' => '\u{c}',
                        'u' => {
                            let hex: String = (0..4)
                                .filter_map(|_| chars.next())
                                .map(|(_, h)| h)
                                .collect();
                            u32::from_str_radix(&hex, 16)
                                .ok()
                                .and_then(char::from_u32)
                                .ok_or_else(|| self.error("bad \\u escape"))?
                        }
                        '"' | '\\' | '/' => e,
                        _ => return Err(self.error(&format!("bad escape `\\{e}`"))),
                    });
                }
                '\n' => return Err(self.error("unfinished string")),
                c => out.push(c),
            }
        }
        Err(self.error("unfinished string"))
    }
}

#[cfg(test)]
mod tests {
    use super::{Node, Value, parse};

    fn table(node: &Node) -> &[(String, usize, Node)] {
        match &node.value {
            Value::Table(t) => t,
            other => panic!("not a table: {other:?}"),
        }
    }

    #[test]
    fn toml_and_json_give_the_same_tree_with_lines() {
        let toml = "a = 1\n\n[b]\nc = \"x\"\nd = [true, 2.5]\n";
        let json = "{\"a\": 1,\n\n\"b\": {\n\"c\": \"x\",\n\"d\": [true, 2.5]}}";
        for text in [toml, json] {
            let root = parse(text).unwrap();
            let entries = table(&root);
            assert_eq!(entries[0].0, "a");
            assert_eq!(entries[0].2.value, Value::Number(1.0));
            let b = table(&entries[1].2);
            assert_eq!((b[0].0.as_str(), b[0].1), ("c", 4), "{text}");
            assert_eq!(b[0].2.value, Value::Str("x".into()));
            assert_eq!(b[1].2.line, 5);
            let Value::Array(d) = &b[1].2.value else {
                panic!()
            };
            assert_eq!(d[0].value, Value::Bool(true));
            assert_eq!(d[1].value, Value::Number(2.5));
        }
    }

    #[test]
    fn syntax_errors_name_the_line() {
        for (text, line) in [
            ("a = 1\nb = = 2\n", "line 2"),
            ("{\"a\": 1,\n\"b\" 2}", "line 2"),
            ("{\"a\": \"x\\q\"}", "line 1"),
            ("{\"a\": 1,\n\"a\": 2}", "line 2: duplicate key `a`"),
            ("{\"a\": [1,\n2,,]}", "line 2"),
        ] {
            let error = parse(text).unwrap_err();
            assert!(error.starts_with(line), "{text:?}: {error}");
        }
    }

    #[test]
    fn json_strings_unescape() {
        let root = parse(r#"{"s": "a\"b\\c\u00e9\n"}"#).unwrap();
        assert_eq!(table(&root)[0].2.value, Value::Str("a\"b\\cé\n".into()));
    }
}
