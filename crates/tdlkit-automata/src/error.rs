//! The engine's one error type.
//!
//! [`Error`] is opaque: callers match on [`Error::kind`], whose wording lives in one
//! `Display` match. Readers attach the file they read with [`Error::with_file`], so a
//! message always names the file and the line or field that is wrong.

use std::fmt;

/// What went wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// An event name that cannot be used.
    InvalidEvent {
        /// The offending name.
        name: String,
        /// Why it cannot be used.
        reason: &'static str,
    },
    /// Two events of one name with different metadata.
    EventConflict {
        /// The name used twice.
        name: String,
    },
    /// More events than [`crate::EventId::LIMIT`].
    TooManyEvents,
    /// A state id that does not exist.
    StateOutOfRange {
        /// The id given.
        state: u64,
        /// The number of states.
        states: u64,
        /// Where it was found (field or construct).
        context: String,
    },
    /// An event index that does not exist.
    EventOutOfRange {
        /// The index given.
        event: u64,
        /// The number of events.
        events: u64,
        /// Where it was found.
        context: String,
    },
    /// More than one initial state where the engine needs exactly one.
    MultipleInitial {
        /// The initial states found.
        states: Vec<u64>,
    },
    /// A construction would exceed the configured state limit.
    TooManyStates {
        /// The configured limit.
        limit: u64,
        /// What was being built.
        operation: &'static str,
    },
    /// More transitions than the CSR layout addresses (2³² − 1).
    TooManyTransitions,
    /// A specification uses events the plant does not have.
    SpecAlphabet {
        /// Events of the specification missing from the plant.
        events: Vec<String>,
    },
    /// Malformed input text (JSON, `.gen`).
    Parse {
        /// The format being read (`json`, `gen`).
        format: &'static str,
        /// 1-based line, when known.
        line: Option<u64>,
        /// 1-based column, when known.
        column: Option<u64>,
        /// The field or token concerned, when known.
        field: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// An operating-system error while reading or writing a file.
    Io {
        /// The OS error's text.
        message: String,
    },
}

/// An engine error: a kind and, when input came from a file, that file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    kind: ErrorKind,
    file: Option<String>,
}

impl Error {
    pub(crate) fn new(kind: ErrorKind) -> Self {
        Error { kind, file: None }
    }

    pub(crate) fn parse(
        format: &'static str,
        line: Option<u64>,
        field: Option<&str>,
        message: impl Into<String>,
    ) -> Self {
        Error::new(ErrorKind::Parse {
            format,
            line,
            column: None,
            field: field.map(str::to_owned),
            message: message.into(),
        })
    }

    /// What went wrong.
    pub fn kind(&self) -> &ErrorKind {
        &self.kind
    }

    /// The file the bad input came from, if any.
    pub fn file(&self) -> Option<&str> {
        self.file.as_deref()
    }

    /// The same error, naming the file it came from.
    pub fn with_file(mut self, file: impl Into<String>) -> Self {
        self.file = Some(file.into());
        self
    }

    /// The 1-based line of a parse error.
    pub fn line(&self) -> Option<u64> {
        match &self.kind {
            ErrorKind::Parse { line, .. } => *line,
            _ => None,
        }
    }

    /// The field of a parse or range error.
    pub fn field(&self) -> Option<&str> {
        match &self.kind {
            ErrorKind::Parse { field, .. } => field.as_deref(),
            ErrorKind::StateOutOfRange { context, .. }
            | ErrorKind::EventOutOfRange { context, .. } => Some(context),
            _ => None,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{file}")?;
            if let Some(line) = self.line() {
                write!(f, ":{line}")?;
                if let ErrorKind::Parse {
                    column: Some(c), ..
                } = &self.kind
                {
                    write!(f, ":{c}")?;
                }
            }
            write!(f, ": ")?;
        } else if let Some(line) = self.line() {
            write!(f, "line {line}")?;
            if let ErrorKind::Parse {
                column: Some(c), ..
            } = &self.kind
            {
                write!(f, ", column {c}")?;
            }
            write!(f, ": ")?;
        }
        match &self.kind {
            ErrorKind::InvalidEvent { name, reason } => {
                write!(f, "invalid event {name:?}: {reason}")
            }
            ErrorKind::EventConflict { name } => {
                write!(
                    f,
                    "event {name:?} is declared twice with different attributes"
                )
            }
            ErrorKind::TooManyEvents => {
                write!(f, "too many events (limit {})", crate::EventId::LIMIT)
            }
            ErrorKind::StateOutOfRange {
                state,
                states,
                context,
            } => {
                write!(
                    f,
                    "{context}: state {state} out of range (the automaton has {states} states)"
                )
            }
            ErrorKind::EventOutOfRange {
                event,
                events,
                context,
            } => {
                write!(f, "{context}: event index {event} out of range (the alphabet has {events} events)")
            }
            ErrorKind::MultipleInitial { states } => {
                write!(
                    f,
                    "more than one initial state ({states:?}); determinize first"
                )
            }
            ErrorKind::TooManyStates { limit, operation } => write!(
                f,
                "{operation} exceeds the state limit of {limit} states (raise it with max_states)"
            ),
            ErrorKind::TooManyTransitions => write!(f, "more than 4294967295 transitions"),
            ErrorKind::SpecAlphabet { events } => write!(
                f,
                "the specification uses events the plant does not have: {}",
                events.join(", ")
            ),
            ErrorKind::Parse {
                format,
                field,
                message,
                ..
            } => {
                write!(f, "invalid {format}")?;
                if let Some(field) = field {
                    write!(f, " in {field}")?;
                }
                write!(f, ": {message}")
            }
            ErrorKind::Io { message } => write!(f, "{message}"),
        }
    }
}

impl std::error::Error for Error {}
