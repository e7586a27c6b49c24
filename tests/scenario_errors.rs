//! Bad scenario files give clear errors naming the file, the field and what
//! is expected — never a panic. One test per kind of mistake.

use std::path::Path;

use deltalane::scenario::{Scenario, ScenarioError};

/// A valid point-goal scenario; tests edit one thing at a time.
const GOOD: &str = r#"
name = "good"
[horizon]
t0 = 0.0
tf = 1.0
[ego]
start = [1.0, -1.0]
goal = [-1.0, 1.0]
[planner]
delta = 0.1
segments = 2
[parameters]
eta1 = { dist = "uniform", low = 0.3, high = 0.4 }
eta2 = { dist = "normal", mean = 0.0, std = 0.1 }
[[obstacle]]
name = "disk"
expr = "eta1^2 + eta2^2 - x1^2 - x2^2"
"#;

/// A valid highway scenario.
const HIGHWAY: &str = r#"
name = "hw"
[horizon]
t0 = 0.0
tf = 4.0
[road]
lanes = 2
[ego]
start = [0.0, 0.0]
length = 5.0
width = 2.0
goal_lane = 1
goal_x1 = [60.0, 120.0]
[planner]
delta = 0.05
segments = 4
[[vehicle]]
name = "leader"
lane = 0
x1 = 30.0
speed = 18.0
offset = { dist = "uniform", low = -3.0, high = 3.0 }
length = { dist = "normal", mean = 5.0, std = 0.25 }
width = 2.0
"#;

/// HIGHWAY with the vehicle's (last) width replaced.
fn vehicle_width(text: &str, value: &str) -> String {
    let i = text.rfind("width = 2.0").unwrap();
    format!(
        "{}width = {value}{}",
        &text[..i],
        &text[i + "width = 2.0".len()..]
    )
}

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml_str(text, Path::new("scenarios/bad.toml"))
}

/// The error message, which must name the file and contain every `needle`.
fn err(text: &str, needles: &[&str]) -> String {
    let e = load(text).expect_err("the scenario should be rejected");
    let msg = e.to_string();
    assert!(
        msg.starts_with("scenarios/bad.toml"),
        "file not named: {msg}"
    );
    for n in needles {
        assert!(msg.contains(n), "expected {n:?} in:\n{msg}");
    }
    msg
}

#[test]
fn the_good_fixtures_load() {
    load(GOOD).unwrap();
    let hw = load(HIGHWAY).unwrap();
    assert_eq!(
        hw.params.len(),
        2,
        "leader_offset and leader_length become parameters"
    );
    assert_eq!(hw.params[0].name, "leader_offset");
}

#[test]
fn unknown_key_is_named() {
    err(
        &GOOD.replace("segments = 2", "segments = 2\nsegmnets = 3"),
        &["segmnets", "line"],
    );
}

/// `allocation` and a vehicle's `shape` are enums of the schema: a value
/// outside them is refused while parsing, with its line, the key and the
/// accepted values.
#[test]
fn unknown_allocation_lists_the_accepted_ones() {
    let msg = err(
        &GOOD.replace("segments = 2", "segments = 2\nallocation = \"shared\""),
        &[
            "line 12",
            "allocation = \"shared\"",
            "`per_obstacle`",
            "`total`",
        ],
    );
    assert!(msg.contains("unknown variant `shared`"), "{msg}");
}

#[test]
fn unknown_vehicle_shape_lists_the_accepted_ones() {
    err(
        &format!("{HIGHWAY}shape = \"square\"\n"),
        &[
            "line 25",
            "shape = \"square\"",
            "unknown variant `square`",
            "`ellipse`",
            "`circle`",
            "`box`",
        ],
    );
}

#[test]
fn missing_field_is_named() {
    err(&GOOD.replace("tf = 1.0\n", ""), &["tf"]);
}

