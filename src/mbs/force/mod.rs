//! Force elements: the open [`ForceElement`] trait, the elements' own states and parameters, and
//! the built-in elements ([`builtin`]).
//!
//! A force element reads body states (through markers) from the [`ForceContext`] and adds forces and
//! torques to [`GeneralizedForces`]. It may own states of its own ([`StateLayout`]):
//! - continuous states x with first-order dynamics ẋ = g(bodies, x, t) (chamber pressures, gas
//!   volumes, a valve-current lag, controller integrators). The engine integrates them together with
//!   the bodies; an element that declares them `stiff` (time constants far below the step) is
//!   integrated by the L-stable implicit part of the step with the Jacobian ∂g/∂x the element
//!   provides ([`ForceElement::rate_jacobian`]);
//! - discrete states d, updated once after every internal step ([`ForceElement::update_discrete`]).
//!
//! Both are part of the system's state value ([`crate::mbs::SystemState`]): snapshots, restarts and
//! the static-equilibrium start (each element starts at its own steady state,
//! [`ForceElement::steady_state`]) include them.
//!
//! Every numeric field of an element that a user may want to change is a named parameter
//! ([`ForceElement::parameters`]), addressed from outside by the path `<element name>.<field>`
//! ([`crate::mbs::System::parameter`]). Implementations list them with [`element_parameters!`].
//!
//! Other modules implement the trait for their own elements (e.g. the vehicle layer's CVSA damper
//! and tyre) and register them for the file format ([`crate::mbs::file::Extensions`]). `apply`,
//! `rates` and `rate_jacobian` must not allocate: they run in every integration stage.
use crate::mbs::body::{BodyRef, BodyStates, Marker, RigidBody};
use crate::mbs::signal::Inputs;
use nalgebra::Vector3;

pub mod builtin;

pub use builtin::{
    AppliedForce, AppliedTorque, Bushing, Curve, Gravity, RotationalSpringDamper, SpringDamper,
    VerticalContact, relative_angle,
};

/// What a force element sees: body states, time, external inputs and mass properties.
pub struct ForceContext<'a> {
    pub states: &'a BodyStates,
    pub time: f64,
    pub inputs: &'a Inputs,
    pub bodies: &'a [RigidBody],
}

/// The element's own states at the point of evaluation: continuous x and discrete d.
#[derive(Clone, Copy, Debug)]
pub struct ElementState<'a> {
    pub continuous: &'a [f64],
    pub discrete: &'a [f64],
}

impl ElementState<'_> {
    /// For elements without states.
    pub const NONE: ElementState<'static> = ElementState {
        continuous: &[],
        discrete: &[],
    };
}

/// How many states an element owns and how the continuous ones are integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct StateLayout {
    pub continuous: usize,
    pub discrete: usize,
    /// The continuous states are stiff: integrate them implicitly (the element provides the
    /// Jacobian of its rates).
    pub stiff: bool,
}

/// One scalar summary of an element for output: e.g. spring length, its rate and the tension force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementMeasure {
    /// Length, angle or deflection (element specific, documented per element).
    pub coordinate: f64,
    pub rate: f64,
    pub force: f64,
}

/// Applied forces and torques (about the CoM) per body in the global frame.
#[derive(Debug, Clone, Default)]
pub struct GeneralizedForces {
    forces: Vec<Vector3<f64>>,
    torques: Vec<Vector3<f64>>,
}

impl GeneralizedForces {
    pub fn new(bodies: usize) -> Self {
        Self {
            forces: vec![Vector3::zeros(); bodies],
            torques: vec![Vector3::zeros(); bodies],
        }
    }
    pub fn clear(&mut self) {
        self.forces.iter_mut().for_each(|f| *f = Vector3::zeros());
        self.torques.iter_mut().for_each(|t| *t = Vector3::zeros());
    }
    pub fn force(&self, body: usize) -> Vector3<f64> {
        self.forces[body]
    }
    pub fn torque(&self, body: usize) -> Vector3<f64> {
        self.torques[body]
    }
    /// Adds a force at the CoM (ignored for the ground).
    pub fn add_force(&mut self, body: BodyRef, force: Vector3<f64>) {
        if let BodyRef::Body(i) = body {
            self.forces[i] += force;
        }
    }
    pub fn add_torque(&mut self, body: BodyRef, torque: Vector3<f64>) {
        if let BodyRef::Body(i) = body {
            self.torques[i] += torque;
        }
    }
    /// Adds a global force acting at a marker point (force plus its moment about the CoM).
    pub fn add_force_at_marker(
        &mut self,
        states: &BodyStates,
        marker: &Marker,
        force: Vector3<f64>,
    ) {
        if let BodyRef::Body(i) = marker.body {
            self.forces[i] += force;
            self.torques[i] += states.marker_arm(marker).cross(&force);
        }
    }
    /// A force along the line of two markers: `tension` pulls the points together.
    pub fn add_line_force(
        &mut self,
        states: &BodyStates,
        marker1: &Marker,
        marker2: &Marker,
        direction: Vector3<f64>,
        tension: f64,
    ) {
        self.add_force_at_marker(states, marker1, tension * direction);
        self.add_force_at_marker(states, marker2, -tension * direction);
    }
}

