//! FMI overhead of one shared library, side by side in one run:
//! - `model_step_rust`: the anchor, `CvsaDamper`'s step called as plain Rust (no FMI at all);
//! - `do_step_c_abi_dlopen`: fmi2DoStep of the packed FMU, dlopen'ed by the Rust host;
//! - `set_get_8_reals_c_abi_dlopen`: one fmi2SetReal and one fmi2GetReal of 8 values each;
//! - `set_8_reals_c_abi_dlopen`, `get_8_reals_c_abi_dlopen`: each call alone (the get without a
//!   set before it, so without the model's recalculation of its outputs).
//!
//! The overhead per doStep is `do_step_c_abi_dlopen - model_step_rust`.
//! Run: `cargo bench --bench fmi_overhead`.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use suspension_fmu::fmi::Model;
use suspension_fmu::fmi::logger::Logger;
use suspension_fmu::fmi::model::InstantiationContext;
use suspension_fmu::models::cvsa_damper::{CvsaDamper, vars};
use suspension_fmu_host::Fmu;

fn packed_cvsa_damper() -> (std::path::PathBuf, Fmu) {
    let library = suspension_fmu_host::pack::library_next_to_executable().expect("the cdylib");
    let dir = std::env::temp_dir().join(format!("sfmu-bench-{}", std::process::id()));
    let paths = suspension_fmu_host::pack::pack_all(&library, &dir).expect("pack");
    let path = paths
        .into_iter()
        .find(|p| p.ends_with("CvsaDamper.fmu"))
        .expect("CvsaDamper.fmu");
    let fmu = Fmu::open(&path).expect("open the FMU");
    (dir, fmu)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("cvsa_damper");

    let logger = Logger::silent(vars::INFO.log_categories);
    let mut model = CvsaDamper::instantiate(&InstantiationContext { resource_dir: None }).unwrap();
    model.initialize(0.0, &logger).unwrap();
    let mut t = 0.0;
    group.bench_function("model_step_rust", |b| {
        b.iter(|| {
            model
                .do_step(black_box(t), black_box(1e-3), &logger)
                .unwrap();
            t += 1e-3;
        })
    });

    let (dir, fmu) = packed_cvsa_damper();
    let instance = fmu.instantiate("bench", false).expect("instantiate");
    assert!(instance.setup_experiment(None, 0.0, None).is_ok());
    assert!(instance.enter_initialization_mode().is_ok());
    assert!(instance.exit_initialization_mode().is_ok());
    let mut t = 0.0;
    group.bench_function("do_step_c_abi_dlopen", |b| {
        b.iter(|| {
            let status = instance.do_step(black_box(t), black_box(1e-3), true);
            t += 1e-3;
            status
        })
    });

    let names_set = [
        "rattle_extension",
        "rattle_velocity",
        "current",
        "force_request",
        "knee_force_soft",
        "knee_force_hard",
        "slope_soft",
        "slope_hard",
    ];
    let names_get = [
        "force",
        "current_for_request",
        "power_dissipated",
        "current_applied",
        "rattle_extension",
        "rattle_velocity",
        "current",
        "force_request",
    ];
    let set_vrs: Vec<u32> = names_set.iter().map(|n| fmu.vr(n).unwrap()).collect();
    let get_vrs: Vec<u32> = names_get.iter().map(|n| fmu.vr(n).unwrap()).collect();
    let values = [0.01, 0.3, 1.0, 500.0, 400.0, 3000.0, 800.0, 3000.0];
    let mut out = [0.0f64; 8];
    let api = fmu.api();
    let raw = instance.raw();
    // SAFETY (both): a live component of this library; arrays of the lengths given.
    let set = || unsafe { (api.set_real)(raw, set_vrs.as_ptr(), 8, black_box(values.as_ptr())) };
    let get = |out: &mut [f64; 8]| {
        unsafe { (api.get_real)(raw, get_vrs.as_ptr(), 8, out.as_mut_ptr()) };
        black_box(out[0])
    };
    group.bench_function("set_get_8_reals_c_abi_dlopen", |b| {
        b.iter(|| {
            set();
            get(&mut out)
        })
    });
    group.bench_function("set_8_reals_c_abi_dlopen", |b| b.iter(set));
    group.bench_function("get_8_reals_c_abi_dlopen", |b| b.iter(|| get(&mut out)));
    group.finish();
    drop(instance);
    drop(fmu);
    let _ = std::fs::remove_dir_all(dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