#[test]
fn non_positive_std_is_rejected() {
    err(
        &GOOD.replace("std = 0.1", "std = 0.0"),
        &["parameters.eta2", "std > 0"],
    );
}

#[test]
fn uniform_low_must_be_below_high() {
    err(
        &GOOD.replace("low = 0.3, high = 0.4", "low = 0.4, high = 0.3"),
        &["parameters.eta1", "low < high"],
    );
}

#[test]
fn delta_outside_unit_interval_is_rejected() {
    err(
        &GOOD.replace("delta = 0.1", "delta = 1.5"),
        &["planner.delta = 1.5", "(0, 1)"],
    );
    err(
        &GOOD.replace("delta = 0.1", "delta = 0.0"),
        &["planner.delta = 0"],
    );
}

#[test]
fn zero_segments_is_rejected() {
    err(
        &GOOD.replace("segments = 2", "segments = 0"),
        &["planner.segments = 0", "1 to 64"],
    );
}

#[test]
fn horizon_must_increase() {
    err(
        &GOOD.replace("tf = 1.0", "tf = 0.0"),
        &["horizon", "t0 < tf"],
    );
}

#[test]
fn vehicle_lane_must_exist() {
    err(
        &HIGHWAY.replace("lane = 0", "lane = 2"),
        &["vehicle[0] 'leader'.lane = 2", "lanes 0 to 1"],
    );
}

#[test]
fn bad_expression_names_obstacle_and_column() {
    let msg = err(
        &GOOD.replace("- x1^2", "- * x1^2"),
        &["obstacle[0] 'disk'.expr", "column 19"],
    );
    assert!(msg.contains('^'), "a caret under the column: {msg}");
}

#[test]
fn unknown_identifier_lists_declared_names() {
    err(
        &GOOD.replace("- x2^2", "- y^2"),
        &["unknown name 'y'", "x1, x2, t, eta1, eta2"],
    );
}

#[test]
fn unbalanced_parenthesis_is_reported() {
    err(
        &GOOD.replace("eta1^2 + eta2^2", "(eta1^2 + eta2^2"),
        &["expected ')'"],
    );
}

#[test]
fn non_integer_power_is_reported() {
    err(
        &GOOD.replace("x1^2", "x1^0.5"),
        &["non-negative integer exponent"],
    );
}

#[test]
fn bad_distribution_table_is_explained() {
    err(
        &GOOD.replace("dist = \"normal\"", "dist = \"cauchy\""),
        &["cauchy"],
    );
    err(
        &vehicle_width(HIGHWAY, "\"wide\""),
        &["expected a number or a distribution table"],
    );
}

#[test]
fn goal_is_required_and_unambiguous() {
    err(
        &GOOD.replace("goal = [-1.0, 1.0]\n", ""),
        &["missing the goal"],
    );
    err(
        &HIGHWAY.replace(
            "goal_x1 = [60.0, 120.0]",
            "goal_x1 = [60.0, 120.0]\ngoal = [1.0, 1.0]",
        ),
        &["not both"],
    );
    err(
        &HIGHWAY.replace("goal_lane = 1", "goal_lane = 5"),
        &["ego.goal_lane = 5"],
    );
}

#[test]
fn vehicles_need_a_road() {
    err(
        &HIGHWAY.replace("[road]\nlanes = 2\n", ""),
        &["need a [road]"],
    );
}

#[test]
fn duplicate_names_are_rejected() {
    let two = format!("{GOOD}\n[[obstacle]]\nname = \"disk\"\nexpr = \"1 - x1^2\"\n");
    err(&two, &["name 'disk' is used by two"]);
}

#[test]
fn reserved_parameter_names_are_rejected() {
    err(
        &GOOD.replace("eta1 = {", "t = {").replace("eta1^2", "t^2"),
        &["parameters.t"],
    );
}

#[test]
fn negative_vehicle_size_is_rejected() {
    err(
        &vehicle_width(HIGHWAY, "-2.0"),
        &[
            "vehicle[0] 'leader'.width = -2",
            "expected a finite number > 0 [m]",
        ],
    );
}

