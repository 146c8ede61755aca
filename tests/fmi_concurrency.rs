//! Instances are independent: interleaved on one thread and simultaneous on many threads,
//! each gives exactly (bitwise) the results it gives alone.

mod common;

use common::*;
use suspension_fmu_host::Fmu;

const STEPS: usize = 200;

/// Models whose outputs the two input patterns leave the same although they have inputs: at these
/// inputs the controller's standard gains ask for less force than the softest damper gives, so
/// every valve stays at the floor current. `tests/fmi_controller_and_road.rs` interleaves
/// instances that differ. Models without inputs (the road, the integrated car) are the same
/// under any pattern.
const SAME_UNDER_BOTH_PATTERNS: [&str; 1] = ["SuspensionController"];

/// The trajectory of an instance alone, with input pattern offset `k0`.
fn solo(fmu: &Fmu, k0: usize) -> Vec<u64> {
    let instance = initialized(fmu, "solo");
    run(fmu, &instance, start_time(fmu), step_size(fmu), k0, STEPS).0
}

#[test]
fn two_interleaved_instances_give_the_solo_results() {
    for fmu in open_all() {
        let (ka, kb) = (0, 17);
        let (solo_a, solo_b) = (solo(&fmu, ka), solo(&fmu, kb));
        if !real_inputs(&fmu).is_empty() && !SAME_UNDER_BOTH_PATTERNS.contains(&fmu.model_name()) {
            assert_ne!(solo_a, solo_b, "the two input patterns must differ");
        }
        let a = initialized(&fmu, "a");
        let b = initialized(&fmu, "b");
        let (t0, h) = (start_time(&fmu), step_size(&fmu));
        let (mut bits_a, mut bits_b) = (Vec::new(), Vec::new());
        for n in 0..STEPS {
            let t = t0 + n as f64 * h;
            bits_a.extend(step_once(&fmu, &a, t, h, ka + n));
            bits_b.extend(step_once(&fmu, &b, t, h, kb + n));
        }
        assert_eq!(bits_a, solo_a, "{}: instance a", fmu.model_name());
        assert_eq!(bits_b, solo_b, "{}: instance b", fmu.model_name());
    }
}

#[test]
fn instances_on_many_threads_at_once_give_the_solo_results() {
    const THREADS: usize = 8;
    for fmu in open_all() {
        let expected: Vec<Vec<u64>> = (0..THREADS).map(|j| solo(&fmu, 5 * j)).collect();
        let barrier = std::sync::Barrier::new(THREADS);
        let results: Vec<Vec<u64>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..THREADS)
                .map(|j| {
                    let (fmu, barrier) = (&fmu, &barrier);
                    scope.spawn(move || {
                        let instance = initialized(fmu, &format!("thread {j}"));
                        barrier.wait();
                        run(
                            fmu,
                            &instance,
                            start_time(fmu),
                            step_size(fmu),
                            5 * j,
                            STEPS,
                        )
                        .0
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (j, (got, want)) in results.iter().zip(&expected).enumerate() {
            assert_eq!(got, want, "{}: thread {j}", fmu.model_name());
        }
    }
}

#[test]
fn instantiating_and_freeing_on_many_threads_is_safe() {
    for fmu in open_all() {
        std::thread::scope(|scope| {
            for j in 0..4 {
                let fmu = &fmu;
                scope.spawn(move || {
                    for n in 0..50 {
                        let instance = initialized(fmu, &format!("churn {j}.{n}"));
                        step_once(fmu, &instance, start_time(fmu), step_size(fmu), n);
                    }
                });
            }
        });
    }
}
