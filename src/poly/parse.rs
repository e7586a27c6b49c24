use super::Poly;

/// Largest total degree an expression may have (exponents are stored in a
/// byte, and squaring for `E[P²]` doubles the degree).
pub const MAX_DEGREE: usize = 64;

/// A syntax error in a polynomial expression, at a 1-based column.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    pub column: usize,
    pub message: String,
}

impl std::fmt::Display for ExprError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "column {}: {}", self.column, self.message)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Op(char),
    End,
}

/// Parses an expression written as in the seed, e.g.
/// `eta1^2 + eta2^2 - (x1 - (t + 0.4 + eta1))^2 - x2^2`.
///
/// Grammar: numbers, identifiers, `+ - *`, `^` with a non-negative integer
/// exponent, and parentheses. `lookup` maps an identifier to its variable
/// index; an unknown one is an error whose message lists `known`.
pub fn parse_expr(
    src: &str,
    nvars: usize,
    lookup: &dyn Fn(&str) -> Option<usize>,
    known: &[&str],
) -> Result<Poly, ExprError> {
    let toks = tokenize(src)?;
    let mut p = Parser {
        toks,
        pos: 0,
        nvars,
        lookup,
        known,
    };
    let out = p.expr()?;
    match p.peek() {
        (Tok::End, _) => Ok(out),
        (t, col) => Err(ExprError {
            column: col,
            message: format!(
                "expected an operator (+ - * ^) or the end, found {}",
                describe(&t)
            ),
        }),
    }
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(v) => format!("the number {v}"),
        Tok::Ident(s) => format!("'{s}'"),
        Tok::Op(c) => format!("'{c}'"),
        Tok::End => "the end of the expression".to_string(),
    }
}

fn tokenize(src: &str) -> Result<Vec<(Tok, usize)>, ExprError> {
    let chars: Vec<char> = src.chars().collect();
    let mut i = 0;
    let mut out = Vec::new();
    while i < chars.len() {
        let c = chars[i];
        let col = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            // Exponent part: 1e-3, 2.5E+2.
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    while j < chars.len() && chars[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            let text: String = chars[start..i].iter().collect();
            let v: f64 = text.parse().map_err(|_| ExprError {
                column: col,
                message: format!("'{text}' is not a number"),
            })?;
            out.push((Tok::Num(v), col));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((Tok::Ident(chars[start..i].iter().collect()), col));
        } else if "+-*^()".contains(c) {
            out.push((Tok::Op(c), col));
            i += 1;
        } else {
            return Err(ExprError {
                column: col,
                message: format!(
                    "unexpected character '{c}': expected a number, a name, + - * ^ or parentheses"
                ),
            });
        }
    }
    out.push((Tok::End, chars.len() + 1));
    Ok(out)
}

struct Parser<'a> {
    toks: Vec<(Tok, usize)>,
    pos: usize,
    nvars: usize,
    lookup: &'a dyn Fn(&str) -> Option<usize>,
    known: &'a [&'a str],
}

impl Parser<'_> {
    fn peek(&self) -> (Tok, usize) {
        self.toks[self.pos].clone()
    }

    fn bump(&mut self) -> (Tok, usize) {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    // expr = term (('+' | '-') term)*
    fn expr(&mut self) -> Result<Poly, ExprError> {
        let mut acc = self.term()?;
        loop {
            match self.peek().0 {
                Tok::Op('+') => {
                    self.bump();
                    acc = acc.add(&self.term()?);
                }
                Tok::Op('-') => {
                    self.bump();
                    acc = acc.sub(&self.term()?);
                }
                _ => return Ok(acc),
            }
        }
    }

    // term = unary ('*' unary)*
    fn term(&mut self) -> Result<Poly, ExprError> {
        let mut acc = self.unary()?;
        while self.peek().0 == Tok::Op('*') {
            let (_, col) = self.bump();
            let rhs = self.unary()?;
            if acc.degree() + rhs.degree() > MAX_DEGREE {
                return Err(ExprError {
                    column: col,
                    message: format!("this product makes the degree exceed {MAX_DEGREE}"),
                });
            }
            acc = acc.mul(&rhs);
        }
        Ok(acc)
    }

    // unary = ('-' | '+') unary | power
    fn unary(&mut self) -> Result<Poly, ExprError> {
        match self.peek().0 {
            Tok::Op('-') => {
                self.bump();
                Ok(self.unary()?.scale(-1.0))
            }
            Tok::Op('+') => {
                self.bump();
                self.unary()
            }
            _ => self.power(),
        }
    }

    // power = atom ('^' integer)?
    fn power(&mut self) -> Result<Poly, ExprError> {
        let base = self.atom()?;
        if self.peek().0 == Tok::Op('^') {
            self.bump();
            let (t, col) = self.bump();
            match t {
                Tok::Num(v) if v >= 0.0 && v.fract() == 0.0 && v <= 64.0 => {
                    if base.degree() * v as usize > MAX_DEGREE {
                        return Err(ExprError {
                            column: col,
                            message: format!("this power makes the degree exceed {MAX_DEGREE}"),
                        });
                    }
                    Ok(base.pow(v as u32))
                }
                other => Err(ExprError {
                    column: col,
                    message: format!(
                        "expected a non-negative integer exponent (at most 64) after '^', found {}",
                        describe(&other)
                    ),
                }),
            }
        } else {
            Ok(base)
        }
    }

    // atom = number | identifier | '(' expr ')'
    fn atom(&mut self) -> Result<Poly, ExprError> {
        let (t, col) = self.bump();
        match t {
            Tok::Num(v) => Ok(Poly::constant(self.nvars, v)),
            Tok::Ident(name) => match (self.lookup)(&name) {
                Some(i) => Ok(Poly::var(self.nvars, i)),
                None => Err(ExprError {
                    column: col,
                    message: format!(
                        "unknown name '{name}'; the declared names are: {}",
                        self.known.join(", ")
                    ),
                }),
            },
            Tok::Op('(') => {
                let inner = self.expr()?;
                let (t2, col2) = self.bump();
                if t2 == Tok::Op(')') {
                    Ok(inner)
                } else {
                    Err(ExprError {
                        column: col2,
                        message: format!(
                            "expected ')' to close the '(' at column {col}, found {}",
                            describe(&t2)
                        ),
                    })
                }
            }
            other => Err(ExprError {
                column: col,
                message: format!(
                    "expected a number, a name or '(', found {}",
                    describe(&other)
                ),
            }),
        }
    }
}