#[test]
fn all_problems_are_reported_at_once() {
    let bad = GOOD
        .replace("delta = 0.1", "delta = 2.0")
        .replace("segments = 2", "segments = 0")
        .replace("std = 0.1", "std = -1.0");
    let e = load(&bad).unwrap_err();
    assert_eq!(e.problems().len(), 3, "{e}");
    assert!(e.to_string().contains("3 problems"));
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let e = Scenario::load("scenarios/does_not_exist.toml").unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
    assert!(e.to_string().contains("does_not_exist.toml"));
}

#[test]
fn degree_overflow_is_an_error_not_a_wrap() {
    err(&GOOD.replace("x1^2", "(x1^64)^4"), &["degree exceed 64"]);
    err(
        &GOOD.replace("x1^2", "x1^40 * x1^40"),
        &["degree exceed 64"],
    );
}

// Numbers that TOML can write but no scenario can use: `nan`, `inf`, `-inf`,
// wrong signs. Each of these used to load (and `deltalane run` then failed
// inside highway-env with a TypeError, or planned from a NaN start).

/// HIGHWAY with one `key = value` line (the first with that key) replaced.
fn set(text: &str, key: &str, value: &str) -> String {
    let i = text
        .find(&format!("\n{key} = "))
        .unwrap_or_else(|| panic!("no {key} in the fixture"))
        + 1;
    let end = i + text[i..].find('\n').unwrap();
    format!("{}{key} = {value}{}", &text[..i], &text[end..])
}

/// HIGHWAY with limits and an ego speed, as `scenarios/highway_lane_change.toml` has.
fn highway_with_limits() -> String {
    HIGHWAY.replace("length = 5.0\n", "length = 5.0\nspeed = 25.0\n")
        + "[limits]\nx1_speed_min = 15.0\nx1_speed_max = 32.0\nx2 = [-1.0, 5.0]\n"
}

#[test]
fn the_highway_fixture_with_limits_loads() {
    let sc = load(&highway_with_limits()).unwrap();
    assert_eq!(sc.ego.speed, Some(25.0));
    assert_eq!(sc.limits.x2, Some([-1.0, 5.0]));
}

#[test]
fn ego_speed_must_be_finite_and_not_negative() {
    let hw = highway_with_limits();
    err(
        &set(&hw, "speed", "nan"),
        &["ego.speed = NaN: expected a finite number ≥ 0 [m/s]"],
    );
    err(&set(&hw, "speed", "inf"), &["ego.speed = inf: expected"]);
    err(&set(&hw, "speed", "-25"), &["ego.speed = -25: expected"]);
}

#[test]
fn ego_size_must_be_finite() {
    err(
        &set(HIGHWAY, "length", "nan"),
        &["ego.length = NaN: expected a finite number ≥ 0 [m]"],
    );
    err(&set(HIGHWAY, "width", "-inf"), &["ego.width = -inf"]);
}

#[test]
fn road_sizes_must_be_finite_and_positive() {
    let with = |line: &str| HIGHWAY.replace("lanes = 2\n", &format!("lanes = 2\n{line}\n"));
    err(
        &with("lane_width = inf"),
        &["road.lane_width = inf: expected a number in (0, 100] [m]"],
    );
    err(&with("lane_width = 101.0"), &["road.lane_width = 101"]);
    err(
        &with("length = inf"),
        &["road.length = inf: expected a finite number > 0 [m]"],
    );
    err(&with("length = -1.0"), &["road.length = -1"]);
}

