//! The language of the user's own control laws and Lyapunov functions: a text such as
//! `-kp*e - kv*de + g` is parsed once ([`parse`]), its names resolved and its shapes checked
//! against the arm's joint count, and compiled to a flat program of operations on slots
//! ([`Program`]), which evaluates over any number type ([`Real`]: `f64` in the scalar
//! engine, a lane group in the batch engine) with no name lookup at run time. The cost of an
//! evaluation is bounded by the text: no loops, no I/O, a text of at most [`MAX_TEXT`] bytes.
//!
//! Values are scalars, `n`-vectors and `n × n` matrices. `+ − /` and the functions act
//! element by element, a scalar broadcast to any shape; `*` is element-wise too, except
//! `matrix * vector` and `matrix * matrix`, the products.

mod eval;
mod fault;
mod parse;

pub use eval::Dual;

use std::collections::HashMap;

use crate::real::Real;
use parse::{BinOp, Expr, Node, Pos};

/// The longest text a law may be (bytes).
pub const MAX_TEXT: usize = 16 * 1024;

/// What is wrong with a text, and where (1-based line and column).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {message}")]
pub struct ExprError {
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// The shape of a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Scalar,
    /// `n` entries, one a joint.
    Vector(usize),
    /// `n × n`, column-major.
    Matrix(usize),
}

impl Shape {
    /// How many numbers it holds.
    pub fn len(self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector(n) => n,
            Shape::Matrix(n) => n * n,
        }
    }

    /// Whether it holds none (never: a 0-joint arm does not exist).
    pub fn is_empty(self) -> bool {
        self.len() == 0
    }

    fn describe(self) -> String {
        match self {
            Shape::Scalar => "a scalar".into(),
            Shape::Vector(n) => format!("a {n}-vector"),
            Shape::Matrix(n) => format!("a {n}×{n} matrix"),
        }
    }
}

/// An element-wise function of one value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Un {
    Neg,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Ln,
    Log10,
    Sqrt,
    Abs,
    Sign,
}

/// An element-wise function of two values (a scalar broadcast).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Atan2,
    Min,
    Max,
    /// `sat(x, φ) = clamp(x / φ, −1, 1)`.
    Sat,
}

const UNARY: &[(&str, Un)] = &[
    ("sin", Un::Sin),
    ("cos", Un::Cos),
    ("tan", Un::Tan),
    ("asin", Un::Asin),
    ("acos", Un::Acos),
    ("atan", Un::Atan),
    ("sinh", Un::Sinh),
    ("cosh", Un::Cosh),
    ("tanh", Un::Tanh),
    ("exp", Un::Exp),
    ("ln", Un::Ln),
    ("log10", Un::Log10),
    ("sqrt", Un::Sqrt),
    ("abs", Un::Abs),
    ("sign", Un::Sign),
];

const BINARY: &[(&str, Bin)] = &[
    ("atan2", Bin::Atan2),
    ("min", Bin::Min),
    ("max", Bin::Max),
    ("sat", Bin::Sat),
];

/// The functions that are not element-wise, with their argument counts.
const OTHER: &[(&str, usize)] = &[
    ("clamp", 3),
    ("dot", 2),
    ("norm", 1),
    ("transpose", 1),
    ("inverse", 1),
];

/// Whether `name` is one of the functions.
fn is_function(name: &str) -> bool {
    UNARY.iter().any(|(n, _)| *n == name)
        || BINARY.iter().any(|(n, _)| *n == name)
        || OTHER.iter().any(|(n, _)| *n == name)
}

/// A slot range: `len` numbers from `at`; `step` 0 reads one number for all (a broadcast
/// scalar), 1 reads them in turn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Arg {
    at: usize,
    step: usize,
}

/// One operation of a compiled program, on slots of its scratch space.
#[derive(Clone, Debug, PartialEq)]
enum Op {
    Const {
        dst: usize,
        value: f64,
    },
    Copy {
        src: usize,
        dst: usize,
        len: usize,
    },
    Un {
        f: Un,
        src: usize,
        dst: usize,
        len: usize,
    },
    Bin {
        f: Bin,
        a: Arg,
        b: Arg,
        dst: usize,
        len: usize,
    },
    Clamp {
        x: Arg,
        lo: Arg,
        hi: Arg,
        dst: usize,
        len: usize,
    },
    MatVec {
        m: usize,
        v: usize,
        dst: usize,
        n: usize,
    },
    MatMat {
        a: usize,
        b: usize,
        dst: usize,
        n: usize,
    },
    Transpose {
        src: usize,
        dst: usize,
        n: usize,
    },
    Inverse {
        src: usize,
        dst: usize,
        n: usize,
    },
    Dot {
        a: usize,
        b: usize,
        dst: usize,
        n: usize,
    },
}

