//! FMI 2.0 Co-Simulation conformance of every FMU under test, driven through the Rust host:
//! calling sequence, state table, instantiation, resource locations, logging, time handling,
//! value checks and fmi2Reset.

mod common;

use common::calling_sequence::{ALL_FUNCTIONS, F, standard_allows};
use common::*;
use suspension_fmu::model_description::Variability;
use suspension_fmu_host::{CallbackSet, Fmu, FmuState, FmuType, Instance, Status, StatusKind};

#[test]
fn the_normal_calling_sequence_succeeds_with_finite_outputs() {
    for fmu in open_all() {
        assert_eq!(fmu.api().version(), "2.0", "{}", fmu.model_name());
        assert_eq!(fmu.api().types_platform(), "default");
        let instance = initialized(&fmu, "normal");
        let outputs = vrs(&real_outputs(&fmu));
        assert!(
            !outputs.is_empty(),
            "{} has no Real output",
            fmu.model_name()
        );
        let (status, values) = instance.get_real(&outputs);
        assert_ok(status, "fmi2GetReal after initialization");
        assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
        let h = step_size(&fmu);
        let steps = ((stop_time(&fmu) - start_time(&fmu)) / h).round() as usize;
        let (bits, t) = run(&fmu, &instance, start_time(&fmu), h, 0, steps);
        assert!(bits.iter().all(|&b| f64::from_bits(b).is_finite()));
        assert!((t - stop_time(&fmu)).abs() < 1e-9);
        let (status, last) = instance.get_real_status(StatusKind::LastSuccessfulTime);
        assert_ok(status, "fmi2GetRealStatus(fmi2LastSuccessfulTime)");
        assert_eq!(
            last,
            stop_time(&fmu),
            "the steps must end exactly on stopTime"
        );
        assert_ok(instance.terminate(), "fmi2Terminate");
        let (status, values) = instance.get_real(&outputs);
        assert_ok(status, "fmi2GetReal after fmi2Terminate");
        assert!(values.iter().all(|v| v.is_finite()));
        // Dropping the instance calls fmi2FreeInstance.
    }
}

// ----- the state table -------------------------------------------------------------------

/// Calls `f` with plausible arguments (so that only the state makes it illegal).
fn call(fmu: &Fmu, instance: &Instance, f: F) -> Status {
    let inputs = real_inputs(fmu);
    let outputs = real_outputs(fmu);
    let input: Vec<u32> = vrs(&inputs).into_iter().take(1).collect();
    let input_value: Vec<f64> = inputs
        .iter()
        .take(1)
        .map(|v| v.start_as_f64().unwrap_or(0.0))
        .collect();
    let output: Vec<u32> = vrs(&outputs).into_iter().take(1).collect();
    let t = start_time(fmu);
    match f {
        F::SetDebugLogging => instance.set_debug_logging(true, &[]),
        F::SetupExperiment => instance.setup_experiment(None, t, Some(stop_time(fmu))),
        F::EnterInitializationMode => instance.enter_initialization_mode(),
        F::ExitInitializationMode => instance.exit_initialization_mode(),
        F::Terminate => instance.terminate(),
        F::Reset => instance.reset(),
        F::GetReal => instance.get_real(&output).0,
        F::GetInteger => instance.get_integer(&[]).0,
        F::GetBoolean => instance.get_boolean(&[]).0,
        F::GetString => instance.get_string(&[]).0,
        F::SetReal => instance.set_real(&input, &input_value),
        F::SetInteger => instance.set_integer(&[], &[]),
        F::SetBoolean => instance.set_boolean(&[], &[]),
        F::SetString => instance.set_string(&[], &[]),
        F::GetFmuState => instance.get_fmu_state(&mut FmuState::null()),
        F::SetFmuState => instance.set_fmu_state(FmuState::null()),
        F::FreeFmuState => instance.free_fmu_state(&mut FmuState::null()),
        F::SerializedFmuStateSize => instance.serialized_fmu_state_size(FmuState::null()).0,
        F::SerializeFmuState => instance.serialize_fmu_state(FmuState::null()).0,
        F::DeSerializeFmuState => instance.deserialize_fmu_state(&[], &mut FmuState::null()),
        F::GetDirectionalDerivative => {
            let seed = vec![1.0; input.len()];
            instance
                .get_directional_derivative(&output, &input, &seed)
                .0
        }
        F::SetRealInputDerivatives => instance.set_real_input_derivatives(
            &input,
            &vec![1; input.len()],
            &vec![0.0; input.len()],
        ),
        F::GetRealOutputDerivatives => {
            instance
                .get_real_output_derivatives(&output, &vec![1; output.len()])
                .0
        }
        F::DoStep => instance.do_step(t, step_size(fmu), true),
        F::CancelStep => instance.cancel_step(),
        F::GetStatus => instance.get_status(StatusKind::DoStepStatus).0,
        F::GetRealStatus => instance.get_real_status(StatusKind::LastSuccessfulTime).0,
        F::GetIntegerStatus => instance.get_integer_status(StatusKind::DoStepStatus).0,
        F::GetBooleanStatus => instance.get_boolean_status(StatusKind::Terminated).0,
        F::GetStringStatus => instance.get_string_status(StatusKind::PendingStatus).0,
    }
}