/// `road.lanes = 1000000000000000000` used to load and `deltalane run` then
/// hung drawing the lanes. The float `1e18` is refused by the schema (an
/// integer field).
#[test]
fn lanes_are_capped() {
    err(
        &HIGHWAY.replace("lanes = 2", "lanes = 1000000000000000000"),
        &["road.lanes = 1000000000000000000: expected 1 to 16 lanes"],
    );
    err(
        &HIGHWAY.replace("lanes = 2", "lanes = 1e18"),
        &["line 7", "expected i64"],
    );
    err(
        &HIGHWAY.replace("lanes = 2", "lanes = 0"),
        &["road.lanes = 0"],
    );
    let sixteen = HIGHWAY.replace("lanes = 2", "lanes = 16");
    assert_eq!(load(&sixteen).unwrap().road.unwrap().lanes, 16);
}

#[test]
fn goals_must_be_finite() {
    err(
        &set(HIGHWAY, "goal_x1", "[-inf, inf]"),
        &["ego.goal_x1 = [-inf, inf]: expected [min, max], finite with min < max [m]"],
    );
    err(
        &set(GOOD, "goal", "[nan, 1]"),
        &["ego.goal = [NaN, 1]: expected two finite numbers [m]"],
    );
}

#[test]
fn limits_must_be_finite_with_a_sign() {
    let hw = highway_with_limits();
    err(
        &set(&hw, "x1_speed_min", "nan"),
        &["limits.x1_speed_min = NaN: expected a finite number ≥ 0 [m/s]"],
    );
    err(
        &set(&hw, "x1_speed_min", "-1.0"),
        &["limits.x1_speed_min = -1"],
    );
    err(
        &set(&hw, "x1_speed_max", "inf"),
        &["limits.x1_speed_max = inf: expected a finite number > 0 [m/s]"],
    );
    err(
        &set(&hw, "x2", "[-1.0, nan]"),
        &["limits.x2 = [-1, NaN]: expected [min, max]"],
    );
}

#[test]
fn heading_max_stays_below_a_right_angle() {
    // A point robot has no atan(width/length) bound; π/2 itself is refused.
    let point = GOOD.replace(
        "goal = [-1.0, 1.0]",
        "goal = [-1.0, 1.0]\nheading_max = 1.5707963267948966",
    );
    err(
        &point,
        &["ego.heading_max = 1.5707963267948966", "below π/2"],
    );
    err(
        &set(HIGHWAY, "goal_lane", "1\nheading_max = nan"),
        &["ego.heading_max = NaN"],
    );
}

