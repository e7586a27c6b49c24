use super::limits::{
    MAX_DEGREE, MAX_EXPR_LEN, MAX_NESTING, MAX_PLANNING_DEGREE, MAX_TERMS, MAX_TERM_PRODUCTS,
};
use super::{Poly, T};

/// A syntax error in a polynomial expression, or an expression beyond one of
/// the [limits](super::limits), at a 1-based column.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    pub column: usize,
    pub message: String,
}

impl ExprError {
    fn at(column: usize, message: impl Into<String>) -> Self {
        Self {
            column,
            message: message.into(),
        }
    }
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
/// index; an unknown one is an error whose message lists `known`. Variables
/// `0..3` are the planning variables `(x1, x2, t)` ([`MAX_PLANNING_DEGREE`]).
///
/// Every limit of [`super::limits`] is checked before the work it bounds, and
/// every number, given or computed (including the coefficients of `P²`, from
/// which `E[P²]` is taken), is finite: otherwise an [`ExprError`].
pub fn parse_expr(
    src: &str,
    nvars: usize,
    lookup: &dyn Fn(&str) -> Option<usize>,
    known: &[&str],
) -> Result<Poly, ExprError> {
    if src.len() > MAX_EXPR_LEN {
        return Err(ExprError::at(
            1,
            format!(
                "the expression is {} bytes long; at most {MAX_EXPR_LEN} are accepted",
                src.len()
            ),
        ));
    }
    let toks = tokenize(src)?;
    let mut p = Parser {
        toks,
        pos: 0,
        nvars,
        lookup,
        known,
        depth: 0,
        products: 0,
        planning_excess: None,
    };
    let out = p.expr()?;
    match p.peek() {
        (Tok::End, _) => {}
        (t, col) => {
            return Err(ExprError::at(
                col,
                format!(
                    "expected an operator (+ - * ^) or the end, found {}",
                    describe(&t)
                ),
            ))
        }
    }
    let planning = p.planning_degree(&out);
    if planning > MAX_PLANNING_DEGREE {
        return Err(ExprError::at(
            p.planning_excess.unwrap_or(1),
            format!(
                "the degree in x1, x2 and t is {planning}; the planner accepts at most {MAX_PLANNING_DEGREE}"
            ),
        ));
    }
    p.check_square(&out)?;
    Ok(out)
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
            let v: f64 = text
                .parse()
                .map_err(|_| ExprError::at(col, format!("'{text}' is not a number")))?;
            if !v.is_finite() {
                return Err(ExprError::at(
                    col,
                    format!(
                        "the number {text} is too large: numbers must be below {:e} in magnitude",
                        f64::MAX
                    ),
                ));
            }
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
    /// Parentheses open at the current position.
    depth: usize,
    /// Term-by-term multiplications performed so far ([`MAX_TERM_PRODUCTS`]).
    products: usize,
    /// The column of the first product or power whose degree in the planning
    /// variables exceeded [`MAX_PLANNING_DEGREE`]: an error if `P`'s does.
    planning_excess: Option<usize>,
}

/// C(n, k), saturating at `usize::MAX`.
fn binomial(n: usize, k: usize) -> usize {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    let mut r: u128 = 1;
    for i in 1..=k {
        // r = C(n − k + i − 1, i − 1) here, so r · (n − k + i) / i is exact.
        r = r * (n - k + i) as u128 / i as u128;
        if r > usize::MAX as u128 {
            return usize::MAX;
        }
    }
    r as usize
}

/// The number of monomials of degree at most `degree` in `vars` variables.
fn monomials(vars: usize, degree: usize) -> usize {
    binomial(degree.saturating_add(vars), vars)
}

/// How many of the variables flagged in `a` or `b` are flagged.
fn count_union(a: &[bool], b: &[bool]) -> usize {
    a.iter().zip(b).filter(|(x, y)| **x || **y).count()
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

    /// Total degree in the planning variables `(x1, x2, t)`.
    fn planning_degree(&self, p: &Poly) -> usize {
        p.degree_in_vars(0..self.nvars.min(T + 1))
    }

    /// Refuses a result of up to `terms` terms beyond [`MAX_TERMS`].
    fn check_terms(&self, terms: usize, col: usize, what: &str) -> Result<(), ExprError> {
        if terms > MAX_TERMS {
            return Err(ExprError::at(
                col,
                format!("{what} would have up to {terms} terms; at most {MAX_TERMS} are accepted"),
            ));
        }
        Ok(())
    }

    /// Counts `n` term-by-term multiplications before they are made.
    fn charge(&mut self, n: usize, col: usize, what: &str) -> Result<(), ExprError> {
        self.products = self.products.saturating_add(n);
        if self.products > MAX_TERM_PRODUCTS {
            return Err(ExprError::at(
                col,
                format!(
                    "{what} would take the expansion of the expression past \
                     {MAX_TERM_PRODUCTS} multiplications of terms"
                ),
            ));
        }
        Ok(())
    }

    fn check_finite(&self, p: Poly, col: usize, what: &str) -> Result<Poly, ExprError> {
        if p.is_finite() {
            Ok(p)
        } else {
            Err(ExprError::at(
                col,
                format!(
                    "{what} overflows: a coefficient exceeds {:e} in magnitude",
                    f64::MAX
                ),
            ))
        }
    }

    fn check_degree(&self, degree: usize, col: usize, what: &str) -> Result<(), ExprError> {
        if degree > MAX_DEGREE {
            return Err(ExprError::at(
                col,
                format!("{what} makes the degree exceed {MAX_DEGREE}"),
            ));
        }
        Ok(())
    }

    /// Checks that a product or power's result is finite, and notes where the
    /// degree in the planning variables first went past its limit.
    fn result(&mut self, p: Poly, col: usize, what: &str) -> Result<Poly, ExprError> {
        let p = self.check_finite(p, col, what)?;
        if self.planning_excess.is_none() && self.planning_degree(&p) > MAX_PLANNING_DEGREE {
            self.planning_excess = Some(col);
        }
        Ok(p)
    }

    /// `P²`, from which `E[P²]` is computed, must keep within the limits too.
    fn check_square(&mut self, p: &Poly) -> Result<(), ExprError> {
        let n = p.n_terms();
        let bound = n
            .saturating_mul(n.saturating_add(1))
            .checked_div(2)
            .unwrap_or(usize::MAX)
            .min(monomials(
                p.vars_used().iter().filter(|u| **u).count(),
                2 * p.degree(),
            ));
        let what = format!("the square of the expression's {n} terms (for E[P^2])");
        self.check_terms(bound, 1, &what)?;
        self.charge(n.saturating_mul(n), 1, &what)?;
        if !p.square_coef_bound().is_finite() {
            return Err(ExprError::at(
                1,
                format!(
                    "the coefficients are too large: {what} would exceed {:e}",
                    f64::MAX
                ),
            ));
        }
        Ok(())
    }

    // expr = term (('+' | '-') term)*
    fn expr(&mut self) -> Result<Poly, ExprError> {
        let mut acc = self.term()?;
        loop {
            let sign = match self.peek() {
                (Tok::Op('+'), _) => 1.0,
                (Tok::Op('-'), _) => -1.0,
                _ => return Ok(acc),
            };
            let (_, col) = self.bump();
            let rhs = self.term()?;
            self.check_terms(acc.n_terms() + rhs.n_terms(), col, "this sum")?;
            acc.add_scaled(&rhs, sign);
            acc = self.check_finite(acc, col, "this sum")?;
        }
    }

    // term = unary ('*' unary)*
    fn term(&mut self) -> Result<Poly, ExprError> {
        let mut acc = self.unary()?;
        while self.peek().0 == Tok::Op('*') {
            let (_, col) = self.bump();
            let rhs = self.unary()?;
            let what = "this product";
            self.check_degree(acc.degree() + rhs.degree(), col, what)?;
            let pairs = acc.n_terms().saturating_mul(rhs.n_terms());
            let vars = count_union(&acc.vars_used(), &rhs.vars_used());
            self.check_terms(
                pairs.min(monomials(vars, acc.degree() + rhs.degree())),
                col,
                what,
            )?;
            self.charge(pairs, col, what)?;
            acc = self.result(acc.mul(&rhs), col, what)?;
        }
        Ok(acc)
    }

    // unary = ('-' | '+')* power, read in a loop (no recursion per sign)
    fn unary(&mut self) -> Result<Poly, ExprError> {
        let mut negate = false;
        loop {
            match self.peek().0 {
                Tok::Op('-') => negate = !negate,
                Tok::Op('+') => {}
                _ => break,
            }
            self.bump();
        }
        let p = self.power()?;
        Ok(if negate { p.scale(-1.0) } else { p })
    }

    // power = atom ('^' integer)?
    fn power(&mut self) -> Result<Poly, ExprError> {
        let base = self.atom()?;
        if self.peek().0 != Tok::Op('^') {
            return Ok(base);
        }
        self.bump();
        let (t, col) = self.bump();
        let k = match t {
            Tok::Num(v) if v >= 0.0 && v.fract() == 0.0 && v <= MAX_DEGREE as f64 => v as usize,
            other => {
                return Err(ExprError::at(
                    col,
                    format!(
                        "expected a non-negative integer exponent (at most {MAX_DEGREE}) after '^', found {}",
                        describe(&other)
                    ),
                ))
            }
        };
        let what = "this power";
        self.check_degree(base.degree() * k, col, what)?;
        // a^k is a sum of products of k terms of a: at most C(n + k − 1, k).
        let n = base.n_terms();
        let vars = base.vars_used().iter().filter(|u| **u).count();
        self.check_terms(
            binomial((n + k).saturating_sub(1), k).min(monomials(vars, base.degree() * k)),
            col,
            what,
        )?;
        // By squaring; every intermediate power is no larger than the estimate.
        let mut out = Poly::constant(self.nvars, 1.0);
        let mut square = base;
        let mut k = k;
        while k > 0 {
            if k & 1 == 1 {
                self.charge(out.n_terms() * square.n_terms(), col, what)?;
                out = out.mul(&square);
            }
            k >>= 1;
            if k > 0 {
                self.charge(square.n_terms() * square.n_terms(), col, what)?;
                square = square.mul(&square);
            }
        }
        self.result(out, col, what)
    }

    // atom = number | identifier | '(' expr ')'
    fn atom(&mut self) -> Result<Poly, ExprError> {
        let (t, col) = self.bump();
        match t {
            Tok::Num(v) => Ok(Poly::constant(self.nvars, v)),
            Tok::Ident(name) => match (self.lookup)(&name) {
                Some(i) => Ok(Poly::var(self.nvars, i)),
                None => Err(ExprError::at(
                    col,
                    format!(
                        "unknown name '{name}'; the declared names are: {}",
                        self.known.join(", ")
                    ),
                )),
            },
            Tok::Op('(') => {
                if self.depth == MAX_NESTING {
                    return Err(ExprError::at(
                        col,
                        format!("parentheses nested deeper than {MAX_NESTING} levels"),
                    ));
                }
                self.depth += 1;
                let inner = self.expr()?;
                self.depth -= 1;
                let (t2, col2) = self.bump();
                if t2 == Tok::Op(')') {
                    Ok(inner)
                } else {
                    Err(ExprError::at(
                        col2,
                        format!(
                            "expected ')' to close the '(' at column {col}, found {}",
                            describe(&t2)
                        ),
                    ))
                }
            }
            other => Err(ExprError::at(
                col,
                format!(
                    "expected a number, a name or '(', found {}",
                    describe(&other)
                ),
            )),
        }
    }
}
