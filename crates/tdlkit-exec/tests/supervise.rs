//! `supervise` picks the monolithic automaton for every task of the examples, and the
//! hybrid form at once (without a doomed monolithic attempt) for a network that cannot
//! compile.

use std::path::PathBuf;

mod common;
use common::supervise;
use tdlkit_lang::{CompileOptions, Program};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn the_examples_run_on_their_compiled_automaton() {
    for file in [
        "examples/paper.tdl",
        "python/tdlkit/data/series/campaigns.tdl",
    ] {
        let p = Program::load(root().join(file));
        assert!(!p.has_errors(), "{file}");
        for t in p.tasks() {
            let s = supervise(&p, Some(&t.name), &CompileOptions::default(), false)
                .unwrap_or_else(|d| panic!("{file} {}: {d:?}", t.name));
            assert!(!s.is_hybrid(), "{file} {} went hybrid", t.name);
        }
    }
}

#[test]
fn a_network_beyond_the_state_limit_goes_hybrid_without_compiling_it_whole() {
    let p = Program::load(root().join("bench/network.tdl"));
    assert!(!p.has_errors());
    // With a state limit of 2M, the monolithic attempt of 101 parallel behaviours used to
    // take seconds and hundreds of megabytes before failing; the bound says so first.
    let opts = CompileOptions::default();
    let s = supervise(&p, Some("Quick"), &opts, false).unwrap();
    assert!(s.is_hybrid());
    // A small limit still compiles what fits.
    let small = Program::from_source("T := Wait(1) || Wait(2);", "small.tdl");
    let s = supervise(&small, None, &opts, false).unwrap();
    assert!(!s.is_hybrid());
}
