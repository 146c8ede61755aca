//! FMU-state cost through the C ABI of the packed FMUs (dlopen'ed by the Rust host), side by side
//! in one run: fmi2GetFMUstate into an existing state plus fmi2SetFMUstate of it, for
//! DoubleWishbone with each damper model and for CvsaDamper, and, as the anchor, one fmi2DoStep
//! of the same DoubleWishbone instance.
//! Run: `cargo bench --bench fmu_state`.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use suspension_fmu_host::{Fmu, FmuState, Instance};

fn packed(model: &str) -> Fmu {
    let library = suspension_fmu_host::pack::library_next_to_executable().expect("the cdylib");
    let dir = std::env::temp_dir().join(format!("sfmu-state-bench-{}", std::process::id()));
    let paths = suspension_fmu_host::pack::pack_all(&library, &dir).expect("pack");
    let path = paths
        .into_iter()
        .find(|p| p.ends_with(format!("{model}.fmu")))
        .expect("packed FMU");
    Fmu::open(&path).expect("open the FMU")
}

/// Initialised with `damper_model` (if given) and run 100 steps, so the state is a running one.
fn running(fmu: &Fmu, damper_model: Option<i32>) -> Instance {
    let instance = fmu.instantiate("bench", false).expect("instantiate");
    assert!(instance.setup_experiment(None, 0.0, None).is_ok());
    if let Some(model) = damper_model {
        let vr = fmu.variable("damper_model").unwrap().value_reference;
        assert!(instance.set_integer(&[vr], &[model]).is_ok());
    }
    assert!(instance.enter_initialization_mode().is_ok());
    assert!(instance.exit_initialization_mode().is_ok());
    for k in 0..100 {
        assert!(instance.do_step(k as f64 * 1e-3, 1e-3, true).is_ok());
    }
    instance
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("fmu_state_get_set");
    let wishbone = packed("DoubleWishbone");
    for (label, model) in [("linear", 0), ("map", 1), ("hydraulic", 2)] {
        let instance = running(&wishbone, Some(model));
        let mut state = FmuState::null();
        assert!(instance.get_fmu_state(&mut state).is_ok());
        group.bench_function(format!("DoubleWishbone_{label}"), |b| {
            b.iter(|| {
                let got = instance.get_fmu_state(&mut state);
                let set = instance.set_fmu_state(black_box(state));
                (got, set)
            })
        });
        if model == 0 {
            let mut t = 0.1;
            group.bench_function("DoubleWishbone_do_step_anchor", |b| {
                b.iter(|| {
                    let status = instance.do_step(t, 1e-3, true);
                    t += 1e-3;
                    status
                })
            });
        }
        assert!(instance.free_fmu_state(&mut state).is_ok());
    }
    let damper = packed("CvsaDamper");
    let instance = running(&damper, None);
    let mut state = FmuState::null();
    assert!(instance.get_fmu_state(&mut state).is_ok());
    group.bench_function("CvsaDamper", |b| {
        b.iter(|| {
            let got = instance.get_fmu_state(&mut state);
            let set = instance.set_fmu_state(black_box(state));
            (got, set)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
