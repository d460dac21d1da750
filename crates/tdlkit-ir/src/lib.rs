//! # tdlkit-ir: the compiled task
//!
//! The one value that crosses every seam after the compiler:
//!
//! ```text
//! source ─tdlkit-lang─▶ CompiledTask ─tdlkit-exec─▶ robot (simulated or real)
//!                            └──────tdlkit-verify─▶ report
//! ```
//!
//! It depends only on the automata engine. The compiler (`tdlkit-lang`) produces it; the
//! executor, the verifier, the binding and Python consume it and nothing else of the front
//! end. Everything in it is typed (arguments, slot paths, statuses, failure causes) and
//! serialises losslessly to JSON.
#![deny(missing_docs)]
pub mod vocabulary;
