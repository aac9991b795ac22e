//! Where a program's value stops being finite: the first input or operation that gives a NaN
//! or an infinity, named by its place in the text — what a run that diverged on a law written
//! as text reports beside the time and the joint.

use super::{Op, Program};

impl Op {
    /// The slots the operation writes.
    fn written(&self) -> core::ops::Range<usize> {
        let (dst, len) = match *self {
            Op::Const { dst, .. } | Op::Dot { dst, .. } => (dst, 1),
            Op::Copy { dst, len, .. }
            | Op::Un { dst, len, .. }
            | Op::Bin { dst, len, .. }
            | Op::Clamp { dst, len, .. } => (dst, len),
            Op::MatVec { dst, n, .. } => (dst, n),
            Op::MatMat { dst, n, .. }
            | Op::Transpose { dst, n, .. }
            | Op::Inverse { dst, n, .. } => (dst, n * n),
        };
        dst..dst + len
    }
}

impl Program {
    /// Evaluates the program in `scratch` (its inputs written, as for [`Program::eval`]) one
    /// operation at a time and says where the first value that is not finite comes from: an
    /// input the text reads, or the place in the text of the operation that made it (with an
    /// excerpt). `None` when every value is finite.
    pub fn first_non_finite(&self, scratch: &mut [f64]) -> Option<String> {
        let s = &mut scratch[..self.slots];
        for (name, v) in &self.inputs {
            if !self.reads(name) {
                continue;
            }
            let values = &s[v.at..v.at + v.shape.len()];
            if let Some(k) = values.iter().position(|x| !x.is_finite()) {
                return Some(format!(
                    "the law's input `{name}` is {} (entry {})",
                    values[k],
                    k + 1
                ));
            }
        }
        for (op, pos) in self.ops.iter().zip(&self.at) {
            super::eval::run(op, s);
            let range = op.written();
            if let Some(k) = s[range.clone()].iter().position(|x| !x.is_finite()) {
                let value = s[range.start + k];
                let entry = if range.len() > 1 {
                    format!(" (entry {})", k + 1)
                } else {
                    String::new()
                };
                return Some(format!(
                    "the law's text gives {value} first at line {}, column {}: `{}`{entry}",
                    pos.line,
                    pos.column,
                    self.excerpt(pos.line, pos.column)
                ));
            }
        }
        None
    }

    /// At most 40 characters of the text from `line`, `column` (1-based, characters).
    fn excerpt(&self, line: usize, column: usize) -> String {
        let text: String = self
            .source
            .lines()
            .nth(line.saturating_sub(1))
            .unwrap_or("")
            .chars()
            .skip(column.saturating_sub(1))
            .take(40)
            .collect();
        text.split('#').next().unwrap_or("").trim().to_string()
    }
}
