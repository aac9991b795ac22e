use super::*;
use crate::batch::lanes::{F, LANES};
use crate::fmath;

/// A 2-joint arm's inputs: `q`, `dq`, `e`, `de`, `g` (vectors), `M`, `C` (matrices), `kp`
/// (a vector parameter), `kv` (a scalar parameter), `t`.
fn symbols() -> Symbols {
    Symbols::new()
        .with("t", Shape::Scalar)
        .with("q", Shape::Vector(2))
        .with("dq", Shape::Vector(2))
        .with("e", Shape::Vector(2))
        .with("de", Shape::Vector(2))
        .with("g", Shape::Vector(2))
        .with("M", Shape::Matrix(2))
        .with("C", Shape::Matrix(2))
        .with("kp", Shape::Vector(2))
        .with("kv", Shape::Scalar)
}

/// The inputs' values, in `symbols`' order (matrices column-major).
const INPUTS: &[(&str, &[f64])] = &[
    ("t", &[0.25]),
    ("q", &[0.3, -0.7]),
    ("dq", &[1.5, 0.25]),
    ("e", &[0.1, -0.2]),
    ("de", &[-0.5, 0.75]),
    ("g", &[3.0, 1.25]),
    ("M", &[2.0, 0.5, 0.5, 1.0]),
    ("C", &[0.1, -0.3, 0.2, 0.05]),
    ("kp", &[10.0, 5.0]),
    ("kv", &[2.0]),
];

fn eval(text: &str) -> Vec<f64> {
    let p = Program::compile(text, &symbols()).unwrap_or_else(|e| panic!("{text}: {e}"));
    let mut s = vec![0.0; p.slots()];
    for (name, values) in INPUTS {
        let Some(at) = p.input(name) else { continue };
        s[at..at + values.len()].copy_from_slice(values);
    }
    p.eval(&mut s).to_vec()
}

fn err(text: &str) -> ExprError {
    Program::compile(text, &symbols()).expect_err(text)
}

#[test]
fn pd_with_gravity_as_text() {
    let tau = eval("-kp*e - kv*de + g");
    assert_eq!(
        tau,
        vec![
            -10.0 * 0.1 - 2.0 * -0.5 + 3.0,
            -5.0 * -0.2 - 2.0 * 0.75 + 1.25
        ]
    );
}

#[test]
fn the_energy_function_as_text() {
    let v = eval("0.5*dot(dq, M*dq) + 0.5*dot(e, kp*e)");
    let mdq = [2.0 * 1.5 + 0.5 * 0.25, 0.5 * 1.5 + 1.0 * 0.25];
    let want = 0.5 * (1.5 * mdq[0] + 0.25 * mdq[1]) + 0.5 * (0.1 * 1.0 + -0.2 * -1.0);
    assert_eq!(v, vec![want]);
}

#[test]
fn lets_entries_literals_and_functions() {
    let text = "# a law\nlet s = 2*e + de   # the surface\nlet u = [sat(s1, 0.1), sign(s[2])]\n-u + [q1, q[2]]^2";
    let s = [2.0 * 0.1 - 0.5, 2.0 * -0.2 + 0.75];
    let want = [-(s[0] / 0.1_f64).clamp(-1.0, 1.0) + 0.3 * 0.3, -1.0 + 0.49];
    let got = eval(text);
    assert!(
        (got[0] - want[0]).abs() < 1e-15 && (got[1] - want[1]).abs() < 1e-15,
        "{got:?}"
    );
    assert_eq!(eval("atan2(q1, q2)"), vec![fmath::atan2(0.3, -0.7)]);
    assert_eq!(eval("clamp(q, -0.5, 0.5)"), vec![0.3, -0.5]);
    assert_eq!(eval("min(q, 0) + max(q, 0)"), vec![0.3, -0.7]);
    assert_eq!(eval("abs(q) * sign(q)"), vec![0.3, -0.7]);
    assert_eq!(eval("norm([3, 4])"), vec![5.0]);
    assert_eq!(eval("-2^2"), vec![-4.0]);
    assert_eq!(eval("2^3^2"), vec![512.0]);
    assert_eq!(eval("transpose(C)"), vec![0.1, 0.2, -0.3, 0.05]);
    assert_eq!(eval("M * M"), vec![4.25, 1.5, 1.5, 1.25]);
    assert_eq!(
        eval("sin(t) + cos(t) - exp(ln(t))"),
        vec![fmath::sin(0.25) + fmath::cos(0.25) - fmath::exp(fmath::ln(0.25))]
    );
}

