//! Numeric CSV tables with errors that name the file, the line and the column.
//!
//! Every data file of the project (bench data, simulation input and output) is a CSV with
//! one header line of column names and then rows of numbers. [`read_csv`] reads the whole
//! file or nothing: any unreadable field, wrong field count, NaN or infinity is a
//! [`DataError`] pointing at the first bad place, so no partly read table is ever used.
//!
//! What is tolerated: a UTF-8 byte-order mark at the start of the file, CRLF and CR-only line
//! ends (old Mac files), blank
//! (or whitespace-only) lines anywhere, spaces around fields, and fields in double quotes
//! (`"frequency_Hz"`, with `""` for a quote inside; a quoted field may hold a comma). Blank
//! lines are skipped without renumbering: [`Table::header_line`] and [`Table::lines`] are
//! the real 1-based lines of the file, so every error names the line an editor shows.
//!
//! Only regular files up to [`files::MAX_CSV_BYTES`] are read (see [`files`]); an error
//! repeats at most [`files::SHOWN_CHARS`] characters of a field. [`write_csv`] writes
//! through a temporary file, so a failed write leaves the old file (or none), never half a
//! table.

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::files::{self, shown, AtomicFile};

/// A data file the tools cannot use, with the place of the fault.
#[derive(Debug, Clone, PartialEq)]
pub struct DataError {
    /// The file at fault.
    pub file: PathBuf,
    /// 1-based line number, when the fault has one.
    pub line: Option<usize>,
    /// The column (CSV column name, or JSON key path / character column), when known.
    pub column: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl DataError {
    pub fn new(
        file: &Path,
        line: Option<usize>,
        column: Option<&str>,
        message: impl Into<String>,
    ) -> Self {
        DataError {
            file: file.to_path_buf(),
            line,
            column: column.map(str::to_string),
            message: message.into(),
        }
    }
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", crate::files::shown_path(&self.file))?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if let Some(c) = &self.column {
            write!(f, ": column {c}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for DataError {}

/// A numeric table: column names and rows of finite values.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub file: PathBuf,
    pub columns: Vec<String>,
    /// The 1-based file line of the header (after any blank lines before it).
    pub header_line: usize,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<f64>>,
    /// The 1-based file line of each row (for errors found after reading).
    pub lines: Vec<usize>,
}

impl Table {
    /// Position of a column by exact name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// One column's values.
    pub fn column(&self, i: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[i]).collect()
    }

    /// An error at row `row` (0-based) and column `col` of this table.
    pub fn error_at(&self, row: usize, col: usize, message: impl Into<String>) -> DataError {
        DataError::new(
            &self.file,
            self.lines.get(row).copied(),
            self.columns.get(col).map(String::as_str),
            message,
        )
    }

    /// Checks that column `col` strictly increases; names the first row that does not.
    pub fn check_increasing(&self, col: usize) -> Result<(), DataError> {
        for k in 1..self.rows.len() {
            if self.rows[k][col] <= self.rows[k - 1][col] {
                return Err(self.error_at(
                    k,
                    col,
                    format!(
                        "values must strictly increase ({} after {})",
                        self.rows[k][col],
                        self.rows[k - 1][col]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks that column `col` is strictly monotonic, ascending or descending (the direction
    /// of the first two rows); names the first row that breaks it. Returns true if descending.
    pub fn check_monotonic(&self, col: usize) -> Result<bool, DataError> {
        if self.rows.len() < 2 {
            return Ok(false);
        }
        let descending = self.rows[1][col] < self.rows[0][col];
        for k in 1..self.rows.len() {
            let (a, b) = (self.rows[k - 1][col], self.rows[k][col]);
            if (descending && b >= a) || (!descending && b <= a) {
                let dir = if descending { "decrease" } else { "increase" };
                return Err(self.error_at(
                    k,
                    col,
                    format!("values must be strictly monotonic ({b} after {a}, where the first rows {dir})"),
                ));
            }
        }
        Ok(descending)
    }
}

/// Splits one CSV line into trimmed fields, removing the quotes of quoted fields. On a
/// malformed quote, returns the 0-based index of the field at fault and what is wrong.
fn split_fields(line: &str) -> Result<Vec<String>, (usize, String)> {
    let mut fields = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        let j = fields.len();
        while chars.peek().is_some_and(|c| c.is_whitespace()) {
            chars.next();
        }
        let mut field = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    None => return Err((j, "quote not closed on this line".into())),
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        field.push('"');
                    }
                    Some('"') => break,
                    Some(c) => field.push(c),
                }
            }
            while chars.peek().is_some_and(|c| c.is_whitespace()) {
                chars.next();
            }
            match chars.peek() {
                None | Some(',') => {}
                Some(c) => return Err((j, format!("'{c}' after the closing quote"))),
            }
            fields.push(field.trim().to_string());
        } else {
            while let Some(&c) = chars.peek() {
                if c == ',' {
                    break;
                }
                field.push(c);
                chars.next();
            }
            fields.push(field.trim().to_string());
        }
        match chars.next() {
            Some(',') => continue,
            _ => return Ok(fields),
        }
    }
}

/// Reads a numeric CSV file (header line, then rows); see the module docs.
pub fn read_csv(path: &Path) -> Result<Table, DataError> {
    let text = files::read_text(path, files::MAX_CSV_BYTES)
        .map_err(|e| DataError::new(path, None, None, e.message))?;
    parse_csv(path, &text)
}

/// The lines of `text` with their 1-based numbers; a line ends at LF, CRLF or a lone CR.
pub fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n')
        .flat_map(|piece| piece.strip_suffix('\r').unwrap_or(piece).split('\r'))
        .enumerate()
        .map(|(i, l)| (i + 1, l))
}

/// Parses CSV text as [`read_csv`] does; `path` is only used in errors.
pub fn parse_csv(path: &Path, text: &str) -> Result<Table, DataError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = numbered_lines(text);
    let (header_line, header) = loop {
        match lines.next() {
            None => {
                return Err(DataError::new(
                    path,
                    None,
                    None,
                    "empty file: no header line",
                ))
            }
            Some((_, l)) if l.trim().is_empty() => continue,
            Some(h) => break h,
        }
    };
    let columns = split_fields(header).map_err(|(j, why)| {
        DataError::new(
            path,
            Some(header_line),
            Some(&format!("#{}", j + 1)),
            format!("{why} in the header"),
        )
    })?;
    for (j, c) in columns.iter().enumerate() {
        if c.is_empty() {
            return Err(DataError::new(
                path,
                Some(header_line),
                Some(&format!("#{}", j + 1)),
                "empty column name in the header",
            ));
        }
        if columns[..j].contains(c) {
            return Err(DataError::new(
                path,
                Some(header_line),
                Some(&shown(c)),
                "column name appears twice in the header",
            ));
        }
    }
    let mut rows = Vec::new();
    let mut row_lines = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let at = |j: usize| columns.get(j.min(columns.len() - 1)).map(|c| shown(c));
        let fields = split_fields(line)
            .map_err(|(j, why)| DataError::new(path, Some(n), at(j).as_deref(), why))?;
        if fields.len() != columns.len() {
            return Err(DataError::new(
                path,
                Some(n),
                at(fields.len()).as_deref(),
                format!(
                    "{} fields where the header has {} (truncated or extra field)",
                    fields.len(),
                    columns.len()
                ),
            ));
        }
        let mut row = Vec::with_capacity(fields.len());
        for (j, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| {
                DataError::new(
                    path,
                    Some(n),
                    Some(&shown(&columns[j])),
                    format!("'{}' is not a number", shown(f)),
                )
            })?;
            if !v.is_finite() {
                return Err(DataError::new(
                    path,
                    Some(n),
                    Some(&shown(&columns[j])),
                    format!("'{}' is not a finite number", shown(f)),
                ));
            }
            row.push(v);
        }
        rows.push(row);
        row_lines.push(n);
    }
    Ok(Table {
        file: path.to_path_buf(),
        columns,
        header_line,
        rows,
        lines: row_lines,
    })
}

/// Writes a numeric table as CSV (17 significant digits, so a value reads back exactly).
/// The file is written through a temporary file and renamed (see [`files::AtomicFile`]):
/// on an error the old file, if any, is left as it was. Returns whether a file was replaced.
pub fn write_csv(
    path: &Path,
    columns: &[&str],
    rows: &[Vec<f64>],
) -> Result<bool, files::FileError> {
    let mut f = AtomicFile::create(path)?;
    let w = f.writer();
    let r: std::io::Result<()> = (|| {
        writeln!(w, "{}", columns.join(","))?;
        for r in rows {
            write_row(w, r)?;
        }
        Ok(())
    })();
    r.map_err(|e| f.error(e))?;
    f.commit()
}

/// One CSV row of values (see [`format_value`]).
pub fn write_row(w: &mut impl Write, row: &[f64]) -> std::io::Result<()> {
    let fields: Vec<String> = row.iter().map(|v| format_value(*v)).collect();
    writeln!(w, "{}", fields.join(","))
}

/// A value in the shortest form that reads back exactly.
pub fn format_value(v: f64) -> String {
    if v == 0.0 || (v.abs() >= 1e-4 && v.abs() < 1e15) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
