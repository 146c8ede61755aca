//! The life-cycle calls: fmi2Instantiate, fmi2SetDebugLogging, fmi2SetupExperiment, Enter and
//! Exit Initialization Mode, fmi2Terminate and fmi2Reset.
use super::*;
use std::ffi::{CString, c_char, c_int};
use suspension_fmu_host::{CallbackSet, FmuType, InstantiateArgs, Log};

fn time_value(arg: &TimeArg) -> f64 {
    match *arg {
        TimeArg::Value(x) => x,
        TimeArg::Nan => f64::NAN,
        TimeArg::Inf => f64::INFINITY,
        TimeArg::NegInf => f64::NEG_INFINITY,
    }
}

impl World<'_> {
    pub(super) fn set_debug_logging(
        &mut self,
        at: Site,
        on: i32,
        categories: &[CategoryArg],
        null_array: bool,
    ) -> Result<Status, String> {
        let facts = self.facts_of(at.slot);
        let names: Vec<Option<CString>> = categories
            .iter()
            .map(|c| match c {
                CategoryArg::Declared(k) if !facts.categories.is_empty() => Some(
                    CString::new(
                        facts.categories[usize::from(*k) % facts.categories.len()].as_str(),
                    )
                    .unwrap(),
                ),
                CategoryArg::NullString => None,
                _ => Some(CString::new("noSuchCategory").unwrap()),
            })
            .collect();
        let pointers: Vec<*const c_char> = names
            .iter()
            .map(|n| n.as_ref().map_or(std::ptr::null(), |n| n.as_ptr()))
            .collect();
        // SAFETY: arrays of the lengths given (or NULL).
        let status = raw(unsafe {
            (self.api().set_debug_logging)(
                at.c,
                on,
                pointers.len(),
                ptr_or_null(&pointers, null_array),
            )
        });
        if !at.allowed {
            return refused(status);
        }
        let valid = (!null_array || pointers.is_empty())
            && categories.iter().all(|c| match c {
                CategoryArg::Declared(_) => !facts.categories.is_empty(),
                _ => false,
            });
        let want = if valid { Status::Ok } else { Status::Error };
        expect(status, &[want], "fmi2SetDebugLogging")?;
        Ok(status)
    }

    pub(super) fn setup_experiment(
        &mut self,
        at: Site,
        tolerance: Option<&TimeArg>,
        start: &TimeArg,
        stop: Option<&TimeArg>,
    ) -> Result<Status, String> {
        let tol = tolerance.map(time_value);
        let start = time_value(start);
        // The stop time is relative to the start (a negative offset is a bad stop time).
        let stop = stop.map(|s| start + time_value(s));
        // SAFETY: plain values.
        let status = raw(unsafe {
            (self.api().setup_experiment)(
                at.c,
                c_int::from(tol.is_some()),
                tol.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        });
        if !at.allowed {
            return refused(status);
        }
        let valid = start.is_finite()
            && tol.is_none_or(|t| t.is_finite() && t > 0.0)
            && stop.is_none_or(|s| s.is_finite() && s >= start);
        if !valid {
            expect(status, &[Status::Error], "fmi2SetupExperiment of bad times")?;
            return Ok(status);
        }
        expect(status, &[Status::Ok], "fmi2SetupExperiment")?;
        let now = &mut self.shadow(at.live()).now;
        now.time = start;
        now.last_successful = start;
        now.stop = stop;
        Ok(status)
    }

    /// fmi2EnterInitializationMode, fmi2Terminate or fmi2Reset.
    pub(super) fn life_cycle(&mut self, at: Site, call: &Call) -> Result<Status, String> {
        let api = self.api();
        let f = match call {
            Call::EnterInitializationMode(_) => api.enter_initialization_mode,
            Call::Terminate(_) => api.terminate,
            _ => api.reset,
        };
        // SAFETY: the instance is the only argument.
        let status = raw(unsafe { f(at.c) });
        if !at.allowed {
            return refused(status);
        }
        expect(status, &[Status::Ok], "life-cycle call")?;
        let bench = self.bench;
        let shadow = self.shadow(at.live());
        match call {
            Call::EnterInitializationMode(_) => shadow.now.state = Reachable::InitializationMode,
            Call::Terminate(_) => shadow.now.state = Reachable::Terminated,
            _ => {
                let model = shadow.model;
                shadow.now = Snapshot::instantiated(&bench.facts[model]);
            }
        }
        Ok(status)
    }

    pub(super) fn exit_initialization_mode(&mut self, at: Site) -> Result<Status, String> {
        // SAFETY: the instance is the only argument.
        let status = raw(unsafe { (self.api().exit_initialization_mode)(at.c) });
        if !at.allowed {
            return refused(status);
        }
        let k = at.live();
        let modified = self.shadow(k).now.modified;
        match status {
            Status::Ok => self.shadow(k).now.state = Reachable::StepComplete,
            Status::Error if modified => {
                let probed = self.probe(at.c)?;
                if probed != Reachable::Error {
                    return fail(format!(
                        "failed fmi2ExitInitializationMode left the instance in {probed:?}"
                    ));
                }
                self.shadow(k).now.state = Reachable::Error;
            }
            other => {
                return fail(format!(
                    "fmi2ExitInitializationMode returned {other} (parameters modified: {modified})"
                ));
            }
        }
        Ok(status)
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn instantiate(
        &mut self,
        name: &NameArg,
        fmu_type: u32,
        guid: &GuidArg,
        resources: bool,
        callbacks: &CallbacksArg,
        logging: bool,
    ) -> Check {
        let Some(k) = self.free_slot() else {
            return Ok(());
        };
        let fmu = self.fmu();
        let other = (self.primary + 1) % self.bench.fmus.len();
        let (guid_text, model) = match guid {
            GuidArg::Own => (Some(fmu.guid().to_string()), Some(self.primary)),
            GuidArg::Other => (Some(self.bench.facts[other].guid.clone()), Some(other)),
            GuidArg::Garbage => (Some("{00000000-not-a-guid}".to_string()), None),
            GuidArg::Null => (None, None),
        };
        let args = InstantiateArgs {
            name: match name {
                NameArg::Normal => Some(format!("random {k}")),
                NameArg::Empty => Some(String::new()),
                NameArg::Null => None,
                NameArg::Percent => Some("%s%n%d%%".to_string()),
                NameArg::Long => Some("n".repeat(10_000)),
            },
            fmu_type: FmuType::Raw(fmu_type),
            guid: guid_text,
            resource_location: Some(if resources {
                fmu.resource_uri()
            } else {
                "http://no.such/place".to_string()
            }),
            callbacks: match callbacks {
                CallbacksArg::Standard => CallbackSet::Standard,
                CallbacksArg::NullStruct => CallbackSet::NullStruct,
                CallbacksArg::NullLogger => CallbackSet::NullLogger,
                CallbacksArg::NullMemory => CallbackSet::NullMemory,
            },
            visible: false,
            logging_on: logging,
            log: Log::new(),
        };
        let instance = fmu.instantiate_raw(&args);
        self.calls += 1;
        let has_logger = matches!(callbacks, CallbacksArg::Standard | CallbacksArg::NullMemory);
        let valid = has_logger
            && matches!(name, NameArg::Normal | NameArg::Percent | NameArg::Long)
            && fmu_type == 1
            && model.is_some();
        match (instance, valid) {
            (Some(instance), true) => {
                let model = model.unwrap();
                instance.clear_log();
                self.slots[k] = Some(Slot {
                    instance,
                    shadow: Shadow {
                        model,
                        now: Snapshot::instantiated(&self.bench.facts[model]),
                        states: Vec::new(),
                    },
                });
                Ok(())
            }
            (None, false) => {
                if has_logger && !args.log.records().iter().any(|r| r.status == Status::Error) {
                    return fail("fmi2Instantiate returned NULL without a logged reason".into());
                }
                Ok(())
            }
            (got, _) => fail(format!(
                "fmi2Instantiate {} (name {name:?}, type {fmu_type}, guid {guid:?}, callbacks {callbacks:?})",
                if got.is_some() {
                    "created an instance"
                } else {
                    "returned NULL"
                }
            )),
        }
    }

    /// The normal start of an instance, each call checked like any other.
    pub(super) fn initialize(&mut self, stop: Option<f64>) -> Check {
        let Some(k) = self.free_slot() else {
            return Ok(());
        };
        self.instantiate(
            &NameArg::Normal,
            1,
            &GuidArg::Own,
            true,
            &CallbacksArg::Standard,
            false,
        )?;
        let target = Target::Slot(k as u8);
        let stop = stop.map(TimeArg::Value);
        for call in [
            Call::SetupExperiment {
                target: target.clone(),
                tolerance: None,
                start: TimeArg::Value(0.0),
                stop,
            },
            Call::EnterInitializationMode(target.clone()),
            Call::ExitInitializationMode(target),
        ] {
            self.step(&call)?;
        }
        Ok(())
    }
}