#[test]
fn the_inverse_of_m_undoes_m() {
    let x = eval("inverse(M) * (M * dq)");
    assert!(
        (x[0] - 1.5).abs() < 1e-15 && (x[1] - 0.25).abs() < 1e-15,
        "{x:?}"
    );
}

#[test]
fn unknown_names_are_named_with_the_nearest_known_one() {
    let e = err("-kpp*e");
    assert_eq!((e.line, e.column), (1, 2));
    assert!(
        e.message
            .contains("unknown name `kpp` (did you mean `kp`?)"),
        "{e}"
    );
    let e = err("sine(q)");
    assert!(e.message.contains("did you mean `sin`?"), "{e}");
    let e = err("zzzzzz");
    assert_eq!(e.message, "unknown name `zzzzzz`");
}

#[test]
fn dimension_mismatches_are_named() {
    let e = err("let x = 1\n[1, 2, 3] + q");
    assert_eq!((e.line, e.column), (2, 11));
    assert!(
        e.message
            .contains("dimension mismatch: the sum of a 3-vector and a 2-vector"),
        "{e}"
    );
    assert!(err("q * M")
        .message
        .contains("a matrix multiplies a vector on its right"));
    assert!(err("M + q").message.contains("a 2×2 matrix and a 2-vector"));
    assert!(err("dot(q, [1, 2, 3])")
        .message
        .contains("dimension mismatch: `dot`"));
    assert!(err("dot(q, 1)")
        .message
        .contains("`dot` takes vectors, not a scalar"));
    assert!(err("inverse(q)")
        .message
        .contains("takes a matrix, not a 2-vector"));
    assert!(err("[q, 1]")
        .message
        .contains("a vector's entries are scalars"));
}

#[test]
fn wrong_entries_calls_and_names() {
    assert!(err("q3")
        .message
        .contains("`q` has 2 entries (1 to 2): there is no entry 3"));
    assert!(err("q[0]")
        .message
        .contains("an index is a whole number from 1"));
    assert!(err("q[t]").message.contains("it cannot be computed"));
    assert!(err("t[1]")
        .message
        .contains("only a vector has numbered entries"));
    assert!(err("sin(1, 2)")
        .message
        .contains("`sin` takes 1 argument, not 2"));
    assert!(err("clamp(q, 1)")
        .message
        .contains("`clamp` takes 3 arguments, not 2"));
    assert!(err("q(1)")
        .message
        .contains("`q` is a value, not a function"));
    assert!(err("let sin = 1\nsin").message.contains("`sin` is taken"));
    assert!(err("let kp = 1\nkp").message.contains("`kp` is taken"));
    let long = "1 + ".repeat(MAX_TEXT / 4) + "1";
    assert!(err(&long).message.contains("at most 16384"));
}

#[test]
fn lanes_compute_what_f64_computes_bit_for_bit() {
    let text = "let s = 1.5*e + de\n-M*(1.5*de) + g + C*dq - 3*tanh(s/0.05) + atan2(q, dq)^2 + inverse(M)*sqrt(abs(q))";
    let p = Program::compile(text, &symbols()).expect("compiles");
    let mut lanes = vec![F::zero(); p.slots()];
    let mut scalars = vec![vec![0.0; p.slots()]; LANES];
    for (name, values) in INPUTS {
        let Some(at) = p.input(name) else { continue };
        for (k, v) in values.iter().enumerate() {
            for (l, s) in scalars.iter_mut().enumerate() {
                let x = v * (1.0 + 0.1 * l as f64) - 0.05 * l as f64;
                s[at + k] = x;
                lanes[at + k].0[l] = x;
            }
        }
    }
    let out = p.eval(&mut lanes).to_vec();
    for (l, s) in scalars.iter_mut().enumerate() {
        let want = p.eval(s);
        for (k, w) in want.iter().enumerate() {
            assert_eq!(out[k].0[l].to_bits(), w.to_bits(), "lane {l}, entry {k}");
        }
    }
}