#[test]
fn every_illegal_call_of_the_state_table_returns_fmi2error() {
    use Reachable::*;
    for fmu in open_all() {
        let mut checked = 0;
        for state in [
            Instantiated,
            InitializationMode,
            StepComplete,
            Terminated,
            Error,
        ] {
            assert!(
                instance_in(&fmu, state, "probe").is_some(),
                "{}: no recipe for state {state:?}",
                fmu.model_name()
            );
            for f in ALL_FUNCTIONS {
                if standard_allows(f, state) {
                    continue;
                }
                let instance = instance_in(&fmu, state, "illegal").unwrap();
                instance.clear_log();
                let status = call(&fmu, &instance, f);
                assert_eq!(
                    status,
                    Status::Error,
                    "{}: {f:?} in state {state:?} must return fmi2Error",
                    fmu.model_name()
                );
                assert!(
                    instance.log().iter().any(|r| r.status == Status::Error),
                    "{}: {f:?} in {state:?}: the error must be logged",
                    fmu.model_name()
                );
                checked += 1;
            }
        }
        // 41 illegal calls in the four states every FMU reaches, 16 more in Error.
        assert!(checked >= 41, "only {checked} illegal calls checked");
    }
}

#[test]
fn illegal_calls_change_nothing() {
    for fmu in open_all() {
        // A doStep before initialization does not start the clock.
        let instance = instantiated(&fmu, "early");
        assert_eq!(
            instance.do_step(start_time(&fmu), step_size(&fmu), true),
            Status::Error
        );
        assert_ok(instance.enter_initialization_mode(), "enter");
        assert_ok(instance.exit_initialization_mode(), "exit");
        let (status, t) = instance.get_real_status(StatusKind::LastSuccessfulTime);
        assert_ok(status, "fmi2GetRealStatus");
        assert_eq!(t, start_time(&fmu));
        // After termination no step is possible, reading still is.
        assert_ok(instance.terminate(), "terminate");
        assert_eq!(instance.do_step(t, step_size(&fmu), true), Status::Error);
        assert_ok(
            instance.get_real(&vrs(&real_outputs(&fmu))).0,
            "read after terminate",
        );
    }
}

// ----- fmi2Instantiate ---------------------------------------------------------------------

#[test]
fn a_wrong_guid_gives_null_and_a_logged_error() {
    for fmu in open_all() {
        let mut args = fmu.instantiate_args("wrong guid", false);
        args.guid = Some("{00000000-0000-0000-0000-000000000000}".to_string());
        assert!(fmu.instantiate_raw(&args).is_none(), "{}", fmu.model_name());
        let records = args.log.records();
        let error = records
            .iter()
            .find(|r| r.status == Status::Error)
            .unwrap_or_else(|| panic!("no error logged: {records:?}"));
        assert_eq!(error.instance, "wrong guid");
        assert!(!error.message.is_empty() && !error.category.is_empty());
        assert!(error.message.contains("GUID"), "{}", error.message);

        let mut args = fmu.instantiate_args("null guid", false);
        args.guid = None;
        assert!(fmu.instantiate_raw(&args).is_none());
    }
}

