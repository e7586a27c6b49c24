//! Property-based tests of the two entry points that read user text: the
//! expression parser and the scenario loader. On any input each returns a
//! value or an error — never a panic, a stack overflow or unbounded work —
//! and what it accepts keeps within the limits of `deltalane::poly::limits`.
//!
//! The cases are generated from a fixed seed per test (proptest's default
//! deterministic runner would differ between runs; a failure prints the
//! input that caused it, shrunk).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use deltalane::poly::limits::{MAX_DEGREE, MAX_EXPR_LEN, MAX_PLANNING_DEGREE, MAX_TERMS};
use deltalane::poly::{parse_expr, ExprError, Poly};
use deltalane::scenario::{Scenario, ScenarioError};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::select;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

/// x1, x2, t and two parameters.
const NAMES: [&str; 5] = ["x1", "x2", "t", "eta1", "eta2"];

/// Longest time one parse or one load may take. The slowest legitimate
/// inputs (expansions near `MAX_TERM_PRODUCTS`) take a fraction of this.
const BOUND: Duration = Duration::from_secs(3);

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(20_261_215),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Runs `f`, failing if it takes longer than [`BOUND`].
fn timed<R>(what: &str, f: impl FnOnce() -> R) -> R {
    let start = Instant::now();
    let r = f();
    let took = start.elapsed();
    assert!(took < BOUND, "{what} took {took:?}");
    r
}

/// Parses `src` and checks what the parser promises of its answer.
fn check_parse(src: &str) {
    let result = timed("parsing", || {
        parse_expr(
            src,
            NAMES.len(),
            &|s| NAMES.iter().position(|n| *n == s),
            &NAMES,
        )
    });
    match result {
        Ok(p) => check_accepted(src, &p),
        Err(ExprError { column, message }) => {
            let columns = src.chars().count() + 1;
            assert!(
                (1..=columns).contains(&column),
                "column {column} outside 1..={columns} for {src:?}: {message}"
            );
            assert!(!message.is_empty());
        }
    }
}

/// An accepted expression is within every limit, with finite coefficients.
fn check_accepted(src: &str, p: &Poly) {
    assert!(src.len() <= MAX_EXPR_LEN);
    assert!(p.is_finite(), "{src:?} gave a non-finite coefficient");
    assert!(p.degree() <= MAX_DEGREE, "{src:?}");
    assert!(p.degree_in_vars(0..3) <= MAX_PLANNING_DEGREE, "{src:?}");
    assert!(p.n_terms() <= MAX_TERMS, "{src:?}");
    // E[P²] is taken from P², which must be finite and within the limit too.
    let square = p.mul(p);
    assert!(square.is_finite(), "{src:?}: P² overflows");
    assert!(square.n_terms() <= MAX_TERMS, "{src:?}: P² too large");
}

/// Pieces of expressions: the grammar's tokens, near-misses and extremes.
const FRAGMENTS: &[&str] = &[
    "x1",
    "x2",
    "t",
    "eta1",
    "eta2",
    "eta3",
    "y",
    "_",
    "η",
    "0",
    "1",
    "2",
    "9",
    "0.5",
    ".",
    "..",
    "1e",
    "e",
    "E",
    "1e-3",
    "2.5E+2",
    "1e308",
    "1e400",
    "1e-400",
    "1.7976931348623157e308",
    "+",
    "-",
    "*",
    "^",
    "^2",
    "^8",
    "^24",
    "^64",
    "^65",
    "^-1",
    "^0.5",
    "(",
    ")",
    " ",
    "  ",
    "\t",
    "(x1+x2+t+eta1+eta2)",
    "--",
    "**",
    "^^",
    "/",
    ",",
    "#",
];

