//! Reading a fit's input table from CSV text (what `jam fit FILE.csv` reads).

use thiserror::Error;

/// A malformed table; names the 1-based line.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TableError {
    /// No header line.
    #[error("the CSV text is empty")]
    Empty,
    /// The header lacks a needed column.
    #[error("the CSV header has no column `{0}`")]
    MissingColumn(String),
    /// A cell is missing or not a number.
    #[error("line {line}: {what}")]
    BadCell {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        what: String,
    },
}

/// Columns `x`, a value column and an optional `sigma`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// The `x` column.
    pub x: Vec<f64>,
    /// The value column.
    pub y: Vec<f64>,
    /// The `sigma` column, when the header has one.
    pub sigma: Option<Vec<f64>>,
}

/// Parse CSV text with a header naming `x`, `column` and optionally `sigma`
/// (any order, other columns ignored; blank lines and `#` comments skipped).
/// Values are parsed as `f64` (`NaN` is accepted and left to the caller).
///
/// ```
/// let t = jam_fit::read_table("x,g,pairs\n1,0.5,10\n2,0.25,9\n", "g")?;
/// assert_eq!(t.y, vec![0.5, 0.25]);
/// # Ok::<(), jam_fit::TableError>(())
/// ```
///
/// # Errors
/// [`TableError`] naming the line and what is wrong.
pub fn read_table(text: &str, column: &str) -> Result<Table, TableError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or(TableError::Empty)?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |n: &str| names.iter().position(|h| *h == n);
    let ix = find("x").ok_or_else(|| TableError::MissingColumn("x".into()))?;
    let iy = find(column).ok_or_else(|| TableError::MissingColumn(column.into()))?;
    let is = find("sigma");
    let mut t = Table {
        sigma: is.map(|_| Vec::new()),
        ..Table::default()
    };
    for (no, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |i: usize, what: &str| -> Result<f64, TableError> {
            let c = cells.get(i).ok_or_else(|| TableError::BadCell {
                line: no + 1,
                what: format!("missing column {what}"),
            })?;
            c.parse::<f64>().map_err(|_| TableError::BadCell {
                line: no + 1,
                what: format!(
                    "`{}` is not a number ({what})",
                    c.chars().take(40).collect::<String>()
                ),
            })
        };
        t.x.push(get(ix, "x")?);
        t.y.push(get(iy, column)?);
        if let (Some(i), Some(s)) = (is, t.sigma.as_mut()) {
            s.push(get(i, "sigma")?);
        }
    }
    Ok(t)
}
