//! The CSV time series of an output stream: `<Output Filename>.csv`, a header row `time` and
//! every global value's name, then one row per written frame (the time and each value), so a
//! force–displacement curve (Users Guide §5.5.2) can be plotted without ParaView, e.g. with
//! `peridigm plot`. Each row is flushed to the operating system when its frame is written, so
//! the file holds every frame of a run that is killed.
//!
//! Numbers are written so that they read back to the same `f64` (shortest round-trip digits),
//! in plain notation between 1e-4 and 1e15 and in exponent notation (`2.5e-7`) elsewhere.
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use super::OutputError;

/// An open CSV time series.
pub struct CsvSeries {
    path: PathBuf,
    writer: csv::Writer<File>,
    columns: usize,
    rows: usize,
}

impl std::fmt::Debug for CsvSeries {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CsvSeries")
            .field("path", &self.path)
            .field("rows", &self.rows)
            .finish_non_exhaustive()
    }
}

/// A number in CSV: shortest round-trip digits (see the module docs).
pub fn format_number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-4..1e15).contains(&a) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn io(path: &Path, source: std::io::Error) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn csv_err(path: &Path, e: csv::Error) -> OutputError {
    io(path, std::io::Error::other(e))
}

impl CsvSeries {
    /// Creates (truncates) the file and writes the header `time, names…`.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn create(path: &Path, names: &[String]) -> Result<Self, OutputError> {
        let file = File::create(path).map_err(|e| io(path, e))?;
        let mut s = CsvSeries {
            path: path.to_path_buf(),
            writer: csv::Writer::from_writer(file),
            columns: names.len() + 1,
            rows: 0,
        };
        let header = std::iter::once("time").chain(names.iter().map(String::as_str));
        s.writer
            .write_record(header)
            .map_err(|e| csv_err(path, e))?;
        s.writer.flush().map_err(|e| io(path, e))?;
        Ok(s)
    }

    /// Continues a file this writer made with the same header, keeping its first `rows` rows
    /// (a restart continuing its output); `None` when the file is missing, has another
    /// header or fewer rows, so the caller starts it anew.
    ///
    /// # Errors
    /// The file exists but cannot be rewritten.
    pub fn reopen(path: &Path, names: &[String], rows: usize) -> Result<Option<Self>, OutputError> {
        let Ok(file) = File::open(path) else {
            return Ok(None);
        };
        let mut kept = Vec::new();
        let mut lines = BufReader::new(file).lines();
        let expected = {
            let mut w = csv::Writer::from_writer(Vec::new());
            w.write_record(std::iter::once("time").chain(names.iter().map(String::as_str)))
                .map_err(|e| csv_err(path, e))?;
            String::from_utf8(w.into_inner().map_err(|e| io(path, e.into_error()))?)
                .expect("invariant: the header is UTF-8")
        };
        match lines.next() {
            Some(Ok(h)) if format!("{h}\n") == expected => {}
            _ => return Ok(None),
        }
        for line in lines.take(rows) {
            match line {
                Ok(l) => kept.push(l),
                Err(_) => return Ok(None),
            }
        }
        if kept.len() < rows {
            return Ok(None);
        }
        let mut file = File::create(path).map_err(|e| io(path, e))?;
        file.write_all(expected.as_bytes())
            .map_err(|e| io(path, e))?;
        for l in &kept {
            writeln!(file, "{l}").map_err(|e| io(path, e))?;
        }
        file.flush().map_err(|e| io(path, e))?;
        Ok(Some(CsvSeries {
            path: path.to_path_buf(),
            writer: csv::Writer::from_writer(file),
            columns: names.len() + 1,
            rows,
        }))
    }

    /// Appends one row and hands it to the operating system.
    ///
    /// # Errors
    /// The write fails.
    pub fn append(&mut self, time: f64, values: &[f64]) -> Result<(), OutputError> {
        debug_assert_eq!(values.len() + 1, self.columns);
        let row = std::iter::once(time)
            .chain(values.iter().copied())
            .map(format_number);
        self.writer
            .write_record(row)
            .map_err(|e| csv_err(&self.path, e))?;
        self.writer.flush().map_err(|e| io(&self.path, e))?;
        self.rows += 1;
        Ok(())
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rows written (frames).
    pub fn rows(&self) -> usize {
        self.rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly() {
        for x in [
            0.0,
            0.1,
            1.0 / 3.0,
            2.5e-7,
            -1.0e20,
            12345.678,
            1e-4,
            9.99e14,
        ] {
            let s = format_number(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(format_number(2.5e-7), "2.5e-7");
        assert_eq!(format_number(0.25), "0.25");
    }

    #[test]
    fn reopen_keeps_the_header_and_the_first_rows() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        let names = vec!["E".to_string(), "F, with comma".to_string()];
        let mut s = CsvSeries::create(&p, &names).unwrap();
        for k in 0..4 {
            s.append(k as f64, &[1.0, 2.0]).unwrap();
        }
        drop(s);
        let mut s = CsvSeries::reopen(&p, &names, 2).unwrap().unwrap();
        s.append(9.0, &[3.0, 4.0]).unwrap();
        drop(s);
        let text = std::fs::read_to_string(&p).unwrap();
        assert_eq!(text, "time,E,\"F, with comma\"\n0,1,2\n1,1,2\n9,3,4\n");
        assert!(CsvSeries::reopen(&p, &names[..1], 1).unwrap().is_none());
        assert!(CsvSeries::reopen(&p, &names, 7).unwrap().is_none());
    }
}
