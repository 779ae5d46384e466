//! A small expression language for plants and references written in the
//! scenario file: numbers, named variables, `+ - * / ^` (or `**`), unary
//! minus, parentheses, and the functions `sin cos tan asin acos atan sinh
//! cosh tanh exp ln log sqrt abs`. Expressions are parsed once into a tree,
//! evaluated per RK4 stage, and differentiated *symbolically* (exact
//! derivatives, no finite differences), which gives the linearized local
//! models and the reference's derivatives.

// Guards like `Num(z) if z == 0.0` say plainly that -0.0 counts as zero.
#![allow(clippy::redundant_guards)]

use std::fmt;

/// A function of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    /// sin
    Sin,
    /// cos
    Cos,
    /// tan
    Tan,
    /// asin
    Asin,
    /// acos
    Acos,
    /// atan
    Atan,
    /// sinh
    Sinh,
    /// cosh
    Cosh,
    /// tanh
    Tanh,
    /// exp
    Exp,
    /// natural logarithm (`ln` or `log`)
    Ln,
    /// sqrt
    Sqrt,
    /// abs
    Abs,
    /// sign: -1, 0 or 1
    Sign,
}

const FUNCS: [(&str, Func); 15] = [
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("asin", Func::Asin),
    ("acos", Func::Acos),
    ("atan", Func::Atan),
    ("sinh", Func::Sinh),
    ("cosh", Func::Cosh),
    ("tanh", Func::Tanh),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("log", Func::Ln),
    ("sqrt", Func::Sqrt),
    ("abs", Func::Abs),
    ("sign", Func::Sign),
];

/// An expression tree. Variables are indices into the slice given to
/// [`Expr::eval`].
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A constant.
    Num(f64),
    /// A variable.
    Var(usize),
    /// `-a`
    Neg(Box<Expr>),
    /// `a + b`
    Add(Box<Expr>, Box<Expr>),
    /// `a - b`
    Sub(Box<Expr>, Box<Expr>),
    /// `a * b`
    Mul(Box<Expr>, Box<Expr>),
    /// `a / b`
    Div(Box<Expr>, Box<Expr>),
    /// `a ^ b`
    Pow(Box<Expr>, Box<Expr>),
    /// `f(a)`
    Call(Func, Box<Expr>),
}

/// A parse error at a character position (0-based).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    /// Character offset of the problem.
    pub pos: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at column {}: {}", self.pos + 1, self.message)
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Op(char),
    LParen,
    RParen,
}

fn lex(src: &str) -> Result<Vec<(usize, Tok)>, ParseError> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text: String = chars[start..i].iter().collect();
            let v: f64 = text.parse().map_err(|_| ParseError {
                pos: start,
                message: format!("`{text}` is not a number"),
            })?;
            out.push((start, Tok::Num(v)));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((start, Tok::Ident(chars[start..i].iter().collect())));
        } else if c == '*' && chars.get(i + 1) == Some(&'*') {
            out.push((i, Tok::Op('^')));
            i += 2;
        } else if "+-*/^".contains(c) {
            out.push((i, Tok::Op(c)));
            i += 1;
        } else if c == '(' {
            out.push((i, Tok::LParen));
            i += 1;
        } else if c == ')' {
            out.push((i, Tok::RParen));
            i += 1;
        } else {
            return Err(ParseError {
                pos: i,
                message: format!("unexpected character `{c}`"),
            });
        }
    }
    Ok(out)
}

/// What names mean while parsing: variables (by index) and constants.
pub struct Names<'a> {
    /// Variable names; `Var(i)` is `vars[i]`.
    pub vars: &'a [String],
    /// Named constants (parameters), folded into the tree.
    pub consts: &'a [(String, f64)],
}

struct Parser<'a> {
    toks: Vec<(usize, Tok)>,
    at: usize,
    end: usize,
    names: &'a Names<'a>,
    depth: usize,
}

/// Deepest nesting an expression may have (deeper ones are refused rather
/// than risk the stack).
pub const MAX_DEPTH: usize = 200;

