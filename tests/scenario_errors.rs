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
        &["vehicle[0] 'leader'.width = -2", "positive"],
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