/// A value during compilation: where it lives and its shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Val {
    at: usize,
    shape: Shape,
}

/// The names a text may read, with their shapes, in the order their values are given.
#[derive(Clone, Debug, Default)]
pub struct Symbols {
    names: Vec<(String, Shape)>,
}

impl Symbols {
    /// No names.
    pub fn new() -> Self {
        Self::default()
    }

    /// One more input. A vector's entries are also `name1`, `name2`, … (1-based).
    #[must_use]
    pub fn with(mut self, name: &str, shape: Shape) -> Self {
        self.names.push((name.to_string(), shape));
        self
    }

    /// Whether `name` is one of them.
    fn has(&self, name: &str) -> bool {
        self.names.iter().any(|(n, _)| n == name)
    }
}

/// A compiled text: evaluate it with [`Program::eval`] after writing its inputs at
/// [`Program::input`].
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    ops: Vec<Op>,
    /// Where in the text each operation comes from.
    at: Vec<Pos>,
    /// The text (for a run-time fault's excerpt).
    source: String,
    inputs: Vec<(String, Val)>,
    read: Vec<String>,
    out: usize,
    shape: Shape,
    slots: usize,
}

struct Compiler<'a> {
    /// The inputs the text reads, each given its slots when first read (an input the text
    /// does not read takes no slot and is not written).
    inputs: Vec<(String, Val)>,
    ops: Vec<Op>,
    /// Where each operation comes from: the node that emitted it.
    at: Vec<Pos>,
    slots: usize,
    names: HashMap<String, Val>,
    symbols: &'a Symbols,
    /// The inputs the text reads.
    read: Vec<String>,
}

fn error(pos: Pos, message: impl Into<String>) -> ExprError {
    ExprError {
        line: pos.line,
        column: pos.column,
        message: message.into(),
    }
}

/// Edit distance, for "did you mean".
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

