//! The expression language's lexer and recursive-descent parser: the tree
//! is built with its height counted, refused past [`MAX_HEIGHT`], and
//! nesting past [`MAX_DEPTH`] (see [`super`]).

use super::{Expr, FUNCS, MAX_DEPTH, MAX_HEIGHT};
use std::fmt;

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
            if !v.is_finite() {
                return Err(ParseError {
                    pos: start,
                    message: format!("`{text}` is too large for a 64-bit float"),
                });
            }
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

/// The names (variables, constants, functions) that `src` mentions, in
/// order of appearance; `None` when it does not lex.
pub fn identifiers(src: &str) -> Option<Vec<String>> {
    lex(src).ok().map(|toks| {
        toks.into_iter()
            .filter_map(|(_, t)| match t {
                Tok::Ident(n) => Some(n),
                _ => None,
            })
            .collect()
    })
}

/// Whether `name` is a function of the language (`sin`, `ln`, ...).
pub fn is_function(name: &str) -> bool {
    FUNCS.iter().any(|(n, _)| *n == name)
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
    /// A binary node over parts of heights `ha` and `hb`, refused when the
    /// tree would be deeper than [`MAX_HEIGHT`] (a long chain `a + b + ...`
    /// makes a tree as deep as it is long).
    fn join(&self, ha: usize, hb: usize) -> Result<usize, ParseError> {
        let h = 1 + ha.max(hb);
        if h > MAX_HEIGHT {
            return self.err(format!(
                "the expression's tree is deeper than {MAX_HEIGHT} levels (a chain of that many `+` or `*` terms, or nesting); group the terms in parentheses, e.g. (a + b + ...) + (c + d + ...)"
            ));
        }
        Ok(h)
    }
    fn expr(&mut self) -> Result<(Expr, usize), ParseError> {
        let (mut a, mut ha) = self.term()?;
        while let Some(Tok::Op(op @ ('+' | '-'))) = self.peek().cloned() {
            self.at += 1;
            let (b, hb) = self.term()?;
            ha = self.join(ha, hb)?;
            a = if op == '+' {
                Expr::Add(Box::new(a), Box::new(b))
            } else {
                Expr::Sub(Box::new(a), Box::new(b))
            };
        }
        Ok((a, ha))
    }
    fn term(&mut self) -> Result<(Expr, usize), ParseError> {
        let (mut a, mut ha) = self.unary()?;
        while let Some(Tok::Op(op @ ('*' | '/'))) = self.peek().cloned() {
            self.at += 1;
            let (b, hb) = self.unary()?;
            ha = self.join(ha, hb)?;
            a = if op == '*' {
                Expr::Mul(Box::new(a), Box::new(b))
            } else {
                Expr::Div(Box::new(a), Box::new(b))
            };
        }
        Ok((a, ha))
    }
    fn unary(&mut self) -> Result<(Expr, usize), ParseError> {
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
    fn unary_inner(&mut self) -> Result<(Expr, usize), ParseError> {
        match self.peek() {
            Some(Tok::Op('-')) => {
                self.at += 1;
                let (a, h) = self.unary()?;
                let h = self.join(h, 0)?;
                Ok((Expr::Neg(Box::new(a)), h))
            }
            Some(Tok::Op('+')) => {
                self.at += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }
    fn power(&mut self) -> Result<(Expr, usize), ParseError> {
        let (base, hb) = self.atom()?;
        if let Some(Tok::Op('^')) = self.peek() {
            self.at += 1;
            let (exp, he) = self.unary()?; // right-associative: a^b^c = a^(b^c)
            let h = self.join(hb, he)?;
            return Ok((Expr::Pow(Box::new(base), Box::new(exp)), h));
        }
        Ok((base, hb))
    }
    fn atom(&mut self) -> Result<(Expr, usize), ParseError> {
        let pos = self.pos();
        match self.peek().cloned() {
            Some(Tok::Num(v)) => {
                self.at += 1;
                Ok((Expr::Num(v), 1))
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
                    let (arg, h) = self.expr()?;
                    if self.peek() != Some(&Tok::RParen) {
                        return self.err(format!("expected `)` to close `{name}(`"));
                    }
                    self.at += 1;
                    let h = self.join(h, 0)?;
                    return Ok((Expr::Call(*f, Box::new(arg)), h));
                }
                if let Some(i) = self.names.vars.iter().position(|v| *v == name) {
                    return Ok((Expr::Var(i), 1));
                }
                if let Some((_, v)) = self.names.consts.iter().find(|(n, _)| *n == name) {
                    return Ok((Expr::Num(*v), 1));
                }
                if name == "pi" {
                    return Ok((Expr::Num(std::f64::consts::PI), 1));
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
    let (e, _) = p.expr()?;
    if p.at < p.toks.len() {
        return p.err("unexpected text after the expression".into());
    }
    Ok(e.simplify())
}
