//! The one declaration of every scenario parameter.
//!
//! Each controller, reference, robot override and run setting declares its parameters here or
//! next to its law (`PARAMS` of each file in `control/`) as [`ParamSpec`]s: key, unit, physical
//! range, default and a one-line doc citing the seed's equation. Everything else reads them:
//! the scenario validation (finiteness and range, with the key, line and column), the app's
//! sliders and tooltips, the CLI's messages. A key that no declaration names is rejected.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// Degrees to radians.
pub const DEG: f64 = std::f64::consts::PI / 180.0;

/// How a parameter's value is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One number (a one-element list is accepted too).
    Scalar,
    /// One number for every joint, or one per joint.
    PerJoint,
    /// A gain matrix: a scalar (times identity), a diagonal, or full symmetric rows.
    Matrix,
    /// Two numbers (a point in the arm's plane).
    Pair,
    /// One of the listed words.
    Choice(&'static [&'static str]),
    /// Any text, checked where it is used (a file name: `[robot] urdf`).
    Text,
    /// Three numbers (a vector in space: `[robot] gravity_m_s2` of an arm read from a file).
    Triple,
    /// A list of words (names: `[robot] lock`).
    Words,
}

/// Where the value of an unset parameter comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DefaultRule {
    /// A fixed number (per joint where the shape is per joint).
    Value(f64),
    /// A word of a [`Shape::Choice`].
    Word(&'static str),
    /// Rule (30)'s recommendation `δ_i = 0.85 ω_i`, `ω_i = √τ_i^max / 2` (seed 003).
    Rule30Delta,
    /// The tip circle's centre: `(0, 0.6 · reach)` above (or below) the shoulder.
    TipCentre,
    /// The tip circle's radius: `0.2 · reach`.
    TipRadius,
    /// The robot model's own value.
    Model,
    /// No value: the parameter is optional and its absence has a meaning (see its doc).
    Unset,
}

/// A physical range `min <(=) v <= max` in the parameter's canonical unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub min: f64,
    /// Upper bound (inclusive).
    pub max: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
}

impl Range {
    /// `(min, max]`.
    pub const fn open(min: f64, max: f64) -> Self {
        Self {
            min,
            max,
            min_inclusive: false,
        }
    }

    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64) -> Self {
        Self {
            min,
            max,
            min_inclusive: true,
        }
    }

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && v <= self.max && (v > self.min || (self.min_inclusive && v == self.min))
    }

    /// `"(0, 10]"`.
    pub fn describe(&self) -> String {
        let open = if self.min_inclusive { "[" } else { "(" };
        format!(
            "{open}{}, {}]",
            crate::error::show_number(self.min),
            crate::error::show_number(self.max)
        )
    }
}

/// A second spelling of a parameter in another unit (`q0_deg` for `q0_rad`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AltUnit {
    /// The key in that unit.
    pub key: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Canonical value = written value × `scale`.
    pub scale: f64,
}

/// The declaration of one parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Scenario key, unit in the name (`step_s`, `torque_limit_nm`).
    pub key: &'static str,
    /// Unit of the canonical value, as shown after a slider ("" when dimensionless).
    pub unit: &'static str,
    /// How it is written.
    pub shape: Shape,
    /// Physical range of every number, in the canonical unit.
    pub range: Range,
    /// The value when unset.
    pub default: DefaultRule,
    /// One line, with the seed's equation number.
    pub doc: &'static str,
    /// A slider should be logarithmic (the range spans decades).
    pub log_scale: bool,
    /// Another spelling in another unit.
    pub alt: Option<AltUnit>,
    /// The span a slider offers (canonical unit) when the physical range is far wider than
    /// any useful setting: `(low, high, smallest positive of a log slider)`. Values outside
    /// it can still be typed (and are validated against [`Self::range`]).
    pub slider: Option<(f64, f64, f64)>,
    /// The value is a whole number (a seed).
    pub whole: bool,
}

impl ParamSpec {
    /// A declaration with the common defaults (linear slider, no second spelling).
    pub const fn new(
        key: &'static str,
        unit: &'static str,
        shape: Shape,
        range: Range,
        default: DefaultRule,
        doc: &'static str,
    ) -> Self {
        Self {
            key,
            unit,
            shape,
            range,
            default,
            doc,
            log_scale: false,
            alt: None,
            slider: None,
            whole: false,
        }
    }