/// Length L, rate L' and unit vector from marker 1 to marker 2 of a line between two markers.
pub fn line_kinematics(
    states: &BodyStates,
    marker1: &Marker,
    marker2: &Marker,
) -> (f64, f64, Vector3<f64>) {
    let d = states.marker_position(marker2) - states.marker_position(marker1);
    let length = d.norm();
    let e = if length > 0.0 {
        d / length
    } else {
        Vector3::zeros()
    };
    let rate = e.dot(&(states.marker_velocity(marker2) - states.marker_velocity(marker1)));
    (length, rate, e)
}

/// Why a parameter value was refused.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterError(pub String);

/// A force element. `apply` adds this element's forces for the current state.
pub trait ForceElement: CloneElement + Send + Sync {
    fn name(&self) -> &str;

    /// The states this element owns (none by default).
    fn layout(&self) -> StateLayout {
        StateLayout::default()
    }

    fn apply(&self, ctx: &ForceContext, own: ElementState, forces: &mut GeneralizedForces);

    /// ẋ of the continuous states into `rates` (length `layout().continuous`).
    fn rates(&self, _ctx: &ForceContext, _own: ElementState, _rates: &mut [f64]) {}

    /// ∂ẋ/∂x, row-major n × n, for stiff elements (the implicit stages' Newton iteration).
    fn rate_jacobian(&self, _ctx: &ForceContext, _own: ElementState, _jacobian: &mut [f64]) {}

    /// Newton convergence threshold of each continuous state: a change below it is converged.
    fn state_tolerance(&self, _index: usize) -> f64 {
        1e-10
    }

    /// Sets the element's states to their steady state at the current kinematics (static
    /// equilibrium start). Default: leave them as they are.
    fn steady_state(&self, _ctx: &ForceContext, _continuous: &mut [f64], _discrete: &mut [f64]) {}

    /// Updates the discrete states after an internal step, at the step's end state.
    fn update_discrete(&self, _ctx: &ForceContext, _continuous: &[f64], _discrete: &mut [f64]) {}

    /// Scalar output (length/deflection, rate, force), if the element has one.
    fn measure(&self, _ctx: &ForceContext, _own: ElementState) -> Option<ElementMeasure> {
        None
    }

    /// Potential energy stored in the element (0 for dissipative or non-conservative elements).
    fn potential_energy(&self, _ctx: &ForceContext, _own: ElementState) -> f64 {
        0.0
    }

    /// Names of the numeric parameters, addressed as `<element name>.<parameter name>`.
    fn parameters(&self) -> &'static [&'static str] {
        &[]
    }

    /// Value of parameter `index` (of [`Self::parameters`]).
    fn parameter(&self, _index: usize) -> f64 {
        f64::NAN
    }

    /// Sets parameter `index`; the engine has checked the value is finite.
    fn set_parameter(&mut self, index: usize, _value: f64) -> Result<(), ParameterError> {
        Err(ParameterError(format!("no parameter {index}")))
    }

    /// Checks the element's parameters together after a change (the engine rolls a refused
    /// change back).
    fn validate(&self) -> Result<(), ParameterError> {
        Ok(())
    }
}

/// Object-safe cloning and downcasting of force elements (blanket-implemented for every
/// `Clone` element).
pub trait CloneElement {
    fn clone_element(&self) -> Box<dyn ForceElement>;
    /// The element as `Any`, so the layer that defined an element type can read its own fields.
    fn as_any(&self) -> &dyn std::any::Any;
}

impl<T: ForceElement + Clone + 'static> CloneElement for T {
    fn clone_element(&self) -> Box<dyn ForceElement> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

impl Clone for Box<dyn ForceElement> {
    fn clone(&self) -> Self {
        self.clone_element()
    }
}

/// A parameter field's value as f64 (booleans as 0 / 1).
pub trait ParameterValue {
    fn get(&self) -> f64;
    fn put(&mut self, value: f64);
}

impl ParameterValue for f64 {
    fn get(&self) -> f64 {
        *self
    }
    fn put(&mut self, value: f64) {
        *self = value;
    }
}

impl ParameterValue for bool {
    fn get(&self) -> f64 {
        f64::from(u8::from(*self))
    }
    fn put(&mut self, value: f64) {
        *self = value != 0.0;
    }
}

/// Implements [`ForceElement::parameters`], `parameter` and `set_parameter` from a list of
/// `"name" => field.path` pairs (fields of type f64 or bool).
#[macro_export]
macro_rules! element_parameters {
    ($($name:literal => $($field:ident).+),+ $(,)?) => {
        fn parameters(&self) -> &'static [&'static str] {
            &[$($name),+]
        }
        fn parameter(&self, index: usize) -> f64 {
            let mut k = 0usize;
            $(
                if index == k {
                    return $crate::mbs::force::ParameterValue::get(&self.$($field).+);
                }
                k += 1;
            )+
            let _ = k;
            f64::NAN
        }
        fn set_parameter(
            &mut self,
            index: usize,
            value: f64,
        ) -> Result<(), $crate::mbs::force::ParameterError> {
            let mut k = 0usize;
            $(
                if index == k {
                    $crate::mbs::force::ParameterValue::put(&mut self.$($field).+, value);
                    return Ok(());
                }
                k += 1;
            )+
            let _ = k;
            Err($crate::mbs::force::ParameterError(format!("no parameter {index}")))
        }
    };
}
