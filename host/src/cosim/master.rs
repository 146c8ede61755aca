//! The co-simulation master: runs a [`System`] of FMI 2.0 Co-Simulation FMUs at a fixed
//! communication step h, by Jacobi or Gauss-Seidel.
//!
//! With `u_i` the inputs and `y_i` the outputs of component i and `t_k = t_0 + k h`:
//!
//! - **Jacobi**: every input is set from the outputs at `t_k`, then every component steps
//!   from `t_k` to `t_k+1`, then every output is read at `t_k+1`. The components could step in
//!   parallel; a value crossing a connection is one step old.
//! - **Gauss-Seidel**: the components go one after the other in the system's order; each one
//!   sets its inputs from the latest outputs (those of components before it already at
//!   `t_k+1`, the others at `t_k`), steps, and has its outputs read at `t_k+1`.
//!
//! Initialization is the one libcosim and ecos do: parameters are set after fmi2Instantiate
//! and fmi2SetupExperiment; in Initialization Mode the outputs are read and the inputs set
//! from them (n - 1 further passes for n components, in the algorithm's order), then every
//! component leaves Initialization Mode and its outputs at `t_0` are read.
//!
//! The loop allocates nothing: the value references, the values and the recorded rows live in
//! buffers sized before the first step, and per step each component gets one fmi2SetReal of
//! all its connected inputs and one fmi2GetReal of all its connected and recorded outputs.
//! Only Real connections are exchanged.

use super::recorder::Recorder;
use super::ssp::Ssp;
use super::system::{Endpoint, System, Value};
use super::timing::{Stopwatch, Timing};
use crate::simulate::Table;
use crate::{Fmu, HostError, Instance, Status};
use std::ops::Range;
use suspension_fmu::model_description::{Causality, ScalarVariable, VariableType};

/// How the components exchange values at a communication point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    Jacobi,
    GaussSeidel,
}

/// A fixed-step run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub algorithm: Algorithm,
}

/// What a run produced.
pub struct Run {
    /// `time` and the recorded variables (`component.variable`) at every communication point.
    pub table: Table,
    pub timing: Timing,
}

/// One component: its FMU, its parameters and its slices of the master's buffers.
struct Unit {
    name: String,
    /// Index into [`Master::fmus`].
    fmu: usize,
    parameters: Vec<(ScalarVariable, Value)>,
    inputs: Range<usize>,
    outputs: Range<usize>,
}

/// A system ready to run: FMUs opened, every name resolved to a value reference, buffers laid
/// out. Each [`Master::run`] instantiates the components afresh.
pub struct Master {
    fmus: Vec<Fmu>,
    units: Vec<Unit>,
    /// Per input slot: its value reference and the output slot that feeds it.
    input_vrs: Vec<u32>,
    input_sources: Vec<usize>,
    /// Per output slot (connected or recorded): its value reference.
    output_vrs: Vec<u32>,
    /// The recorded variables: name and output slot.
    record: Vec<(String, usize)>,
}

fn variable<'a>(fmu: &'a Fmu, end: &Endpoint) -> Result<&'a ScalarVariable, HostError> {
    fmu.variable(&end.variable).ok_or_else(|| {
        HostError::Invalid(format!(
            "{end}: the FMU {} has no variable \"{}\"",
            fmu.model_name(),
            end.variable
        ))
    })
}

fn real(v: &ScalarVariable, end: &Endpoint, role: &str) -> Result<u32, HostError> {
    if v.variable_type != VariableType::Real {
        return Err(HostError::Invalid(format!(
            "{end} is a {} variable: this master {role} Real variables only",
            v.variable_type.as_str()
        )));
    }
    Ok(v.value_reference)
}

/// The value a parameter binding gives, in the variable's own type (an SSV Integer may set a
/// Real variable; nothing else converts).
fn typed(v: &ScalarVariable, value: &Value, end: &Endpoint) -> Result<Value, HostError> {
    Ok(match (v.variable_type, value) {
        (VariableType::Real, Value::Real(x)) => Value::Real(*x),
        (VariableType::Real, Value::Integer(i)) => Value::Real(f64::from(*i)),
        (VariableType::Integer | VariableType::Enumeration, Value::Integer(i)) => {
            Value::Integer(*i)
        }
        (VariableType::Boolean, Value::Boolean(b)) => Value::Boolean(*b),
        (VariableType::String, Value::String(s)) => Value::String(s.clone()),
        (t, value) => {
            return Err(HostError::Invalid(format!(
                "parameter {end}: a {} value for a {} variable",
                value.value_type().as_str(),
                t.as_str()
            )));
        }
    })
}