    /// The same with a logarithmic slider.
    pub const fn log(mut self) -> Self {
        self.log_scale = true;
        self
    }

    /// The same with a slider over `low..=high` (canonical unit); `smallest` is the first
    /// non-zero value of a logarithmic slider that starts at 0 or spans it.
    pub const fn slider(mut self, low: f64, high: f64, smallest: f64) -> Self {
        self.slider = Some((low, high, smallest));
        self
    }

    /// The same for a whole number.
    pub const fn whole(mut self) -> Self {
        self.whole = true;
        self
    }

    /// The same with a second spelling in degrees (`key_deg` beside `key_rad`, ...).
    pub const fn degrees(mut self, key: &'static str, unit: &'static str) -> Self {
        self.alt = Some(AltUnit {
            key,
            unit,
            scale: DEG,
        });
        self
    }

    /// Whether `key` is this parameter's key or its other spelling.
    pub fn names(&self, key: &str) -> bool {
        self.key == key || self.alt.is_some_and(|a| a.key == key)
    }

    /// Checks one number (canonical unit) against the range; `path` is the dotted key.
    pub fn check(&self, path: &str, v: f64) -> Result<f64, ConfigError> {
        if self.range.contains(v) {
            if self.whole && v.fract() != 0.0 {
                return Err(ConfigError::out_of_range(
                    path,
                    v,
                    &format!("a whole number ({})", self.doc),
                ));
            }
            return Ok(v);
        }
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let expected = if v.is_finite() {
            format!("a number in {}{unit} ({})", self.range.describe(), self.doc)
        } else {
            format!(
                "a finite number in {}{unit} ({})",
                self.range.describe(),
                self.doc
            )
        };
        Err(ConfigError::out_of_range(path, v, &expected))
    }

    /// The choices of a [`Shape::Choice`] (empty otherwise).
    pub fn choices(&self) -> &'static [&'static str] {
        match self.shape {
            Shape::Choice(c) => c,
            _ => &[],
        }
    }
}

/// Finds the declaration of `key` (or of its other spelling) in a list.
pub fn find<'a>(specs: &'a [ParamSpec], key: &str) -> Option<&'a ParamSpec> {
    specs.iter().find(|s| s.names(key))
}

/// A written value, before it is checked against its declaration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// One number.
    Number(f64),
    /// A list of numbers.
    List(Vec<f64>),
    /// Rows of numbers.
    Matrix(Vec<Vec<f64>>),
    /// A word.
    Word(String),
    /// A list of words.
    Words(Vec<String>),
}

impl From<f64> for ParamValue {
    fn from(v: f64) -> Self {
        Self::Number(v)
    }
}

impl From<Vec<f64>> for ParamValue {
    fn from(v: Vec<f64>) -> Self {
        Self::List(v)
    }
}

impl From<&str> for ParamValue {
    fn from(v: &str) -> Self {
        Self::Word(v.to_string())
    }
}

impl From<Vec<Vec<f64>>> for ParamValue {
    fn from(v: Vec<Vec<f64>>) -> Self {
        Self::Matrix(v)
    }
}

impl ParamValue {
    /// Every number in the value (for finiteness checks).
    pub fn numbers(&self) -> Vec<f64> {
        match self {
            Self::Number(v) => vec![*v],
            Self::List(v) => v.clone(),
            Self::Matrix(m) => m.iter().flatten().copied().collect(),
            Self::Word(_) | Self::Words(_) => Vec::new(),
        }
    }
}

/// The parameters of one section, keyed by their written key, in a stable order.
pub type ParamSet = BTreeMap<String, ParamValue>;

/// What derived defaults depend on: the robot's motor limits and two-link geometry.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DefaultContext {
    /// Motor torque limits (N m), one per joint.
    pub torque_limits_nm: Vec<f64>,
    /// `(reach, y_sign)` of a planar two-link arm.
    pub two_link: Option<(f64, f64)>,
}

