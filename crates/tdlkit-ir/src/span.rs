//! Source positions: byte spans and file ids, shared by the front end and the compiled task.
//!
//! A [`Span`] is a half-open range of **byte** offsets `start..end` into one source file,
//! named by a [`FileId`]. The front end's source map (`tdlkit_lang::SourceMap`) owns the text;
//! a compiled task carries the file names and each leaf's line and column, so a task shipped
//! without its source still points at it.

use serde::{Deserialize, Serialize};

/// A half-open byte range `start..end` into one source file.
///
/// ```text
///   Agent := Init ;
///            ^^^^        Span { start: 9, end: 13 }
/// ```
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub struct Span {
    /// Offset of the first byte.
    pub start: u32,
    /// Offset one past the last byte.
    pub end: u32,
}

impl Span {
    /// The span `start..end`.
    pub fn new(start: u32, end: u32) -> Self {
        debug_assert!(start <= end);
        Span { start, end }
    }

    /// An empty span at `at`.
    pub fn point(at: u32) -> Self {
        Span { start: at, end: at }
    }

    /// The smallest span covering both.
    ///
    /// ```text
    ///   self:   ^^^^
    ///   other:          ^^^
    ///   merge:  ^^^^^^^^^^^
    /// ```
    pub fn merge(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    /// Length in bytes.
    pub fn len(self) -> u32 {
        self.end - self.start
    }

    /// Whether the span is empty.
    pub fn is_empty(self) -> bool {
        self.start == self.end
    }

    /// The span as a `usize` range for slicing.
    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// The index of a file in the compiled task's file table (and the front end's source map).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub struct FileId(pub u32);
