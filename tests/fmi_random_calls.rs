//! A hostile host: random sequences of every fmi2 function, with NULL pointers, unknown and
//! duplicate value references, NaN, ±inf, subnormal and huge values, out-of-range Integers
//! and Booleans, calls in every state, FMU states of other instances, other models and random
//! bytes, and tiny, huge and negative step sizes, through the C ABI of every packed FMU. After
//! every call the invariants of `random_calls::world` hold.
//!
//! A failing sequence is shrunk (proptest) to a minimal one and written to
//! `tests/data/random_calls/<Model>-<seed>-<batch>.json`; [`every_reproducer_replays_cleanly`] runs
//! every file there, so a defect once found stays fixed.
//!
//! `RANDOM_CALLS` sets the calls per FMU (default 100 000), `RANDOM_CALLS_SECONDS` the
//! wall time per FMU after which the driver stops early (default 10 s, what keeps `./test.sh`
//! cheap: the car FMUs' steps cost some 0.3 ms each and their sequences reach fewer calls in
//! that time; the count reached is printed), `RANDOM_CALLS_MODEL` one model only,
//! `RANDOM_CALLS_SEED` the seed (default 2026); a million calls per FMU with another seed:
//!
//! ```sh
//! RANDOM_CALLS=1000000 RANDOM_CALLS_SECONDS=100000 RANDOM_CALLS_SEED=7 \
//!     cargo test --release --test fmi_random_calls -- --nocapture
//! ```

mod common;
mod random_calls;

use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};
use random_calls::calls::{Call, sequence};
use random_calls::world::{Bench, World};
use std::cell::Cell;
use std::path::PathBuf;

/// Calls per sequence at most.
const LONGEST: usize = 120;

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(default)
}

fn reproducer_dir() -> PathBuf {
    common::repo_root().join("tests/data/random_calls")
}

/// A reproducer file: the model, the shrunk sequence and what went wrong.
#[derive(serde::Serialize, serde::Deserialize)]
struct Reproducer {
    model: String,
    seed: u64,
    reason: String,
    calls: Vec<Call>,
}

fn run_sequence(bench: &Bench, primary: usize, calls: &[Call]) -> (Result<(), String>, u64) {
    let mut world = World::new(bench, primary);
    let result = world.run(calls);
    (result, world.calls)
}

#[test]
fn random_call_sequences_keep_every_invariant() {
    let per_fmu = env_number("RANDOM_CALLS", 100_000);
    let seed = env_number("RANDOM_CALLS_SEED", 2026);
    let budget = std::time::Duration::from_secs(env_number("RANDOM_CALLS_SECONDS", 10));
    let only = std::env::var("RANDOM_CALLS_MODEL").ok();
    let bench = Bench::new(common::open_all());
    for primary in 0..bench.fmus.len() {
        let model = bench.fmus[primary].model_name().to_string();
        if only.as_ref().is_some_and(|m| *m != model) {
            continue;
        }
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        key[8] = primary as u8;
        let config = Config {
            cases: 16,
            max_shrink_iters: 2048,
            failure_persistence: None,
            ..Config::default()
        };
        let calls = Cell::new(0u64);
        let sequences = Cell::new(0u64);
        let started = std::time::Instant::now();
        // A runner per batch of 16 sequences (key bytes 9..13 count the batches): a runner
        // runs its number of cases once.
        for batch in 0u32.. {
            if calls.get() >= per_fmu || started.elapsed() >= budget {
                break;
            }
            key[9..13].copy_from_slice(&batch.to_le_bytes());
            let mut runner = TestRunner::new_with_rng(
                config.clone(),
                TestRng::from_seed(RngAlgorithm::ChaCha, &key),
            );
            let outcome = runner.run(&sequence(LONGEST), |seq| {
                let (result, n) = run_sequence(&bench, primary, &seq);
                calls.set(calls.get() + n);
                sequences.set(sequences.get() + 1);
                result.map_err(TestCaseError::fail)
            });
            match outcome {
                Ok(()) => {}
                Err(TestError::Fail(reason, shrunk)) => {
                    let file = reproducer_dir().join(format!("{model}-{seed}-{batch}.json"));
                    let reproducer = Reproducer {
                        model: model.clone(),
                        seed,
                        reason: reason.to_string(),
                        calls: shrunk.clone(),
                    };
                    std::fs::create_dir_all(reproducer_dir()).unwrap();
                    std::fs::write(&file, serde_json::to_string_pretty(&reproducer).unwrap())
                        .unwrap();
                    panic!(
                        "{model}: {reason}\nshrunk to {} calls, written to {}",
                        shrunk.len(),
                        file.display()
                    );
                }
                Err(TestError::Abort(reason)) => panic!("{model}: aborted: {reason}"),
            }
        }
        eprintln!(
            "{model}: {} fmi2 calls in {} sequences, {:.1} s, every invariant held",
            calls.get(),
            sequences.get(),
            started.elapsed().as_secs_f64()
        );
    }
}

/// Every shrunk sequence ever found (the defects they showed are fixed) runs cleanly now.
#[test]
fn every_reproducer_replays_cleanly() {
    let bench = Bench::new(common::open_all());
    let mut files: Vec<PathBuf> = std::fs::read_dir(reproducer_dir())
        .map(|dir| dir.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| p.extension().is_some_and(|e| e == "json"));
    files.sort();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let reproducer: Reproducer =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let primary = bench
            .fmus
            .iter()
            .position(|f| f.model_name() == reproducer.model)
            .unwrap_or_else(|| panic!("{}: no FMU {}", file.display(), reproducer.model));
        let (result, calls) = run_sequence(&bench, primary, &reproducer.calls);
        if let Err(e) = result {
            panic!(
                "{} (first seen: {}) fails again after {calls} calls: {e}",
                file.display(),
                reproducer.reason
            );
        }
    }
    eprintln!("{} reproducers replayed", files.len());
}