impl DefaultContext {
    /// The default of `spec` for joint `joint` (component `joint` of a pair); `None` when the
    /// parameter has no default value.
    pub fn value(&self, spec: &ParamSpec, joint: usize) -> Option<f64> {
        match spec.default {
            DefaultRule::Value(v) => Some(v),
            DefaultRule::Rule30Delta => self
                .torque_limits_nm
                .get(joint)
                .map(|t| 0.85 * t.sqrt() / 2.0),
            DefaultRule::TipCentre => self.two_link.map(|(reach, y_sign)| {
                if joint == 0 {
                    0.0
                } else {
                    y_sign * 0.6 * reach
                }
            }),
            DefaultRule::TipRadius => self.two_link.map(|(reach, _)| 0.2 * reach),
            DefaultRule::Word(_) | DefaultRule::Model | DefaultRule::Unset => None,
        }
    }
}

/// Reads a checked parameter set: the accessors apply the declaration (shape, spelling, range,
/// default) and name the offending key in every error. `section` is the dotted prefix.
pub struct Reader<'a> {
    /// `"controller"`, `"reference"`, `"robot"`.
    pub section: &'a str,
    /// The declarations that apply.
    pub specs: &'a [ParamSpec],
    /// The written values.
    pub set: &'a ParamSet,
    /// For derived defaults.
    pub context: &'a DefaultContext,
}

