//! Text to syntax tree: a lexer and a recursive-descent parser of the law language, every
//! node with its line and column, every error with what was expected there.
//!
//! ```text
//! program   := statement (SEP statement)*        SEP: `;`, or a line break after a complete term
//! statement := "let" NAME "=" expr | expr        (the last statement is the value)
//! expr      := term (("+" | "-") term)*
//! term      := unary (("*" | "/") unary)*
//! unary     := ("-" | "+") unary | power
//! power     := postfix ("^" unary)?              (right-associative: 2^3^2 = 2^9, -x^2 = -(x^2))
//! postfix   := primary ("[" expr "]")*
//! primary   := NUMBER | NAME | NAME "(" args ")" | "(" expr ")" | "[" args "]"
//! ```
//! `#` starts a comment to the end of the line.

use super::ExprError;

/// Where a node starts (1-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pos {
    pub line: usize,
    pub column: usize,
}

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

/// An expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Num(f64),
    Name(String),
    Neg(Box<Node>),
    Bin(BinOp, Box<Node>, Box<Node>),
    Call(String, Vec<Node>),
    Index(Box<Node>, Box<Node>),
    List(Vec<Node>),
}

/// An expression and where it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub expr: Expr,
    pub pos: Pos,
}

/// A parsed text: its `let` lines in order, and the value.
#[derive(Clone, Debug, PartialEq)]
pub struct Parsed {
    pub lets: Vec<(String, Pos, Node)>,
    pub value: Node,
}

/// How deep brackets and unary operators may nest: the parser recurses once a level, and a
/// text of 16 KiB of `(` must be an error, not a stack overflow.
const MAX_DEPTH: usize = 64;

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Let,
    Sym(char),
    /// A statement's end: `;` or a line break after a complete term.
    Sep,
    End,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::Num(v) => format!("the number {v}"),
            Tok::Name(n) => format!("`{n}`"),
            Tok::Let => "`let`".into(),
            Tok::Sym(c) => format!("`{c}`"),
            Tok::Sep => "the end of the line".into(),
            Tok::End => "the end of the text".into(),
        }
    }

    /// Whether a line break after this token ends the statement (it completes a term).
    fn completes(&self) -> bool {
        matches!(
            self,
            Tok::Num(_) | Tok::Name(_) | Tok::Sym(')') | Tok::Sym(']')
        )
    }
}

fn error(pos: Pos, message: impl Into<String>) -> ExprError {
    ExprError {
        line: pos.line,
        column: pos.column,
        message: message.into(),
    }
}

/// The tokens of `text`, each with its position.
fn lex(text: &str) -> Result<Vec<(Tok, Pos)>, ExprError> {
    let mut out: Vec<(Tok, Pos)> = Vec::new();
    let mut depth = 0_i64;
    let (mut line, mut column) = (1, 1);
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let pos = Pos { line, column };
        if c == '\n' {
            let ends = depth <= 0 && out.last().is_some_and(|(t, _)| t.completes());
            if ends {
                out.push((Tok::Sep, pos));
            }
            (line, column, i) = (line + 1, 1, i + 1);
            continue;
        }
        if c == '#' {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
            continue;
        }
        if c.is_whitespace() {
            (column, i) = (column + 1, i + 1);
            continue;
        }
        let start = i;
        let tok = if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit))
        {
            i = number_end(&chars, i);
            let s: String = chars[start..i].iter().collect();
            let v: f64 = s
                .parse()
                .map_err(|_| error(pos, format!("`{s}` is not a number")))?;
            Tok::Num(v)
        } else if c.is_alphabetic() || c == '_' {
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            let s: String = chars[start..i].iter().collect();
            if s == "let" {
                Tok::Let
            } else {
                Tok::Name(s)
            }
        } else if "+-*/^()[],=;".contains(c) {
            i += 1;
            match c {
                '(' | '[' => depth += 1,
                ')' | ']' => depth -= 1,
                _ => {}
            }
            if c == ';' {
                Tok::Sep
            } else {
                Tok::Sym(c)
            }
        } else {
            return Err(error(
                pos,
                format!("unexpected character `{c}` (a law is numbers, names, + - * / ^, ( ), [ ] and commas)"),
            ));
        };
        column += i - start;
        out.push((tok, pos));
    }
    out.push((Tok::End, Pos { line, column }));
    Ok(out)
}

/// The end of the number starting at `i`: digits, a fraction, an exponent.
fn number_end(chars: &[char], mut i: usize) -> usize {
    let digits = |i: &mut usize| {
        while *i < chars.len() && chars[*i].is_ascii_digit() {
            *i += 1;
        }
    };
    digits(&mut i);
    if chars.get(i) == Some(&'.') {
        i += 1;
        digits(&mut i);
    }
    if matches!(chars.get(i), Some('e' | 'E')) {
        let mut j = i + 1;
        if matches!(chars.get(j), Some('+' | '-')) {
            j += 1;
        }
        if chars.get(j).is_some_and(char::is_ascii_digit) {
            i = j;
            digits(&mut i);
        }
    }
    i
}

