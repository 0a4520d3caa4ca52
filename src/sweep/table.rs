//! A sweep's result table: one CSV row per case, written as each case finishes (in case
//! order, each row flushed), so that a run that is killed leaves a valid prefix of the table
//! and a rerun continues after it; and, once every case is in, the envelope and the Arrow IPC
//! copy of the table, derived from the CSV text so that a resumed, a parallel and a serial run
//! give the same files byte for byte.
//!
//! The streamed table is the one result file that does not go through `post::files::Batch`
//! (which installs whole files at the end): being readable while it grows is its point.

use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::path::Path;
use std::sync::Arc;

/// The status of a case that gave its results.
pub const OK: &str = "ok";

/// What a table holds: its header cells, and how many of them are swept parameters and
/// results (after the `case` and `name` columns; `status` is last).
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub header: Vec<String>,
    pub params: usize,
    pub results: usize,
    /// The header positions of the results that are texts (the ISO 2631-1 comfort reaction):
    /// no envelope, strings in the Arrow file.
    pub text: Vec<usize>,
}

impl Layout {
    /// The header line (without its newline).
    pub fn header_line(&self) -> String {
        self.header.join(",")
    }
}

/// Why an existing table cannot be continued.
#[derive(Debug)]
pub enum Resume {
    Io(std::io::Error),
    /// The file is not a prefix of this sweep's table: what differs.
    Mismatch(String),
}

impl From<std::io::Error> for Resume {
    fn from(e: std::io::Error) -> Resume {
        Resume::Io(e)
    }
}

/// Opens the table at `path` to append to: a new file gets the header; an existing one must
/// start with the same header and hold complete rows whose first cells are `prefix(k)` for
/// row k (the case's id, name and swept values: a table of another design is refused). A last
/// line without its newline (a row cut by a kill) is removed. Returns the file, positioned at
/// its end, and the number of rows it already holds.
pub fn open(path: &Path, layout: &Layout, prefix: impl Fn(usize) -> Option<String>) -> Result<(File, usize), Resume> {
    let header = layout.header_line();
    let text = match std::fs::read(path) {
        Ok(b) => String::from_utf8(b).map_err(|_| Resume::Mismatch("it is not text".into()))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e.into()),
    };
    let mut f = OpenOptions::new().create(true).read(true).write(true).truncate(false).open(path)?;
    // The complete lines: up to the last newline.
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    if complete == 0 {
        f.set_len(0)?;
        f.write_all(format!("{header}\n").as_bytes())?;
        return Ok((f, 0));
    }
    let mut lines = text[..complete].lines();
    if lines.next() != Some(header.as_str()) {
        return Err(Resume::Mismatch(format!("its header is not `{header}`")));
    }
    let width = layout.header.len();
    let mut done = 0;
    for line in lines {
        let ok = prefix(done).is_some_and(|p| line.starts_with(&p)) && line.split(',').count() == width;
        if !ok {
            return Err(Resume::Mismatch(format!("its row {} is not case {} of this sweep", done + 1, done + 1)));
        }
        done += 1;
    }
    f.set_len(complete as u64)?;
    f.seek(SeekFrom::End(0))?;
    Ok((f, done))
}

/// Appends one row (with its newline) and hands it to the operating system at once.
pub fn append(f: &mut File, row: &str) -> std::io::Result<()> {
    f.write_all(format!("{row}\n").as_bytes())
}

/// A table read back: its layout and its rows' cells.
pub struct Rows {
    pub layout: Layout,
    pub rows: Vec<Vec<String>>,
}

/// Reads the rows of a complete table written by [`append`].
pub fn read(path: &Path, layout: &Layout) -> std::io::Result<Rows> {
    Ok(parse(&std::fs::read_to_string(path)?, layout))
}

/// The rows of a table's text (header first).
pub fn parse(text: &str, layout: &Layout) -> Rows {
    let rows = text.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect();
    Rows { layout: layout.clone(), rows }
}

impl Rows {
    fn status(&self) -> usize {
        self.layout.header.len() - 1
    }

