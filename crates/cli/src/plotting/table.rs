//! A small CSV reader for the logs the workspace writes (comma-separated, a header row, no
//! quoting): every error names the file, and the line and column where it applies.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

/// A CSV file read into memory.
#[derive(Debug)]
pub(crate) struct Table {
    path: PathBuf,
    header: Vec<String>,
    /// (1-based line number in the file, fields).
    rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Reads `path`: the first non-empty line is the header; every other non-empty line must
    /// have as many fields as the header.
    pub(crate) fn read(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Self::parse(path, &text)
    }

    /// Parses `text` as the contents of `path` (used in error messages).
    pub(crate) fn parse(path: &Path, text: &str) -> anyhow::Result<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((_, head)) = lines.next() else {
            bail!("{}: empty file (no header row)", path.display());
        };
        let header: Vec<String> = head.split(',').map(|s| s.trim().to_owned()).collect();
        // A last line without its newline is a write that was cut off (a training run killed
        // while appending to its log; `jumpctl train --resume` cuts it away too): it is left out
        // with a warning if it is short. Any other short line is an error.
        let cut_off = (!text.ends_with('\n')).then(|| text.lines().count());
        let mut rows = Vec::new();
        for (n, l) in lines {
            let fields: Vec<String> = l.split(',').map(|s| s.trim().to_owned()).collect();
            if fields.len() < header.len() && Some(n) == cut_off {
                eprintln!(
                    "warning: {}: line {n}: left out, cut off without its newline ({} of {} fields)",
                    path.display(),
                    fields.len(),
                    header.len()
                );
                continue;
            }
            if fields.len() != header.len() {
                bail!(
                    "{}: line {n}: {} fields, the header has {}",
                    path.display(),
                    fields.len(),
                    header.len()
                );
            }
            rows.push((n, fields));
        }
        Ok(Self {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// Whether there is no data row.
    pub(crate) fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Fails unless there is at least one data row.
    pub(crate) fn require_rows(&self) -> anyhow::Result<()> {
        if self.is_empty() {
            bail!("{}: no data rows (only the header)", self.path.display());
        }
        Ok(())
    }

    /// Whether the header has `name`.
    pub(crate) fn has(&self, name: &str) -> bool {
        self.header.iter().any(|h| h == name)
    }

    fn index(&self, name: &str) -> anyhow::Result<usize> {
        self.header.iter().position(|h| h == name).with_context(|| {
            format!(
                "{}: missing column `{name}` (the header has: {})",
                self.path.display(),
                abbreviate(&self.header)
            )
        })
    }

    /// The column `name` as finite numbers; NaN, infinities and unparsable cells are errors
    /// naming the line.
    pub(crate) fn numbers(&self, name: &str) -> anyhow::Result<Vec<f64>> {
        let i = self.index(name)?;
        self.rows
            .iter()
            .map(|(n, f)| {
                let cell = &f[i];
                let v: f64 = cell.parse().map_err(|_| {
                    anyhow::anyhow!(
                        "{}: line {n}, column `{name}`: {cell:?} is not a number",
                        self.path.display()
                    )
                })?;
                if !v.is_finite() {
                    bail!(
                        "{}: line {n}, column `{name}`: {cell} (not a finite number)",
                        self.path.display()
                    );
                }
                Ok(v)
            })
            .collect()
    }

    /// The 1-based file line of data row `row`.
    pub(crate) fn line_of(&self, row: usize) -> usize {
        self.rows.get(row).map_or(0, |(n, _)| *n)
    }

    /// Fails unless `xs` (a column of this table) never decreases, naming the first line where
    /// it does.
    pub(crate) fn require_non_decreasing(&self, name: &str, xs: &[f64]) -> anyhow::Result<()> {
        if let Some(k) = xs.windows(2).position(|w| w[1] < w[0]) {
            bail!(
                "{}: line {}, column `{name}`: {} after {} (the column must not decrease)",
                self.path.display(),
                self.line_of(k + 1),
                xs[k + 1],
                xs[k]
            );
        }
        Ok(())
    }
}

fn abbreviate(header: &[String]) -> String {
    if header.len() <= 12 {
        header.join(", ")
    } else {
        format!("{}, ... ({} columns)", header[..8].join(", "), header.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(text: &str) -> anyhow::Result<Table> {
        Table::parse(Path::new("x.csv"), text)
    }

    #[test]
    fn reads_columns_and_skips_blank_lines() {
        let tab = t("a,b\n1,2\n\n3,4.5\n").unwrap();
        assert!(!tab.is_empty());
        assert_eq!(tab.numbers("b").unwrap(), vec![2.0, 4.5]);
        assert_eq!(tab.line_of(1), 4);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = t("a,b\n1,2\n3,NaN\n").unwrap().numbers("b").unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.csv: line 3, column `b`: NaN (not a finite number)"
        );
        let e = t("a,b\n1,zz\n").unwrap().numbers("b").unwrap_err();
        assert!(e.to_string().contains("line 2, column `b`: \"zz\""), "{e}");
        let e = t("a,b\n1,2\n").unwrap().numbers("c").unwrap_err();
        assert!(e.to_string().contains("missing column `c`"), "{e}");
        let e = t("a,b\n1\n").unwrap_err();
        assert_eq!(e.to_string(), "x.csv: line 2: 1 fields, the header has 2");
        // a last line cut off without its newline (a killed writer) is left out...
        let tab = t("a,b\n1,2\n3").unwrap();
        assert_eq!(tab.numbers("a").unwrap(), vec![1.0]);
        // ...but not a short line followed by others, nor a long last line
        assert!(t("a,b\n3\n1,2").is_err());
        assert!(t("a,b\n1,2\n3,4,5").is_err());
        assert!(t("").is_err());
        assert!(t("a,b\n").unwrap().require_rows().is_err());
    }

    #[test]
    fn decreasing_column_is_named() {
        let tab = t("s\n1\n5\n3\n").unwrap();
        let xs = tab.numbers("s").unwrap();
        let e = tab.require_non_decreasing("s", &xs).unwrap_err();
        assert!(e.to_string().contains("line 4"), "{e}");
    }
}
