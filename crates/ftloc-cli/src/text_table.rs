//! Tables: one type, two renderers. Plain text whose columns line up (each
//! column as wide as its widest cell, counted in characters, so `±` and `°`
//! count once: [`TextTable::render`]), and Markdown
//! ([`TextTable::render_markdown`]).

use std::fmt::Write as _;

/// How a column's cells sit in its width.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// Flush left (text).
    Left,
    /// Flush right (numbers).
    Right,
}

/// A table: a header row and data rows of the same length.
#[derive(Debug, Clone)]
pub struct TextTable {
    header: Vec<String>,
    align: Vec<Align>,
    rows: Vec<Vec<String>>,
}

impl TextTable {
    /// A table with these column headers and alignments.
    pub fn new(columns: &[(&str, Align)]) -> Self {
        Self {
            header: columns.iter().map(|(h, _)| (*h).to_owned()).collect(),
            align: columns.iter().map(|(_, a)| *a).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row (missing cells are blank, extra ones dropped).
    pub fn row(&mut self, cells: Vec<String>) {
        let mut cells = cells;
        cells.resize(self.header.len(), String::new());
        self.rows.push(cells);
    }

    /// The table, each line indented by `indent` spaces, columns two spaces
    /// apart, no trailing blanks.
    pub fn render(&self, indent: usize) -> String {
        let width = |s: &str| s.chars().count();
        let widths: Vec<usize> = (0..self.header.len())
            .map(|c| {
                std::iter::once(&self.header[c])
                    .chain(self.rows.iter().map(|r| &r[c]))
                    .map(|s| width(s))
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        for row in std::iter::once(&self.header).chain(&self.rows) {
            let mut line = " ".repeat(indent);
            for (c, cell) in row.iter().enumerate() {
                if c > 0 {
                    line.push_str("  ");
                }
                let pad = widths[c] - width(cell);
                match self.align[c] {
                    Align::Left => {
                        line.push_str(cell);
                        line.push_str(&" ".repeat(pad));
                    }
                    Align::Right => {
                        line.push_str(&" ".repeat(pad));
                        line.push_str(cell);
                    }
                }
            }
            let _ = writeln!(out, "{}", line.trim_end());
        }
        out
    }
}

impl TextTable {
    /// The table in Markdown: the header, a `|---|` rule, one line per row;
    /// a cell as ` text `, an empty one as one space (the alignments are
    /// the plain renderer's only).
    pub fn render_markdown(&self) -> String {
        let line = |cells: &[String]| {
            let mut line = String::from("|");
            for cell in cells {
                if cell.is_empty() {
                    line.push_str(" |");
                } else {
                    let _ = write!(line, " {cell} |");
                }
            }
            line
        };
        let mut out = String::new();
        let _ = writeln!(out, "{}", line(&self.header));
        let _ = writeln!(out, "|{}", "---|".repeat(self.header.len()));
        for row in &self.rows {
            let _ = writeln!(out, "{}", line(row));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_line_up_whatever_the_cell_widths() {
        let mut t = TextTable::new(&[("name", Align::Left), ("value (mm)", Align::Right)]);
        t.row(vec!["a".into(), "1.5".into()]);
        t.row(vec!["longer name".into(), "±12.25".into()]);
        let text = t.render(2);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        // Every line's last column ends at the same character.
        let ends: Vec<usize> = lines.iter().map(|l| l.chars().count()).collect();
        assert!(ends.iter().all(|e| *e == ends[0]), "{text}");
        assert!(lines[2].starts_with("  longer name"), "{text}");
    }

    #[test]
    fn markdown_has_a_rule_and_one_space_for_an_empty_cell() {
        let mut t = TextTable::new(&[
            ("name", Align::Left),
            ("value (mm)", Align::Right),
            ("note", Align::Left),
        ]);
        t.row(vec!["**RMS**".into(), "1.5".into()]);
        t.row(vec!["b".into(), String::new(), "x".into()]);
        assert_eq!(
            t.render_markdown(),
            "| name | value (mm) | note |\n|---|---|---|\n| **RMS** | 1.5 | |\n| b | | x |\n"
        );
    }
}
