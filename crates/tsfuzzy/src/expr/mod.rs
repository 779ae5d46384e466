//! A small expression language for plants and references written in the
//! scenario file: numbers, named variables, `+ - * / ^` (or `**`), unary
//! minus, parentheses, and the functions `sin cos tan asin acos atan sinh
//! cosh tanh exp ln log sqrt abs`. Expressions are parsed once into a tree,
//! evaluated per RK4 stage, and differentiated *symbolically* (exact
//! derivatives, no finite differences), which gives the linearized local
//! models and the reference's derivatives.

// Guards like `Num(z) if z == 0.0` say plainly that -0.0 counts as zero.
#![allow(clippy::redundant_guards)]

mod diff;
mod parse;

pub use parse::{identifiers, is_function, parse, Names, ParseError};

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

pub(crate) const FUNCS: [(&str, Func); 15] = [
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

/// Deepest nesting of parentheses, calls and unary signs an expression may
/// have (deeper ones are refused rather than risk the parser's stack).
pub const MAX_DEPTH: usize = 200;

/// Deepest tree an expression, or any derivative built from it, may have.
/// Evaluation, differentiation and simplification recurse once per level,
/// so this bounds their stack on any thread (a test runs them at this
/// height on a 1 MiB stack).
pub const MAX_HEIGHT: usize = 500;

/// Most nodes a derivative (or a substitution) may have; a larger one is
/// refused from a bound computed before it is built.
pub const MAX_NODES: usize = 200_000;

/// A derivative or substitution refused before it was built: its bound
/// exceeds [`MAX_NODES`] or [`MAX_HEIGHT`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TooLarge {
    /// The bound on its nodes.
    pub nodes: usize,
    /// The bound on its height.
    pub height: usize,
}

impl fmt::Display for TooLarge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "its derivatives grow too large to evaluate (up to {} nodes, {} levels deep; at most {MAX_NODES} and {MAX_HEIGHT}); simplify the formula or split long products and sums",
            self.nodes, self.height
        )
    }
}

impl TooLarge {
    fn check(nodes: usize, height: usize) -> Result<(), TooLarge> {
        if nodes > MAX_NODES || height > MAX_HEIGHT {
            Err(TooLarge { nodes, height })
        } else {
            Ok(())
        }
    }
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

    /// Whether variable `v` appears where an expression affine in it cannot
    /// have it: inside a function (`sign(u)`, whose derivative is zero
    /// though it is not affine), in a power, or in a denominator.
    pub fn nonlinear_in(&self, v: usize) -> bool {
        use Expr::*;
        match self {
            Num(_) | Var(_) => false,
            Neg(a) => a.nonlinear_in(v),
            Add(a, b) | Sub(a, b) | Mul(a, b) => a.nonlinear_in(v) || b.nonlinear_in(v),
            Div(a, b) => a.nonlinear_in(v) || b.depends_on(v),
            Pow(a, b) => a.depends_on(v) || b.depends_on(v),
            Call(_, a) => a.depends_on(v),
        }
    }

    /// The tree's height (a leaf is 1).
    pub fn height(&self) -> usize {
        self.bounds().height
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
        // a literal past the largest float is refused, not taken as inf
        let e = p("x + 1e400", &["x"]).unwrap_err();
        assert_eq!(e.pos, 4);
        assert!(e.message.contains("`1e400` is too large"), "{e}");
        assert_eq!(p("1.7e308", &[]).unwrap().eval(&[]), 1.7e308);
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