#[test]
fn model_exchange_and_unknown_types_give_null() {
    for fmu in open_all() {
        for fmu_type in [
            FmuType::ModelExchange,
            FmuType::Raw(2),
            FmuType::Raw(u32::MAX),
        ] {
            let mut args = fmu.instantiate_args("wrong type", false);
            args.fmu_type = fmu_type;
            assert!(fmu.instantiate_raw(&args).is_none(), "{fmu_type:?}");
            assert!(args.log.records().iter().any(|r| r.status == Status::Error));
        }
    }
}

#[test]
fn null_callbacks_or_names_give_null() {
    for fmu in open_all() {
        for callbacks in [CallbackSet::NullStruct, CallbackSet::NullLogger] {
            let mut args = fmu.instantiate_args("no callbacks", false);
            args.callbacks = callbacks;
            assert!(fmu.instantiate_raw(&args).is_none(), "{callbacks:?}");
        }
        for name in [None, Some(String::new())] {
            let mut args = fmu.instantiate_args("", false);
            args.name = name.clone();
            assert!(
                fmu.instantiate_raw(&args).is_none(),
                "instanceName {name:?}"
            );
        }
        // Still instantiable afterwards.
        drop(initialized(&fmu, "after the failures"));
    }
}

/// FMI 2.0, 2.1.5: with canNotUseMemoryManagementFunctions="true" the FMU does not use
/// allocateMemory/freeMemory and a host may pass NULL for them. Such an instance runs exactly
/// like one given calloc/free, without a warning.
#[test]
fn null_memory_callbacks_are_accepted_as_the_description_declares() {
    for fmu in open_all() {
        let cs = fmu.description().co_simulation.as_ref().unwrap();
        assert!(
            cs.can_not_use_memory_management_functions,
            "{} must declare canNotUseMemoryManagementFunctions",
            fmu.model_name()
        );
        let mut args = fmu.instantiate_args("no memory callbacks", false);
        args.callbacks = CallbackSet::NullMemory;
        let without = fmu.instantiate_raw(&args).unwrap_or_else(|| {
            panic!(
                "{}: fmi2Instantiate returned NULL: {:?}",
                fmu.model_name(),
                args.log.messages()
            )
        });
        assert_ok(
            without.setup_experiment(None, start_time(&fmu), Some(stop_time(&fmu))),
            "fmi2SetupExperiment",
        );
        assert_ok(without.enter_initialization_mode(), "enter initialization");
        assert_ok(without.exit_initialization_mode(), "exit initialization");
        let with = initialized(&fmu, "calloc and free");
        let (t0, h) = (start_time(&fmu), step_size(&fmu));
        let (bits_without, _) = run(&fmu, &without, t0, h, 0, 20);
        let (bits_with, _) = run(&fmu, &with, t0, h, 0, 20);
        assert_eq!(bits_without, bits_with, "{}", fmu.model_name());
        assert_ok(without.terminate(), "fmi2Terminate");
        let complaints: Vec<_> = without
            .log()
            .into_iter()
            .filter(|r| r.status != Status::Ok)
            .collect();
        assert!(complaints.is_empty(), "{complaints:?}");
    }
}

/// Every spelling of the resource location instantiates and simulates without warnings.
#[test]
fn every_resource_location_spelling_instantiates() {
    for fmu in open_all() {
        // A copy of the extracted FMU in a directory whose name needs percent-encoding.
        let base = std::env::temp_dir().join(format!(
            "sfmu host test {}-{} (é)",
            std::process::id(),
            fmu.model_name()
        ));
        let copy = base.join("extracted fmu");
        copy_dir(fmu.extracted_dir(), &copy);
        std::fs::create_dir_all(copy.join("resources")).unwrap();
        let resources = copy.join("resources");
        let plain = resources.to_str().unwrap().to_string();
        let encoded = suspension_fmu_host::uri::path_to_file_uri(&resources);
        assert!(
            encoded.contains("%20") && encoded.contains("%C3%A9"),
            "{encoded}"
        );
        let spellings = [
            Some(fmu.resource_uri()),
            Some(encoded.clone()),
            Some(encoded.replacen("file:///", "file:/", 1)),
            Some(encoded.replacen("file:///", "file://localhost/", 1)),
            Some(format!("{encoded}/")),
            None,
        ];
        for location in spellings {
            let mut args = fmu.instantiate_args("resources", true);
            args.resource_location = location.clone();
            let instance = fmu
                .instantiate_raw(&args)
                .unwrap_or_else(|| panic!("{location:?}: NULL; log {:?}", args.log.messages()));
            assert_ok(
                instance.setup_experiment(None, start_time(&fmu), None),
                "setup",
            );
            assert_ok(instance.enter_initialization_mode(), "enter");
            assert_ok(instance.exit_initialization_mode(), "exit");
            assert_ok(
                instance.do_step(start_time(&fmu), step_size(&fmu), true),
                "step",
            );
            if location.is_some() {
                let complaints: Vec<_> = instance
                    .log()
                    .into_iter()
                    .filter(|r| r.status != Status::Ok)
                    .collect();
                assert!(complaints.is_empty(), "{location:?}: {complaints:?}");
            }
        }
        let _ = plain;
        std::fs::remove_dir_all(&base).unwrap();
    }
}

fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

// ----- logging -------------------------------------------------------------------------------

#[test]
fn the_logger_receives_messages_with_category_and_instance_name() {
    for fmu in open_all() {
        let instance = fmu.instantiate("logged instance", true).unwrap();
        assert_ok(instance.set_debug_logging(true, &[]), "all categories");
        assert_ok(
            instance.setup_experiment(None, start_time(&fmu), None),
            "setup",
        );
        assert_ok(instance.enter_initialization_mode(), "enter");
        assert_ok(instance.exit_initialization_mode(), "exit");
        assert_ok(
            instance.do_step(start_time(&fmu), step_size(&fmu), true),
            "step",
        );
        assert_eq!(instance.do_step(-1.0, 0.1, true), Status::Error);
        let log = instance.log();
        assert!(!log.is_empty(), "{}: nothing logged", fmu.model_name());
        let declared: Vec<&str> = fmu
            .description()
            .log_categories
            .iter()
            .map(|c| c.name.as_str())
            .collect();
        for record in &log {
            assert_eq!(record.instance, "logged instance", "{record:?}");
            assert!(!record.category.is_empty(), "{record:?}");
            if !declared.is_empty() {
                assert!(declared.contains(&record.category.as_str()), "{record:?}");
            }
        }
        assert!(
            log.iter()
                .any(|r| r.status == Status::Error && r.message.contains("fmi2DoStep")),
            "{log:?}"
        );
        // Off: no more OK messages, errors still arrive.
        instance.clear_log();
        assert_ok(instance.set_debug_logging(false, &[]), "logging off");
        assert_ok(
            instance.do_step(start_time(&fmu) + step_size(&fmu), step_size(&fmu), true),
            "step",
        );
        assert!(
            instance.log().iter().all(|r| r.status != Status::Ok),
            "{:?}",
            instance.log()
        );
    }
}

#[test]
fn printf_directives_arrive_verbatim_and_unknown_categories_are_errors() {
    for fmu in open_all() {
        let name = "inst %s %d %n %%";
        let instance = fmu.instantiate(name, true).unwrap();
        let evil = "cat %s %d %n %p %%";
        assert_eq!(instance.set_debug_logging(true, &[evil]), Status::Error);
        let log = instance.log();
        let record = log
            .iter()
            .find(|r| r.status == Status::Error)
            .unwrap_or_else(|| panic!("no error logged: {log:?}"));
        assert_eq!(record.instance, name);
        assert!(record.message.contains(evil), "{}", record.message);
        // Longer than the shim's 1 KiB buffer.
        let long = format!("x{}%s%n", "y".repeat(3000));
        instance.clear_log();
        assert_eq!(instance.set_debug_logging(true, &[&long]), Status::Error);
        assert!(instance.log().iter().any(|r| r.message.contains(&long)));
        // A known category is accepted.
        if let Some(category) = fmu.description().log_categories.first() {
            assert_ok(
                instance.set_debug_logging(true, &[&category.name]),
                "known category",
            );
        }
    }
}

// ----- time ----------------------------------------------------------------------------------

