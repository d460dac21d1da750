//! Language equality and inclusion (placeholder; filled in by the language-decisions change).
use crate::automaton::Automaton;
use crate::error::Error;

/// Whether `Lm(a) = Lm(b)`.
///
/// # Errors
/// Determinisation exceeding the state limit.
pub fn language_equal(_a: &Automaton, _b: &Automaton) -> Result<bool, Error> {
    unimplemented!("language_equal")
}

/// Whether `Lm(a) ⊆ Lm(b)`.
///
/// # Errors
/// Determinisation exceeding the state limit.
pub fn language_included(_a: &Automaton, _b: &Automaton) -> Result<bool, Error> {
    unimplemented!("language_included")
}