impl Compiler<'_> {
    /// Notes that the text reads `name`, if it is an input.
    fn read(&mut self, name: &str) {
        let input = self.symbols.names.iter().any(|(n, _)| n == name);
        if input && !self.read.iter().any(|n| n == name) {
            self.read.push(name.to_string());
        }
    }

    fn alloc(&mut self, shape: Shape) -> Val {
        let v = Val {
            at: self.slots,
            shape,
        };
        self.slots += shape.len();
        v
    }

    /// The input `name`'s slots (given them at its first read); `None` for a name that is
    /// no input.
    fn input_val(&mut self, name: &str) -> Option<Val> {
        if let Some((_, v)) = self.inputs.iter().find(|(n, _)| n == name) {
            return Some(*v);
        }
        let shape = self.symbols.names.iter().find(|(n, _)| n == name)?.1;
        let v = self.alloc(shape);
        self.inputs.push((name.to_string(), v));
        Some(v)
    }

    /// A `let`'s value or an input, by name.
    fn lookup(&mut self, name: &str) -> Option<Val> {
        if let Some(v) = self.names.get(name).copied() {
            return Some(v);
        }
        let v = self.input_val(name)?;
        self.read(name);
        Some(v)
    }

    fn known_names(&self) -> Vec<String> {
        let mut all: Vec<String> = self.names.keys().cloned().collect();
        all.extend(self.symbols.names.iter().map(|(n, _)| n.clone()));
        all.extend(UNARY.iter().map(|(n, _)| n.to_string()));
        all.extend(BINARY.iter().map(|(n, _)| n.to_string()));
        all.extend(OTHER.iter().map(|(n, _)| n.to_string()));
        all.sort();
        all
    }

    fn unknown(&self, name: &str, pos: Pos) -> ExprError {
        let nearest = self
            .known_names()
            .into_iter()
            .min_by_key(|k| (distance(name, k), k.len()));
        let hint = match nearest {
            Some(k) if distance(name, &k) <= 2.max(name.len() / 3) => {
                format!(" (did you mean `{k}`?)")
            }
            _ => String::new(),
        };
        error(pos, format!("unknown name `{name}`{hint}"))
    }

    /// `name`, or `name` + a 1-based joint number of a vector input (`q1`, `e2`).
    fn name(&mut self, name: &str, pos: Pos) -> Result<Val, ExprError> {
        if let Some(v) = self.lookup(name) {
            return Ok(v);
        }
        let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
        if digits > 0 && digits < name.len() {
            let (stem, num) = name.split_at(name.len() - digits);
            if let Ok(k) = num.parse::<usize>() {
                if let Some(v) = self.lookup(stem) {
                    return self.entry(v, k, &format!("`{stem}`"), pos);
                }
            }
        }
        Err(self.unknown(name, pos))
    }

    /// Entry `k` (1-based) of the vector `v`.
    fn entry(&mut self, v: Val, k: usize, what: &str, pos: Pos) -> Result<Val, ExprError> {
        match v.shape {
            Shape::Vector(n) if (1..=n).contains(&k) => Ok(Val {
                at: v.at + k - 1,
                shape: Shape::Scalar,
            }),
            Shape::Vector(n) => Err(error(
                pos,
                format!("{what} has {n} entries (1 to {n}): there is no entry {k}"),
            )),
            other => Err(error(
                pos,
                format!(
                    "{what} is {}: only a vector has numbered entries",
                    other.describe()
                ),
            )),
        }
    }

    /// Compiles `node`; its own operations (those its children did not emit) are marked as
    /// coming from its place in the text.
    fn node(&mut self, node: &Node) -> Result<Val, ExprError> {
        let v = self.node_ops(node);
        self.at.resize(self.ops.len(), node.pos);
        v
    }

    fn node_ops(&mut self, node: &Node) -> Result<Val, ExprError> {
        let pos = node.pos;
        match &node.expr {
            Expr::Num(v) => {
                let out = self.alloc(Shape::Scalar);
                self.ops.push(Op::Const {
                    dst: out.at,
                    value: *v,
                });
                Ok(out)
            }
            Expr::Name(n) => self.name(n, pos),
            Expr::Neg(inner) => {
                let v = self.node(inner)?;
                Ok(self.unary(Un::Neg, v))
            }
            Expr::Bin(op, a, b) => {
                let (va, vb) = (self.node(a)?, self.node(b)?);
                self.binary(*op, va, vb, pos)
            }
            Expr::Call(name, args) => self.call(name, args, pos),
            Expr::Index(base, index) => {
                let v = self.node(base)?;
                let k = match index.expr {
                    Expr::Num(k) if k >= 1.0 && k.fract() == 0.0 => k as usize,
                    _ => {
                        return Err(error(
                            index.pos,
                            "an index is a whole number from 1 (`q[1]`): it cannot be computed",
                        ))
                    }
                };
                self.entry(v, k, "the value indexed", pos)
            }
            Expr::List(items) => self.list(items, pos),
        }
    }

    fn list(&mut self, items: &[Node], pos: Pos) -> Result<Val, ExprError> {
        let mut vals = Vec::with_capacity(items.len());
        for item in items {
            let v = self.node(item)?;
            if v.shape != Shape::Scalar {
                return Err(error(
                    item.pos,
                    format!(
                        "a vector's entries are scalars, this is {}",
                        v.shape.describe()
                    ),
                ));
            }
            vals.push(v);
        }
        if vals.is_empty() {
            return Err(error(pos, "an empty vector"));
        }
        let out = self.alloc(Shape::Vector(vals.len()));
        for (k, v) in vals.iter().enumerate() {
            self.ops.push(Op::Copy {
                src: v.at,
                dst: out.at + k,
                len: 1,
            });
        }
        Ok(out)
    }

    fn unary(&mut self, f: Un, v: Val) -> Val {
        let out = self.alloc(v.shape);
        self.ops.push(Op::Un {
            f,
            src: v.at,
            dst: out.at,
            len: v.shape.len(),
        });
        out
    }

    /// The shape of an element-wise result of `a` and `b`, broadcasting a scalar.
    fn broadcast(&self, a: Val, b: Val, what: &str, pos: Pos) -> Result<Shape, ExprError> {
        match (a.shape, b.shape) {
            (Shape::Scalar, s) | (s, Shape::Scalar) => Ok(s),
            (x, y) if x == y => Ok(x),
            (x, y) => Err(error(
                pos,
                format!(
                    "dimension mismatch: {what} of {} and {}",
                    x.describe(),
                    y.describe()
                ),
            )),
        }
    }

    fn elementwise(
        &mut self,
        f: Bin,
        a: Val,
        b: Val,
        what: &str,
        pos: Pos,
    ) -> Result<Val, ExprError> {
        let shape = self.broadcast(a, b, what, pos)?;
        let out = self.alloc(shape);
        let arg = |v: Val| Arg {
            at: v.at,
            step: usize::from(v.shape != Shape::Scalar),
        };
        self.ops.push(Op::Bin {
            f,
            a: arg(a),
            b: arg(b),
            dst: out.at,
            len: shape.len(),
        });
        Ok(out)
    }

    fn binary(&mut self, op: BinOp, a: Val, b: Val, pos: Pos) -> Result<Val, ExprError> {
        match (op, a.shape, b.shape) {
            (BinOp::Mul, Shape::Matrix(n), Shape::Vector(m)) if n == m => {
                let out = self.alloc(Shape::Vector(n));
                self.ops.push(Op::MatVec {
                    m: a.at,
                    v: b.at,
                    dst: out.at,
                    n,
                });
                Ok(out)
            }
            (BinOp::Mul, Shape::Matrix(n), Shape::Matrix(m)) if n == m => {
                let out = self.alloc(Shape::Matrix(n));
                self.ops.push(Op::MatMat {
                    a: a.at,
                    b: b.at,
                    dst: out.at,
                    n,
                });
                Ok(out)
            }
            (BinOp::Mul, Shape::Matrix(_), Shape::Vector(_)) | (BinOp::Mul, Shape::Vector(_), Shape::Matrix(_)) => {
                Err(error(
                    pos,
                    format!(
                        "dimension mismatch: the product of {} and {} (a matrix multiplies a vector on its right)",
                        a.shape.describe(),
                        b.shape.describe()
                    ),
                ))
            }
            (BinOp::Add, ..) => self.elementwise(Bin::Add, a, b, "the sum", pos),
            (BinOp::Sub, ..) => self.elementwise(Bin::Sub, a, b, "the difference", pos),
            (BinOp::Mul, ..) => self.elementwise(Bin::Mul, a, b, "the product", pos),
            (BinOp::Div, ..) => self.elementwise(Bin::Div, a, b, "the quotient", pos),
            (BinOp::Pow, ..) => self.elementwise(Bin::Pow, a, b, "the power", pos),
        }
    }

    fn call(&mut self, name: &str, args: &[Node], pos: Pos) -> Result<Val, ExprError> {
        let count = |want: usize| -> Result<(), ExprError> {
            if args.len() == want {
                Ok(())
            } else {
                Err(error(
                    pos,
                    format!(
                        "`{name}` takes {want} argument{}, not {}",
                        if want == 1 { "" } else { "s" },
                        args.len()
                    ),
                ))
            }
        };
        if let Some((_, f)) = UNARY.iter().find(|(n, _)| *n == name) {
            count(1)?;
            let v = self.node(&args[0])?;
            return Ok(self.unary(*f, v));
        }
        if let Some((_, f)) = BINARY.iter().find(|(n, _)| *n == name) {
            count(2)?;
            let (a, b) = (self.node(&args[0])?, self.node(&args[1])?);
            return self.elementwise(*f, a, b, &format!("`{name}`"), pos);
        }
        let Some((_, want)) = OTHER.iter().find(|(n, _)| *n == name) else {
            return Err(if self.names.contains_key(name) || self.symbols.has(name) {
                error(pos, format!("`{name}` is a value, not a function"))
            } else {
                self.unknown(name, pos)
            });
        };
        count(*want)?;
        let vals = args
            .iter()
            .map(|a| self.node(a))
            .collect::<Result<Vec<_>, _>>()?;
        self.structural(name, &vals, pos)
    }

    /// `clamp`, `dot`, `norm`, `transpose`, `inverse`.
    fn structural(&mut self, name: &str, vals: &[Val], pos: Pos) -> Result<Val, ExprError> {
        let wrong = |what: &str, v: Val| {
            error(
                pos,
                format!("`{name}` takes {what}, not {}", v.shape.describe()),
            )
        };
        match name {
            "clamp" => {
                let s = self.broadcast(vals[0], vals[1], "`clamp`", pos)?;
                let shape = self.broadcast(Val { at: 0, shape: s }, vals[2], "`clamp`", pos)?;
                let out = self.alloc(shape);
                let arg = |v: Val| Arg {
                    at: v.at,
                    step: usize::from(v.shape != Shape::Scalar),
                };
                self.ops.push(Op::Clamp {
                    x: arg(vals[0]),
                    lo: arg(vals[1]),
                    hi: arg(vals[2]),
                    dst: out.at,
                    len: shape.len(),
                });
                Ok(out)
            }
            "dot" | "norm" => {
                let (a, b) = (vals[0], *vals.last().unwrap_or(&vals[0]));
                let n = match (a.shape, b.shape) {
                    (Shape::Vector(n), Shape::Vector(m)) if n == m => n,
                    (Shape::Vector(_), Shape::Vector(_)) => {
                        return Err(error(
                            pos,
                            format!(
                                "dimension mismatch: `dot` of {} and {}",
                                a.shape.describe(),
                                b.shape.describe()
                            ),
                        ))
                    }
                    (Shape::Vector(_), other) | (other, _) => {
                        return Err(wrong(
                            "vectors",
                            Val {
                                at: 0,
                                shape: other,
                            },
                        ))
                    }
                };
                let out = self.alloc(Shape::Scalar);
                self.ops.push(Op::Dot {
                    a: a.at,
                    b: b.at,
                    dst: out.at,
                    n,
                });
                Ok(if name == "norm" {
                    self.unary(Un::Sqrt, out)
                } else {
                    out
                })
            }
            _ => {
                let Shape::Matrix(n) = vals[0].shape else {
                    return Err(wrong("a matrix", vals[0]));
                };
                let out = self.alloc(Shape::Matrix(n));
                let (src, dst) = (vals[0].at, out.at);
                self.ops.push(if name == "transpose" {
                    Op::Transpose { src, dst, n }
                } else {
                    Op::Inverse { src, dst, n }
                });
                Ok(out)
            }
        }
    }
}