/// `t_k` for k = 0..=n: `t_0 + k h`, the last one exactly `stop` (a remainder below 1e-9 steps
/// is absorbed, as the single-FMU host does).
fn communication_points(start: f64, stop: f64, step: f64) -> impl Iterator<Item = f64> {
    let span = (stop - start) / step;
    let n = (span - 1e-9).ceil().max(0.0) as u64;
    (0..=n).map(move |k| {
        if k == n {
            stop
        } else {
            start + k as f64 * step
        }
    })
}

impl Master {
    /// Opens the package's FMUs and resolves the system: every connection must join a Real
    /// output to a Real input of the FMUs, every parameter must name a variable of its
    /// component, and `record` (empty: every Real output of every component) must name Real
    /// variables.
    pub fn new(ssp: &Ssp, record: &[Endpoint]) -> Result<Self, HostError> {
        let system: &System = &ssp.system;
        let mut sources: Vec<&str> = Vec::new();
        let mut fmus = Vec::new();
        for c in &system.components {
            if !sources.contains(&c.source.as_str()) {
                fmus.push(Fmu::open(ssp.component_fmu(&c.source)?)?);
                sources.push(&c.source);
            }
        }
        let fmu_of = |name: &str| -> usize {
            let c = system.component(name).expect("checked by System::check");
            sources
                .iter()
                .position(|s| *s == c.source)
                .expect("every source was opened")
        };
        let unit_of = |name: &str| system.components.iter().position(|c| c.name == name);

        let everything: Vec<Endpoint>;
        let record = if record.is_empty() {
            everything = system
                .components
                .iter()
                .flat_map(|c| {
                    fmus[fmu_of(&c.name)]
                        .description()
                        .variables
                        .iter()
                        .filter(|v| {
                            v.causality == Causality::Output
                                && v.variable_type == VariableType::Real
                        })
                        .map(|v| Endpoint {
                            component: c.name.clone(),
                            variable: v.name.clone(),
                        })
                })
                .collect();
            &everything
        } else {
            record
        };

        // Output slots per unit: connected sources first, then recorded variables, no repeats.
        let mut outputs: Vec<Vec<Endpoint>> = vec![Vec::new(); system.components.len()];
        let mut add_output = |end: &Endpoint, role: &str| -> Result<(), HostError> {
            let u = unit_of(&end.component).ok_or_else(|| {
                HostError::Invalid(format!(
                    "{end}: the system has no component \"{}\"",
                    end.component
                ))
            })?;
            real(variable(&fmus[fmu_of(&end.component)], end)?, end, role)?;
            if !outputs[u].contains(end) {
                outputs[u].push(end.clone());
            }
            Ok(())
        };
        for c in &system.connections {
            add_output(&c.from, "connects")?;
        }
        for end in record {
            add_output(end, "records")?;
        }
        let mut output_vrs = Vec::new();
        let mut output_slot = Vec::new();
        let mut output_ranges = Vec::new();
        for (u, ends) in outputs.iter().enumerate() {
            let first = output_vrs.len();
            for end in ends {
                let fmu = &fmus[fmu_of(&system.components[u].name)];
                output_vrs.push(variable(fmu, end)?.value_reference);
                output_slot.push(end.clone());
            }
            output_ranges.push(first..output_vrs.len());
        }
        let slot = |end: &Endpoint| {
            output_slot
                .iter()
                .position(|e| e == end)
                .expect("added above")
        };

        let mut input_vrs = Vec::new();
        let mut input_sources = Vec::new();
        let mut units = Vec::new();
        for (u, c) in system.components.iter().enumerate() {
            let fmu = &fmus[fmu_of(&c.name)];
            let first = input_vrs.len();
            for connection in system
                .connections
                .iter()
                .filter(|k| k.to.component == c.name)
            {
                let v = variable(fmu, &connection.to)?;
                if v.causality != Causality::Input {
                    return Err(HostError::Invalid(format!(
                        "{}: the connection {} -> {} ends at a variable of causality {}, not an input",
                        connection.to,
                        connection.from,
                        connection.to,
                        v.causality.as_str()
                    )));
                }
                input_vrs.push(real(v, &connection.to, "connects")?);
                input_sources.push(slot(&connection.from));
            }
            let parameters = c
                .parameters
                .iter()
                .map(|p| {
                    let end = Endpoint {
                        component: c.name.clone(),
                        variable: p.name.clone(),
                    };
                    let v = variable(fmu, &end)?;
                    Ok((v.clone(), typed(v, &p.value, &end)?))
                })
                .collect::<Result<Vec<_>, HostError>>()?;
            units.push(Unit {
                name: c.name.clone(),
                fmu: fmu_of(&c.name),
                parameters,
                inputs: first..input_vrs.len(),
                outputs: output_ranges[u].clone(),
            });
        }
        let record = record
            .iter()
            .map(|end| (end.to_string(), slot(end)))
            .collect();
        Ok(Self {
            fmus,
            units,
            input_vrs,
            input_sources,
            output_vrs,
            record,
        })
    }

