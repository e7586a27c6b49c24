//! Reading binding arguments. The bindings take their arguments as Python
//! objects and read each one through a helper here, so that every bad
//! argument is a `DeltalaneError` naming the argument and what is expected:
//! a wrong value (out of range, non-finite, too large for the Rust type, a
//! wrong array shape) raises `DeltalaneError`, a wrong Python type raises
//! `ArgumentTypeError`, which is both a `DeltalaneError` and a `TypeError`.

use std::fmt::Display;
use std::ops::RangeInclusive;

use numpy::ndarray::Dimension;
use numpy::{PyReadonlyArray, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::conversion::FromPyObjectOwned;
use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;

use super::{argument_type_error, DeltalaneError};
use crate::scenario::Delta;

/// Longest rendering of a bad value in a message.
const SHOWN: usize = 60;

/// `repr(obj)`, cut to [`SHOWN`] characters.
fn shown(obj: &Bound<'_, PyAny>) -> String {
    let r = obj
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unprintable>".into());
    if r.chars().count() <= SHOWN {
        r
    } else {
        format!("{}…", r.chars().take(SHOWN).collect::<String>())
    }
}

/// The error for argument `name` = `obj` that could not be read as
/// `expected`: a `TypeError` from the conversion becomes an
/// `ArgumentTypeError`, any other (an `OverflowError`, a `ValueError`) a
/// `DeltalaneError`.
fn unreadable(name: &str, obj: &Bound<'_, PyAny>, expected: &str, e: PyErr) -> PyErr {
    let py = obj.py();
    if e.is_instance_of::<PyTypeError>(py) {
        let ty = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".into());
        let why = e.value(py).to_string();
        argument_type_error(
            py,
            format!(
                "{name} = {}: expected {expected}, not {ty} ({why})",
                shown(obj)
            ),
        )
    } else {
        DeltalaneError::new_err(format!("{name} = {}: expected {expected}", shown(obj)))
    }
}

/// A wrong value of argument `name`.
pub(crate) fn bad_value(name: &str, value: impl Display, expected: &str) -> PyErr {
    DeltalaneError::new_err(format!("{name} = {value}: expected {expected}"))
}

/// Argument `name` read as a `T` (described to the user as `expected`).
pub(crate) fn arg<'py, T: FromPyObjectOwned<'py>>(
    name: &str,
    obj: &Bound<'py, PyAny>,
    expected: &str,
) -> PyResult<T> {
    obj.extract::<T>()
        .map_err(|e| unreadable(name, obj, expected, e.into()))
}

/// An optional argument: `None` stays `None`, anything else is read by `read`.
pub(crate) fn opt<'py, T>(
    obj: Option<&Bound<'py, PyAny>>,
    read: impl FnOnce(&Bound<'py, PyAny>) -> PyResult<T>,
) -> PyResult<Option<T>> {
    obj.filter(|o| !o.is_none()).map(read).transpose()
}

/// An integer argument in `range`, as the Rust integer type `T`: never an
/// `OverflowError`, whatever the Python integer.
pub(crate) fn arg_int<T>(
    name: &str,
    obj: &Bound<'_, PyAny>,
    range: RangeInclusive<T>,
) -> PyResult<T>
where
    T: Copy + Display + TryFrom<i128> + TryInto<i128>,
{
    let (lo, hi) = (*range.start(), *range.end());
    let (lo_i, hi_i) = (
        lo.try_into().unwrap_or(i128::MIN),
        hi.try_into().unwrap_or(i128::MAX),
    );
    // An end at the type's limit goes unsaid (but "≥ 0" is said).
    let open_lo = lo_i < 0 && T::try_from(lo_i.saturating_sub(1)).is_err();
    let open_hi = T::try_from(hi_i.saturating_add(1)).is_err();
    let expected = match (open_lo, open_hi) {
        (true, true) => "an integer".to_string(),
        (true, false) => format!("an integer ≤ {hi}"),
        (false, true) => format!("an integer ≥ {lo}"),
        (false, false) => format!("an integer from {lo} to {hi}"),
    };
    let out_of_range = |v: &dyn Display| {
        DeltalaneError::new_err(format!("{name} = {v} is out of range: expected {expected}"))
    };
    let v: i128 = match obj.extract::<i128>() {
        Ok(v) => v,
        Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => {
            return Err(out_of_range(&shown(obj)))
        }
        Err(e) => return Err(unreadable(name, obj, &expected, e)),
    };
    if !(lo_i..=hi_i).contains(&v) {
        return Err(out_of_range(&v));
    }
    T::try_from(v).map_err(|_| out_of_range(&v))
}

/// A finite float argument.
pub(crate) fn arg_f64(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    arg_f64_where(name, obj, |_| true, "a finite number")
}

/// A finite float argument for which `ok` holds (`expected` says what it is).
pub(crate) fn arg_f64_where(
    name: &str,
    obj: &Bound<'_, PyAny>,
    ok: impl Fn(f64) -> bool,
    expected: &str,
) -> PyResult<f64> {
    let v: f64 = arg(name, obj, expected)?;
    if v.is_finite() && ok(v) {
        Ok(v)
    } else {
        Err(bad_value(name, format!("{v:?}"), expected))
    }
}

/// A risk bound Δ (the rule of [`Delta::new`]).
pub(crate) fn arg_delta(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    arg_f64_where(name, obj, |v| Delta::new(v).is_ok(), Delta::EXPECTED)
}

/// A confidence level strictly between 0 and 1.
pub(crate) fn arg_unit(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    arg_f64_where(
        name,
        obj,
        |v| v > 0.0 && v < 1.0,
        "a number in (0, 1), both ends excluded",
    )
}

/// Checks that every value of argument `name` is finite, naming the first
/// that is not.
pub(crate) fn finite<'a>(name: &str, values: impl IntoIterator<Item = &'a f64>) -> PyResult<()> {
    match values.into_iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((i, v)) => Err(bad_value(
            &format!("{name}[{i}]"),
            format!("{v:?}"),
            "a finite number",
        )),
        None => Ok(()),
    }
}

/// A numpy float64 array argument of `D`'s number of dimensions.
pub(crate) fn arg_array<'py, D: Dimension>(
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<PyReadonlyArray<'py, f64, D>> {
    let expected = match D::NDIM {
        Some(d) => format!("a {d}-D numpy array of float64"),
        None => "a numpy array of float64".into(),
    };
    obj.extract::<PyReadonlyArray<'py, f64, D>>()
        .map_err(|e| match obj.cast::<PyUntypedArray>() {
            Ok(a) => argument_type_error(
                obj.py(),
                format!(
                    "{name}: expected {expected}, not a {}-D array of {} with shape {}",
                    a.ndim(),
                    a.dtype(),
                    a.getattr("shape")
                        .map_or_else(|_| "?".into(), |s| shown(&s))
                ),
            ),
            Err(_) => unreadable(name, obj, &expected, e),
        })
}
