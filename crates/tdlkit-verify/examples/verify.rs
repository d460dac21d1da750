//! `cargo run -p tdlkit-verify --example verify -- FILE [TASK] [--copies K] [--json]`:
//! verifies one task and prints the report (a stand-in for `tdl verify` in Rust tests).
//! With `--spec NAME` (repeatable) it synthesises a supervisor instead (`tdl synth`); with
//! `--synth` and no spec, a supervisor for nonblocking alone.
use std::time::Instant;

use tdlkit_lang::Program;
use tdlkit_verify::{synth, verify, VerifyOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut opts = VerifyOptions::default();
    let mut json = false;
    let mut specs: Vec<String> = Vec::new();
    let mut do_synth = false;
    let mut pos = Vec::new();
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--copies" => {
                i += 1;
                opts.copies = args[i].parse().expect("a number");
            }
            "--json" => json = true,
            "--synth" => do_synth = true,
            "--spec" => {
                i += 1;
                specs.push(args[i].clone());
                do_synth = true;
            }
            a => pos.push(a.to_owned()),
        }
        i += 1;
    }
    let prog = Program::load(&pos[0]);
    let t0 = Instant::now();
    if do_synth {
        let names: Vec<&str> = specs.iter().map(String::as_str).collect();
        match synth(&prog, pos.get(1).map(String::as_str), &names, &opts) {
            Ok(r) => {
                if json {
                    println!("{}", r.to_json());
                } else {
                    print!("{}", r.render(prog.sources(), false));
                }
                eprintln!("synthesised in {:.3} ms", t0.elapsed().as_secs_f64() * 1e3);
                std::process::exit(i32::from(r.has_errors(opts.strict)));
            }
            Err(d) => {
                eprint!(
                    "{}",
                    tdlkit_lang::render_all(&d, prog.sources(), Default::default())
                );
                std::process::exit(2);
            }
        }
    }
    match verify(&prog, pos.get(1).map(String::as_str), &opts) {
        Ok(r) => {
            let dt = t0.elapsed();
            if json {
                println!("{}", r.to_json());
            } else {
                print!("{}", r.render(prog.sources(), false));
            }
            eprintln!("verified in {:.3} ms", dt.as_secs_f64() * 1e3);
            std::process::exit(i32::from(r.has_errors(opts.strict)));
        }
        Err(d) => {
            eprint!(
                "{}",
                tdlkit_lang::render_all(&d, prog.sources(), Default::default())
            );
            std::process::exit(2);
        }
    }
}
