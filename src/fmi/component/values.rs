//! fmi2SetXXX and fmi2GetXXX of a [`Component`]: every value checked (known, settable in the
//! current state, finite, within [min, max]) before any is stored; Reals leave only finite.

use super::Component;
use crate::fmi::model::{VariableInfo, VariableKind};
use crate::fmi::{FmiError, FmiResult, FmiState};

impl Component {
    pub(super) fn lookup(
        &self,
        function: &str,
        kind: VariableKind,
        vr: u32,
    ) -> FmiResult<&'static VariableInfo> {
        self.table
            .variable(kind, vr)
            .ok_or_else(|| Self::unknown(function, kind, vr))
    }

    // The checks below run for every value of every call; their messages are built apart
    // (cold), so that a value that passes costs a table load and a few comparisons.

    #[cold]
    fn unknown(function: &str, kind: VariableKind, vr: u32) -> FmiError {
        FmiError::error(format!(
            "{function}: unknown value reference {vr} (no {kind:?} variable has it)"
        ))
    }

    #[cold]
    fn not_settable(function: &str, v: &VariableInfo, state: FmiState) -> FmiError {
        FmiError::error(format!(
            "{function}: variable \"{}\" (causality {}, variability {}) cannot be set in state {}",
            v.name,
            v.causality.as_str(),
            v.variability.as_str(),
            state.name()
        ))
    }

    #[cold]
    fn out_of_range(function: &str, v: &VariableInfo, value: f64) -> FmiError {
        if value.is_finite() {
            FmiError::error(format!(
                "{function}: value {value} for \"{}\" is outside [{}, {}] {}",
                v.name, v.min, v.max, v.unit
            ))
        } else {
            FmiError::error(format!(
                "{function}: value {value} for \"{}\" is not a finite number",
                v.name
            ))
        }
    }

    /// The variable of `vr` if the host may set it in the current state.
    #[inline]
    fn settable(
        &self,
        function: &str,
        kind: VariableKind,
        vr: u32,
    ) -> FmiResult<&'static VariableInfo> {
        match self.table.settable(kind, vr, self.clock.state) {
            Ok(Some(v)) => Ok(v),
            Ok(None) => Err(Self::unknown(function, kind, vr)),
            Err(v) => Err(Self::not_settable(function, v, self.clock.state)),
        }
    }

    /// Validates every value before storing any, so a rejected call changes nothing.
    fn check_settable(&self, function: &str, kind: VariableKind, vrs: &[u32]) -> FmiResult {
        for &vr in vrs {
            self.settable(function, kind, vr)?;
        }
        Ok(())
    }

    /// Finite and within the variable's [min, max].
    #[inline]
    fn check_range(v: &VariableInfo, function: &str, value: f64) -> FmiResult {
        if value.is_finite() && value >= v.min && value <= v.max {
            Ok(())
        } else {
            Err(Self::out_of_range(function, v, value))
        }
    }

    pub(super) fn refresh(&mut self) {
        if self.clock.dirty && self.clock.state != FmiState::Instantiated {
            self.model.calculate();
            self.clock.dirty = false;
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        const F: &str = "fmi2SetReal";
        // Every value checked (settable in this state, finite, in range) before any is stored.
        for (&vr, &value) in vrs.iter().zip(values) {
            Self::check_range(self.settable(F, VariableKind::Real, vr)?, F, value)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_real(vr, value);
        }
        self.clock.dirty |= !vrs.is_empty();
        Ok(())
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        const F: &str = "fmi2SetInteger";
        for (&vr, &value) in vrs.iter().zip(values) {
            Self::check_range(
                self.settable(F, VariableKind::Integer, vr)?,
                F,
                f64::from(value),
            )?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_integer(vr, value);
        }
        self.clock.dirty |= !vrs.is_empty();
        Ok(())
    }

    /// Booleans arrive as C ints: 0 is false, anything else true (as the standard's fmi2True = 1
    /// and C's truth rule).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        self.check_settable("fmi2SetBoolean", VariableKind::Boolean, vrs)?;
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_boolean(vr, value != 0);
        }
        self.clock.dirty |= !vrs.is_empty();
        Ok(())
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> FmiResult {
        self.check_settable("fmi2SetString", VariableKind::String, vrs)?;
        for (&vr, value) in vrs.iter().zip(values) {
            self.model.set_string(vr, value);
        }
        self.clock.dirty |= !vrs.is_empty();
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        self.refresh();
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            // The model's typed getter knows exactly the Real value references of the model
            // description (both come from it): `None` is an unknown reference.
            let value = self
                .model
                .get_real(vr)
                .ok_or_else(|| Self::unknown("fmi2GetReal", VariableKind::Real, vr))?;
            *slot = if value.is_finite() {
                value
            } else {
                return Err(self.not_finite("fmi2GetReal", self.real_name(vr)));
            };
        }
        Ok(())
    }

    /// A Real leaves the FMU with fmi2OK only if it is finite; otherwise fmi2Error naming the
    /// variable and why the model has no value for it.
    /// The error for a Real the model could not compute (a value never leaves non-finite).
    #[cold]
    pub(super) fn not_finite(&self, function: &str, name: &str) -> FmiError {
        FmiError::error(format!(
            "{function}: \"{name}\" has no finite value in state {}: {}",
            self.clock.state.name(),
            self.model
                .outputs_unavailable()
                .unwrap_or_else(|| "the model could not compute it".to_string())
        ))
    }

    #[cold]
    fn real_name(&self, vr: u32) -> &'static str {
        self.table
            .variable(VariableKind::Real, vr)
            .map_or("?", |v| v.name)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        self.refresh();
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            self.lookup("fmi2GetInteger", VariableKind::Integer, vr)?;
            *slot = self.model.get_integer(vr).unwrap_or_default();
        }
        Ok(())
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        self.refresh();
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            self.lookup("fmi2GetBoolean", VariableKind::Boolean, vr)?;
            *slot = i32::from(self.model.get_boolean(vr).unwrap_or_default());
        }
        Ok(())
    }

    /// Calls `each` with every requested string (the FFI layer keeps them alive for the host).
    pub fn get_strings(&mut self, vrs: &[u32], mut each: impl FnMut(usize, &str)) -> FmiResult {
        self.refresh();
        for (i, &vr) in vrs.iter().enumerate() {
            self.lookup("fmi2GetString", VariableKind::String, vr)?;
            each(i, self.model.get_string(vr).unwrap_or_default());
        }
        Ok(())
    }

    pub fn keep_returned_strings(&mut self, strings: Vec<std::ffi::CString>) {
        self.returned_strings = strings;
    }
}