    /// The names of the recorded columns, after `time`.
    pub fn recorded(&self) -> impl Iterator<Item = &str> {
        self.record.iter().map(|(name, _)| name.as_str())
    }

    /// Instantiates every component, initializes the system and steps it from `start` to
    /// `stop`; terminates the components at the end. Any status but fmi2OK or fmi2Warning
    /// stops the run with an error that names the component, the function and the time.
    pub fn run(&self, experiment: &Experiment) -> Result<Run, HostError> {
        let Experiment {
            start,
            stop,
            step,
            algorithm,
        } = *experiment;
        if !(step.is_finite() && step > 0.0) {
            return Err(HostError::Invalid(format!(
                "step size {step} must be positive"
            )));
        }
        if !(start.is_finite() && stop.is_finite() && stop >= start) {
            return Err(HostError::Invalid(format!(
                "start {start} and stop {stop} must be finite with stop >= start"
            )));
        }
        let instances = self
            .units
            .iter()
            .map(|u| self.fmus[u.fmu].instantiate(&u.name, false))
            .collect::<Result<Vec<Instance>, HostError>>()?;
        let mut exchange = Exchange {
            master: self,
            instances: &instances,
            inputs: vec![0.0; self.input_vrs.len()],
            outputs: vec![f64::NAN; self.output_vrs.len()],
        };
        exchange.initialize(start, stop, algorithm)?;

        let points: Vec<f64> = communication_points(start, stop, step).collect();
        let (columns, slots) = self.record.iter().cloned().unzip();
        let mut recorder = Recorder::new(columns, slots, points.len());
        recorder.record(start, &exchange.outputs);
        let mut timing = Timing::new(self.units.iter().map(|u| u.name.clone()));
        let mut clock = Stopwatch::start();
        let loop_started = std::time::Instant::now();
        for pair in points.windows(2) {
            let (t, next) = (pair[0], pair[1]);
            clock.lap(&mut timing.recording);
            match algorithm {
                Algorithm::Jacobi => {
                    for u in 0..self.units.len() {
                        exchange.set_inputs(u, t)?;
                    }
                    clock.lap(&mut timing.exchange);
                    for u in 0..self.units.len() {
                        exchange.do_step(u, t, next)?;
                        clock.lap(&mut timing.do_step[u].1);
                    }
                    for u in 0..self.units.len() {
                        exchange.get_outputs(u, next)?;
                    }
                    clock.lap(&mut timing.exchange);
                }
                Algorithm::GaussSeidel => {
                    for u in 0..self.units.len() {
                        exchange.set_inputs(u, t)?;
                        clock.lap(&mut timing.exchange);
                        exchange.do_step(u, t, next)?;
                        clock.lap(&mut timing.do_step[u].1);
                        exchange.get_outputs(u, next)?;
                        clock.lap(&mut timing.exchange);
                    }
                }
            }
            recorder.record(next, &exchange.outputs);
            timing.steps += 1;
        }
        timing.total = loop_started.elapsed();
        for (u, instance) in instances.iter().enumerate() {
            exchange.check(u, "fmi2Terminate", instance.terminate(), stop)?;
        }
        Ok(Run {
            table: recorder.into_table(),
            timing,
        })
    }
}

/// The live instances of one run and the values crossing the connections.
struct Exchange<'a> {
    master: &'a Master,
    instances: &'a [Instance],
    inputs: Vec<f64>,
    outputs: Vec<f64>,
}

