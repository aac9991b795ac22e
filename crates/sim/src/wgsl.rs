//! The GPU form of Brazo's own code: a number type, [`Sym`], that records what a law (and a
//! robot's closed-form dynamics, [`crate::batch::kernels`]) computes instead of computing
//! it, and writes the record as WGSL — straight-line code, one `let` a node, in `f32`.
//!
//! The laws are written once over [`Real`]; run over `Sym` they are *traced*: every
//! arithmetic operation, comparison, selection and named function ([`Real::fun`]) becomes a
//! node of a graph (constants folded in `f64`, equal nodes shared), loops over joints
//! unrolled, gains baked in as constants. A law that calls an unnamed function (`Real::map`
//! with a closure) cannot be traced: [`Trace::finish`] says so, and the map runs on the CPU.
//! A user's law written as text evaluates through the same `Real` ([`crate::expr`]), so it
//! traces too; its time `t` comes from [`Sym::TIME`].
//!
//! The graph lives in a thread-local while a [`Trace`] is open (one at a time per thread).

use std::cell::RefCell;
use std::collections::HashMap;

use crate::real::{scratch_of, Cond, Fun, Fun2, Real};

/// A recorded number: a node of the open trace's graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sym(u32);

/// A recorded condition (a WGSL `bool`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SymCond(u32);

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Node {
    /// An `f64` constant, by its bits.
    Const(u64),
    BoolConst(bool),
    /// The `k`-th input of the traced function.
    Input(u32),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    Abs(u32),
    Sqrt(u32),
    Clamp(u32, u32, u32),
    Fun(Fun, u32),
    Fun2(Fun2, u32, u32),
    Lt(u32, u32),
    Gt(u32, u32),
    Le(u32, u32),
    Ge(u32, u32),
    And(u32, u32),
    Or(u32, u32),
    Select(u32, u32, u32),
}

#[derive(Default)]
struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, u32>,
    /// Why the trace cannot be written (a closure called through `Real::map`).
    opaque: Option<&'static str>,
    open: bool,
}

thread_local! {
    static GRAPH: RefCell<Graph> = RefCell::new(Graph::default());
}

fn push(node: Node) -> u32 {
    GRAPH.with(|g| {
        let mut g = g.borrow_mut();
        if let Some(&i) = g.index.get(&node) {
            return i;
        }
        let i = u32::try_from(g.nodes.len()).unwrap_or(u32::MAX);
        g.nodes.push(node);
        g.index.insert(node, i);
        i
    })
}

fn node(i: u32) -> Node {
    GRAPH.with(|g| g.borrow().nodes[i as usize])
}

fn constant(i: u32) -> Option<f64> {
    match node(i) {
        Node::Const(bits) => Some(f64::from_bits(bits)),
        _ => None,
    }
}

fn mark_opaque(why: &'static str) {
    GRAPH.with(|g| {
        g.borrow_mut().opaque.get_or_insert(why);
    });
}

impl Sym {
    /// The bits a law's `t_s` (an `f64` for every lane) carries while it is traced: a NaN
    /// payload no computation produces. [`Real::splat`] of it is the time input.
    pub const TIME: f64 = f64::from_bits(0x7ff8_dead_beef_0001);

    /// The `k`-th input of the traced function.
    pub fn input(k: u32) -> Self {
        Self(push(Node::Input(k)))
    }

    fn konst(v: f64) -> Self {
        Self(push(Node::Const(v.to_bits())))
    }

    fn binary(self, rhs: Self, op: fn(u32, u32) -> Node, fold: fn(f64, f64) -> f64) -> Self {
        match (constant(self.0), constant(rhs.0)) {
            (Some(a), Some(b)) => Self::konst(fold(a, b)),
            _ => Self(push(op(self.0, rhs.0))),
        }
    }
}

macro_rules! sym_op {
    ($trait:ident, $fn:ident, $node:ident, $op:tt) => {
        impl core::ops::$trait for Sym {
            type Output = Sym;
            fn $fn(self, rhs: Sym) -> Sym {
                self.binary(rhs, Node::$node, |a, b| a $op b)
            }
        }
    };
}
sym_op!(Add, add, Add, +);
sym_op!(Sub, sub, Sub, -);
sym_op!(Mul, mul, Mul, *);
sym_op!(Div, div, Div, /);

impl core::ops::Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        match constant(self.0) {
            Some(a) => Sym::konst(-a),
            None => Sym(push(Node::Neg(self.0))),
        }
    }
}