struct Parser {
    toks: Vec<(Tok, Pos)>,
    at: usize,
    depth: usize,
}

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.at].0
    }

    fn pos(&self) -> Pos {
        self.toks[self.at].1
    }

    fn next(&mut self) -> (Tok, Pos) {
        let t = self.toks[self.at].clone();
        if self.at + 1 < self.toks.len() {
            self.at += 1;
        }
        t
    }

    fn eat(&mut self, c: char) -> bool {
        if *self.peek() == Tok::Sym(c) {
            self.next();
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: char, what: &str) -> Result<(), ExprError> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(self.unexpected(what))
        }
    }

    fn unexpected(&self, expected: &str) -> ExprError {
        error(
            self.pos(),
            format!("expected {expected}, found {}", self.peek().describe()),
        )
    }

    fn deeper(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(error(
                self.pos(),
                format!("nested more than {MAX_DEPTH} levels deep"),
            ));
        }
        Ok(())
    }

    fn program(&mut self) -> Result<Parsed, ExprError> {
        let mut lets = Vec::new();
        loop {
            while *self.peek() == Tok::Sep {
                self.next();
            }
            if *self.peek() == Tok::Let {
                self.next();
                let (name, pos) = match self.next() {
                    (Tok::Name(n), p) => (n, p),
                    (t, p) => {
                        return Err(error(
                            p,
                            format!("expected a name after `let`, found {}", t.describe()),
                        ))
                    }
                };
                self.expect('=', "`=` after the name")?;
                let value = self.expr()?;
                lets.push((name, pos, value));
                self.end_of_statement()?;
                continue;
            }
            if *self.peek() == Tok::End {
                return Err(
                    self.unexpected("the law's value (an expression) after its `let` lines")
                );
            }
            let value = self.expr()?;
            self.end_of_statement()?;
            while *self.peek() == Tok::Sep {
                self.next();
            }
            if *self.peek() != Tok::End {
                return Err(self.unexpected(
                    "the end of the text: the value is the last line, and the lines before it are `let name = …`",
                ));
            }
            return Ok(Parsed { lets, value });
        }
    }

    fn end_of_statement(&mut self) -> Result<(), ExprError> {
        match self.peek() {
            Tok::Sep | Tok::End => Ok(()),
            _ => Err(self.unexpected("an operator or the end of the line")),
        }
    }

    fn expr(&mut self) -> Result<Node, ExprError> {
        let mut left = self.term()?;
        loop {
            let op = match self.peek() {
                Tok::Sym('+') => BinOp::Add,
                Tok::Sym('-') => BinOp::Sub,
                _ => return Ok(left),
            };
            let pos = self.next().1;
            let right = self.term()?;
            left = bin(op, left, right, pos);
        }
    }

    fn term(&mut self) -> Result<Node, ExprError> {
        let mut left = self.unary()?;
        loop {
            let op = match self.peek() {
                Tok::Sym('*') => BinOp::Mul,
                Tok::Sym('/') => BinOp::Div,
                _ => return Ok(left),
            };
            let pos = self.next().1;
            let right = self.unary()?;
            left = bin(op, left, right, pos);
        }
    }

    fn unary(&mut self) -> Result<Node, ExprError> {
        let pos = self.pos();
        if self.eat('-') {
            self.deeper()?;
            let inner = self.unary()?;
            self.depth -= 1;
            return Ok(Node {
                expr: Expr::Neg(Box::new(inner)),
                pos,
            });
        }
        if self.eat('+') {
            self.deeper()?;
            let inner = self.unary();
            self.depth -= 1;
            return inner;
        }
        self.power()
    }

    fn power(&mut self) -> Result<Node, ExprError> {
        let base = self.postfix()?;
        let pos = self.pos();
        if self.eat('^') {
            self.deeper()?;
            let exponent = self.unary()?;
            self.depth -= 1;
            return Ok(bin(BinOp::Pow, base, exponent, pos));
        }
        Ok(base)
    }

    fn postfix(&mut self) -> Result<Node, ExprError> {
        let mut node = self.primary()?;
        while *self.peek() == Tok::Sym('[') {
            let pos = self.next().1;
            self.deeper()?;
            let index = self.expr()?;
            self.depth -= 1;
            self.expect(']', "`]` after the index")?;
            node = Node {
                expr: Expr::Index(Box::new(node), Box::new(index)),
                pos,
            };
        }
        Ok(node)
    }

    fn primary(&mut self) -> Result<Node, ExprError> {
        let (tok, pos) = (self.peek().clone(), self.pos());
        let expr = match tok {
            Tok::Num(v) => {
                self.next();
                Expr::Num(v)
            }
            Tok::Name(name) => {
                self.next();
                if self.eat('(') {
                    Expr::Call(name, self.list(')')?)
                } else {
                    Expr::Name(name)
                }
            }
            Tok::Sym('(') => {
                self.next();
                self.deeper()?;
                let inner = self.expr()?;
                self.depth -= 1;
                self.expect(')', "`)`")?;
                return Ok(inner);
            }
            Tok::Sym('[') => {
                self.next();
                Expr::List(self.list(']')?)
            }
            _ => return Err(self.unexpected("a number, a name, `(` or `[`")),
        };
        Ok(Node { expr, pos })
    }

    /// Comma-separated expressions up to `close` (the opening bracket read).
    fn list(&mut self, close: char) -> Result<Vec<Node>, ExprError> {
        self.deeper()?;
        let mut items = Vec::new();
        if !self.eat(close) {
            loop {
                items.push(self.expr()?);
                if self.eat(close) {
                    break;
                }
                self.expect(',', &format!("`,` or `{close}`"))?;
            }
        }
        self.depth -= 1;
        Ok(items)
    }
}