impl Program {
    /// Compiles `text` with the inputs `symbols`; a `let` may not reuse a name.
    ///
    /// # Errors
    /// The text's first error: line, column, what was expected or what is wrong.
    pub fn compile(text: &str, symbols: &Symbols) -> Result<Program, ExprError> {
        if text.len() > MAX_TEXT {
            return Err(ExprError {
                line: 1,
                column: 1,
                message: format!(
                    "the text is {} bytes: a law's text is at most {MAX_TEXT}",
                    text.len()
                ),
            });
        }
        let parsed = parse::parse(text)?;
        let mut c = Compiler {
            inputs: Vec::new(),
            ops: Vec::new(),
            at: Vec::new(),
            slots: 0,
            names: HashMap::new(),
            symbols,
            read: Vec::new(),
        };
        for (name, pos, value) in &parsed.lets {
            if c.names.contains_key(name) || c.symbols.has(name) || is_function(name) {
                return Err(error(
                    *pos,
                    format!("`{name}` is taken: give the `let` another name"),
                ));
            }
            let v = c.node(value)?;
            c.names.insert(name.clone(), v);
        }
        let out = c.node(&parsed.value)?;
        c.at.resize(c.ops.len(), parsed.value.pos);
        Ok(Program {
            ops: c.ops,
            at: c.at,
            source: text.to_string(),
            inputs: c.inputs,
            read: c.read,
            out: out.at,
            shape: out.shape,
            slots: c.slots,
        })
    }

