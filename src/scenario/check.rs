//! Checks of single numbers and `[min, max]` pairs of a scenario file. Each
//! pushes one problem naming the field, its value and what is expected
//! (e.g. `ego.speed = NaN: expected a finite number ≥ 0 [m/s]`) and tells
//! whether the value passed.

/// What a number must be (every kind is finite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Expect {
    Finite,
    AtLeastZero,
    Positive,
    /// In `(0, max]`.
    PositiveUpTo(f64),
}

impl Expect {
    fn holds(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Expect::Finite => true,
                Expect::AtLeastZero => v >= 0.0,
                Expect::Positive => v > 0.0,
                Expect::PositiveUpTo(max) => v > 0.0 && v <= max,
            }
    }

    fn describe(self) -> String {
        match self {
            Expect::Finite => "a finite number".into(),
            Expect::AtLeastZero => "a finite number ≥ 0".into(),
            Expect::Positive => "a finite number > 0".into(),
            Expect::PositiveUpTo(max) => format!("a number in (0, {max}]"),
        }
    }
}

/// `unit` is written after the expectation in brackets (empty: none).
fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" [{unit}]")
    }
}

/// Checks `field = v` against `expect`.
pub(crate) fn number(
    problems: &mut Vec<String>,
    field: &str,
    v: f64,
    expect: Expect,
    unit: &str,
) -> bool {
    let ok = expect.holds(v);
    if !ok {
        problems.push(format!(
            "{field} = {v}: expected {}{}",
            expect.describe(),
            unit_suffix(unit)
        ));
    }
    ok
}

/// Checks an optional `field = v`.
pub(crate) fn optional(
    problems: &mut Vec<String>,
    field: &str,
    v: Option<f64>,
    expect: Expect,
    unit: &str,
) -> bool {
    v.is_none_or(|v| number(problems, field, v, expect, unit))
}

/// Checks a point `field = [a, b]`: two finite numbers.
pub(crate) fn point(problems: &mut Vec<String>, field: &str, p: [f64; 2]) -> bool {
    let ok = p.iter().all(|v| v.is_finite());
    if !ok {
        problems.push(format!(
            "{field} = [{}, {}]: expected two finite numbers [m]",
            p[0], p[1]
        ));
    }
    ok
}

/// Checks a window `field = [min, max]`: finite with `min < max`.
pub(crate) fn window(problems: &mut Vec<String>, field: &str, w: [f64; 2], unit: &str) -> bool {
    let ok = w[0].is_finite() && w[1].is_finite() && w[0] < w[1];
    if !ok {
        problems.push(format!(
            "{field} = [{}, {}]: expected [min, max], finite with min < max{}",
            w[0],
            w[1],
            unit_suffix(unit)
        ));
    }
    ok
}

/// Whether `[lo, hi]` lies inside the window `within` (none: no bound).
pub(crate) fn inside(lo: f64, hi: f64, within: Option<[f64; 2]>) -> bool {
    within.is_none_or(|[a, b]| a <= lo && hi <= b)
}