impl Exchange<'_> {
    fn check(
        &self,
        u: usize,
        function: &'static str,
        status: Status,
        t: f64,
    ) -> Result<(), HostError> {
        if status.is_ok() {
            return Ok(());
        }
        let log = self.instances[u].log_handle().messages();
        Err(HostError::Invalid(format!(
            "component \"{}\": {function} returned {status} at t = {t}{}",
            self.master.units[u].name,
            if log.is_empty() {
                String::new()
            } else {
                format!("; log: {}", log.join(" | "))
            }
        )))
    }

    /// Gathers unit `u`'s inputs from the output buffer and sets them (one fmi2SetReal).
    fn set_inputs(&mut self, u: usize, t: f64) -> Result<(), HostError> {
        let range = self.master.units[u].inputs.clone();
        if range.is_empty() {
            return Ok(());
        }
        for i in range.clone() {
            self.inputs[i] = self.outputs[self.master.input_sources[i]];
        }
        let status =
            self.instances[u].set_real(&self.master.input_vrs[range.clone()], &self.inputs[range]);
        self.check(u, "fmi2SetReal", status, t)
    }

    /// Reads unit `u`'s connected and recorded outputs (one fmi2GetReal).
    fn get_outputs(&mut self, u: usize, t: f64) -> Result<(), HostError> {
        let range = self.master.units[u].outputs.clone();
        if range.is_empty() {
            return Ok(());
        }
        let status = self.instances[u].get_real_into(
            &self.master.output_vrs[range.clone()],
            &mut self.outputs[range],
        );
        self.check(u, "fmi2GetReal", status, t)
    }

    fn do_step(&self, u: usize, t: f64, next: f64) -> Result<(), HostError> {
        self.check(
            u,
            "fmi2DoStep",
            self.instances[u].do_step(t, next - t, true),
            t,
        )
    }

    fn set_parameters(&self, u: usize, t: f64) -> Result<(), HostError> {
        let instance = &self.instances[u];
        for (v, value) in &self.master.units[u].parameters {
            let vr = [v.value_reference];
            let (function, status) = match value {
                Value::Real(x) => ("fmi2SetReal", instance.set_real(&vr, &[*x])),
                Value::Integer(i) => ("fmi2SetInteger", instance.set_integer(&vr, &[*i])),
                Value::Boolean(b) => ("fmi2SetBoolean", instance.set_boolean(&vr, &[*b])),
                Value::String(s) => ("fmi2SetString", instance.set_string(&vr, &[s.as_str()])),
            };
            self.check(u, function, status, t)?;
        }
        Ok(())
    }

    /// Setup, parameters, Initialization Mode with the initial values propagated, exit, and
    /// the outputs at `start`.
    fn initialize(&mut self, start: f64, stop: f64, algorithm: Algorithm) -> Result<(), HostError> {
        let n = self.instances.len();
        for u in 0..n {
            let instance = &self.instances[u];
            self.check(
                u,
                "fmi2SetupExperiment",
                instance.setup_experiment(None, start, Some(stop)),
                start,
            )?;
            self.set_parameters(u, start)?;
            self.check(
                u,
                "fmi2EnterInitializationMode",
                instance.enter_initialization_mode(),
                start,
            )?;
        }
        for u in 0..n {
            self.get_outputs(u, start)?;
        }
        for _ in 1..n {
            match algorithm {
                Algorithm::Jacobi => {
                    for u in 0..n {
                        self.set_inputs(u, start)?;
                    }
                    for u in 0..n {
                        self.get_outputs(u, start)?;
                    }
                }
                Algorithm::GaussSeidel => {
                    for u in 0..n {
                        self.set_inputs(u, start)?;
                        self.get_outputs(u, start)?;
                    }
                }
            }
        }
        for u in 0..n {
            let status = self.instances[u].exit_initialization_mode();
            self.check(u, "fmi2ExitInitializationMode", status, start)?;
        }
        for u in 0..n {
            self.get_outputs(u, start)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::communication_points;

    #[test]
    fn communication_points_end_exactly_at_stop() {
        let p: Vec<f64> = communication_points(0.0, 1.0, 0.3).collect();
        assert_eq!(p, [0.0, 0.3, 0.6, 0.8999999999999999, 1.0]);
        let p: Vec<f64> = communication_points(0.0, 12.0, 1e-3).collect();
        assert_eq!(p.len(), 12001);
        assert_eq!(p[1], 1e-3);
        assert_eq!(*p.last().unwrap(), 12.0);
        assert_eq!(
            communication_points(2.0, 2.0, 0.1).collect::<Vec<_>>(),
            [2.0]
        );
    }
}
