//! State minimisation (placeholder; filled in by the minimisation change).
use crate::automaton::Automaton;
use crate::error::Error;

/// The minimal deterministic generator with the same languages and statuses.
///
/// # Errors
/// Determinisation exceeding the state limit.
pub fn minimize(_a: &Automaton) -> Result<Automaton, Error> {
    unimplemented!("minimize")
}