/// Expressions over the grammar's alphabet.
fn grammar_text() -> impl Strategy<Value = String> {
    prop_oneof![
        vec(select(FRAGMENTS), 0..60).prop_map(|v| v.concat()),
        "[0-9.eE+*^() x12taη-]{0,120}",
    ]
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn the_parser_answers_any_bytes(bytes in vec(any::<u8>(), 0..300)) {
        check_parse(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn the_parser_answers_any_text_over_its_alphabet(src in grammar_text()) {
        check_parse(&src);
    }
}

proptest! {
    #![proptest_config(config(300))]

    /// Deep nesting and long runs of signs, on both sides of `MAX_EXPR_LEN`.
    #[test]
    fn the_parser_answers_deep_nesting_and_long_sign_runs(
        open in 0usize..12_000,
        close in 0usize..12_000,
        signs in 0usize..25_000,
        sign in select(&["-", "+", "-+", "- "][..]),
        inner in grammar_text(),
    ) {
        let depth = format!("{}{inner}{}", "(".repeat(open), ")".repeat(close));
        check_parse(&depth);
        check_parse(&format!("{}{inner}", sign.repeat(signs / sign.len())));
        check_parse(&format!("{}x1{}", "(-".repeat(open / 2), ")".repeat(open / 2)));
    }
}

/// The shipped scenarios, `(path, text)`.
fn shipped() -> &'static [(PathBuf, String)] {
    static FILES: OnceLock<Vec<(PathBuf, String)>> = OnceLock::new();
    FILES.get_or_init(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let mut files: Vec<(PathBuf, String)> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .map(|p| {
                let text = std::fs::read_to_string(&p).unwrap();
                (p, text)
            })
            .collect();
        files.sort();
        assert!(files.len() >= 5, "the shipped scenarios are in {dir:?}");
        files
    })
}

fn load(text: &str, path: &Path) {
    // Ok or a ScenarioError: both are answers; only the time is checked here.
    let _ = timed("loading", || Scenario::from_toml_str(text, path));
}

/// Values a number in a scenario may be replaced by.
const NUMBERS: &[&str] = &[
    "0",
    "-0.0",
    "-1",
    "1e400",
    "-1e400",
    "1e308",
    "1e-320",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775808",
    "18446744073709551616",
    "4294967296",
    "65",
    "1_000_000",
    "0x10",
    "1.5e",
    "\"2\"",
];

/// One edit of a scenario file's bytes; positions are taken modulo the length.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the `n`-th number by a value from [`NUMBERS`] or a random one.
    Number(usize, String),
    DeleteLine(usize),
    DuplicateLine(usize),
    InsertBytes(usize, Vec<u8>),
    /// Replace the `n`-th number by an array nested `depth` deep.
    Nest(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let number = prop_oneof![
        select(NUMBERS).prop_map(str::to_string),
        any::<f64>().prop_map(|x| format!("{x:?}")),
        any::<i64>().prop_map(|x| x.to_string()),
    ];
    prop_oneof![
        (any::<usize>(), number).prop_map(|(n, v)| Mutation::Number(n, v)),
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), vec(any::<u8>(), 1..40)).prop_map(|(i, b)| Mutation::InsertBytes(i, b)),
        (any::<usize>(), 1usize..200).prop_map(|(n, d)| Mutation::Nest(n, d)),
    ]
}

