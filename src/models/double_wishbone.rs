//! `DoubleWishbone`: seed 000's double A-arm quarter car as an FMU, on the multibody engine.
//! Variables: `modelDescription/DoubleWishbone.xml`; mechanism: `mechanisms/double_a_arm.json`.

use crate::fmi::logger::Logger;
use crate::fmi::model::{InstantiationContext, StateError, StateReader, StateWriter};
use crate::fmi::{Model, ModelError, ModelInfo, Status, StepFailure};
use crate::mbs::body::BodyState;
use crate::mbs::double_a_arm::{JointA, QuarterCar, QuarterCarOutputs, QuarterCarParams, Road};
use crate::mbs::signal::RateHistory;
use crate::mbs::system::SolverMemory;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The value-reference enums and variable table generated from the model description.
pub mod vars {
    include!(concat!(env!("OUT_DIR"), "/DoubleWishbone.rs"));
}
use vars::{Boolean, Integer, Real};

/// Numbers per body in the serialized state: position 3, quaternion 4, velocity 3, angular velocity 3.
const BODY_STATE_LEN: usize = 13;
/// Numbers per body pose of the solver memory's factorisation: position 3, quaternion 4.
const POSE_LEN: usize = 7;
/// More multipliers than any quarter car has: a forged length cannot make the reader allocate much.
const MAX_CONSTRAINTS: u64 = 64;

/// One quarter car with its FMI variables.
pub struct DoubleWishbone {
    params: QuarterCarParams,
    max_step: f64,
    z_road: f64,
    dz_road: f64,
    /// dz_road at the last two communication points, for the road's curvature inside a step.
    road_history: RateHistory,
    /// Built (in static equilibrium) when the outputs are first needed after the parameters are final.
    car: Option<QuarterCar>,
    /// The parameters `car` was built with.
    built_with: Option<QuarterCarParams>,
    /// Why the last build failed, reported by fmi2ExitInitializationMode.
    build_error: Option<String>,
    outputs: Option<QuarterCarOutputs>,
    /// The body states at the start of the current step, to roll back a failed step.
    backup: Vec<BodyState>,
}

impl DoubleWishbone {
    fn ensure_built(&mut self) {
        if self.built_with == Some(self.params) && self.car.is_some() {
            return;
        }
        match QuarterCar::new(&self.params, Road::External { z0: self.z_road }) {
            Ok(car) => {
                self.backup = car.system().states().as_slice().to_vec();
                self.car = Some(car);
                self.build_error = None;
            }
            Err(e) => {
                self.car = None;
                self.build_error = Some(format!("no static equilibrium for these parameters: {e}"));
            }
        }
        self.built_with = Some(self.params);
    }

    fn output(&self, pick: impl Fn(&QuarterCarOutputs) -> f64) -> f64 {
        self.outputs.as_ref().map_or(f64::NAN, pick)
    }

    fn reaction(&self, joint: usize, axis: usize) -> f64 {
        self.output(|o| o.reactions[joint].force2[axis])
    }

    /// Copies the dynamic state of `source` (same parameters) into `self` without rebuilding.
    fn copy_motion(&mut self, source: &Self) {
        if let (Some(car), Some(from)) = (self.car.as_mut(), source.car.as_ref()) {
            let t = from.time();
            for (i, state) in from.system().states().as_slice().iter().enumerate() {
                *car.system_mut().states_mut().body_mut(i) = *state;
            }
            car.system_mut().set_time(t);
            // Same mechanism (same parameters): restoring cannot fail.
            let _ = car
                .system_mut()
                .restore_solver_memory(&from.system().solver_memory());
        }
        self.z_road = source.z_road;
        self.dz_road = source.dz_road;
        self.road_history = source.road_history;
        self.outputs = source.outputs;
        self.build_error.clone_from(&source.build_error);
    }
}

impl Clone for DoubleWishbone {
    fn clone(&self) -> Self {
        let mut copy = Self {
            params: self.params,
            max_step: self.max_step,
            z_road: self.z_road,
            dz_road: self.dz_road,
            road_history: self.road_history,
            car: None,
            built_with: None,
            build_error: None,
            outputs: None,
            backup: Vec::new(),
        };
        if self.car.is_some() {
            copy.ensure_built();
        }
        copy.built_with = self.built_with;
        copy.copy_motion(self);
        copy
    }

    /// FMU states and fmi2Reset copy into an existing instance: only the motion when the
    /// structure is the same, a full rebuild otherwise.
    fn clone_from(&mut self, source: &Self) {
        let same_structure =
            self.params == source.params && self.car.is_some() == source.car.is_some();
        if same_structure {
            self.max_step = source.max_step;
            self.copy_motion(source);
        } else {
            *self = source.clone();
        }
    }
}

