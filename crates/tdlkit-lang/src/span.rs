//! Source positions: byte spans, file ids and the source map.
//!
//! Every token, AST node and diagnostic label carries a [`Span`]: a half-open range of
//! **byte** offsets `start..end` (exclusive end) into one source file. Spans are `Copy` and
//! eight bytes; the file they belong to is named by a [`FileId`] into a [`SourceMap`], which
//! owns the text and answers line/column questions for the renderers.
//!
//! Columns are **1-based and counted in characters** (Unicode scalar values), lines are
//! 1-based. Converting an offset is `O(log L)` for `L` lines (binary search over the line
//! starts computed once per file).

pub use tdlkit_ir::span::{FileId, Span};

/// A value with the span it was read from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Spanned<T> {
    /// The value.
    pub node: T,
    /// Where it was written.
    pub span: Span,
}

/// One loaded source file.
#[derive(Clone, Debug)]
pub struct SourceFile {
    name: String,
    text: String,
    line_starts: Vec<u32>,
}

impl SourceFile {
    /// The file's display name (a path or `<prelude>`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The full text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The number of lines (at least 1).
    pub fn num_lines(&self) -> usize {
        self.line_starts.len()
    }

    /// The 0-based line index containing byte `offset`.
    pub fn line_index(&self, offset: u32) -> usize {
        match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        }
    }

    /// The text of 0-based line `line`, without its line terminator.
    pub fn line_text(&self, line: usize) -> &str {
        let start = self.line_starts[line] as usize;
        let end = self
            .line_starts
            .get(line + 1)
            .map(|&e| e as usize)
            .unwrap_or(self.text.len());
        self.text[start..end].trim_end_matches(['\n', '\r'])
    }

    /// Byte offset where 0-based line `line` starts.
    pub fn line_start(&self, line: usize) -> u32 {
        self.line_starts[line]
    }

    /// 1-based `(line, column)` of byte `offset`; the column counts characters.
    /// Offsets inside a multi-byte character or past the end are clamped.
    pub fn line_col(&self, offset: u32) -> (usize, usize) {
        let offset = offset.min(self.text.len() as u32);
        let line = self.line_index(offset);
        let start = self.line_starts[line] as usize;
        let mut end = offset as usize;
        while !self.text.is_char_boundary(end) {
            end -= 1;
        }
        let col = self.text[start..end].chars().count() + 1;
        (line + 1, col)
    }
}

/// All files of one program: the prelude, the root file and its imports.
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    /// An empty map.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a file and returns its id.
    ///
    /// # Panics
    /// If the text is 4 GiB or longer (spans are `u32`); callers reject such input first.
    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> FileId {
        let text = text.into();
        assert!(
            text.len() < u32::MAX as usize,
            "source files must be smaller than 4 GiB"
        );
        let mut line_starts = vec![0u32];
        for (i, b) in text.bytes().enumerate() {
            if b == b'\n' {
                line_starts.push(i as u32 + 1);
            }
        }
        let id = FileId(self.files.len() as u32);
        self.files.push(SourceFile {
            name: name.into(),
            text,
            line_starts,
        });
        id
    }

    /// The file `id`.
    ///
    /// # Panics
    /// If `id` was not returned by this map.
    pub fn file(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    /// The id of the file named `name`, if loaded.
    pub fn find(&self, name: &str) -> Option<FileId> {
        self.files
            .iter()
            .position(|f| f.name == name)
            .map(|i| FileId(i as u32))
    }

    /// The number of files.
    pub fn len(&self) -> usize {
        self.files.len()
    }

    /// Whether no file is loaded.
    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }

    /// The text under `span` in file `id`.
    pub fn snippet(&self, id: FileId, span: Span) -> &str {
        let t = self.file(id).text();
        t.get(span.range()).unwrap_or("")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters() {
        let mut m = SourceMap::new();
        let f = m.add("a.tdl", "ab\n⟨x⟩ y\n");
        let file = m.file(f);
        assert_eq!(file.line_col(0), (1, 1));
        assert_eq!(file.line_col(3), (2, 1));
        // `⟨` is three bytes; `x` is the second character.
        assert_eq!(file.line_col(6), (2, 2));
        assert_eq!(file.line_text(1), "⟨x⟩ y");
        assert_eq!(file.line_col(1000), (3, 1));
    }

    #[test]
    fn merge_covers_both() {
        assert_eq!(Span::new(4, 6).merge(Span::new(1, 2)), Span::new(1, 6));
    }
}
