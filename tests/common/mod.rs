//! Shared helpers of the FMI conformance tests: where the FMUs are, how to bring an instance
//! into a state, deterministic input patterns and bitwise trajectories.
#![allow(dead_code)] // each test file uses a different part

pub mod calling_sequence;
pub mod rng;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use suspension_fmu::model_description::{Causality, ScalarVariable, Variability, VariableType};
use suspension_fmu_host::{Fmu, Instance, Status};

pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `target/<profile>` of the running test binary (`target/<profile>/deps/<test>-<hash>`).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps")
        .to_path_buf()
}

/// The cdylib of the code under test: cargo builds it for the tests into
/// `target/<profile>/deps/` (it copies it up to `target/<profile>/` only for `cargo build`).
pub fn current_cdylib() -> PathBuf {
    let library = profile_dir()
        .join("deps")
        .join(suspension_fmu_host::pack::LIBRARY_FILE);
    assert!(
        library.is_file(),
        "cargo did not build the cdylib {}",
        library.display()
    );
    library
}

fn modified(path: &Path) -> Option<std::time::SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// Packs every model with the crate's packager (`suspension_fmu_host::pack::pack_all`) into
/// `out_dir`, unless FMUs newer than the library are there already. Packs into a directory of
/// this process first and renames, so concurrent test processes never see half an FMU.
fn pack_into(library: &Path, out_dir: &Path) -> Vec<PathBuf> {
    let expected: Vec<PathBuf> = suspension_fmu::models::REGISTRY
        .iter()
        .map(|e| out_dir.join(format!("{}.fmu", e.info.model_identifier)))
        .collect();
    let library_time = modified(library);
    if expected
        .iter()
        .all(|p| modified(p).is_some_and(|t| Some(t) > library_time))
    {
        return expected;
    }
    let private = out_dir.join(format!(".pack-{}", std::process::id()));
    let packed = suspension_fmu_host::pack::pack_all(library, &private)
        .unwrap_or_else(|e| panic!("packing the test FMUs: {e}"));
    let moved: Vec<PathBuf> = packed
        .iter()
        .map(|p| {
            let target = out_dir.join(p.file_name().unwrap());
            std::fs::rename(p, &target).expect("move the packed FMU");
            target
        })
        .collect();
    let _ = std::fs::remove_dir_all(&private);
    moved
}

/// Every FMU under test: the crate's packager packs the cdylib that cargo built with this test
/// into `target/<profile>/test-fmu/`, so the tests always see the current code (a stale
/// `fmu/*.fmu` from an older `pack` cannot hide a regression). Panics if there is none.
pub fn fmu_paths() -> &'static [PathBuf] {
    static PATHS: OnceLock<Vec<PathBuf>> = OnceLock::new();
    PATHS.get_or_init(|| {
        let library = current_cdylib();
        let out_dir = profile_dir().join("test-fmu");
        std::fs::create_dir_all(&out_dir).unwrap();
        let built = pack_into(&library, &out_dir);
        assert!(!built.is_empty(), "no FMU to test");
        built
    })
}