fn joint_a_from(value: i32) -> JointA {
    if value == 1 {
        JointA::Cylindrical
    } else {
        JointA::Revolute
    }
}

impl Model for DoubleWishbone {
    type Real = Real;
    type Integer = Integer;
    type Boolean = Boolean;
    type String = vars::String;

    fn info() -> &'static ModelInfo {
        &vars::INFO
    }

    fn instantiate(_context: &InstantiationContext) -> Result<Self, ModelError> {
        Ok(Self {
            params: QuarterCarParams::default(),
            max_step: 1e-3,
            z_road: 0.0,
            dz_road: 0.0,
            road_history: RateHistory::default(),
            car: None,
            built_with: None,
            build_error: None,
            outputs: None,
            backup: Vec::new(),
        })
    }

    fn get_real(&self, vr: Real) -> f64 {
        let p = &self.params;
        match vr {
            Real::ZRoad => self.z_road,
            Real::DzRoad => self.dz_road,
            Real::Z1 => self.output(|o| o.z1),
            Real::V1 => self.output(|o| o.v1),
            Real::A1 => self.output(|o| o.a1),
            Real::ZWheel => self.output(|o| o.wheel_centre.z),
            Real::SpringLength => self.output(|o| o.spring_length),
            Real::SpringForce => self.output(|o| o.spring_force),
            Real::TyreForce => self.output(|o| o.tyre_force),
            Real::Travel => self.output(|o| o.suspension_travel),
            Real::ConstraintViolation => self.output(|o| o.violation.0),
            Real::VelocityViolation => self.output(|o| o.violation.1),
            Real::ReactionJ1X => self.reaction(0, 0),
            Real::ReactionJ1Y => self.reaction(0, 1),
            Real::ReactionJ1Z => self.reaction(0, 2),
            Real::ReactionJ2X => self.reaction(1, 0),
            Real::ReactionJ2Y => self.reaction(1, 1),
            Real::ReactionJ2Z => self.reaction(1, 2),
            Real::ReactionJ3X => self.reaction(2, 0),
            Real::ReactionJ3Y => self.reaction(2, 1),
            Real::ReactionJ3Z => self.reaction(2, 2),
            Real::ReactionJ4X => self.reaction(3, 0),
            Real::ReactionJ4Y => self.reaction(3, 1),
            Real::ReactionJ4Z => self.reaction(3, 2),
            Real::ReactionJ5X => self.reaction(4, 0),
            Real::ReactionJ5Y => self.reaction(4, 1),
            Real::ReactionJ5Z => self.reaction(4, 2),
            Real::M1 => p.m1,
            Real::M2 => p.m2,
            Real::M3 => p.m3,
            Real::M4 => p.m4,
            Real::Ks => p.ks,
            Real::Ns => p.ns,
            Real::Kt => p.kt,
            Real::Nt => p.nt,
            Real::Ls0 => p.ls0,
            Real::MaxStep => self.max_step,
        }
    }

    fn set_real(&mut self, vr: Real, value: f64) {
        let p = &mut self.params;
        match vr {
            Real::ZRoad => self.z_road = value,
            Real::DzRoad => self.dz_road = value,
            // Outputs are calculated; the FMI layer never lets a host set them.
            Real::Z1
            | Real::V1
            | Real::A1
            | Real::ZWheel
            | Real::SpringLength
            | Real::SpringForce
            | Real::TyreForce
            | Real::Travel
            | Real::ConstraintViolation
            | Real::VelocityViolation
            | Real::ReactionJ1X
            | Real::ReactionJ1Y
            | Real::ReactionJ1Z
            | Real::ReactionJ2X
            | Real::ReactionJ2Y
            | Real::ReactionJ2Z
            | Real::ReactionJ3X
            | Real::ReactionJ3Y
            | Real::ReactionJ3Z
            | Real::ReactionJ4X
            | Real::ReactionJ4Y
            | Real::ReactionJ4Z
            | Real::ReactionJ5X
            | Real::ReactionJ5Y
            | Real::ReactionJ5Z => {}
            Real::M1 => p.m1 = value,
            Real::M2 => p.m2 = value,
            Real::M3 => p.m3 = value,
            Real::M4 => p.m4 = value,
            Real::Ks => p.ks = value,
            Real::Ns => p.ns = value,
            Real::Kt => p.kt = value,
            Real::Nt => p.nt = value,
            Real::Ls0 => p.ls0 = value,
            Real::MaxStep => self.max_step = value,
        }
    }

    fn get_integer(&self, vr: Integer) -> i32 {
        match vr {
            Integer::JointA => i32::from(self.params.joint_a == JointA::Cylindrical),
        }
    }

    fn set_integer(&mut self, vr: Integer, value: i32) {
        match vr {
            Integer::JointA => self.params.joint_a = joint_a_from(value),
        }
    }

    fn get_boolean(&self, vr: Boolean) -> bool {
        match vr {
            Boolean::TyreLiftoff => self.params.tyre_liftoff,
        }
    }

    fn set_boolean(&mut self, vr: Boolean, value: bool) {
        match vr {
            Boolean::TyreLiftoff => self.params.tyre_liftoff = value,
        }
    }

    fn get_string(&self, vr: vars::String) -> &str {
        match vr {}
    }

    fn set_string(&mut self, vr: vars::String, _value: &str) {
        match vr {}
    }

    /// Outputs at the current state with the current road input (tyre force and a1 feel the
    /// road at once).
    fn calculate(&mut self) {
        self.ensure_built();
        let (z, dz) = (self.z_road, self.dz_road);
        self.outputs = self.car.as_mut().map(|car| {
            car.set_road_hold(z, dz, 0.0);
            car.outputs()
        });
    }

    fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError> {
        self.ensure_built();
        if let Some(reason) = &self.build_error {
            return Err(ModelError::Infeasible {
                reason: reason.clone(),
            });
        }
        if let Some(car) = self.car.as_mut() {
            car.system_mut().set_time(start_time);
        }
        self.calculate();
        logger.log_with(Status::Ok, "logModel", || {
            format!(
                "static equilibrium: z1 = {:.6} m, spring force {:.3} N, tyre force {:.3} N",
                self.get_real(Real::Z1),
                self.get_real(Real::SpringForce),
                self.get_real(Real::TyreForce)
            )
        });
        Ok(())
    }

    /// Inside the step the road follows z_road + dz_road τ + ½ c τ² (τ = t − t_k), with the
    /// curvature c estimated from dz_road at this and the last two communication points
    /// ([`RateHistory`]).
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure> {
        let (z, dz, max_step) = (self.z_road, self.dz_road, self.max_step);
        let curvature = self.road_history.curvature(time, dz);
        let Some(car) = self.car.as_mut() else {
            return Err(StepFailure::Error {
                reason: "the quarter car was never built".to_string(),
            });
        };
        for (slot, state) in self.backup.iter_mut().zip(car.system().states().as_slice()) {
            *slot = *state;
        }
        car.system_mut().set_time(time);
        car.set_road_hold(z, dz, curvature);
        match car.advance(step, max_step) {
            Ok(()) => {
                self.road_history.push(time, dz);
                self.outputs = Some(car.outputs());
                Ok(())
            }
            Err(e) => {
                // Roll back to the start of the step: the instance stays usable there.
                for (i, state) in self.backup.iter().enumerate() {
                    *car.system_mut().states_mut().body_mut(i) = *state;
                }
                car.system_mut().set_time(time);
                self.outputs = Some(car.outputs());
                logger.log_with(Status::Discard, "logStatusDiscard", || {
                    format!("multibody step failed: {e}")
                });
                Err(StepFailure::Discard {
                    reached_time: time,
                    reason: e.to_string(),
                })
            }
        }
    }

    fn write_state(&self, out: &mut StateWriter) {
        let p = &self.params;
        out.f64s(&[
            p.m1,
            p.m2,
            p.m3,
            p.m4,
            p.ks,
            p.ns,
            p.kt,
            p.nt,
            p.ls0,
            self.max_step,
            self.z_road,
            self.dz_road,
        ]);
        for sample in self.road_history.samples() {
            out.bool(sample.is_some());
            let (t, rate) = sample.unwrap_or_default();
            out.f64s(&[t, rate]);
        }
        out.i32(i32::from(p.joint_a == JointA::Cylindrical));
        out.bool(p.tyre_liftoff);
        match &self.car {
            None => out.bool(false),
            Some(car) => {
                out.bool(true);
                out.f64(car.time());
                let states = car.system().states().as_slice();
                out.u64(states.len() as u64);
                for s in states {
                    let (r, q, v, w) = (
                        s.position(),
                        s.orientation(),
                        s.velocity(),
                        s.angular_velocity(),
                    );
                    out.f64s(&[
                        r.x, r.y, r.z, q.w, q.i, q.j, q.k, v.x, v.y, v.z, w.x, w.y, w.z,
                    ]);
                }
                // What the next steps solve with, so they continue bit-identically.
                let memory = car.system().solver_memory();
                out.u64(u64::from(memory.steps_since_factorization));
                out.bool(memory.factorized_poses.is_some());
                for (r, q) in memory.factorized_poses.iter().flatten() {
                    out.f64s(&[r.x, r.y, r.z, q.w, q.i, q.j, q.k]);
                }
                out.u64(memory.lambda.len() as u64);
                out.f64s(&memory.lambda);
            }
        }
    }

    fn read_state(&mut self, input: &mut StateReader) -> Result<(), StateError> {
        let mut f = [0.0; 12];
        input.f64s_into(&mut f)?;
        if f.iter().any(|x| !x.is_finite()) {
            return Err(StateError(
                "non-finite parameter in the quarter-car state".to_string(),
            ));
        }
        let [
            m1,
            m2,
            m3,
            m4,
            ks,
            ns,
            kt,
            nt,
            ls0,
            max_step,
            z_road,
            dz_road,
        ] = f;
        let mut samples = [None; 2];
        for sample in &mut samples {
            let present = input.bool()?;
            let mut pair = [0.0; 2];
            input.f64s_into(&mut pair)?;
            if pair.iter().any(|x| !x.is_finite()) {
                return Err(StateError("non-finite road history".to_string()));
            }
            *sample = present.then_some((pair[0], pair[1]));
        }
        let joint_a = match input.i32()? {
            0 => JointA::Revolute,
            1 => JointA::Cylindrical,
            other => return Err(StateError(format!("joint_a = {other} is neither 0 nor 1"))),
        };
        let tyre_liftoff = input.bool()?;
        let params = QuarterCarParams {
            m1,
            m2,
            m3,
            m4,
            ks,
            ns,
            kt,
            nt,
            ls0,
            joint_a,
            tyre_liftoff,
        };
        let mut motion = None;
        if input.bool()? {
            let time = input.f64()?;
            let n = input.u64()?;
            let mut states = Vec::new();
            for _ in 0..n.min(64) {
                let mut b = [0.0; BODY_STATE_LEN];
                input.f64s_into(&mut b)?;
                if b.iter().any(|x| !x.is_finite()) {
                    return Err(StateError("non-finite body state".to_string()));
                }
                // Stored as written: renormalising would change the bits and break bit-identical restarts.
                let orientation =
                    UnitQuaternion::new_unchecked(Quaternion::new(b[3], b[4], b[5], b[6]));
                let mut s = BodyState::default();
                s.set_position(Vector3::new(b[0], b[1], b[2]));
                s.set_orientation(orientation);
                s.set_velocity(Vector3::new(b[7], b[8], b[9]));
                s.set_angular_velocity(Vector3::new(b[10], b[11], b[12]));
                states.push(s);
            }
            if !time.is_finite() {
                return Err(StateError("non-finite time".to_string()));
            }
            let steps_since_factorization = u32::try_from(input.u64()?)
                .map_err(|_| StateError("factorisation age out of range".to_string()))?;
            let mut factorized_poses = None;
            if input.bool()? {
                let mut poses = Vec::with_capacity(states.len());
                for _ in 0..states.len() {
                    let mut p = [0.0; POSE_LEN];
                    input.f64s_into(&mut p)?;
                    if p.iter().any(|x| !x.is_finite()) {
                        return Err(StateError("non-finite factorisation pose".to_string()));
                    }
                    poses.push((
                        Vector3::new(p[0], p[1], p[2]),
                        UnitQuaternion::new_unchecked(Quaternion::new(p[3], p[4], p[5], p[6])),
                    ));
                }
                factorized_poses = Some(poses);
            }
            let mut lambda = vec![0.0; input.u64()?.min(MAX_CONSTRAINTS) as usize];
            input.f64s_into(&mut lambda)?;
            if lambda.iter().any(|x| !x.is_finite()) {
                return Err(StateError("non-finite multipliers".to_string()));
            }
            let memory = SolverMemory {
                factorized_poses,
                steps_since_factorization,
                lambda,
            };
            motion = Some((time, states, memory));
        }
        // Everything read and checked: now change the model.
        self.params = params;
        self.max_step = max_step;
        (self.z_road, self.dz_road) = (z_road, dz_road);
        self.road_history = RateHistory::from_samples(samples);
        match motion {
            None => {
                self.car = None;
                self.built_with = None;
                self.outputs = None;
            }
            Some((time, states, memory)) => {
                self.ensure_built();
                let car = self.car.as_mut().ok_or_else(|| {
                    StateError("the stored parameters have no equilibrium".to_string())
                })?;
                if states.len() != car.system().states().len() {
                    return Err(StateError(format!(
                        "{} body states for a model with {}",
                        states.len(),
                        car.system().states().len()
                    )));
                }
                for (i, s) in states.into_iter().enumerate() {
                    *car.system_mut().states_mut().body_mut(i) = s;
                }
                car.system_mut().set_time(time);
                car.system_mut()
                    .restore_solver_memory(&memory)
                    .map_err(|e| StateError(e.to_string()))?;
                let (z, dz) = (self.z_road, self.dz_road);
                car.set_road_hold(z, dz, 0.0);
                self.outputs = Some(car.outputs());
            }
        }
        Ok(())
    }
}