#[test]
fn wrong_communication_points_and_step_sizes_are_errors() {
    for fmu in open_all() {
        let instance = initialized(&fmu, "time");
        let t0 = start_time(&fmu);
        let h = step_size(&fmu);
        for (t, step) in [
            (t0 + h, h),
            (t0 - h, h),
            (t0 + 0.5 * h, h),
            (f64::NAN, h),
            (t0, 0.0),
            (t0, -h),
            (t0, -0.0),
            (t0, f64::NAN),
            (t0, f64::INFINITY),
        ] {
            assert_eq!(
                instance.do_step(t, step, true),
                Status::Error,
                "{}: doStep({t}, {step})",
                fmu.model_name()
            );
            let (status, last) = instance.get_real_status(StatusKind::LastSuccessfulTime);
            assert_ok(status, "fmi2GetRealStatus");
            assert_eq!(last, t0, "a rejected step must not move the time");
        }
        assert_ok(instance.do_step(t0, h, true), "a correct step afterwards");
    }
}

#[test]
fn accumulated_time_lands_exactly_on_stop_time() {
    for fmu in open_all() {
        let instance = fmu.instantiate("accumulate", false).unwrap();
        assert_ok(
            instance.setup_experiment(None, 0.0, Some(1.0)),
            "setup 0..1",
        );
        assert_ok(instance.enter_initialization_mode(), "enter");
        assert_ok(instance.exit_initialization_mode(), "exit");
        let mut t = 0.0;
        for _ in 0..10 {
            let status = instance.do_step(t, 0.1, true);
            let log = instance.log();
            assert_ok(
                status,
                &format!("{}: step at {t}: {log:?}", fmu.model_name()),
            );
            t += 0.1;
        }
        assert_ne!(t, 1.0, "the host's accumulated time is not 1.0 exactly");
        let (status, last) = instance.get_real_status(StatusKind::LastSuccessfulTime);
        assert_ok(status, "fmi2GetRealStatus");
        assert_eq!(last, 1.0, "LastSuccessfulTime {last:e}");
        // Past stopTime.
        assert_eq!(instance.do_step(1.0, 0.1, true), Status::Error);
        assert_eq!(instance.do_step(t, 1e-6, true), Status::Error);
        let instance = fmu.instantiate("overshoot", false).unwrap();
        assert_ok(instance.setup_experiment(None, 0.0, Some(1.0)), "setup");
        assert_ok(instance.enter_initialization_mode(), "enter");
        assert_ok(instance.exit_initialization_mode(), "exit");
        assert_eq!(instance.do_step(0.0, 1.001, true), Status::Error);
        assert_ok(instance.do_step(0.0, 1.0, true), "exactly to stopTime");
    }
}

#[test]
fn variable_communication_step_sizes_work() {
    for fmu in open_all() {
        let cs = fmu.description().co_simulation.clone().unwrap();
        assert!(
            cs.can_handle_variable_communication_step_size,
            "{}: canHandleVariableCommunicationStepSize",
            fmu.model_name()
        );
        let instance = fmu.instantiate("variable steps", false).unwrap();
        assert_ok(instance.setup_experiment(None, 0.0, Some(1.0)), "setup");
        assert_ok(instance.enter_initialization_mode(), "enter");
        assert_ok(instance.exit_initialization_mode(), "exit");
        let inputs = real_inputs(&fmu);
        let outputs = vrs(&real_outputs(&fmu));
        let sizes = [1e-4, 1e-2, 0.05, 1e-4, 0.05, 1e-2];
        let mut t = 0.0;
        let mut k = 0;
        while t + 0.05 < 1.0 {
            let h = sizes[k % sizes.len()];
            assert_ok(
                instance.set_real(&vrs(&inputs), &smooth_input_values(&inputs, t)),
                "inputs",
            );
            assert_ok(
                instance.do_step(t, h, true),
                &format!("{}: step {h} at {t}", fmu.model_name()),
            );
            t += h;
            k += 1;
            let (status, last) = instance.get_real_status(StatusKind::LastSuccessfulTime);
            assert_ok(status, "status");
            assert_eq!(last, t, "time after a step of {h}");
            let (status, values) = instance.get_real(&outputs);
            assert_ok(status, "outputs");
            assert!(values.iter().all(|v| v.is_finite()));
        }
        assert!(k > 30);
        assert_ok(instance.do_step(t, 1.0 - t, true), "the rest to stopTime");
        assert_eq!(
            instance.get_real_status(StatusKind::LastSuccessfulTime).1,
            1.0
        );
    }
}

// ----- values --------------------------------------------------------------------------------