impl core::ops::AddAssign for Sym {
    fn add_assign(&mut self, rhs: Sym) {
        *self = *self + rhs;
    }
}

impl core::ops::SubAssign for Sym {
    fn sub_assign(&mut self, rhs: Sym) {
        *self = *self - rhs;
    }
}

/// The tree algorithms ([`brazo_rbd`]) traced: an arm read from URDF gets a GPU form.
impl brazo_rbd::Real for Sym {
    fn cst(x: f64) -> Self {
        Sym::konst(x)
    }
    /// Not known while tracing: NaN (the algorithms never read it).
    fn value(self) -> f64 {
        constant(self.0).unwrap_or(f64::NAN)
    }
    fn sin_cos(self) -> (Self, Self) {
        (self.fun(Fun::Sin), self.fun(Fun::Cos))
    }
}

impl Cond for SymCond {
    fn and(self, other: Self) -> Self {
        match (node(self.0), node(other.0)) {
            (Node::BoolConst(a), Node::BoolConst(b)) => SymCond(push(Node::BoolConst(a && b))),
            _ => SymCond(push(Node::And(self.0, other.0))),
        }
    }
    fn or(self, other: Self) -> Self {
        match (node(self.0), node(other.0)) {
            (Node::BoolConst(a), Node::BoolConst(b)) => SymCond(push(Node::BoolConst(a || b))),
            _ => SymCond(push(Node::Or(self.0, other.0))),
        }
    }
}

fn compare(a: Sym, b: Sym, op: fn(u32, u32) -> Node, fold: fn(f64, f64) -> bool) -> SymCond {
    match (constant(a.0), constant(b.0)) {
        (Some(x), Some(y)) => SymCond(push(Node::BoolConst(fold(x, y)))),
        _ => SymCond(push(op(a.0, b.0))),
    }
}

impl Real for Sym {
    type Cond = SymCond;
    scratch_of!(Sym, Sym(0));

    fn splat(v: f64) -> Self {
        if v.to_bits() == Self::TIME.to_bits() {
            return Self(push(Node::Input(TIME_INPUT)));
        }
        Self::konst(v)
    }
    fn map(self, _f: impl Fn(f64) -> f64) -> Self {
        mark_opaque("a function the law calls without naming it (Real::map)");
        self
    }
    fn map2(self, _f: impl Fn(f64) -> (f64, f64)) -> (Self, Self) {
        mark_opaque("a function the law calls without naming it (Real::map2)");
        (self, self)
    }
    fn zip_map(self, _other: Self, _f: impl Fn(f64, f64) -> f64) -> Self {
        mark_opaque("a function the law calls without naming it (Real::zip_map)");
        self
    }
    fn fun(self, f: Fun) -> Self {
        match constant(self.0) {
            Some(a) => Sym::konst(f.eval(a)),
            None => Sym(push(Node::Fun(f, self.0))),
        }
    }
    fn fun2(self, other: Self, f: Fun2) -> Self {
        match (constant(self.0), constant(other.0)) {
            (Some(a), Some(b)) => Sym::konst(f.eval(a, b)),
            _ => Sym(push(Node::Fun2(f, self.0, other.0))),
        }
    }
    fn sinh_cosh(self) -> (Self, Self) {
        (self.fun(Fun::Sinh), self.fun(Fun::Cosh))
    }
    fn abs(self) -> Self {
        match constant(self.0) {
            Some(a) => Sym::konst(a.abs()),
            None => Sym(push(Node::Abs(self.0))),
        }
    }
    fn sqrt(self) -> Self {
        match constant(self.0) {
            Some(a) => Sym::konst(a.sqrt()),
            None => Sym(push(Node::Sqrt(self.0))),
        }
    }
    fn clamp(self, lo: Self, hi: Self) -> Self {
        Sym(push(Node::Clamp(self.0, lo.0, hi.0)))
    }
    fn lt(self, other: Self) -> SymCond {
        compare(self, other, Node::Lt, |a, b| a < b)
    }
    fn gt(self, other: Self) -> SymCond {
        compare(self, other, Node::Gt, |a, b| a > b)
    }
    fn le(self, other: Self) -> SymCond {
        compare(self, other, Node::Le, |a, b| a <= b)
    }
    fn ge(self, other: Self) -> SymCond {
        compare(self, other, Node::Ge, |a, b| a >= b)
    }
    fn select(c: SymCond, a: Self, b: Self) -> Self {
        match node(c.0) {
            Node::BoolConst(true) => a,
            Node::BoolConst(false) => b,
            _ if a == b => a,
            _ => Sym(push(Node::Select(c.0, a.0, b.0))),
        }
    }
}

