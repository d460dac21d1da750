//! Reading and writing generators: JSON (the tdlkit format), libFAUDES `.gen`, Graphviz DOT.
//!
//! Every reader returns an [`Error`](crate::Error) of kind
//! [`ErrorKind::Parse`](crate::ErrorKind::Parse) naming the line (`.gen`) or the field
//! (JSON) that is wrong; none of them panics on any input. Readers take text, not paths:
//! callers that read a file attach its name with [`Error::with_file`](crate::Error::with_file).
//!
//! * [`to_json`] / [`from_json`]: lossless (metadata, statuses, ε, state names).
//! * [`to_gen`] / [`from_gen`]: libFAUDES `Generator` and `System` files; keeps names,
//!   controllability and marking, drops TDL metadata and statuses, cannot hold ε.
//! * [`to_dot`]: a drawing, write-only.
//! * [`to_text`]: a listing of states and moves for a terminal, write-only.

mod dot;
mod faudes;
mod json;
mod text;

pub use dot::to_dot;
pub use faudes::{from_gen, to_gen};
pub use json::{from_json, from_json_with, to_json};
pub use text::to_text;
