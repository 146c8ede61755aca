//! FMI overhead of one shared library, side by side in one run:
//! - `model_step_rust`: the anchor, `CvsaDamper`'s step called as plain Rust (no FMI at all);
//! - `do_step_c_abi_dlopen`: fmi2DoStep of the packed FMU, dlopen'ed by the Rust host;
//! - `set_get_8_reals_c_abi_dlopen`: one fmi2SetReal and one fmi2GetReal of 8 values each;
//! - `set_8_reals_c_abi_dlopen`, `get_8_reals_c_abi_dlopen`: each call alone (the get without a
//!   set before it, so without the model's recalculation of its outputs).
//!
//! The overhead per doStep is `do_step_c_abi_dlopen - model_step_rust`.
//! Run: `cargo bench --bench fmi_overhead`.
use criterion::Criterion;
use std::hint::black_box;
use suspension_fmu::fmi::Model;
use suspension_fmu::fmi::logger::Logger;
use suspension_fmu::fmi::model::InstantiationContext;
use suspension_fmu::models::cvsa_damper::{CvsaDamper, vars};
use suspension_fmu_host::api::Api;
use suspension_fmu_host::{Fmu, Instance};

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

fn initialised(fmu: &Fmu) -> Instance {
    let instance = fmu.instantiate("bench", false).expect("instantiate");
    assert!(instance.setup_experiment(None, 0.0, None).is_ok());
    assert!(instance.enter_initialization_mode().is_ok());
    assert!(instance.exit_initialization_mode().is_ok());
    instance
}

/// fmi2SetReal and fmi2GetReal of 8 values each on one initialised CvsaDamper instance.
struct EightReals<'a> {
    api: &'a Api,
    raw: *mut std::ffi::c_void,
    set_vrs: Vec<u32>,
    get_vrs: Vec<u32>,
    values: [f64; 8],
    out: [f64; 8],
}

impl<'a> EightReals<'a> {
    fn new(fmu: &'a Fmu, instance: &Instance) -> Self {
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
        EightReals {
            api: fmu.api(),
            raw: instance.raw(),
            set_vrs: names_set.iter().map(|n| fmu.vr(n).unwrap()).collect(),
            get_vrs: names_get.iter().map(|n| fmu.vr(n).unwrap()).collect(),
            values: [0.01, 0.3, 1.0, 500.0, 400.0, 3000.0, 800.0, 3000.0],
            out: [0.0; 8],
        }
    }

    fn set(&self) -> u32 {
        // SAFETY: a live component of this library; arrays of the length given.
        unsafe {
            (self.api.set_real)(
                self.raw,
                self.set_vrs.as_ptr(),
                8,
                black_box(self.values.as_ptr()),
            )
        }
    }

    /// fmi2GetReal of the first `n` (at most 8) output references.
    fn get(&mut self, n: usize) -> f64 {
        // SAFETY: a live component of this library; arrays of at least the length given.
        unsafe { (self.api.get_real)(self.raw, self.get_vrs.as_ptr(), n, self.out.as_mut_ptr()) };
        black_box(self.out[0])
    }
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
    let instance = initialised(&fmu);
    let mut t = 0.0;
    group.bench_function("do_step_c_abi_dlopen", |b| {
        b.iter(|| {
            let status = instance.do_step(black_box(t), black_box(1e-3), true);
            t += 1e-3;
            status
        })
    });

    let mut calls = EightReals::new(&fmu, &instance);
    group.bench_function("set_get_8_reals_c_abi_dlopen", |b| {
        b.iter(|| {
            calls.set();
            calls.get(8)
        })
    });
    group.bench_function("set_8_reals_c_abi_dlopen", |b| b.iter(|| calls.set()));
    group.bench_function("get_8_reals_c_abi_dlopen", |b| b.iter(|| calls.get(8)));
    group.finish();
    drop(calls);
    drop(instance);
    drop(fmu);
    let _ = std::fs::remove_dir_all(dir);
}

/// The counting mode (`FMI_CALLS=<kind>:<n>`, see the module's documentation).
fn count_calls(spec: &str) {
    let (kind, n) = spec.split_once(':').expect("FMI_CALLS=<kind>:<n>");
    let n: usize = n.parse().expect("FMI_CALLS: a call count");
    let (dir, fmu) = packed_cvsa_damper();
    let instance = initialised(&fmu);
    let mut calls = EightReals::new(&fmu, &instance);
    calls.get(8); // the outputs clean before a "get" run
    for _ in 0..n {
        match kind {
            "set" => {
                calls.set();
            }
            "get" => {
                calls.get(8);
            }
            "get0" => {
                calls.get(0);
            }
            "setget" => {
                calls.set();
                calls.get(8);
            }
            _ => panic!("FMI_CALLS kinds: set, get, get0, setget"),
        }
    }
    drop(calls);
    drop(instance);
    drop(fmu);
    let _ = std::fs::remove_dir_all(dir);
}

fn main() {
    if let Ok(spec) = std::env::var("FMI_CALLS") {
        count_calls(&spec);
        return;
    }
    let mut criterion = Criterion::default().configure_from_args();
    bench(&mut criterion);
    criterion.final_summary();
}