#[cfg(test)]
mod tests {
    use crate::fmi::test_model::{self as t, instance, stepping};
    use crate::fmi::{Component, FmiState};

    fn y(c: &mut Component) -> f64 {
        let mut out = [f64::NAN];
        c.get_real(&[t::Y], &mut out).unwrap();
        out[0]
    }

    #[test]
    fn set_real_checks_every_value_before_storing_any() {
        let mut c = stepping(0.0);
        // Unknown, not settable in StepComplete (an output; a fixed parameter), out of range.
        let e = c.set_real(&[t::GAIN, 99], &[2.0, 0.0]).unwrap_err();
        assert!(e.message.contains("unknown value reference 99"), "{e:?}");
        let e = c.set_real(&[t::GAIN, t::Y], &[2.0, 0.0]).unwrap_err();
        assert!(e.message.contains("\"y\""), "{e:?}");
        assert!(c.set_real(&[t::K], &[3.0]).is_err());
        for u in [100.5, -100.5, f64::NAN, f64::INFINITY] {
            let e = c.set_real(&[t::GAIN, t::U], &[2.0, u]).unwrap_err();
            assert!(e.message.contains("\"u\""), "{e:?}");
        }
        assert_eq!(y(&mut c), 4.5, "nothing of a refused call was stored");
        // The bounds themselves are in range.
        for u in [-100.0, 100.0] {
            c.set_real(&[t::U], &[u]).unwrap();
            assert_eq!(y(&mut c), u + 4.5);
        }
    }