fn bin(op: BinOp, a: Node, b: Node, pos: Pos) -> Node {
    Node {
        expr: Expr::Bin(op, Box::new(a), Box::new(b)),
        pos,
    }
}

/// Parses a law's text.
pub fn parse(text: &str) -> Result<Parsed, ExprError> {
    let toks = lex(text)?;
    Parser {
        toks,
        at: 0,
        depth: 0,
    }
    .program()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> ExprError {
        parse(text).expect_err("an error")
    }

    #[test]
    fn precedence_and_associativity() {
        let p = parse("-2^2").expect("parses");
        assert!(matches!(p.value.expr, Expr::Neg(_)));
        let p = parse("2^3^2").expect("parses");
        match p.value.expr {
            Expr::Bin(BinOp::Pow, _, right) => {
                assert!(matches!(right.expr, Expr::Bin(BinOp::Pow, _, _)))
            }
            other => panic!("{other:?}"),
        }
        let p = parse("1 - 2 - 3").expect("parses");
        match p.value.expr {
            Expr::Bin(BinOp::Sub, left, _) => {
                assert!(matches!(left.expr, Expr::Bin(BinOp::Sub, _, _)))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn lets_comments_and_lines() {
        let p = parse(
            "# gains\nlet a = 2 * (1 +\n  3)  # continued inside brackets\nlet b = a;\na + b\n",
        )
        .expect("parses");
        assert_eq!(p.lets.len(), 2);
        assert_eq!(p.lets[1].1, Pos { line: 4, column: 5 });
        let p = parse("1 +\n2").expect("a line ending in an operator continues");
        assert!(p.lets.is_empty());
    }

    #[test]
    fn errors_say_where_and_what_was_expected() {
        let e = err("let x = 1\nx +* 2");
        assert_eq!((e.line, e.column), (2, 4));
        assert!(e.message.contains("expected a number, a name"), "{e}");
        let e = err("sin(1, 2");
        assert!(e.message.contains("`,` or `)`"), "{e}");
        let e = err("1\n2");
        assert_eq!(e.line, 2);
        assert!(e.message.contains("the value is the last line"), "{e}");
        let e = err("let = 3");
        assert!(e.message.contains("a name after `let`"), "{e}");
        let e = err("let a = 1");
        assert!(e.message.contains("the law's value"), "{e}");
        let e = err("q @ 2");
        assert_eq!((e.line, e.column), (1, 3));
        assert!(e.message.contains("unexpected character `@`"), "{e}");
        let e = err("1 2");
        assert!(
            e.message.contains("an operator or the end of the line"),
            "{e}"
        );
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let text = "(".repeat(16 * 1024);
        assert!(err(&text).message.contains("nested more than"));
        let text = "-".repeat(16 * 1024) + "1";
        assert!(err(&text).message.contains("nested more than"));
        let text = "[".repeat(16 * 1024);
        assert!(err(&text).message.contains("nested more than"));
    }

    #[test]
    fn numbers() {
        for (text, v) in [("1e-3", 1e-3), (".5", 0.5), ("2.", 2.0), ("3E2", 300.0)] {
            assert_eq!(
                parse(text).expect("parses").value.expr,
                Expr::Num(v),
                "{text}"
            );
        }
        // `2e` is the number 2 and the name `e`: an error of two terms in a row.
        assert!(parse("2e").is_err());
    }
}
