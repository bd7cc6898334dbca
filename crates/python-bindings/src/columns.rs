//! A CSV file diffbot writes, handed to Python column by column: a column whose every
//! cell is a number (or empty, which becomes NaN) as packed little-endian float64 bytes,
//! which numpy takes without a loop over the samples (`numpy.frombuffer`); any other as
//! a list of strings. Reading the very text the command line writes is what makes the
//! arrays the file's samples, digit for digit.

use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyList};

/// One column: its name, `"f8"` or `"str"`, and its data.
type Column<'py> = (String, &'static str, Bound<'py, PyAny>);

/// The columns of CSV `text` (a header line, then rows), in order.
pub fn columns<'py>(py: Python<'py>, text: &str) -> PyResult<Vec<Column<'py>>> {
    let (names, cells) = py.detach(|| split(text)).map_err(crate::errors::input)?;
    let mut out = Vec::with_capacity(names.len());
    for (name, column) in names.into_iter().zip(cells) {
        let numbers: Option<Vec<f64>> = column
            .iter()
            .map(|c| {
                if c.is_empty() {
                    Some(f64::NAN)
                } else {
                    c.parse::<f64>().ok()
                }
            })
            .collect();
        match numbers {
            Some(v) => {
                let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
                out.push((name, "f8", PyByteArray::new(py, &bytes).into_any()));
            }
            None => out.push((name, "str", PyList::new(py, column)?.into_any())),
        }
    }
    Ok(out)
}

/// The header and the cells column by column.
fn split(text: &str) -> Result<(Vec<String>, Vec<Vec<String>>), csv::Error> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let names: Vec<String> = reader.headers()?.iter().map(str::to_string).collect();
    let mut cells = vec![Vec::new(); names.len()];
    for record in reader.records() {
        for (column, cell) in cells.iter_mut().zip(record?.iter()) {
            column.push(cell.to_string());
        }
    }
    Ok((names, cells))
}

/// `csv_columns(text)`: the columns of a CSV text diffbot wrote (a path file, a track
/// log, a tree, `bench-runs.csv`, `episodes.csv`).
#[pyfunction]
pub fn csv_columns<'py>(py: Python<'py>, text: &str) -> PyResult<Vec<Column<'py>>> {
    columns(py, text)
}