    #[test]
    fn a_value_set_after_initialization_reaches_the_outputs() {
        let mut c = stepping(0.0);
        c.set_real(&[t::U, t::GAIN], &[2.0, 3.0]).unwrap();
        assert_eq!(y(&mut c), 3.0 * 2.0 + 4.5);
        c.set_boolean(&[0], &[1]).unwrap();
        let mut out = [0.0];
        let e = c.get_real(&[t::Y], &mut out).unwrap_err();
        // A Real never leaves non-finite: the error names the variable, the state and why.
        assert!(e.message.contains("\"y\""), "{e:?}");
        assert!(e.message.contains(t::NO_Y), "{e:?}");
        assert!(e.message.contains("StepComplete"), "{e:?}");
        // Any nonzero int is true (C's truth), 0 false.
        let mut flag = [7];
        c.get_boolean(&[0], &mut flag).unwrap();
        assert_eq!(flag, [1]);
        c.set_boolean(&[0], &[0]).unwrap();
        c.get_boolean(&[0], &mut flag).unwrap();
        assert_eq!(flag, [0]);
        assert_eq!(y(&mut c), 10.5);
    }

    #[test]
    fn integer_and_string_values_set_in_initialization_mode_reach_the_outputs() {
        let mut c = instance();
        c.enter_initialization_mode().unwrap();
        assert_eq!(y(&mut c), 4.5);
        c.set_integer(&[0], &[7]).unwrap();
        assert_eq!(y(&mut c), 8.5);
        c.set_string(&[0], &["abc"]).unwrap();
        assert_eq!(y(&mut c), 10.5);
        let mut n = [0];
        c.get_integer(&[0], &mut n).unwrap();
        assert_eq!(n, [7]);
        let mut got = Vec::new();
        c.get_strings(&[0, 0], |i, s| got.push((i, s.to_string())))
            .unwrap();
        assert_eq!(got, [(0, "abc".to_string()), (1, "abc".to_string())]);
        // Integers have a range too; unknown references are refused for every type.
        for n in [0, 8] {
            assert!(c.set_integer(&[0], &[n]).is_err(), "{n}");
        }
        assert!(c.set_integer(&[1], &[3]).is_err());
        assert!(c.set_boolean(&[1], &[1]).is_err());
        assert!(c.set_string(&[1], &["x"]).is_err());
        assert!(c.get_integer(&[1], &mut n).is_err());
        assert!(c.get_boolean(&[1], &mut n).is_err());
        assert!(c.get_strings(&[1], |_, _| {}).is_err());
        let mut r = [0.0];
        assert!(c.get_real(&[99], &mut r).is_err());
        // After initialization the fixed String cannot be set.
        c.exit_initialization_mode().unwrap();
        assert!(c.set_string(&[0], &["b"]).is_err());
        // An empty call stores nothing and is fine.
        assert_eq!(c.set_string(&[], &[]), Ok(()));
    }

    #[test]
    fn outputs_are_not_calculated_before_initialization_mode() {
        // In Instantiated the model is not yet initialised: a getter shows its value from
        // fmi2Instantiate (the fixture's -1 for y), not a calculated one.
        let mut c = instance();
        assert_eq!(y(&mut c), -1.0);
    }

    #[test]
    fn the_strings_handed_out_are_kept_until_the_next_call() {
        let mut c = stepping(0.0);
        c.keep_returned_strings(vec![c"a".into(), c"b".into()]);
        assert_eq!(c.returned_strings.len(), 2);
        assert_eq!(c.state(), FmiState::StepComplete);
    }
}