impl Parser<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.at).map(|(_, t)| t)
    }
    fn pos(&self) -> usize {
        self.toks.get(self.at).map_or(self.end, |(p, _)| *p)
    }
    fn err<T>(&self, msg: String) -> Result<T, ParseError> {
        Err(ParseError {
            pos: self.pos(),
            message: msg,
        })
    }
    fn expr(&mut self) -> Result<Expr, ParseError> {
        let mut a = self.term()?;
        while let Some(Tok::Op(op @ ('+' | '-'))) = self.peek().cloned() {
            self.at += 1;
            let b = self.term()?;
            a = if op == '+' {
                Expr::Add(Box::new(a), Box::new(b))
            } else {
                Expr::Sub(Box::new(a), Box::new(b))
            };
        }
        Ok(a)
    }
    fn term(&mut self) -> Result<Expr, ParseError> {
        let mut a = self.unary()?;
        while let Some(Tok::Op(op @ ('*' | '/'))) = self.peek().cloned() {
            self.at += 1;
            let b = self.unary()?;
            a = if op == '*' {
                Expr::Mul(Box::new(a), Box::new(b))
            } else {
                Expr::Div(Box::new(a), Box::new(b))
            };
        }
        Ok(a)
    }
    fn unary(&mut self) -> Result<Expr, ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return self.err(format!(
                "the expression nests deeper than {MAX_DEPTH} levels"
            ));
        }
        let r = self.unary_inner();
        self.depth -= 1;
        r
    }
    fn unary_inner(&mut self) -> Result<Expr, ParseError> {
        match self.peek() {
            Some(Tok::Op('-')) => {
                self.at += 1;
                Ok(Expr::Neg(Box::new(self.unary()?)))
            }
            Some(Tok::Op('+')) => {
                self.at += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }
    fn power(&mut self) -> Result<Expr, ParseError> {
        let base = self.atom()?;
        if let Some(Tok::Op('^')) = self.peek() {
            self.at += 1;
            let exp = self.unary()?; // right-associative: a^b^c = a^(b^c)
            return Ok(Expr::Pow(Box::new(base), Box::new(exp)));
        }
        Ok(base)
    }
    fn atom(&mut self) -> Result<Expr, ParseError> {
        let pos = self.pos();
        match self.peek().cloned() {
            Some(Tok::Num(v)) => {
                self.at += 1;
                Ok(Expr::Num(v))
            }
            Some(Tok::LParen) => {
                self.at += 1;
                let e = self.expr()?;
                if self.peek() != Some(&Tok::RParen) {
                    return self.err("expected `)`".into());
                }
                self.at += 1;
                Ok(e)
            }
            Some(Tok::Ident(name)) => {
                self.at += 1;
                if self.peek() == Some(&Tok::LParen) {
                    let Some((_, f)) = FUNCS.iter().find(|(n, _)| *n == name) else {
                        return Err(ParseError {
                            pos,
                            message: format!(
                                "unknown function `{name}` (known: {})",
                                FUNCS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
                            ),
                        });
                    };
                    self.at += 1;
                    let arg = self.expr()?;
                    if self.peek() != Some(&Tok::RParen) {
                        return self.err(format!("expected `)` to close `{name}(`"));
                    }
                    self.at += 1;
                    return Ok(Expr::Call(*f, Box::new(arg)));
                }
                if let Some(i) = self.names.vars.iter().position(|v| *v == name) {
                    return Ok(Expr::Var(i));
                }
                if let Some((_, v)) = self.names.consts.iter().find(|(n, _)| *n == name) {
                    return Ok(Expr::Num(*v));
                }
                if name == "pi" {
                    return Ok(Expr::Num(std::f64::consts::PI));
                }
                let known: Vec<&str> = self
                    .names
                    .vars
                    .iter()
                    .map(String::as_str)
                    .chain(self.names.consts.iter().map(|(n, _)| n.as_str()))
                    .collect();
                let hint = crate::error::nearest(&name, known.iter().copied())
                    .map(|n| format!("; did you mean `{n}`?"))
                    .unwrap_or_default();
                Err(ParseError {
                    pos,
                    message: format!(
                        "unknown name `{name}` (known: {}, pi){hint}",
                        known.join(", ")
                    ),
                })
            }
            Some(Tok::Op(c)) => self.err(format!("unexpected `{c}`")),
            Some(Tok::RParen) => self.err("unexpected `)`".into()),
            None => self.err("unexpected end of expression".into()),
        }
    }
}

/// Parses `src` with the given names.
pub fn parse(src: &str, names: &Names<'_>) -> Result<Expr, ParseError> {
    let toks = lex(src)?;
    let end = src.chars().count();
    if toks.len() > 20_000 {
        return Err(ParseError {
            pos: 0,
            message: "the expression is too long (more than 20000 tokens)".into(),
        });
    }
    let mut p = Parser {
        toks,
        at: 0,
        end,
        names,
        depth: 0,
    };
    let e = p.expr()?;
    if p.at < p.toks.len() {
        return p.err("unexpected text after the expression".into());
    }
    Ok(e.simplify())
}

fn num(v: f64) -> Box<Expr> {
    Box::new(Expr::Num(v))
}

impl Expr {
    /// The value with variables `vars`.
    pub fn eval(&self, vars: &[f64]) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::Var(i) => vars.get(*i).copied().unwrap_or(f64::NAN),
            Expr::Neg(a) => -a.eval(vars),
            Expr::Add(a, b) => a.eval(vars) + b.eval(vars),
            Expr::Sub(a, b) => a.eval(vars) - b.eval(vars),
            Expr::Mul(a, b) => a.eval(vars) * b.eval(vars),
            Expr::Div(a, b) => a.eval(vars) / b.eval(vars),
            Expr::Pow(a, b) => match **b {
                Expr::Num(n) if n == 2.0 => {
                    let x = a.eval(vars);
                    x * x
                }
                Expr::Num(n) if n.fract() == 0.0 && n.abs() < 64.0 => a.eval(vars).powi(n as i32),
                _ => a.eval(vars).powf(b.eval(vars)),
            },
            Expr::Call(f, a) => {
                let x = a.eval(vars);
                match f {
                    Func::Sin => x.sin(),
                    Func::Cos => x.cos(),
                    Func::Tan => x.tan(),
                    Func::Asin => x.asin(),
                    Func::Acos => x.acos(),
                    Func::Atan => x.atan(),
                    Func::Sinh => x.sinh(),
                    Func::Cosh => x.cosh(),
                    Func::Tanh => x.tanh(),
                    Func::Exp => x.exp(),
                    Func::Ln => x.ln(),
                    Func::Sqrt => x.sqrt(),
                    Func::Abs => x.abs(),
                    Func::Sign => {
                        if x > 0.0 {
                            1.0
                        } else if x < 0.0 {
                            -1.0
                        } else {
                            x // 0 (or NaN)
                        }
                    }
                }
            }
        }
    }

    /// The number of nodes.
    pub fn size(&self) -> usize {
        match self {
            Expr::Num(_) | Expr::Var(_) => 1,
            Expr::Neg(a) | Expr::Call(_, a) => 1 + a.size(),
            Expr::Add(a, b)
            | Expr::Sub(a, b)
            | Expr::Mul(a, b)
            | Expr::Div(a, b)
            | Expr::Pow(a, b) => 1 + a.size() + b.size(),
        }
    }

    /// Whether the tree mentions variable `v`.
    pub fn depends_on(&self, v: usize) -> bool {
        match self {
            Expr::Num(_) => false,
            Expr::Var(i) => *i == v,
            Expr::Neg(a) | Expr::Call(_, a) => a.depends_on(v),
            Expr::Add(a, b)
            | Expr::Sub(a, b)
            | Expr::Mul(a, b)
            | Expr::Div(a, b)
            | Expr::Pow(a, b) => a.depends_on(v) || b.depends_on(v),
        }
    }

    /// The exact derivative with respect to variable `v`, simplified.
    pub fn diff(&self, v: usize) -> Expr {
        use Expr::*;
        let d = |e: &Expr| Box::new(e.diff(v));
        let b = |e: &Expr| Box::new(e.clone());
        let out = match self {
            Num(_) => Num(0.0),
            Var(i) => Num(if *i == v { 1.0 } else { 0.0 }),
            Neg(a) => Neg(d(a)),
            Add(x, y) => Add(d(x), d(y)),
            Sub(x, y) => Sub(d(x), d(y)),
            Mul(x, y) => Add(Box::new(Mul(d(x), b(y))), Box::new(Mul(b(x), d(y)))),
            Div(x, y) => Div(
                Box::new(Sub(Box::new(Mul(d(x), b(y))), Box::new(Mul(b(x), d(y))))),
                Box::new(Pow(b(y), num(2.0))),
            ),
            Pow(x, y) if !y.depends_on(v) => {
                // d(x^c) = c x^(c-1) dx
                Mul(
                    Box::new(Mul(
                        b(y),
                        Box::new(Pow(b(x), Box::new(Sub(b(y), num(1.0))))),
                    )),
                    d(x),
                )
            }
            Pow(x, y) => {
                // d(x^y) = x^y (y' ln x + y x'/x)
                Mul(
                    Box::new(self.clone()),
                    Box::new(Add(
                        Box::new(Mul(d(y), Box::new(Call(Func::Ln, b(x))))),
                        Box::new(Div(Box::new(Mul(b(y), d(x))), b(x))),
                    )),
                )
            }
            Call(f, x) => {
                let inner: Expr = match f {
                    Func::Sin => Call(Func::Cos, b(x)),
                    Func::Cos => Neg(Box::new(Call(Func::Sin, b(x)))),
                    Func::Tan => Add(
                        num(1.0),
                        Box::new(Pow(Box::new(Call(Func::Tan, b(x))), num(2.0))),
                    ),
                    Func::Asin => Div(
                        num(1.0),
                        Box::new(Call(
                            Func::Sqrt,
                            Box::new(Sub(num(1.0), Box::new(Pow(b(x), num(2.0))))),
                        )),
                    ),
                    Func::Acos => Neg(Box::new(Div(
                        num(1.0),
                        Box::new(Call(
                            Func::Sqrt,
                            Box::new(Sub(num(1.0), Box::new(Pow(b(x), num(2.0))))),
                        )),
                    ))),
                    Func::Atan => Div(
                        num(1.0),
                        Box::new(Add(num(1.0), Box::new(Pow(b(x), num(2.0))))),
                    ),
                    Func::Sinh => Call(Func::Cosh, b(x)),
                    Func::Cosh => Call(Func::Sinh, b(x)),
                    Func::Tanh => Sub(
                        num(1.0),
                        Box::new(Pow(Box::new(Call(Func::Tanh, b(x))), num(2.0))),
                    ),
                    Func::Exp => Call(Func::Exp, b(x)),
                    Func::Ln => Div(num(1.0), b(x)),
                    Func::Sqrt => Div(num(0.5), Box::new(Call(Func::Sqrt, b(x)))),
                    // d|x| = sign(x), taken as 0 at 0
                    Func::Abs => Call(Func::Sign, b(x)),
                    // sign is piecewise constant
                    Func::Sign => Num(0.0),
                };
                Mul(Box::new(inner), d(x))
            }
        };
        out.simplify()
    }

    /// Constant folding and the identities `0 + a`, `1 * a`, `0 * a`, `a ^ 1`.
    pub fn simplify(self) -> Expr {
        use Expr::*;
        match self {
            Neg(a) => match a.simplify() {
                Num(v) => Num(-v),
                Neg(x) => *x,
                x => Neg(Box::new(x)),
            },
            Add(a, b) => match (a.simplify(), b.simplify()) {
                (Num(x), Num(y)) => Num(x + y),
                (Num(z), e) | (e, Num(z)) if z == 0.0 => e,
                (x, y) => Add(Box::new(x), Box::new(y)),
            },
            Sub(a, b) => match (a.simplify(), b.simplify()) {
                (Num(x), Num(y)) => Num(x - y),
                (e, Num(z)) if z == 0.0 => e,
                (Num(z), e) if z == 0.0 => Neg(Box::new(e)).simplify(),
                (x, y) => Sub(Box::new(x), Box::new(y)),
            },
            Mul(a, b) => match (a.simplify(), b.simplify()) {
                (Num(x), Num(y)) => Num(x * y),
                (Num(z), _) | (_, Num(z)) if z == 0.0 => Num(0.0),
                (Num(o), e) | (e, Num(o)) if o == 1.0 => e,
                (x, y) => Mul(Box::new(x), Box::new(y)),
            },
            Div(a, b) => match (a.simplify(), b.simplify()) {
                (Num(x), Num(y)) if y != 0.0 => Num(x / y),
                (Num(z), _) if z == 0.0 => Num(0.0),
                (e, Num(o)) if o == 1.0 => e,
                (x, y) => Div(Box::new(x), Box::new(y)),
            },
            Pow(a, b) => match (a.simplify(), b.simplify()) {
                (Num(x), Num(y)) => Num(x.powf(y)),
                (e, Num(o)) if o == 1.0 => e,
                (_, Num(z)) if z == 0.0 => Num(1.0),
                (x, y) => Pow(Box::new(x), Box::new(y)),
            },
            Call(f, a) => match a.simplify() {
                Num(x) => Num(Call(f, Box::new(Num(x))).eval(&[])),
                x => Call(f, Box::new(x)),
            },
            e => e,
        }
    }

    /// The tree with variable `i` replaced by `subs[i]` (for every `i` with
    /// a substitute).
    pub fn substitute(&self, subs: &[Option<Expr>]) -> Expr {
        use Expr::*;
        let s = |e: &Expr| Box::new(e.substitute(subs));
        match self {
            Var(i) => subs.get(*i).and_then(Clone::clone).unwrap_or(Var(*i)),
            Num(v) => Num(*v),
            Neg(a) => Neg(s(a)),
            Add(a, b) => Add(s(a), s(b)),
            Sub(a, b) => Sub(s(a), s(b)),
            Mul(a, b) => Mul(s(a), s(b)),
            Div(a, b) => Div(s(a), s(b)),
            Pow(a, b) => Pow(s(a), s(b)),
            Call(f, a) => Call(*f, s(a)),
        }
        .simplify()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(src: &str, vars: &[&str]) -> Result<Expr, ParseError> {
        let vars: Vec<String> = vars.iter().map(|s| s.to_string()).collect();
        let consts = vec![("k".to_string(), 2.0)];
        parse(
            src,
            &Names {
                vars: &vars,
                consts: &consts,
            },
        )
    }

    #[test]
    fn precedence_and_values() {
        let e = p("-x^2 + 3*x*k - 4/2 + 2^3^0", &["x"]).unwrap();
        // -9 + 18 - 2 + 2
        assert_eq!(e.eval(&[3.0]), 9.0);
        assert_eq!(p("(1 + x) * 2 ** 2", &["x"]).unwrap().eval(&[1.0]), 8.0);
        assert_eq!(p("1e-3 * 2.5E2", &[]).unwrap().eval(&[]), 0.25);
        assert!((p("sin(pi/2) + ln(exp(2))", &[]).unwrap().eval(&[]) - 3.0).abs() < 1e-15);
    }

    #[test]
    fn errors_say_where() {
        let e = p("x + y", &["x"]).unwrap_err();
        assert_eq!(e.pos, 4);
        assert!(e.message.contains("unknown name `y`"), "{e}");
        let e = p("x + kk", &["x"]).unwrap_err();
        assert!(e.message.contains("did you mean `k`"), "{e}");
        assert_eq!(p("x +", &["x"]).unwrap_err().pos, 3);
        assert!(p("sin x", &["x"]).is_err());
        assert!(p("foo(x)", &["x"])
            .unwrap_err()
            .message
            .contains("unknown function"));
        assert_eq!(p("(x", &["x"]).unwrap_err().pos, 2);
        assert!(p("x $ 2", &["x"]).unwrap_err().message.contains("`$`"));
    }

    #[test]
    fn derivatives_agree_with_finite_differences() {
        let exprs = [
            "sin(x)*(y^2 - k) - y*(k + cos(x))",
            "exp(-x*y)/(1 + x^2)",
            "sqrt(1 + x^2) * tanh(y) - atan(x*y)",
            "(1 + x^2)^y + ln(1 + y^2) * abs(x)",
            "cosh(x) - sinh(y) + tan(x/3) + asin(y/4) + acos(x/5)",
        ];
        for src in exprs {
            let e = p(src, &["x", "y"]).unwrap();
            for v in 0..2 {
                let d = e.diff(v);
                for pt in [[0.3, 0.7], [1.1, -0.4], [-0.8, 1.9]] {
                    let h = 1e-6;
                    let (mut a, mut b) = (pt, pt);
                    a[v] += h;
                    b[v] -= h;
                    let fd = (e.eval(&a) - e.eval(&b)) / (2.0 * h);
                    let exact = d.eval(&pt);
                    assert!(
                        (exact - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                        "{src} d/d{v} at {pt:?}: {exact} vs {fd}"
                    );
                }
            }
        }
        // higher derivatives of a sine are exact
        let s = p("0.5*sin(2*x + 0.3)", &["x"]).unwrap();
        let d3 = s.diff(0).diff(0).diff(0);
        let x = 0.7f64;
        assert!((d3.eval(&[x]) - (-0.5 * 8.0 * (2.0 * x + 0.3).cos())).abs() < 1e-12);
    }
}