/// The input index [`Sym::TIME`] becomes (named by the caller like the others).
pub const TIME_INPUT: u32 = u32::MAX;

/// An open trace: records every [`Sym`] operation on this thread until [`Trace::finish`].
pub struct Trace {
    _private: (),
}

impl Trace {
    /// Opens a trace on this thread.
    ///
    /// # Errors
    /// Another trace is open on this thread.
    pub fn open() -> Result<Self, String> {
        GRAPH.with(|g| {
            let mut g = g.borrow_mut();
            if g.open {
                return Err("a trace is already open on this thread".to_string());
            }
            *g = Graph {
                open: true,
                ..Graph::default()
            };
            // Node 0: zero, so that the scratch buffer's filler is a real node.
            g.nodes.push(Node::Const(0.0_f64.to_bits()));
            g.index.insert(Node::Const(0.0_f64.to_bits()), 0);
            Ok(Self { _private: () })
        })
    }

    /// Writes the WGSL that computes `outputs`, as `let` lines (indented by `indent`) that
    /// end by assigning each output `(target, value)` (`target = value;`), and `conds` the
    /// same for conditions (`target = value;` with a `bool`); `input(k)` names input `k`
    /// (and [`TIME_INPUT`]), `inf` the expression of `f32` infinity.
    ///
    /// # Errors
    /// What in the traced code has no GPU form.
    pub fn finish(
        self,
        outputs: &[(String, Sym)],
        conds: &[(String, SymCond)],
        input: &dyn Fn(u32) -> String,
        indent: &str,
    ) -> Result<String, String> {
        let graph = GRAPH.with(|g| std::mem::take(&mut *g.borrow_mut()));
        if let Some(why) = graph.opaque {
            return Err(why.to_string());
        }
        Ok(emit(&graph.nodes, outputs, conds, input, indent))
    }
}

impl Drop for Trace {
    fn drop(&mut self) {
        GRAPH.with(|g| {
            if let Ok(mut g) = g.try_borrow_mut() {
                g.open = false;
            }
        });
    }
}

/// An `f32` literal for `v` (infinities and NaN through expressions, never as literals: a
/// WGSL constant expression may not overflow).
pub fn literal(v: f64) -> String {
    let f = v as f32;
    if f.is_nan() {
        "nan_f32()".into()
    } else if f.is_infinite() {
        if f > 0.0 { "inf_f32()" } else { "(-inf_f32())" }.into()
    } else if f < 0.0 || (f == 0.0 && f.is_sign_negative()) {
        format!("({f:e}f)")
    } else {
        format!("{f:e}f")
    }
}

fn emit(
    nodes: &[Node],
    outputs: &[(String, Sym)],
    conds: &[(String, SymCond)],
    input: &dyn Fn(u32) -> String,
    indent: &str,
) -> String {
    // Only what the outputs read, in the order recorded (every operand precedes its node).
    let mut live = vec![false; nodes.len()];
    let mut stack: Vec<u32> = outputs.iter().map(|(_, s)| s.0).collect();
    stack.extend(conds.iter().map(|(_, c)| c.0));
    while let Some(i) = stack.pop() {
        if std::mem::replace(&mut live[i as usize], true) {
            continue;
        }
        stack.extend(operands(nodes[i as usize]));
    }
    let name = |i: u32| -> String {
        match nodes[i as usize] {
            Node::Const(bits) => literal(f64::from_bits(bits)),
            Node::BoolConst(b) => b.to_string(),
            Node::Input(k) => input(k),
            _ => format!("v{i}"),
        }
    };
    let mut out = String::new();
    for (i, n) in nodes.iter().enumerate() {
        if !live[i] {
            continue;
        }
        let expr = match *n {
            Node::Const(_) | Node::BoolConst(_) | Node::Input(_) => continue,
            Node::Add(a, b) => format!("{} + {}", name(a), name(b)),
            Node::Sub(a, b) => format!("{} - {}", name(a), name(b)),
            Node::Mul(a, b) => format!("{} * {}", name(a), name(b)),
            Node::Div(a, b) => format!("{} / {}", name(a), name(b)),
            Node::Neg(a) => format!("-{}", name(a)),
            Node::Abs(a) => format!("abs({})", name(a)),
            Node::Sqrt(a) => format!("sqrt({})", name(a)),
            Node::Clamp(x, lo, hi) => {
                format!("min(max({}, {}), {})", name(x), name(lo), name(hi))
            }
            Node::Fun(f, a) => fun_call(f, &name(a)),
            Node::Fun2(f, a, b) => {
                let (a, b) = (name(a), name(b));
                match f {
                    Fun2::Pow => format!("pow({a}, {b})"),
                    Fun2::Atan2 => format!("atan2({a}, {b})"),
                    Fun2::Min => format!("min({a}, {b})"),
                    Fun2::Max => format!("max({a}, {b})"),
                }
            }
            Node::Lt(a, b) => format!("{} < {}", name(a), name(b)),
            Node::Gt(a, b) => format!("{} > {}", name(a), name(b)),
            Node::Le(a, b) => format!("{} <= {}", name(a), name(b)),
            Node::Ge(a, b) => format!("{} >= {}", name(a), name(b)),
            Node::And(a, b) => format!("{} && {}", name(a), name(b)),
            Node::Or(a, b) => format!("{} || {}", name(a), name(b)),
            // WGSL's select(false_value, true_value, condition).
            Node::Select(c, a, b) => format!("select({}, {}, {})", name(b), name(a), name(c)),
        };
        out.push_str(&format!("{indent}let v{i} = {expr};\n"));
    }
    for (target, s) in outputs {
        out.push_str(&format!("{indent}{target} = {};\n", name(s.0)));
    }
    for (target, c) in conds {
        out.push_str(&format!("{indent}{target} = {};\n", name(c.0)));
    }
    out
}

