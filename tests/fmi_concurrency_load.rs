//! Concurrency under load: 16 threads, each with its own instance of every model, make random
//! but legal calls (inputs set inside their ranges, steps of varied length, outputs read, FMU
//! states taken, restored and serialized) for `LOAD_SECONDS` (default 5 s in `./test.sh`);
//! then each thread's calls run again alone, one thread after the other, and every result
//! must be bitwise the same. The minute the hardening issue asks for:
//!
//! ```sh
//! LOAD_SECONDS=60 cargo test --release --test fmi_concurrency_load -- --nocapture
//! ```

mod common;

use common::rng::Rng;
use common::*;
use std::time::{Duration, Instant};
use suspension_fmu::model_description::ScalarVariable;
use suspension_fmu_host::{Fmu, FmuState, Instance};

const THREADS: usize = 16;

/// One instance of a model and what the caller keeps of it.
struct Driven {
    instance: Instance,
    inputs: Vec<ScalarVariable>,
    outputs: Vec<u32>,
    time: f64,
    saved: Option<(FmuState, f64)>,
}

impl Driven {
    fn new(fmu: &Fmu) -> Self {
        let instance = fmu.instantiate("load", false).unwrap();
        assert_ok(instance.setup_experiment(None, 0.0, None), "setup");
        assert_ok(instance.enter_initialization_mode(), "enter");
        assert_ok(instance.exit_initialization_mode(), "exit");
        Self {
            instance,
            inputs: real_inputs(fmu),
            outputs: vrs(&real_outputs(fmu)),
            time: 0.0,
            saved: None,
        }
    }

    /// One random legal call; folds what it returns into `digest`.
    fn call(&mut self, rng: &mut Rng, digest: &mut u64) {
        let mut fold = |bits: u64| *digest = (*digest ^ bits).wrapping_mul(0x100_0000_01b3);
        let i = &self.instance;
        match rng.next() % 10 {
            0..=3 => {
                let h = [1e-4, 5e-4, 1e-3, 2e-3][(rng.next() % 4) as usize];
                assert_ok(i.do_step(self.time, h, true), "fmi2DoStep");
                self.time += h;
            }
            4 | 5 => {
                // Small excursions around the start values keep every model in its range.
                let values: Vec<f64> = self
                    .inputs
                    .iter()
                    .map(|v| {
                        let start = v.start_as_f64().unwrap_or(0.0);
                        let span = (v.max.unwrap_or(1.0) - v.min.unwrap_or(-1.0)).min(2.0);
                        (start + 0.01 * span * (2.0 * rng.unit() - 1.0))
                            .clamp(v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX))
                    })
                    .collect();
                assert_ok(i.set_real(&vrs(&self.inputs), &values), "fmi2SetReal");
            }
            6 | 7 => {
                let (status, values) = i.get_real(&self.outputs);
                assert_ok(status, "fmi2GetReal");
                values.iter().for_each(|v| fold(v.to_bits()));
            }
            8 => {
                let mut state = self.saved.map_or(FmuState::null(), |(s, _)| s);
                assert_ok(i.get_fmu_state(&mut state), "fmi2GetFMUstate");
                let (status, bytes) = i.serialize_fmu_state(state);
                assert_ok(status, "fmi2SerializeFMUstate");
                fold(bytes.len() as u64);
                self.saved = Some((state, self.time));
            }
            _ => {
                if let Some((state, time)) = self.saved {
                    assert_ok(i.set_fmu_state(state), "fmi2SetFMUstate");
                    self.time = time;
                }
            }
        }
    }
}

/// `calls` calls (or, with `None`, calls until `until`) of thread `j` on its own instances;
/// the number made and their digest.
fn drive(fmus: &[Fmu], j: usize, calls: Option<u64>, until: Instant) -> (u64, u64) {
    let mut rng = Rng(0x1234_5678_9abc_def1 ^ (j as u64 + 1).wrapping_mul(0x9e37_79b9));
    let mut driven: Vec<Driven> = fmus.iter().map(Driven::new).collect();
    let (mut n, mut digest) = (0u64, 0xcbf2_9ce4_8422_2325u64);
    loop {
        match calls {
            Some(total) if n >= total => break,
            None if n % 64 == 0 && Instant::now() >= until => break,
            _ => {}
        }
        let k = (rng.next() % driven.len() as u64) as usize;
        driven[k].call(&mut rng, &mut digest);
        n += 1;
    }
    (n, digest)
}

#[test]
fn sixteen_threads_under_load_give_the_results_of_each_thread_alone() {
    let seconds: u64 = std::env::var("LOAD_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    let fmus = open_all();
    let until = Instant::now() + Duration::from_secs(seconds);
    let barrier = std::sync::Barrier::new(THREADS);
    let loaded: Vec<(u64, u64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..THREADS)
            .map(|j| {
                let (fmus, barrier) = (&fmus, &barrier);
                scope.spawn(move || {
                    barrier.wait();
                    drive(fmus, j, None, until)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let total: u64 = loaded.iter().map(|(n, _)| n).sum();
    eprintln!("{THREADS} threads made {total} calls in {seconds} s under load");
    for (j, &(n, digest)) in loaded.iter().enumerate() {
        assert!(n > 0, "thread {j} made no call");
        let alone = drive(&fmus, j, Some(n), Instant::now());
        assert_eq!(
            alone,
            (n, digest),
            "thread {j}: {n} calls under load differ from alone"
        );
    }
}