fn duals(p: &Program, values: &[(&str, &[f64], &[f64])]) -> Vec<Dual> {
    let mut s = vec![Dual::new(0.0, 0.0); p.slots()];
    for (name, v, d) in values {
        let Some(at) = p.input(name) else { continue };
        for k in 0..v.len() {
            s[at + k] = Dual::new(v[k], d[k]);
        }
    }
    p.eval_dual(&mut s).to_vec()
}

#[test]
fn the_energy_functions_derivative_by_forward_mode() {
    // V = ½ q̇ᵀMq̇ + ½ eᵀ K e along q̇' = q̈, M' = Ṁ, e' = ė (a set point: ė = q̇).
    let p = Program::compile("0.5*dot(dq, M*dq) + 0.5*dot(e, kp*e)", &symbols()).expect("compiles");
    let (dq, ddq) = ([1.5, 0.25], [-0.4, 2.0]);
    let (m, mdot) = ([2.0, 0.5, 0.5, 1.0], [0.3, -0.1, -0.1, 0.2]);
    let (e, kp) = ([0.1, -0.2], [10.0, 5.0]);
    let got = duals(
        &p,
        &[
            ("dq", &dq, &ddq),
            ("M", &m, &mdot),
            ("e", &e, &dq),
            ("kp", &kp, &[0.0, 0.0]),
        ],
    )[0];
    let mv = |m: &[f64; 4], x: &[f64; 2]| [m[0] * x[0] + m[2] * x[1], m[1] * x[0] + m[3] * x[1]];
    let dot = |a: &[f64; 2], b: &[f64; 2]| a[0] * b[0] + a[1] * b[1];
    let want = dot(&dq, &mv(&m, &ddq))
        + 0.5 * dot(&dq, &mv(&mdot, &dq))
        + dot(&[kp[0] * e[0], kp[1] * e[1]], &dq);
    assert!((got.d - want).abs() < 1e-13, "{} against {want}", got.d);
    assert_eq!(got.v, eval("0.5*dot(dq, M*dq) + 0.5*dot(e, kp*e)")[0]);
}

#[test]
fn every_function_differentiates_as_a_finite_difference_says() {
    let h = 1e-6;
    for text in [
        "sin(t) * cos(2*t) + tan(t)",
        "asin(t) + acos(t/2) + atan(3*t)",
        "sinh(t) + cosh(t) * tanh(t)",
        "exp(-t) * ln(1 + t) + log10(2 + t)",
        "sqrt(t) + abs(t - 1) + t^3 + 2^t + t^t",
        "atan2(t, 1 - t) + min(t, 0.3) + max(t, 0.1)",
        "sat(t, 0.5) + clamp(t, 0, 0.2) + sign(t)",
        "norm([t, 1]) + dot([t, t^2], [1, 2])",
        "let A = inverse(M + t*C)\n(A*[1, t])[1] + (transpose(A)*[t, 1])[2]",
    ] {
        let p = Program::compile(text, &symbols()).unwrap_or_else(|e| panic!("{text}: {e}"));
        let at = |t: f64| {
            let mut s = vec![Dual::new(0.0, 0.0); p.slots()];
            for (name, values) in INPUTS {
                let Some(a) = p.input(name) else { continue };
                for (k, v) in values.iter().enumerate() {
                    s[a + k] = Dual::new(*v, 0.0);
                }
            }
            if let Some(at) = p.input("t") {
                s[at] = Dual::new(t, 1.0);
            }
            p.eval_dual(&mut s).to_vec()
        };
        for t in [0.35, 0.45] {
            let mid = at(t);
            let (up, down) = (at(t + h), at(t - h));
            for k in 0..mid.len() {
                let fd = (up[k].v - down[k].v) / (2.0 * h);
                assert!(
                    (mid[k].d - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{text} at t = {t}, entry {k}: {} against {fd}",
                    mid[k].d
                );
            }
        }
    }
}
