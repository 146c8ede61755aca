//! fmi2DoStep with tiny, huge, negative and non-finite steps and communication points, and the
//! status queries fmi2Get{,Real,Integer,Boolean,String}Status.
use super::*;
use std::ffi::{c_char, c_int};

impl World<'_> {
    pub(super) fn do_step(
        &mut self,
        at: Site,
        point: &PointArg,
        step: &StepArg,
    ) -> Result<Status, String> {
        let now = at
            .slot
            .map(|k| self.slots[k].as_ref().unwrap().shadow.now.clone());
        let t = now.as_ref().map_or(0.0, |n| n.time);
        let stop = now.as_ref().and_then(|n| n.stop);
        let h = match *step {
            StepArg::Normal(u) => 10f64.powf(-5.0 + 3.0 * u),
            StepArg::Tiny(k) => [1e-300, f64::from_bits(1), 1e-12][usize::from(k) % 3],
            StepArg::Huge(e) => 10f64.powf(e),
            StepArg::ToStop => stop.map_or(0.01, |s| s - t),
            StepArg::Zero => 0.0,
            StepArg::Negative(x) => -x,
            StepArg::Nan => f64::NAN,
            StepArg::Inf => f64::INFINITY,
        };
        let scale = t.abs().max(1.0);
        let p = match *point {
            PointArg::Current => t,
            PointArg::Off(x) => t + x * scale,
            PointArg::Nan => f64::NAN,
            PointArg::Inf => f64::INFINITY,
        };
        // SAFETY: plain values.
        let status = raw(unsafe { (self.api().do_step)(at.c, p, h, 1) });
        if !at.allowed {
            expect(status, &[Status::Error], "fmi2DoStep refused")?;
            return Ok(status);
        }
        let now = now.unwrap();
        let k = at.live();
        let tolerance = 1e-9 * scale;
        let end = t + h;
        let arguments_ok = h.is_finite()
            && h > 0.0
            && p.is_finite()
            && (p - t).abs() <= tolerance
            && stop.is_none_or(|s| end <= s + tolerance);
        if !arguments_ok {
            expect(status, &[Status::Error], "fmi2DoStep with bad arguments")?;
            let probed = self.probe(at.c)?;
            if probed != Reachable::StepComplete {
                return fail(format!("a refused step left the instance in {probed:?}"));
            }
            return Ok(status);
        }
        let must_succeed = !now.modified && h <= 0.01 && t.abs() < 100.0;
        let allowed_statuses: &[Status] = if must_succeed {
            &[Status::Ok]
        } else {
            &[Status::Ok, Status::Discard, Status::Error]
        };
        expect(status, allowed_statuses, "fmi2DoStep")?;
        let reached = match status {
            Status::Ok => {
                let landed = stop.filter(|s| (end - s).abs() <= tolerance).unwrap_or(end);
                let shadow = self.shadow(k);
                shadow.now.time = landed;
                shadow.now.last_successful = landed;
                return Ok(status);
            }
            _ => self.probe(at.c)?,
        };
        let (last, _) = self.real_status(at.c);
        let shadow = self.shadow(k);
        match (status, reached) {
            (Status::Discard, Reachable::StepFailed) => {
                let r = last.unwrap_or(f64::NAN);
                if !(r >= t && r <= end) {
                    return fail(format!("discarded step from {t} to {end} reports {r}"));
                }
                shadow.now.state = Reachable::StepFailed;
                shadow.now.time = r;
                shadow.now.last_successful = r;
            }
            (Status::Error, Reachable::Error) => shadow.now.state = Reachable::Error,
            (Status::Error, Reachable::StepComplete) if last == Some(t) => {}
            (s, r) => {
                return fail(format!(
                    "fmi2DoStep returned {s} and left the instance in {r:?} at {last:?}"
                ));
            }
        }
        Ok(status)
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    fn real_status(&mut self, c: *mut c_void) -> (Option<f64>, Status) {
        let mut value = f64::NAN;
        // SAFETY: value is a valid double.
        let status = raw(unsafe {
            (self.api().get_real_status)(c, suspension_fmu::abi::fmi2LastSuccessfulTime, &mut value)
        });
        self.calls += 1;
        ((status == Status::Ok).then_some(value), status)
    }

    /// Which of StepComplete, StepFailed or Error (or the modes before) the instance is in:
    /// fmi2SetReal of nothing is allowed only up to StepComplete, fmi2GetRealStatus only from
    /// StepComplete to Terminated.
    pub(super) fn probe(&mut self, c: *mut c_void) -> Result<Reachable, String> {
        // SAFETY: no values.
        let set = raw(unsafe { (self.api().set_real)(c, std::ptr::null(), 0, std::ptr::null()) });
        self.calls += 1;
        let (_, get) = self.real_status(c);
        Ok(match (set, get) {
            (Status::Ok, Status::Ok) => Reachable::StepComplete,
            (Status::Error, Status::Ok) => Reachable::StepFailed,
            (Status::Error, Status::Error) => Reachable::Error,
            (Status::Ok, Status::Error) => Reachable::Instantiated,
            other => return fail(format!("probe statuses {other:?}")),
        })
    }

    pub(super) fn get_status(
        &mut self,
        at: Site,
        function: F,
        kind: u32,
        null_value: bool,
    ) -> Result<Status, String> {
        let mut real = f64::NAN;
        let mut int: c_int = -7;
        let mut status_value: c_uint = 99;
        let mut text: *const c_char = std::ptr::null();
        let api = self.api();
        let c = at.c;
        // SAFETY: each out-pointer is NULL or points to a variable of its type.
        let status = raw(unsafe {
            match function {
                F::GetStatus => {
                    (api.get_status)(c, kind, out_or_null(&mut status_value, null_value))
                }
                F::GetRealStatus => {
                    (api.get_real_status)(c, kind, out_or_null(&mut real, null_value))
                }
                F::GetIntegerStatus => {
                    (api.get_integer_status)(c, kind, out_or_null(&mut int, null_value))
                }
                F::GetBooleanStatus => {
                    (api.get_boolean_status)(c, kind, out_or_null(&mut int, null_value))
                }
                _ => (api.get_string_status)(c, kind, out_or_null(&mut text, null_value)),
            }
        });
        if !at.allowed {
            expect(status, &[Status::Error], "status query refused")?;
            return Ok(status);
        }
        use suspension_fmu::abi;
        // Kinds the FMU provides: the last successful time (Real) and whether it asks to
        // terminate (Boolean); for the others the information is not available: fmi2Discard.
        let provided = (function == F::GetRealStatus && kind == abi::fmi2LastSuccessfulTime)
            || (function == F::GetBooleanStatus && kind == abi::fmi2Terminated);
        let want = if kind > 3 {
            Status::Error
        } else if !provided {
            Status::Discard
        } else if null_value {
            Status::Error
        } else {
            Status::Ok
        };
        expect(status, &[want], "status query")?;
        if status == Status::Ok {
            let now = &self.slots[at.live()].as_ref().unwrap().shadow.now;
            if function == F::GetRealStatus && real.to_bits() != now.last_successful.to_bits() {
                return fail(format!(
                    "last successful time {real}, expected {}",
                    now.last_successful
                ));
            }
            if function == F::GetBooleanStatus && int != 0 {
                return fail(format!(
                    "fmi2Terminated status {int}: the FMU never asks to stop"
                ));
            }
        }
        Ok(status)
    }
}
