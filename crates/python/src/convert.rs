//! Python values to TOML (options, files given as dicts) and JSON documents to
//! Python values.
//!
//! The array rule (documented in python/README.md): a JSON array whose items
//! are all numbers becomes a 1-D numpy `float64` array, an array of equally
//! long, non-empty arrays of numbers a 2-D one; every other array (objects,
//! strings, mixed items, nulls, empty) stays a list. Numbers outside arrays
//! are `int` where the document has an integer and `float` otherwise, so a
//! document read back with `json.loads` compares equal item by item.

use numpy::{PyArray1, PyArray2};
use overturn_model::Problem;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

use crate::errors;

/// A value as Python writes it, for a message.
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "(no repr)".into())
}

/// A value that cannot be written to TOML: an `InputError` naming its key
/// (`what`), the value (its `repr`) and what it must be.
fn unwritable(obj: &Bound<'_, PyAny>, what: &str, constraint: &str) -> PyErr {
    let value = repr(obj);
    let key = if what.is_empty() { "(top level)" } else { what };
    errors::problem(obj.py(), &Problem::new(key, value, constraint))
}

const TYPES: &str = "must be a bool, int, float, str, list or dict";

/// An int of TOML's range (a 64-bit integer).
fn integer(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    obj.extract::<i64>()
        .map(toml::Value::Integer)
        .map_err(|_| unwritable(obj, what, "must be a whole number between -2**63 and 2**63 - 1"))
}

/// A Python value as TOML; `None` (Python's `None`) means "not given". A value
/// of no TOML type is an `InputError` naming its key.
pub fn py_to_toml(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Option<toml::Value>> {
    nested(obj, what, 0)
}

/// Deeper than this a value is refused: a dict or list that holds itself
/// would recurse until the stack overflows (no file nests so deep).
const MAX_DEPTH: usize = 64;

fn nested(obj: &Bound<'_, PyAny>, what: &str, depth: usize) -> PyResult<Option<toml::Value>> {
    if depth > MAX_DEPTH {
        let constraint = format!("nests deeper than {MAX_DEPTH} levels (does a dict or list hold itself?)");
        return Err(unwritable(obj, what, &constraint));
    }
    if obj.is_none() {
        return Ok(None);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Some(toml::Value::Boolean(obj.extract()?)));
    }
    if obj.is_instance_of::<PyInt>() {
        return integer(obj, what).map(Some);
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Some(toml::Value::Float(obj.extract()?)));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Some(toml::Value::String(s.to_cow()?.into_owned())));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(Some(toml::Value::Table(table_at(d, what, depth + 1)?)));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            let item = item?;
            let key = format!("{what}[{i}]");
            match nested(&item, &key, depth + 1)? {
                Some(v) => items.push(v),
                None => return Err(unwritable(&item, &key, "an item of a list cannot be None")),
            }
        }
        return Ok(Some(toml::Value::Array(items)));
    }
    // numpy arrays and scalars, os.PathLike.
    if obj.hasattr("tolist")? && obj.hasattr("ndim")? {
        return nested(&obj.call_method0("tolist")?, what, depth + 1);
    }
    if obj.hasattr("__fspath__")? {
        return nested(&obj.call_method0("__fspath__")?, what, depth + 1);
    }
    if obj.hasattr("__index__")? {
        return integer(obj, what).map(Some);
    }
    if obj.hasattr("__float__")? {
        return match obj.extract::<f64>() {
            Ok(f) => Ok(Some(toml::Value::Float(f))),
            Err(_) => Err(unwritable(obj, what, TYPES)),
        };
    }
    Err(unwritable(obj, what, TYPES))
}

/// A dict with string keys as a TOML table (items that are `None` left out).
pub fn dict_to_table(d: &Bound<'_, PyDict>, what: &str) -> PyResult<toml::Table> {
    table_at(d, what, 0)
}

fn table_at(d: &Bound<'_, PyDict>, what: &str, depth: usize) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let Ok(key) = k.extract::<String>() else {
            let key = if what.is_empty() {
                "(key)".to_string()
            } else {
                format!("{what}.(key)")
            };
            return Err(unwritable(&k, &key, "every key of a dict must be a str"));
        };
        let path = if what.is_empty() {
            key.clone()
        } else {
            format!("{what}.{key}")
        };
        if let Some(v) = nested(&v, &path, depth)? {
            t.insert(key, v);
        }
    }
    Ok(t)
}

/// A TOML value as plain Python (dicts, lists, str, int, float, bool; dates as str).
pub fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(toml_to_py(py, x)?)?;
            }
            l.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, toml_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn number_to_py<'py>(py: Python<'py>, n: &serde_json::Number) -> PyResult<Bound<'py, PyAny>> {
    Ok(if let Some(i) = n.as_i64() {
        i.into_pyobject(py)?.into_any()
    } else if let Some(u) = n.as_u64() {
        u.into_pyobject(py)?.into_any()
    } else {
        PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any()
    })
}

fn numbers(a: &[Value]) -> Option<Vec<f64>> {
    if a.is_empty() {
        return None;
    }
    a.iter().map(|x| x.as_number().and_then(|n| n.as_f64())).collect()
}

/// A JSON value as Python: with `arrays`, numeric arrays as numpy arrays (the
/// rule in the module's documentation); without, plain lists (what `json.load` gives).
pub fn json_to_py<'py>(py: Python<'py>, v: &Value, arrays: bool) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => number_to_py(py, n)?,
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            if arrays {
                if let Some(x) = numbers(a) {
                    return Ok(PyArray1::from_vec(py, x).into_any());
                }
                let rows: Option<Vec<Vec<f64>>> = a.iter().map(|r| r.as_array().and_then(|r| numbers(r))).collect();
                if let Some(rows) = rows {
                    if !rows.is_empty() && rows.iter().all(|r| r.len() == rows[0].len()) {
                        if let Ok(m) = PyArray2::from_vec2(py, &rows) {
                            return Ok(m.into_any());
                        }
                    }
                }
            }
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x, arrays)?)?;
            }
            l.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x, arrays)?)?;
            }
            d.into_any()
        }
    })
}
