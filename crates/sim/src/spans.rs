//! Where each value of a scenario file is written: a map from dotted keys
//! (`controller.k[1]`) to line and column, built from the TOML parser's spans, so that every
//! error — a parse error, a non-finite number, a value out of its declared range — names its
//! place in the file.

use std::collections::HashMap;
use std::fmt;

use serde::de::{Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use toml::Spanned;

use crate::error::ConfigError;

/// A parsed TOML value, with the spans of its children.
enum Node {
    Table(Vec<(String, Spanned<Node>)>),
    Array(Vec<Spanned<Node>>),
    Float(f64),
    Other,
}

struct NodeVisitor;

impl<'de> Visitor<'de> for NodeVisitor {
    type Value = Node;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a TOML value")
    }

    fn visit_bool<E>(self, _: bool) -> Result<Node, E> {
        Ok(Node::Other)
    }
    fn visit_i64<E>(self, _: i64) -> Result<Node, E> {
        Ok(Node::Other)
    }
    fn visit_u64<E>(self, _: u64) -> Result<Node, E> {
        Ok(Node::Other)
    }
    fn visit_f64<E>(self, v: f64) -> Result<Node, E> {
        Ok(Node::Float(v))
    }
    fn visit_str<E>(self, _: &str) -> Result<Node, E> {
        Ok(Node::Other)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element::<Spanned<Node>>()? {
            out.push(v);
        }
        Ok(Node::Array(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
        let mut out = Vec::new();
        while let Some(k) = map.next_key::<String>()? {
            let v = map.next_value::<Spanned<Node>>()?;
            out.push((k, v));
        }
        Ok(Node::Table(out))
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NodeVisitor)
    }
}

/// 1-based line and column of a byte offset.
pub fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// A TOML syntax or schema error with its line and column.
pub fn toml_error(src: &str, e: &toml::de::Error) -> ConfigError {
    let msg = e.message().trim().to_string();
    match e.span() {
        Some(span) => {
            let (line, col) = line_col(src, span.start);
            ConfigError::Parse(format!("line {line}, column {col}: {msg}"))
        }
        None => ConfigError::Parse(msg),
    }
}

/// Dotted key → (line, column) of its key (or of the array element).
pub struct SpanIndex {
    places: HashMap<String, (usize, usize)>,
}

impl SpanIndex {
    /// Parses `src` and indexes every value; rejects any non-finite number (TOML allows `nan`
    /// and `inf`, no physical parameter does) with its key and place.
    pub fn parse(src: &str) -> Result<Self, ConfigError> {
        let root: Node = toml::from_str(src).map_err(|e| toml_error(src, &e))?;
        let mut index = Self {
            places: HashMap::new(),
        };
        index.walk(src, "", &root, None)?;
        Ok(index)
    }

    fn walk(
        &mut self,
        src: &str,
        path: &str,
        node: &Node,
        span: Option<std::ops::Range<usize>>,
    ) -> Result<(), ConfigError> {
        match node {
            Node::Table(entries) => {
                for (k, v) in entries {
                    let child = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    let start = key_start(src, v.span().start, k);
                    self.places.insert(child.clone(), line_col(src, start));
                    self.walk(src, &child, v.get_ref(), Some(v.span()))?;
                }
            }
            Node::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    let child = format!("{path}[{i}]");
                    self.places
                        .insert(child.clone(), line_col(src, v.span().start));
                    self.walk(src, &child, v.get_ref(), Some(v.span()))?;
                }
            }
            Node::Float(v) if !v.is_finite() => {
                let (l, c) = span.map_or((0, 0), |s| line_col(src, s.start));
                return Err(ConfigError::out_of_range(
                    path,
                    *v,
                    "a finite number (NaN and infinities are no physical value)",
                )
                .with_location(l, c));
            }
            Node::Float(_) | Node::Other => {}
        }
        Ok(())
    }

    /// Adds the line and column of the error's key (or of the nearest enclosing key).
    pub fn locate(&self, err: ConfigError) -> ConfigError {
        let Some(mut key) = err.key().map(str::to_string) else {
            return err;
        };
        loop {
            if let Some((l, c)) = self.places.get(&key) {
                return err.with_location(*l, *c);
            }
            let cut = match (key.rfind('['), key.rfind('.')) {
                (Some(b), Some(d)) => b.max(d),
                (Some(b), None) => b,
                (None, Some(d)) => d,
                (None, None) => return err,
            };
            key.truncate(cut);
        }
    }
}

/// The offset of `key` written before the value that starts at `value_start` on the same
/// line (`key = value`), or the value's offset when it cannot be found (inline tables).
fn key_start(src: &str, value_start: usize, key: &str) -> usize {
    let value_start = value_start.min(src.len());
    let line_start = src[..value_start].rfind('\n').map_or(0, |i| i + 1);
    let line = &src[line_start..value_start];
    match line.rfind(key) {
        Some(i) => {
            // Prefer the start of a quoted key.
            let before = &line[..i];
            let i = if before.ends_with('"') || before.ends_with('\'') {
                i - 1
            } else {
                i
            };
            line_start + i
        }
        None => value_start,
    }
}