/// Values each variable must refuse: NaN, ±inf and just outside [min, max].
fn refused_values(v: &suspension_fmu::model_description::ScalarVariable) -> Vec<f64> {
    let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    if let Some(max) = v.max.filter(|m| m.is_finite()) {
        values.push(max + (max.abs() * 1e-6).max(1e-6));
    }
    if let Some(min) = v.min.filter(|m| m.is_finite()) {
        values.push(min - (min.abs() * 1e-6).max(1e-6));
    }
    values
}

#[test]
fn non_finite_and_out_of_range_values_are_refused_and_change_nothing() {
    for fmu in open_all() {
        let instance = initialized(&fmu, "values");
        let mut settable = real_inputs(&fmu);
        settable.extend(real_parameters(&fmu, Variability::Tunable));
        let t0 = start_time(&fmu);
        let h = step_size(&fmu);
        let mut t = t0;
        for v in &settable {
            let vr = [v.value_reference];
            let (_, before) = instance.get_real(&vr);
            for bad in refused_values(v) {
                assert_eq!(
                    instance.set_real(&vr, &[bad]),
                    Status::Error,
                    "{}: {} = {bad}",
                    fmu.model_name(),
                    v.name
                );
                let (status, after) = instance.get_real(&vr);
                assert_ok(status, "read back");
                assert_eq!(
                    after[0].to_bits(),
                    before[0].to_bits(),
                    "{} changed",
                    v.name
                );
                // A refused value in a batch with a good one: nothing of the batch is stored.
                if let Some(other) = settable
                    .iter()
                    .find(|o| o.value_reference != v.value_reference)
                {
                    let ovr = [other.value_reference];
                    let (_, other_before) = instance.get_real(&ovr);
                    let good = input_value(other, 0, 3);
                    assert_eq!(
                        instance
                            .set_real(&[other.value_reference, v.value_reference], &[good, bad]),
                        Status::Error
                    );
                    assert_eq!(
                        instance.get_real(&ovr).1[0].to_bits(),
                        other_before[0].to_bits()
                    );
                }
            }
            assert_ok(instance.do_step(t, h, true), "still steps");
            t += h;
        }
        // Parameters before initialization, read back in initialization mode.
        let fresh = instantiated(&fmu, "parameters");
        let fixed = real_parameters(&fmu, Variability::Fixed);
        for v in &fixed {
            for bad in refused_values(v) {
                assert_eq!(
                    fresh.set_real(&[v.value_reference], &[bad]),
                    Status::Error,
                    "{}",
                    v.name
                );
            }
        }
        assert_ok(fresh.enter_initialization_mode(), "enter");
        for v in &fixed {
            let (status, value) = fresh.get_real(&[v.value_reference]);
            assert_ok(status, "read");
            assert_eq!(Some(value[0]), v.start_as_f64(), "{}", v.name);
        }
        assert_ok(fresh.exit_initialization_mode(), "exit");
    }
}

#[test]
fn unknown_value_references_are_errors() {
    for fmu in open_all() {
        let instance = initialized(&fmu, "unknown vr");
        let bad = unknown_vr(&fmu);
        assert_eq!(instance.get_real(&[bad]).0, Status::Error);
        assert_eq!(instance.set_real(&[bad], &[0.0]), Status::Error);
        assert_eq!(instance.get_integer(&[bad]).0, Status::Error);
        assert_eq!(instance.set_integer(&[bad], &[0]), Status::Error);
        assert_eq!(instance.get_boolean(&[bad]).0, Status::Error);
        assert_eq!(instance.set_boolean(&[bad], &[true]), Status::Error);
        assert_eq!(instance.get_string(&[bad]).0, Status::Error);
        assert_eq!(instance.set_string(&[bad], &["x"]), Status::Error);
        let outputs = vrs(&real_outputs(&fmu));
        assert_eq!(instance.get_real(&[outputs[0], bad]).0, Status::Error);
        // A Real value reference used as another type.
        if fmu.description().variables.iter().all(|v| {
            v.value_reference != outputs[0]
                || v.variable_type == suspension_fmu::model_description::VariableType::Real
        }) {
            assert_eq!(instance.get_integer(&[outputs[0]]).0, Status::Error);
        }
        assert_ok(
            instance.do_step(start_time(&fmu), step_size(&fmu), true),
            "still steps",
        );
    }
}