/// Byte ranges of the numbers in `text` (runs of digits and `.eE+-_`
/// starting with a digit, or a sign before one).
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = text[i].is_ascii_digit()
            || (text[i] == b'-' && text.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_');
        if starts && !after_word {
            let start = i;
            i += 1;
            while i < text.len() && (text[i].is_ascii_digit() || b".eE+-_".contains(&text[i])) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

fn lines(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, &b) in text.iter().enumerate() {
        if b == b'\n' {
            out.push((start, i + 1));
            start = i + 1;
        }
    }
    if start < text.len() {
        out.push((start, text.len()));
    }
    out
}

fn splice(text: &mut Vec<u8>, (a, b): (usize, usize), with: &[u8]) {
    text.splice(a..b, with.iter().copied());
}

fn apply(text: &mut Vec<u8>, m: &Mutation) {
    let pick = |ranges: Vec<(usize, usize)>, n: usize| {
        (!ranges.is_empty()).then(|| ranges[n % ranges.len()])
    };
    match m {
        Mutation::Number(n, v) => {
            if let Some(r) = pick(numbers(text), *n) {
                splice(text, r, v.as_bytes());
            }
        }
        Mutation::DeleteLine(n) => {
            if let Some(r) = pick(lines(text), *n) {
                splice(text, r, b"");
            }
        }
        Mutation::DuplicateLine(n) => {
            if let Some((a, b)) = pick(lines(text), *n) {
                let line = text[a..b].to_vec();
                splice(text, (b, b), &line);
            }
        }
        Mutation::InsertBytes(i, bytes) => {
            let i = i % (text.len() + 1);
            splice(text, (i, i), bytes);
        }
        Mutation::Nest(n, depth) => {
            if let Some(r) = pick(numbers(text), *n) {
                let nested = format!("{}1{}", "[".repeat(*depth), "]".repeat(*depth));
                splice(text, r, nested.as_bytes());
            }
        }
    }
}

#[test]
fn the_shipped_scenarios_load() {
    for (path, text) in shipped() {
        Scenario::from_toml_str(text, path).unwrap_or_else(|e| panic!("{e}"));
    }
}

proptest! {
    #![proptest_config(config(1500))]

    #[test]
    fn the_loader_answers_mutated_shipped_scenarios(
        file in any::<usize>(),
        mutations in vec(mutation(), 1..5),
    ) {
        let (path, text) = &shipped()[file % shipped().len()];
        let mut bytes = text.as_bytes().to_vec();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        load(&String::from_utf8_lossy(&bytes), path);
    }
}

proptest! {
    #![proptest_config(config(500))]

    #[test]
    fn the_loader_answers_any_bytes(bytes in vec(any::<u8>(), 0..2000)) {
        load(&String::from_utf8_lossy(&bytes), Path::new("random.toml"));
    }

    /// Random bytes after a valid prefix reach deeper into the schema.
    #[test]
    fn the_loader_answers_a_valid_file_with_a_random_tail(
        file in any::<usize>(),
        cut in any::<usize>(),
        tail in "[\\[\\]{}=,.\"a-z0-9 \n-]{0,200}",
    ) {
        let (path, text) = &shipped()[file % shipped().len()];
        let cut = cut % (text.len() + 1);
        let head = String::from_utf8_lossy(&text.as_bytes()[..cut]);
        load(&format!("{head}{tail}"), path);
    }
}

#[test]
fn an_expression_nested_beyond_any_limit_in_a_scenario_is_an_error() {
    // A scenario whose obstacle nests 4,000 parentheses inside the length limit.
    let (path, text) = &shipped()[0];
    let start = text
        .find("expr = \"")
        .expect("the first scenario has an expression")
        + 8;
    let nested = format!("{}x1{}", "(".repeat(4_000), ")".repeat(4_000));
    let text = format!("{}{nested} - {}", &text[..start], &text[start..]);
    let e = Scenario::from_toml_str(&text, path).unwrap_err();
    assert!(
        e.to_string().contains("parentheses nested deeper than"),
        "{e:.400}"
    );
}

#[test]
fn toml_nested_a_hundred_thousand_deep_is_a_syntax_error_not_a_stack_overflow() {
    // The toml crate limits its recursion; the loader reports where it stopped.
    let n = 100_000;
    for text in [
        format!("x = {}1{}\n", "[".repeat(n), "]".repeat(n)),
        format!("x = {}\n", "[".repeat(n)),
        format!("x = {}1{}\n", "{a=".repeat(n), "}".repeat(n)),
        format!("[{}]\nx = 1\n", vec!["a"; n].join(".")),
    ] {
        let e = timed("loading", || {
            Scenario::from_toml_str(&text, Path::new("nested.toml")).unwrap_err()
        });
        assert!(
            matches!(e, ScenarioError::Syntax { .. }) && e.to_string().contains("line 1"),
            "{e:.200}"
        );
    }
}