#[test]
fn distribution_parameters_must_be_valid() {
    let with = |d: &str| GOOD.replace(r#"{ dist = "normal", mean = 0.0, std = 0.1 }"#, d);
    err(
        &with(r#"{ dist = "normal", mean = nan, std = 0.1 }"#),
        &["parameters.eta2: mean = NaN"],
    );
    err(
        &with(r#"{ dist = "normal", mean = 0.0, std = inf }"#),
        &["std > 0"],
    );
    err(
        &with(r#"{ dist = "beta", a = 0.0, b = 1.0 }"#),
        &["beta needs a > 0"],
    );
    err(
        &with(r#"{ dist = "gamma", shape = 1.0, scale = nan }"#),
        &["gamma needs"],
    );
    err(
        &with(r#"{ dist = "constant", value = -inf }"#),
        &["value = -inf"],
    );
    err(
        &with(r#"{ dist = "uniform", low = -1e308, high = 1e308 }"#),
        &["parameters.eta2: uniform needs a finite width"],
    );
}

/// `mean = 1e300, std = 1e300` used to load; its moments are infinite and
/// so were the contours.
#[test]
fn overflowing_moments_are_rejected_naming_obstacle_and_parameter() {
    let with = |d: &str| GOOD.replace(r#"{ dist = "normal", mean = 0.0, std = 0.1 }"#, d);
    err(
        &with(r#"{ dist = "normal", mean = 1e300, std = 1e300 }"#),
        &["parameters.eta2", "finite variance"],
    );
    // A valid distribution whose fourth moment (eta2^4 in E[P²]) overflows.
    err(
        &with(r#"{ dist = "normal", mean = 1e100, std = 1.0 }"#),
        &[
            "obstacle[0] 'disk'",
            "E[P²]",
            "parameter eta2 (normal(",
            "E[eta2^4] overflows",
        ],
    );
    // Coefficients whose square (in E[P²]) overflows: refused by the
    // expression parser's bound on P², before any moment is computed.
    err(
        &GOOD.replace("eta1^2 + eta2^2", "1e300 * eta1^2 + eta2^2"),
        &["obstacle[0] 'disk'.expr", "(for E[P^2]) would exceed"],
    );
    // E[P²] of eta2^64 needs E[eta2^128], about 10^363 for Normal(0, 100): it
    // used to come out as NaN (0 · inf in the moment recursion), was dropped
    // from `scenario check`'s output, and `plan` said the start was inside
    // the contour.
    err(
        &with(r#"{ dist = "normal", mean = 0.0, std = 100.0 }"#)
            .replace("eta1^2 + eta2^2", "eta1^2 + eta2^64"),
        &["obstacle[0] 'disk'", "E[eta2^128] overflows"],
    );
}

#[test]
fn vehicle_quantities_must_be_finite_with_sensible_signs() {
    err(
        &HIGHWAY.replace("x1 = 30.0", "x1 = nan"),
        &["vehicle[0] 'leader'.x1 = NaN: expected a finite number [m]"],
    );
    err(
        &HIGHWAY.replace("speed = 18.0", "speed = -18.0"),
        &["vehicle[0] 'leader'.speed = -18: expected a finite number ≥ 0 [m/s]"],
    );
    err(
        &HIGHWAY.replace("low = -3.0, high = 3.0", "low = -inf, high = 3.0"),
        &["vehicle[0] 'leader'.offset: low = -inf"],
    );
    // A size whose distribution reaches below 0 where it is bounded.
    err(
        &vehicle_width(HIGHWAY, r#"{ dist = "uniform", low = -1.0, high = 3.0 }"#),
        &["vehicle[0] 'leader'.width = uniform(-1, 3): expected a distribution with mean > 0 and no values below 0"],
    );
    // A normal size keeps its (negligible) chance of a negative draw.
    load(&vehicle_width(
        HIGHWAY,
        r#"{ dist = "normal", mean = 2.0, std = 0.1 }"#,
    ))
    .unwrap();
}

#[test]
fn the_start_and_goal_lie_inside_the_environment_bounds() {
    let bounded = GOOD.replace(
        "segments = 2\n",
        "segments = 2\n[limits]\nx1 = [-1.0, 1.0]\nx2 = [-1.0, 1.0]\n",
    );
    load(&bounded).unwrap();
    // A start outside limits.x1 used to give a Certified plan starting there.
    err(
        &bounded.replace("start = [1.0, -1.0]", "start = [3.0, -1.0]"),
        &["ego.start = [3, -1]: x1 = 3: outside limits.x1 = [-1, 1]"],
    );
    err(
        &bounded.replace("goal = [-1.0, 1.0]", "goal = [-1.0, 2.0]"),
        &["ego.goal = [-1, 2]: x2 = 2: outside limits.x2 = [-1, 1]"],
    );
    let hw = highway_with_limits();
    err(
        &hw.replace("x2 = [-1.0, 5.0]", "x2 = [-1.0, 3.0]"),
        &["ego.goal_lane = 1: its centre x2 = 4: outside limits.x2 = [-1, 3]"],
    );
    err(
        &format!("{hw}x1 = [-10.0, 100.0]\n"),
        &["ego.goal_x1 = [60, 120]: outside limits.x1 = [-10, 100]"],
    );
}

#[test]
fn parameters_and_obstacles_are_capped() {
    let params = |n: usize| -> String {
        let extra: String = (0..n - 2)
            .map(|i| format!("p{i:02} = {{ dist = \"uniform\", low = 0.0, high = 1.0 }}\n"))
            .collect();
        GOOD.replace("[parameters]\n", &format!("[parameters]\n{extra}"))
    };
    let at_cap = load(&params(64)).unwrap();
    assert_eq!(at_cap.params.len(), 64);
    err(
        &params(65),
        &["parameters: 65 declared, expected at most 64"],
    );

    let obstacles = |n: usize| -> String {
        (1..n).fold(GOOD.to_string(), |s, i| {
            format!("{s}[[obstacle]]\nname = \"d{i}\"\nexpr = \"eta1^2 - (x1 - {i})^2 - x2^2\"\n")
        })
    };
    assert_eq!(load(&obstacles(32)).unwrap().obstacles.len(), 32);
    err(
        &obstacles(33),
        &["33 obstacles and 0 vehicles: expected at most 32"],
    );
}

#[test]
fn a_file_over_one_mebibyte_is_refused_before_parsing() {
    let big = format!("{GOOD}#{}\n", "x".repeat(1 << 20));
    let e = load(&big).unwrap_err();
    assert!(matches!(e, ScenarioError::TooLarge { .. }), "{e}");
    assert!(e
        .to_string()
        .starts_with("scenarios/bad.toml: the file has 1048"));
    // The same through the file reader (which stops reading past the limit).
    let path = std::env::temp_dir().join(format!("deltalane-big-{}.toml", std::process::id()));
    std::fs::write(&path, &big).unwrap();
    let e = Scenario::load(&path).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert!(matches!(e, ScenarioError::TooLarge { .. }), "{e}");
}

/// 100,000 nested `[` (or inline tables, or dotted keys) could overflow the
/// parser's stack; the toml crate stops at its recursion limit instead.
#[test]
fn deep_nesting_is_a_syntax_error_not_a_stack_overflow() {
    let n = 100_000;
    for deep in [
        format!("x = {}", "[".repeat(n)),
        format!("x = {}", "{a = ".repeat(n)),
        format!("{} = 1", vec!["a"; n].join(".")),
        format!("[{}]", vec!["a"; n].join(".")),
    ] {
        let e = load(&deep).unwrap_err();
        assert!(matches!(e, ScenarioError::Syntax { .. }), "{e}");
        assert!(e.to_string().contains("recursion"), "{e}");
    }
}

#[test]
fn every_shipped_scenario_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 7, "{n} scenarios");
}

/// A special file of unknown size (`/dev/zero` reports 0 bytes) is read only
/// up to the limit.
#[cfg(unix)]
#[test]
fn an_endless_file_is_refused_at_the_limit() {
    let e = Scenario::load("/dev/zero").unwrap_err();
    assert!(
        matches!(
            e,
            ScenarioError::TooLarge {
                bytes: 1_048_577,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn an_expression_list_names_the_entry_at_fault_and_is_bounded() {
    let list = |exprs: &str| {
        GOOD.replace(
            "expr = \"eta1^2 + eta2^2 - x1^2 - x2^2\"",
            &format!("expr = {exprs}"),
        )
    };
    let ok = load(&list(
        "[\"x1 - eta1\", \"0.5 - x1\", \"x2 + 0.2\", \"0.2 - x2\"]",
    ))
    .unwrap();
    assert_eq!(ok.obstacles[0].polys.len(), 4);
    err(
        &list("[\"x1 - eta1\", \"0.5 - x1 +\"]"),
        &["obstacle[0] 'disk'.expr[1]", "0.5 - x1 +"],
    );
    err(
        &list("[]"),
        &["expr: a list of 0 expressions; expected 1 to 8"],
    );
    let nine = format!("[{}]", ["\"1 - x1\""; 9].join(", "));
    err(&list(&nine), &["a list of 9 expressions; expected 1 to 8"]);
    err(
        &list("[\"eta1 - 1\"]"),
        &["expr[0]: depends on neither x1 nor x2"],
    );
}