#[test]
fn outputs_and_fixed_parameters_cannot_be_set_after_initialization() {
    for fmu in open_all() {
        let instance = initialized(&fmu, "read only");
        for v in real_outputs(&fmu) {
            let vr = [v.value_reference];
            let before = instance.get_real(&vr).1[0];
            assert_eq!(
                instance.set_real(&vr, &[1.0]),
                Status::Error,
                "output {}",
                v.name
            );
            assert_eq!(instance.get_real(&vr).1[0].to_bits(), before.to_bits());
        }
        for v in real_parameters(&fmu, Variability::Fixed) {
            let vr = [v.value_reference];
            let before = instance.get_real(&vr).1[0];
            let legal = input_value(&v, 1, 1);
            assert_eq!(
                instance.set_real(&vr, &[legal]),
                Status::Error,
                "fixed {}",
                v.name
            );
            assert_eq!(instance.get_real(&vr).1[0].to_bits(), before.to_bits());
        }
        assert_ok(
            instance.do_step(start_time(&fmu), step_size(&fmu), true),
            "still steps",
        );
    }
}

// ----- fmi2Reset -----------------------------------------------------------------------------

#[test]
fn reset_reruns_bit_identically() {
    for fmu in open_all() {
        let instance = initialized(&fmu, "reset");
        let h = step_size(&fmu);
        let (first, _) = run(&fmu, &instance, start_time(&fmu), h, 0, 40);
        for _ in 0..2 {
            assert_ok(instance.reset(), "fmi2Reset");
            // Back in Instantiated: no step before initialization.
            assert_eq!(instance.do_step(start_time(&fmu), h, true), Status::Error);
            assert_ok(
                instance.setup_experiment(None, start_time(&fmu), Some(stop_time(&fmu))),
                "setup",
            );
            assert_ok(instance.enter_initialization_mode(), "enter");
            assert_ok(instance.exit_initialization_mode(), "exit");
            let (again, _) = run(&fmu, &instance, start_time(&fmu), h, 0, 40);
            assert_eq!(
                first,
                again,
                "{}: rerun after fmi2Reset differs",
                fmu.model_name()
            );
        }
        // Reset also restores parameters to their start values.
        let tunable = real_parameters(&fmu, Variability::Tunable);
        if let Some(p) = tunable.first() {
            let vr = [p.value_reference];
            let changed = input_value(p, 2, 5);
            assert_ok(instance.set_real(&vr, &[changed]), "tune");
            assert_ok(instance.reset(), "reset");
            assert_ok(instance.enter_initialization_mode(), "enter");
            assert_eq!(
                Some(instance.get_real(&vr).1[0]),
                p.start_as_f64(),
                "{}",
                p.name
            );
        }
        // Reset from Terminated.
        let instance = initialized(&fmu, "reset after terminate");
        assert_ok(instance.terminate(), "terminate");
        assert_ok(instance.reset(), "reset from Terminated");
    }
}

#[test]
fn setup_experiment_refuses_impossible_times_and_tolerances() {
    for fmu in open_all() {
        let instance = fmu.instantiate("setup", false).unwrap();
        for (tolerance, start, stop) in [
            (None, f64::NAN, None),
            (None, f64::INFINITY, None),
            (None, 1.0, Some(0.5)),
            (None, 0.0, Some(f64::NAN)),
            (Some(0.0), 0.0, None),
            (Some(-1e-6), 0.0, None),
            (Some(f64::NAN), 0.0, None),
        ] {
            assert_eq!(
                instance.setup_experiment(tolerance, start, stop),
                Status::Error,
                "{}: setup({tolerance:?}, {start}, {stop:?})",
                fmu.model_name()
            );
        }
        // A non-zero start time is honoured.
        assert_ok(
            instance.setup_experiment(Some(1e-6), 2.5, Some(3.0)),
            "setup",
        );
        assert_ok(instance.enter_initialization_mode(), "enter");
        assert_ok(instance.exit_initialization_mode(), "exit");
        assert_eq!(instance.do_step(0.0, 0.1, true), Status::Error);
        assert_ok(instance.do_step(2.5, 0.5, true), "2.5 -> 3.0");
        assert_eq!(
            instance.get_real_status(StatusKind::LastSuccessfulTime).1,
            3.0
        );
    }
}