impl Reader<'_> {
    fn spec(&self, key: &str) -> &ParamSpec {
        // Declarations are compile-time constants: a missing one is a bug in this crate.
        find(self.specs, key).unwrap_or(&UNDECLARED)
    }

    fn path(&self, key: &str) -> String {
        if self.section.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.section)
        }
    }

    /// Rejects keys that no declaration of this section names, and a key given in both
    /// spellings.
    pub fn check_keys(&self, what: &str) -> Result<(), ConfigError> {
        for key in self.set.keys() {
            if find(self.specs, key).is_none() {
                let keys: Vec<&str> = self
                    .specs
                    .iter()
                    .flat_map(|s| std::iter::once(s.key).chain(s.alt.map(|a| a.key)))
                    .collect();
                let verb = if self.section == "robot" {
                    "is not a parameter of"
                } else {
                    "does not apply to"
                };
                return Err(ConfigError::Invalid {
                    key: self.path(key),
                    message: format!("{verb} {what} (its keys: {})", keys.join(", ")),
                });
            }
        }
        for spec in self.specs {
            if let Some(alt) = spec.alt {
                if self.set.contains_key(spec.key) && self.set.contains_key(alt.key) {
                    return Err(ConfigError::Invalid {
                        key: self.path(spec.key),
                        message: format!("give either {} or {}, not both", alt.key, spec.key),
                    });
                }
            }
        }
        Ok(())
    }

    /// The written value and the key it was written under, with the scale to canonical.
    fn written(&self, key: &str) -> Option<(String, &ParamValue, f64)> {
        let spec = self.spec(key);
        if let Some(v) = self.set.get(spec.key) {
            return Some((self.path(spec.key), v, 1.0));
        }
        let alt = spec.alt?;
        self.set
            .get(alt.key)
            .map(|v| (self.path(alt.key), v, alt.scale))
    }

    /// Whether the parameter is written (in either spelling).
    pub fn is_set(&self, key: &str) -> bool {
        self.written(key).is_some()
    }

    fn missing(&self, key: &str) -> ConfigError {
        ConfigError::Invalid {
            key: self.path(key),
            message: "has no default here: give a value".into(),
        }
    }

    /// Checks the keys and every written value of the section for `n` joints (shape, spelling,
    /// length, range), without needing the robot; `what` names the section in errors.
    pub fn check_all(&self, what: &str, n: usize) -> Result<(), ConfigError> {
        self.check_keys(what)?;
        for spec in self.specs.iter().filter(|s| self.is_set(s.key)) {
            match spec.shape {
                Shape::PerJoint => {
                    self.per_joint(spec.key, n)?;
                }
                Shape::Matrix => {
                    self.matrix(spec.key, n)?;
                }
                Shape::Pair => {
                    self.pair(spec.key)?;
                }
                Shape::Choice(_) => {
                    self.word(spec.key)?;
                }
                Shape::Scalar => {
                    self.scalar(spec.key)?;
                }
                Shape::Text => {
                    self.text(spec.key)?;
                }
                Shape::Triple => {
                    self.triple(spec.key)?;
                }
                Shape::Words => {
                    self.words(spec.key)?;
                }
            }
        }
        Ok(())
    }

    /// A scalar parameter (canonical unit), checked.
    pub fn scalar(&self, key: &str) -> Result<f64, ConfigError> {
        let spec = self.spec(key);
        match self.written(key) {
            None => self.context.value(spec, 0).ok_or_else(|| self.missing(key)),
            Some((path, value, scale)) => {
                let v = match value {
                    ParamValue::Number(v) => *v,
                    ParamValue::List(l) if l.len() == 1 => l[0],
                    ParamValue::List(l) => {
                        return Err(ConfigError::wrong_length(&path, l.len(), 1))
                    }
                    _ => return Err(wrong_type(&path, "a number")),
                };
                spec.check(&path, v * scale).map_err(|e| restate(e, v))
            }
        }
    }

    /// An optional scalar: `None` when unset and without a default.
    pub fn scalar_opt(&self, key: &str) -> Result<Option<f64>, ConfigError> {
        if self.is_set(key) || self.context.value(self.spec(key), 0).is_some() {
            self.scalar(key).map(Some)
        } else {
            Ok(None)
        }
    }

    /// `n` values (canonical unit) of a per-joint parameter, checked.
    pub fn per_joint(&self, key: &str, n: usize) -> Result<Vec<f64>, ConfigError> {
        let spec = self.spec(key);
        match self.written(key) {
            None => (0..n)
                .map(|j| self.context.value(spec, j).ok_or_else(|| self.missing(key)))
                .collect(),
            Some((path, value, scale)) => {
                let raw = match value {
                    ParamValue::Number(v) => vec![*v; n],
                    ParamValue::List(l) if l.len() == n => l.clone(),
                    ParamValue::List(l) => {
                        return Err(ConfigError::wrong_length(&path, l.len(), n))
                    }
                    _ => return Err(wrong_type(&path, "a number or a list of numbers")),
                };
                raw.iter()
                    .enumerate()
                    .map(|(j, v)| {
                        spec.check(&format!("{path}[{j}]"), v * scale)
                            .map_err(|e| restate(e, *v))
                    })
                    .collect()
            }
        }
    }

    /// An optional per-joint parameter: `None` when unset and without a default.
    pub fn per_joint_opt(&self, key: &str, n: usize) -> Result<Option<Vec<f64>>, ConfigError> {
        if self.is_set(key) || self.context.value(self.spec(key), 0).is_some() {
            self.per_joint(key, n).map(Some)
        } else {
            Ok(None)
        }
    }

    /// Three numbers (canonical unit), each checked against the range; `None` when unset.
    pub fn triple(&self, key: &str) -> Result<Option<[f64; 3]>, ConfigError> {
        let spec = self.spec(key);
        match self.written(key) {
            None => Ok(None),
            Some((path, ParamValue::List(v), scale)) => {
                if v.len() != 3 {
                    return Err(wrong_type(
                        &path,
                        &format!("3 numbers [x, y, z], got {}", v.len()),
                    ));
                }
                let mut out = [0.0; 3];
                for (i, x) in v.iter().enumerate() {
                    out[i] = spec
                        .check(&format!("{path}[{i}]"), x * scale)
                        .map_err(|e| restate(e, *x))?;
                }
                Ok(Some(out))
            }
            Some((path, _, _)) => Err(wrong_type(&path, "a list of 3 numbers")),
        }
    }

    /// A text parameter as written; `None` when unset.
    pub fn text(&self, key: &str) -> Result<Option<&str>, ConfigError> {
        match self.written(key) {
            None => Ok(None),
            Some((_, ParamValue::Word(w), _)) => Ok(Some(w.as_str())),
            Some((path, _, _)) => Err(wrong_type(&path, "a text in quotes")),
        }
    }

    /// A list of words as written (one word alone counts as a list of one); empty when unset.
    pub fn words(&self, key: &str) -> Result<Vec<String>, ConfigError> {
        match self.written(key) {
            None => Ok(Vec::new()),
            Some((_, ParamValue::Words(w), _)) => Ok(w.clone()),
            Some((_, ParamValue::Word(w), _)) => Ok(vec![w.clone()]),
            Some((_, ParamValue::List(l), _)) if l.is_empty() => Ok(Vec::new()),
            Some((path, _, _)) => Err(wrong_type(&path, "a list of names in quotes")),
        }
    }

    /// A pair (canonical unit), checked.
    pub fn pair(&self, key: &str) -> Result<[f64; 2], ConfigError> {
        let v = self.per_joint(key, 2)?;
        Ok([v[0], v[1]])
    }

    /// An `n × n` gain matrix (rows), each entry checked against the range; the diagonal of
    /// a scalar or diagonal gain, zeros elsewhere.
    pub fn matrix(&self, key: &str, n: usize) -> Result<Vec<Vec<f64>>, ConfigError> {
        let spec = self.spec(key);
        let diag = |d: Vec<f64>| -> Vec<Vec<f64>> {
            (0..n)
                .map(|i| (0..n).map(|j| if i == j { d[i] } else { 0.0 }).collect())
                .collect()
        };
        match self.written(key) {
            None => {
                let d: Result<Vec<f64>, _> = (0..n)
                    .map(|j| self.context.value(spec, j).ok_or_else(|| self.missing(key)))
                    .collect();
                Ok(diag(d?))
            }
            Some((path, ParamValue::Matrix(rows), _)) => {
                if rows.len() != n {
                    return Err(ConfigError::wrong_length(&path, rows.len(), n));
                }
                let mut out = vec![vec![0.0; n]; n];
                for (i, row) in rows.iter().enumerate() {
                    if row.len() != n {
                        return Err(ConfigError::wrong_length(
                            &format!("{path}[{i}]"),
                            row.len(),
                            n,
                        ));
                    }
                    for (j, v) in row.iter().enumerate() {
                        if !(v.is_finite() && v.abs() <= spec.range.max) {
                            return Err(ConfigError::out_of_range(
                                &format!("{path}[{i}][{j}]"),
                                *v,
                                &format!(
                                    "finite entries with |a| <= {} ({})",
                                    spec.range.max, spec.doc
                                ),
                            ));
                        }
                        out[i][j] = *v;
                    }
                }
                Ok(out)
            }
            Some(_) => Ok(diag(self.per_joint(key, n)?)),
        }
    }

    /// A word of a [`Shape::Choice`], checked.
    pub fn word(&self, key: &str) -> Result<&str, ConfigError> {
        let spec = self.spec(key);
        match self.written(key) {
            None => match spec.default {
                DefaultRule::Word(w) => Ok(w),
                _ => Err(self.missing(key)),
            },
            Some((path, ParamValue::Word(w), _)) => spec
                .choices()
                .iter()
                .find(|c| **c == w.as_str())
                .copied()
                .ok_or_else(|| ConfigError::Invalid {
                    key: path,
                    message: format!(
                        "\"{w}\" is not one of {} ({})",
                        spec.choices().join(" | "),
                        spec.doc
                    ),
                }),
            Some((path, _, _)) => Err(wrong_type(
                &path,
                &format!("one of {}", spec.choices().join(" | ")),
            )),
        }
    }
}

/// Declarations are `'static`; a reader asked for an undeclared key sees this one, which
/// accepts nothing (so the bug surfaces as an error, never as a panic).
const UNDECLARED: ParamSpec = ParamSpec::new(
    "(undeclared)",
    "",
    Shape::Scalar,
    Range::closed(f64::NAN, f64::NAN),
    DefaultRule::Unset,
    "undeclared parameter",
);

fn wrong_type(path: &str, expected: &str) -> ConfigError {
    ConfigError::Invalid {
        key: path.to_string(),
        message: format!("expected {expected}"),
    }
}

/// Range errors report the value as written (in the written unit).
fn restate(e: ConfigError, written: f64) -> ConfigError {
    match e {
        ConfigError::OutOfRange {
            key,
            expected,
            location,
            ..
        } => ConfigError::OutOfRange {
            key,
            value: written,
            expected,
            location,
        },
        other => other,
    }
}