/// Opens every FMU under test.
pub fn open_all() -> Vec<Fmu> {
    fmu_paths()
        .iter()
        .map(|p| Fmu::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .collect()
}

/// Opens the FMU of this model, if it is under test.
pub fn open_model(name: &str) -> Option<Fmu> {
    open_all().into_iter().find(|f| f.model_name() == name)
}

pub fn assert_ok(status: Status, what: &str) {
    assert_eq!(status, Status::Ok, "{what}");
}

/// The stop time the tests set up: the default experiment's, else 10 s.
pub fn stop_time(fmu: &Fmu) -> f64 {
    fmu.description()
        .default_experiment
        .as_ref()
        .and_then(|e| e.stop_time)
        .unwrap_or(10.0)
}

pub fn start_time(fmu: &Fmu) -> f64 {
    fmu.description()
        .default_experiment
        .as_ref()
        .and_then(|e| e.start_time)
        .unwrap_or(0.0)
}

/// A step size that reaches the stop time in 50 steps or more.
pub fn step_size(fmu: &Fmu) -> f64 {
    let span = stop_time(fmu) - start_time(fmu);
    let default = fmu
        .description()
        .default_experiment
        .as_ref()
        .and_then(|e| e.step_size)
        .unwrap_or(span / 100.0);
    default.min(span / 50.0)
}

fn vars_where(fmu: &Fmu, keep: impl Fn(&ScalarVariable) -> bool) -> Vec<ScalarVariable> {
    fmu.description()
        .variables
        .iter()
        .filter(|v| keep(v))
        .cloned()
        .collect()
}

pub fn real_inputs(fmu: &Fmu) -> Vec<ScalarVariable> {
    vars_where(fmu, |v| {
        v.causality == Causality::Input && v.variable_type == VariableType::Real
    })
}

pub fn real_outputs(fmu: &Fmu) -> Vec<ScalarVariable> {
    vars_where(fmu, |v| {
        v.causality == Causality::Output && v.variable_type == VariableType::Real
    })
}

pub fn real_parameters(fmu: &Fmu, variability: Variability) -> Vec<ScalarVariable> {
    vars_where(fmu, |v| {
        v.causality == Causality::Parameter
            && v.variability == variability
            && v.variable_type == VariableType::Real
    })
}

pub fn vrs(vars: &[ScalarVariable]) -> Vec<u32> {
    vars.iter().map(|v| v.value_reference).collect()
}

/// A value reference that no variable of the FMU has.
pub fn unknown_vr(fmu: &Fmu) -> u32 {
    fmu.description()
        .variables
        .iter()
        .map(|v| v.value_reference)
        .max()
        .unwrap_or(0)
        + 1000
}

/// Inputs that follow a smooth signal of time, a physical excitation whatever the step sizes:
/// start + nominal/10 sin(2 pi t + 1.3 j), inside [min, max] (for a quarter car's road: 0.1 m at
/// 1 Hz). The pattern of `input_values` jumps by up to 4 nominals from one step to the next,
/// whatever the step: fine for a few steps, a violent excitation over hundreds.
pub fn smooth_input_values(inputs: &[ScalarVariable], t: f64) -> Vec<f64> {
    inputs
        .iter()
        .enumerate()
        .map(|(j, v)| {
            let start = v.start_as_f64().unwrap_or(0.0);
            let nominal = v.nominal.unwrap_or(1.0).abs().max(1e-3);
            let x = start + 0.1 * nominal * (std::f64::consts::TAU * t + 1.3 * j as f64).sin();
            x.clamp(
                v.min.unwrap_or(f64::NEG_INFINITY),
                v.max.unwrap_or(f64::INFINITY),
            )
        })
        .collect()
}

/// Deterministic, varied values inside [min, max]: start + 2 nominal sin(0.37 k + 1.3 j).
pub fn input_value(v: &ScalarVariable, j: usize, k: usize) -> f64 {
    let start = v.start_as_f64().unwrap_or(0.0);
    let nominal = v.nominal.unwrap_or(1.0).abs().max(1e-3);
    let x = start + 2.0 * nominal * (0.37 * k as f64 + 1.3 * j as f64).sin();
    x.clamp(
        v.min.unwrap_or(f64::NEG_INFINITY),
        v.max.unwrap_or(f64::INFINITY),
    )
}

pub fn input_values(inputs: &[ScalarVariable], k: usize) -> Vec<f64> {
    inputs
        .iter()
        .enumerate()
        .map(|(j, v)| input_value(v, j, k))
        .collect()
}

/// Instantiated, set up with the test's start and stop time.
pub fn instantiated(fmu: &Fmu, name: &str) -> Instance {
    let instance = fmu
        .instantiate(name, false)
        .unwrap_or_else(|e| panic!("{}: {e}", fmu.model_name()));
    assert_ok(
        instance.setup_experiment(None, start_time(fmu), Some(stop_time(fmu))),
        "fmi2SetupExperiment",
    );
    instance
}

/// Initialized: in StepComplete at the start time.
pub fn initialized(fmu: &Fmu, name: &str) -> Instance {
    let instance = instantiated(fmu, name);
    assert_ok(
        instance.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
    );
    assert_ok(
        instance.exit_initialization_mode(),
        "fmi2ExitInitializationMode",
    );
    instance
}

/// One communication step from `t` with the input pattern `k`; the bits of every Real
/// output afterwards.
pub fn step_once(fmu: &Fmu, instance: &Instance, t: f64, h: f64, k: usize) -> Vec<u64> {
    let inputs = real_inputs(fmu);
    assert_ok(
        instance.set_real(&vrs(&inputs), &input_values(&inputs, k)),
        "fmi2SetReal inputs",
    );
    assert_ok(instance.do_step(t, h, true), &format!("fmi2DoStep at {t}"));
    let (status, values) = instance.get_real(&vrs(&real_outputs(fmu)));
    assert_ok(status, "fmi2GetReal outputs");
    values.iter().map(|v| v.to_bits()).collect()
}

/// Steps `steps` times from `t0` with the input pattern from index `k0` on; returns the bits
/// of every output after every step, and the time reached (`t0 + n h`, not accumulated).
pub fn run(
    fmu: &Fmu,
    instance: &Instance,
    t0: f64,
    h: f64,
    k0: usize,
    steps: usize,
) -> (Vec<u64>, f64) {
    let mut bits = Vec::new();
    let mut t = t0;
    for n in 0..steps {
        bits.extend(step_once(fmu, instance, t, h, k0 + n));
        t = t0 + (n + 1) as f64 * h;
    }
    (bits, t)
}

/// The states of the FMI 2.0 CS calling sequence a test can reach through the API.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reachable {
    Instantiated,
    InitializationMode,
    StepComplete,
    /// After fmi2DoStep returned fmi2Discard.
    StepFailed,
    Terminated,
    Error,
}

