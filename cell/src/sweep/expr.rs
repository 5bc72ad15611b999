//! The arithmetic of `[derive]`: `+ − * /`, parentheses, unary minus, numbers (`5e-4`) and
//! names — a scenario key by its dotted path (`parts.hole_diameter_m`) or a `[vars]` variable
//! (`clearance_m`). Written here rather than taken from a crate: the maintained evaluator
//! (evalexpr) is AGPL, which this MIT/Apache workspace cannot link, and the grammar is five
//! rules.
//!
//! ```text
//! expr   = term (("+" | "-") term)*
//! term   = unary (("*" | "/") unary)*
//! unary  = ("-" | "+") unary | atom
//! atom   = number | name | "(" expr ")"
//! name   = [A-Za-z_][A-Za-z0-9_.]*
//! ```

/// A parsed expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Number(f64),
    Name(String),
    Neg(Box<Expr>),
    Binary(Op, Box<Expr>, Box<Expr>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    Add,
    Sub,
    Mul,
    Div,
}

struct Parser<'s> {
    src: &'s str,
    pos: usize,
}

impl Expr {
    /// Parses `src`; the error says what is wrong where (byte offset).
    pub fn parse(src: &str) -> Result<Expr, String> {
        let mut p = Parser { src, pos: 0 };
        let e = p.expr()?;
        p.skip_space();
        match p.peek() {
            None => Ok(e),
            Some(c) => Err(format!("unexpected {c:?} at {} in {src:?}", p.pos)),
        }
    }

    /// Every name the expression reads, in order of appearance.
    pub fn names(&self) -> Vec<&str> {
        match self {
            Expr::Number(_) => Vec::new(),
            Expr::Name(n) => vec![n.as_str()],
            Expr::Neg(e) => e.names(),
            Expr::Binary(_, a, b) => {
                let mut v = a.names();
                v.extend(b.names());
                v
            }
        }
    }

    /// The value with names looked up by `value_of` (which the caller has checked).
    pub fn eval(&self, value_of: &dyn Fn(&str) -> f64) -> f64 {
        match self {
            Expr::Number(x) => *x,
            Expr::Name(n) => value_of(n),
            Expr::Neg(e) => -e.eval(value_of),
            Expr::Binary(op, a, b) => {
                let (a, b) = (a.eval(value_of), b.eval(value_of));
                match op {
                    Op::Add => a + b,
                    Op::Sub => a - b,
                    Op::Mul => a * b,
                    Op::Div => a / b,
                }
            }
        }
    }
}

impl Parser<'_> {
    fn peek(&self) -> Option<char> {
        self.src[self.pos..].chars().next()
    }

    fn skip_space(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.pos += 1;
        }
    }

    /// The next non-space character, consumed if it is one of `ops`.
    fn eat(&mut self, ops: &[char]) -> Option<char> {
        self.skip_space();
        let c = self.peek().filter(|c| ops.contains(c))?;
        self.pos += c.len_utf8();
        Some(c)
    }

    fn expr(&mut self) -> Result<Expr, String> {
        let mut e = self.term()?;
        while let Some(c) = self.eat(&['+', '-']) {
            let op = if c == '+' { Op::Add } else { Op::Sub };
            e = Expr::Binary(op, Box::new(e), Box::new(self.term()?));
        }
        Ok(e)
    }

    fn term(&mut self) -> Result<Expr, String> {
        let mut e = self.unary()?;
        while let Some(c) = self.eat(&['*', '/']) {
            let op = if c == '*' { Op::Mul } else { Op::Div };
            e = Expr::Binary(op, Box::new(e), Box::new(self.unary()?));
        }
        Ok(e)
    }

    fn unary(&mut self) -> Result<Expr, String> {
        match self.eat(&['-', '+']) {
            Some('-') => Ok(Expr::Neg(Box::new(self.unary()?))),
            Some(_) => self.unary(),
            None => self.atom(),
        }
    }

    fn atom(&mut self) -> Result<Expr, String> {
        self.skip_space();
        let start = self.pos;
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                let e = self.expr()?;
                match self.eat(&[')']) {
                    Some(_) => Ok(e),
                    None => Err(format!("missing ')' at {} in {:?}", self.pos, self.src)),
                }
            }
            Some(c) if c.is_ascii_digit() || c == '.' => {
                self.take_while(|c, prev| {
                    c.is_ascii_digit()
                        || c == '.'
                        || c == 'e'
                        || c == 'E'
                        || ((c == '-' || c == '+') && matches!(prev, Some('e' | 'E')))
                });
                let text = &self.src[start..self.pos];
                text.parse::<f64>()
                    .map(Expr::Number)
                    .map_err(|_| format!("bad number {text:?} at {start} in {:?}", self.src))
            }
            Some(c) if c.is_ascii_alphabetic() || c == '_' => {
                self.take_while(|c, _| c.is_ascii_alphanumeric() || c == '_' || c == '.');
                Ok(Expr::Name(self.src[start..self.pos].to_owned()))
            }
            Some(c) => Err(format!("unexpected {c:?} at {start} in {:?}", self.src)),
            None => Err(format!("unexpected end of {:?}", self.src)),
        }
    }

    /// Consumes characters while `keep(c, previous)`.
    fn take_while(&mut self, keep: impl Fn(char, Option<char>) -> bool) {
        let mut prev = None;
        while let Some(c) = self.peek().filter(|c| keep(*c, prev)) {
            self.pos += c.len_utf8();
            prev = Some(c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(src: &str) -> f64 {
        let e = Expr::parse(src).unwrap();
        e.eval(&|n| match n {
            "parts.hole_diameter_m" => 0.02,
            "c" => 2.0,
            _ => panic!("unknown {n}"),
        })
    }

    #[test]
    fn precedence_associativity_and_unary_minus() {
        assert_eq!(eval("1 + 2 * 3"), 7.0);
        assert_eq!(eval("(1 + 2) * 3"), 9.0);
        assert_eq!(eval("8 / 4 / 2"), 1.0);
        assert_eq!(eval("8 - 4 - 2"), 2.0);
        assert_eq!(eval("-c * -c"), 4.0);
        assert_eq!(eval("2 * -(c + 1)"), -6.0);
        assert_eq!(eval("+c"), 2.0);
    }

    #[test]
    fn dotted_names_and_exponents() {
        assert_eq!(eval("parts.hole_diameter_m - 2.4e-5"), 0.02 - 2.4e-5);
        assert_eq!(eval("1E+2 + .5"), 100.5);
        let e = Expr::parse("parts.hole_diameter_m - c * c").unwrap();
        assert_eq!(e.names(), ["parts.hole_diameter_m", "c", "c"]);
    }

    #[test]
    fn syntax_errors_say_where() {
        assert_eq!(Expr::parse("1 +").unwrap_err(), "unexpected end of \"1 +\"");
        assert_eq!(
            Expr::parse("(1 + 2").unwrap_err(),
            "missing ')' at 6 in \"(1 + 2\""
        );
        assert_eq!(
            Expr::parse("a b").unwrap_err(),
            "unexpected 'b' at 2 in \"a b\""
        );
        assert!(
            Expr::parse("1e-")
                .unwrap_err()
                .starts_with("bad number \"1e-\"")
        );
        assert!(
            Expr::parse("a % 2")
                .unwrap_err()
                .starts_with("unexpected '%'")
        );
    }
}