/// WGSL for a named function; those WGSL lacks (`ln_1p`, `log10`) from the ones it has.
fn fun_call(f: Fun, a: &str) -> String {
    match f {
        Fun::Sin => format!("sin({a})"),
        Fun::Cos => format!("cos({a})"),
        Fun::Tan => format!("tan({a})"),
        Fun::Asin => format!("asin({a})"),
        Fun::Acos => format!("acos({a})"),
        Fun::Atan => format!("atan({a})"),
        // WGSL's sinh/cosh/tanh/exp overflow to inf past |x| ≈ 88, as f32 does; tanh saturates.
        Fun::Sinh => format!("sinh({a})"),
        Fun::Cosh => format!("cosh({a})"),
        Fun::Tanh => format!("tanh_f32({a})"),
        Fun::Exp => format!("exp({a})"),
        Fun::Ln => format!("log({a})"),
        Fun::Ln1p => format!("ln_1p_f32({a})"),
        Fun::Log10 => format!("(log({a}) * 0.4342944819f)"),
    }
}

fn operands(n: Node) -> Vec<u32> {
    match n {
        Node::Const(_) | Node::BoolConst(_) | Node::Input(_) => vec![],
        Node::Neg(a) | Node::Abs(a) | Node::Sqrt(a) | Node::Fun(_, a) => vec![a],
        Node::Add(a, b)
        | Node::Sub(a, b)
        | Node::Mul(a, b)
        | Node::Div(a, b)
        | Node::Fun2(_, a, b)
        | Node::Lt(a, b)
        | Node::Gt(a, b)
        | Node::Le(a, b)
        | Node::Ge(a, b)
        | Node::And(a, b)
        | Node::Or(a, b) => vec![a, b],
        Node::Clamp(a, b, c) | Node::Select(a, b, c) => vec![a, b, c],
    }
}

/// The helper functions the emitted code calls (`inf_f32`, `nan_f32`, `tanh_f32`,
/// `ln_1p_f32`), to be pasted once into the shader.
pub const PRELUDE: &str = r"
// Through private variables: a constant expression may not be inf or NaN (Tint refuses it).
var<private> INF_BITS: u32 = 0x7f800000u;
var<private> NAN_BITS: u32 = 0x7fc00000u;
fn inf_f32() -> f32 { return bitcast<f32>(INF_BITS); }
fn nan_f32() -> f32 { return bitcast<f32>(NAN_BITS); }
fn finite_f32(x: f32) -> bool { return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u; }
// tanh that saturates instead of giving inf / inf for large |x|.
fn tanh_f32(x: f32) -> f32 {
    let c = clamp(x, -15.0f, 15.0f);
    let e = exp(2.0f * c);
    return (e - 1.0f) / (e + 1.0f);
}
// ln(1 + x), accurate near 0 (Kahan's trick).
fn ln_1p_f32(x: f32) -> f32 {
    let u = 1.0f + x;
    if (u == 1.0f) { return x; }
    return log(u) * x / (u - 1.0f);
}
";
