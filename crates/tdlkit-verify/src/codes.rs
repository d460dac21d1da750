//! The verifier's diagnostic codes (`V0001`…): their one home. [`crate::Kind::code`] and
//! the synthesis report read them from here; a test checks that they are unique and that
//! docs/verify.md lists each. (The front end's `E`/`W`/`N`/`P` codes live in
//! `tdlkit_lang::diag::codes`.)

/// A reachable non-final state with no move.
pub const DEADLOCK: &str = "V0001";
/// A closed cycle from which no final state is reachable.
pub const LIVELOCK: &str = "V0002";
/// No successful final state is reachable.
pub const UNREACHABLE_SUCCESS: &str = "V0003";
/// An uncontrollable event of an active instance that the composite state does not enable.
pub const BLOCKED_UNCONTROLLABLE: &str = "V0004";
/// The `::` bound state is reachable.
pub const BOUND: &str = "V0005";
/// A shortest trace to the task's failure through an elementary failure event.
pub const FAILURE_CAUSE: &str = "V0006";
/// One event leads to different states.
pub const NONDETERMINISM: &str = "V0007";
/// A `property` of the file does not hold.
pub const PROPERTY_VIOLATION: &str = "V0008";
/// A `property` names nothing the task has.
pub const VACUOUS_PROPERTY: &str = "V0009";
/// `--spec` names no property of the file (and other synthesis input errors).
pub const NO_SUCH_PROPERTY: &str = "V0010";
/// The synthesised supervisor is empty: no start survives.
pub const EMPTY: &str = "V0011";
/// A reachable state can reach no final state (compositional method, no trace).
pub const BLOCKING: &str = "V0012";
/// A controllable event the synthesised supervisor disables in some situation.
pub const DISABLED: &str = "V0013";

/// Every code with a one-line description, in order.
pub const ALL: &[(&str, &str)] = &[
    (DEADLOCK, "deadlock"),
    (LIVELOCK, "livelock"),
    (
        UNREACHABLE_SUCCESS,
        "no successful final state is reachable",
    ),
    (BLOCKED_UNCONTROLLABLE, "an uncontrollable event is blocked"),
    (BOUND, "the `::` bound is reachable"),
    (FAILURE_CAUSE, "a failure cause, with its trace"),
    (NONDETERMINISM, "nondeterminism"),
    (PROPERTY_VIOLATION, "a property does not hold"),
    (VACUOUS_PROPERTY, "a property says nothing about the task"),
    (NO_SUCH_PROPERTY, "no such property"),
    (EMPTY, "the supervisor is empty"),
    (BLOCKING, "blocking (compositional method)"),
    (DISABLED, "the supervisor disables an event"),
];

#[cfg(test)]
mod tests {
    use super::ALL;

    #[test]
    fn codes_are_unique_and_documented() {
        let doc = include_str!("../../../docs/verify.md");
        for (i, (code, _)) in ALL.iter().enumerate() {
            assert!(ALL[..i].iter().all(|(c, _)| c != code), "{code} twice");
            assert!(
                doc.contains(&format!("| {code} |")),
                "docs/verify.md has no table row for {code}"
            );
        }
        // Every V code the docs name is defined.
        for (i, _) in doc.match_indices('V') {
            let code = &doc[i..(i + 5).min(doc.len())];
            if code.len() == 5 && code[1..].bytes().all(|b| b.is_ascii_digit()) {
                assert!(ALL.iter().any(|(c, _)| *c == code), "docs name {code}");
            }
        }
    }
}