    /// The envelope: for each result, its smallest and largest value over the cases that
    /// gave results, with the id of the (first) case that gave it.
    pub fn envelope_csv(&self) -> String {
        let mut out = String::from("quantity,min,case_of_min,max,case_of_max,cases\n");
        let first = 2 + self.layout.params;
        for k in (first..first + self.layout.results).filter(|k| !self.layout.text.contains(k)) {
            let mut lo: Option<(f64, &str)> = None;
            let mut hi: Option<(f64, &str)> = None;
            let mut n = 0;
            for r in self.rows.iter().filter(|r| r[self.status()] == OK) {
                let Ok(v) = r[k].parse::<f64>() else { continue };
                n += 1;
                if lo.is_none_or(|(l, _)| v < l) {
                    lo = Some((v, &r[0]));
                }
                if hi.is_none_or(|(h, _)| v > h) {
                    hi = Some((v, &r[0]));
                }
            }
            let cell = |x: Option<(f64, &str)>| x.map_or(",".to_string(), |(v, c)| format!("{},{c}", crate::post::fmt_f64(v)));
            out.push_str(&format!("{},{},{},{n}\n", self.layout.header[k], cell(lo), cell(hi)));
        }
        out
    }

    /// The table in the Arrow IPC file format: `case` (UInt64), `name` and `status` (Utf8),
    /// the swept values and results (Float64, null for a case without results), the columns
    /// named as in the CSV header (units in brackets).
    pub fn arrow_ipc(&self) -> Result<Vec<u8>, String> {
        use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
        use arrow_schema::{DataType, Field, Schema};
        let h = &self.layout.header;
        let mut fields = vec![Field::new(&h[0], DataType::UInt64, false), Field::new(&h[1], DataType::Utf8, false)];
        let mut columns: Vec<ArrayRef> = vec![
            Arc::new(UInt64Array::from_iter_values(self.rows.iter().map(|r| r[0].parse::<u64>().unwrap_or(0)))),
            Arc::new(StringArray::from_iter_values(self.rows.iter().map(|r| r[1].as_str()))),
        ];
        for (k, name) in h.iter().enumerate().take(self.status()).skip(2) {
            if self.layout.text.contains(&k) {
                fields.push(Field::new(name, DataType::Utf8, true));
                columns.push(Arc::new(StringArray::from_iter(self.rows.iter().map(|r| Some(r[k].as_str()).filter(|t| !t.is_empty())))));
                continue;
            }
            fields.push(Field::new(name, DataType::Float64, true));
            columns.push(Arc::new(Float64Array::from_iter(self.rows.iter().map(|r| r[k].parse::<f64>().ok()))));
        }
        fields.push(Field::new(&h[self.status()], DataType::Utf8, false));
        columns.push(Arc::new(StringArray::from_iter_values(self.rows.iter().map(|r| r[self.status()].as_str()))));
        let schema = Arc::new(Schema::new(fields));
        let batch = RecordBatch::try_new(schema.clone(), columns).map_err(|e| e.to_string())?;
        let mut bytes = Vec::new();
        let mut w = arrow_ipc::writer::FileWriter::try_new(&mut bytes, &schema).map_err(|e| e.to_string())?;
        w.write(&batch).map_err(|e| e.to_string())?;
        w.finish().map_err(|e| e.to_string())?;
        drop(w);
        Ok(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout() -> Layout {
        Layout {
            header: ["case", "name", "k [N/m]", "peak [m]", "status"].map(String::from).to_vec(),
            params: 1,
            results: 1,
            text: Vec::new(),
        }
    }

    /// A cut last row is dropped and the table continues after the complete rows; a table of
    /// another design is refused.
    #[test]
    fn resumes_after_the_complete_rows() {
        let dir = std::env::temp_dir().join(format!("mbdc-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.csv");
        std::fs::write(&p, "case,name,k [N/m],peak [m],status\n1,1,10,0.5,ok\n2,2,20,0.2").unwrap();
        let prefix = |k: usize| Some(format!("{},{},{}0,", k + 1, k + 1, k + 1));
        let (mut f, done) = open(&p, &layout(), prefix).unwrap();
        assert_eq!(done, 1);
        append(&mut f, "2,2,20,0.25,ok").unwrap();
        drop(f);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "case,name,k [N/m],peak [m],status\n1,1,10,0.5,ok\n2,2,20,0.25,ok\n");
        let other = |k: usize| Some(format!("{},{},{}5,", k + 1, k + 1, k + 1));
        assert!(matches!(open(&p, &layout(), other), Err(Resume::Mismatch(_))));
        let rows = read(&p, &layout()).unwrap();
        assert_eq!(rows.envelope_csv(), "quantity,min,case_of_min,max,case_of_max,cases\npeak [m],0.25,2,0.5,1,2\n");
        let ipc = rows.arrow_ipc().unwrap();
        assert_eq!(&ipc[..6], b"ARROW1");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