    /// Whether the text reads the input `name` (a `let` of the same name aside).
    pub fn reads(&self, name: &str) -> bool {
        self.read.iter().any(|n| n == name)
    }

    /// The shape of the value.
    pub fn shape(&self) -> Shape {
        self.shape
    }

    /// The scratch space an evaluation needs (slots).
    pub fn slots(&self) -> usize {
        self.slots
    }

    /// Where input `name`'s values go in the scratch space (`None` for a name not given, or
    /// one the text does not read: it has no slots).
    pub fn input(&self, name: &str) -> Option<usize> {
        self.inputs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.at)
    }

    /// Evaluates the program in `scratch` (at least [`Program::slots`] long, its inputs
    /// written) and returns the value's slots.
    ///
    /// # Panics
    /// When `scratch` is shorter than [`Program::slots`].
    pub fn eval<'s, T: Real>(&self, scratch: &'s mut [T]) -> &'s [T] {
        let s = &mut scratch[..self.slots];
        for op in &self.ops {
            eval::run(op, s);
        }
        &s[self.out..self.out + self.shape.len()]
    }

    /// [`Program::eval`] over dual numbers: every input written with its derivative along
    /// one direction (for `V̇`: each input's time derivative along the closed loop), the
    /// value comes with its derivative, by forward-mode differentiation through the same
    /// program.
    ///
    /// # Panics
    /// When `scratch` is shorter than [`Program::slots`].
    pub fn eval_dual<'s>(&self, scratch: &'s mut [Dual]) -> &'s [Dual] {
        let s = &mut scratch[..self.slots];
        for op in &self.ops {
            eval::run(op, s);
        }
        &s[self.out..self.out + self.shape.len()]
    }
}

#[cfg(test)]
mod tests;