/// A fresh instance in `state`; `None` if this test knows no way to get this FMU there.
/// The Error and StepFailed states need a model-specific recipe (an initialization that must
/// fail, a step that must be discarded).
pub fn instance_in(fmu: &Fmu, state: Reachable, name: &str) -> Option<Instance> {
    match state {
        Reachable::Instantiated => Some(instantiated(fmu, name)),
        Reachable::InitializationMode => {
            let i = instantiated(fmu, name);
            assert_ok(i.enter_initialization_mode(), "fmi2EnterInitializationMode");
            Some(i)
        }
        Reachable::StepComplete => {
            let i = initialized(fmu, name);
            assert_ok(
                i.do_step(start_time(fmu), step_size(fmu), true),
                "fmi2DoStep",
            );
            Some(i)
        }
        Reachable::StepFailed => {
            let (parameter, value, input, road) = match fmu.model_name() {
                // RK4 at a 0.1 s internal step against the 13.8 Hz wheel hop diverges on a
                // road step: the step is discarded.
                "DoubleWishbone" => ("max_step", 0.1, "z_road", 0.05),
                _ => return None,
            };
            let i = instantiated(fmu, name);
            assert_ok(
                i.set_real(&[fmu.vr(parameter).unwrap()], &[value]),
                parameter,
            );
            assert_ok(i.enter_initialization_mode(), "fmi2EnterInitializationMode");
            assert_ok(i.exit_initialization_mode(), "fmi2ExitInitializationMode");
            assert_ok(i.set_real(&[fmu.vr(input).unwrap()], &[road]), input);
            let mut t = start_time(fmu);
            loop {
                match i.do_step(t, value, true) {
                    Status::Ok => t += value,
                    Status::Discard => return Some(i),
                    other => panic!("{}: fmi2DoStep returned {other:?}", fmu.model_name()),
                }
                assert!(t < stop_time(fmu), "the diverging run was never discarded");
            }
        }
        Reachable::Terminated => {
            let i = initialized(fmu, name);
            assert_ok(i.terminate(), "fmi2Terminate");
            Some(i)
        }
        Reachable::Error => {
            let design = error_design(fmu.model_name())?;
            let i = instantiated(fmu, name);
            into_error(fmu, &i, design);
            Some(i)
        }
    }
}

/// Parameters (each inside its declared range) for which this model's initialization must fail:
/// fmi2ExitInitializationMode returns fmi2Error and the instance is in the Error state.
pub fn error_design(model: &str) -> Option<&'static [(&'static str, f64)]> {
    Some(match model {
        // current_min above current_max: no valve range.
        "CvsaDamper" => &[("current_min", 1.9)],
        // 1500 kg on the design spring: the static equilibrium lies beyond the travel
        // the spring carries (the m1 = 2610 kg case, inside the narrowed range).
        "DoubleWishbone" => &[("m1", 1500.0)],
        // All four corners on the centre line: no roll, no modal transform.
        "SuspensionController" => &[("y_FL", 0.0), ("y_FR", 0.0), ("y_RL", 0.0), ("y_RR", 0.0)],
        // An hour of scaled white noise at 1 ms: more samples than the scaling's pass over
        // the run takes.
        "FourPosterRoad" => &[("run_length", 3600.0), ("noise_interval", 1e-3)],
        // The embedded scaled road of an hour at 10 us: more samples than its generator scales (refused
        // at once; the softest springs, 1 kN/m, also fail, but only after 0.3 s of Newton
        // iterations, which fmi_memory's 1200 cycles per model cannot afford).
        "CarPlant" | "SemiActiveCar" => &[("run_length", 3600.0), ("noise_interval", 1e-5)],
        _ => return None,
    })
}

/// Sets `design` on an instance in Instantiated and initializes it, which must fail with
/// fmi2Error at fmi2ExitInitializationMode.
pub fn into_error(fmu: &Fmu, instance: &Instance, design: &[(&str, f64)]) {
    for &(parameter, value) in design {
        assert_ok(
            instance.set_real(&[fmu.vr(parameter).unwrap()], &[value]),
            &format!("set {parameter}"),
        );
    }
    assert_ok(
        instance.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
    );
    assert_eq!(instance.exit_initialization_mode(), Status::Error);
}

/// Resident set size of this process in KiB (`VmRSS` of `/proc/self/status`, which is the
/// resident page count of `/proc/self/statm` times the page size).
pub fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|rest| rest.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status")
}
