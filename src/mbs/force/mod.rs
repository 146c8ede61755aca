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

    /// Newton convergence threshold of each continuous state: a change below it is converged
    /// (1e-10 by default).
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

    /// Checks the element's parameters together after parameter `changed` (of
    /// [`Self::parameters`]) was set (the engine rolls a refused change back). A controller may
    /// set a parameter every step: what the change cannot have affected need not be checked.
    fn validate(&self, _changed: usize) -> Result<(), ParameterError> {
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

#[cfg(test)]
mod tests {
    //! Expected values are hand calculations on poses chosen so that every product is exact
    //! or nearly so (a quarter turn about z maps body x to global y and body y to −x).
    use super::*;
    use crate::mbs::body::BodyState;
    use nalgebra::{Matrix3, UnitQuaternion};

    fn close(a: Vector3<f64>, b: [f64; 3]) -> bool {
        (a - Vector3::from(b)).norm() <= 1e-12 * (1.0 + a.norm())
    }

    /// Body 0 at (1, 2, 3) turned a quarter turn about z, moving at (0.1, 0, 0) and spinning
    /// at 2 rad/s about z; body 1 at rest at the origin.
    fn states() -> BodyStates {
        let quarter =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        BodyStates::new(vec![
            BodyState::new(
                Vector3::new(1.0, 2.0, 3.0),
                quarter,
                Vector3::new(0.1, 0.0, 0.0),
                Vector3::new(0.0, 0.0, 2.0),
            ),
            BodyState::default(),
        ])
    }

    fn marker(body: BodyRef, point: [f64; 3]) -> Marker {
        Marker {
            body,
            point: Vector3::from(point),
            frame: Matrix3::identity(),
        }
    }

    #[test]
    fn forces_and_torques_accumulate_per_body_the_ground_takes_none_and_clear_zeroes() {
        let mut f = GeneralizedForces::new(2);
        f.add_force(BodyRef::Ground, Vector3::new(9.0, 9.0, 9.0));
        f.add_torque(BodyRef::Ground, Vector3::new(9.0, 9.0, 9.0));
        for _ in 0..2 {
            f.add_force(BodyRef::Body(1), Vector3::new(1.0, 2.0, 3.0));
            f.add_torque(BodyRef::Body(0), Vector3::new(-1.0, 0.5, 4.0));
        }
        assert_eq!(f.force(0), Vector3::zeros());
        assert_eq!(f.force(1), Vector3::new(2.0, 4.0, 6.0));
        assert_eq!(f.torque(0), Vector3::new(-2.0, 1.0, 8.0));
        assert_eq!(f.torque(1), Vector3::zeros());
        f.clear();
        for i in 0..2 {
            assert_eq!(
                (f.force(i), f.torque(i)),
                (Vector3::zeros(), Vector3::zeros())
            );
        }
    }

    #[test]
    fn a_force_at_a_marker_adds_its_moment_about_the_centre_of_mass() {
        // Body point (1, 0, 0) of body 0 is the global arm (0, 1, 0): (0, 1, 0) × (0, 0, 2) = (2, 0, 0).
        let s = states();
        let mut f = GeneralizedForces::new(2);
        for _ in 0..2 {
            f.add_force_at_marker(
                &s,
                &marker(BodyRef::Body(0), [1.0, 0.0, 0.0]),
                Vector3::new(0.0, 0.0, 2.0),
            );
        }
        f.add_force_at_marker(
            &s,
            &marker(BodyRef::Ground, [1.0, 0.0, 0.0]),
            Vector3::new(5.0, 0.0, 0.0),
        );
        assert_eq!(f.force(0), Vector3::new(0.0, 0.0, 4.0));
        assert!(close(f.torque(0), [4.0, 0.0, 0.0]), "{}", f.torque(0));
        assert_eq!(
            (f.force(1), f.torque(1)),
            (Vector3::zeros(), Vector3::zeros())
        );
    }

    #[test]
    fn a_line_force_pulls_marker_1_along_the_direction_and_marker_2_against_it() {
        let s = states();
        let mut f = GeneralizedForces::new(2);
        let (m1, m2) = (
            marker(BodyRef::Body(0), [0.0; 3]),
            marker(BodyRef::Body(1), [0.0; 3]),
        );
        f.add_line_force(&s, &m1, &m2, Vector3::new(0.6, 0.0, 0.8), 3.0);
        assert!(close(f.force(0), [1.8, 0.0, 2.4]));
        assert!(close(f.force(1), [-1.8, 0.0, -2.4]));
    }

    #[test]
    fn line_kinematics_gives_length_rate_and_unit_vector_and_no_nan_for_coincident_points() {
        // Marker 1: body 0's point (0, −0.5, 0), globally (1, 2, 3) + (0.5, 0, 0), moving at
        // (0.1, 0, 0) + (0, 0, 2) × (0.5, 0, 0) = (0.1, 1, 0). Marker 2 on the ground at
        // (4.5, 6, 3): d = (3, 4, 0), L = 5, e = (0.6, 0.8, 0), L' = e · (0 − (0.1, 1, 0)) = −0.86.
        let s = states();
        let m1 = marker(BodyRef::Body(0), [0.0, -0.5, 0.0]);
        let (length, rate, e) = line_kinematics(&s, &m1, &marker(BodyRef::Ground, [4.5, 6.0, 3.0]));
        assert!((length - 5.0).abs() < 1e-12, "{length}");
        assert!((rate + 0.86).abs() < 1e-12, "{rate}");
        assert!(close(e, [0.6, 0.8, 0.0]), "{e}");
        // The reverse line: same length, same rate, the opposite direction.
        let (length, rate, e) = line_kinematics(&s, &marker(BodyRef::Ground, [4.5, 6.0, 3.0]), &m1);
        assert!((length - 5.0).abs() < 1e-12 && (rate + 0.86).abs() < 1e-12);
        assert!(close(e, [-0.6, -0.8, 0.0]), "{e}");
        let (length, rate, e) = line_kinematics(&s, &m1, &marker(BodyRef::Ground, [1.5, 2.0, 3.0]));
        assert_eq!((length, rate, e), (0.0, 0.0, Vector3::zeros()));
    }

    /// An element with only the required methods, and one with named parameters of both kinds.
    #[derive(Clone)]
    struct Bare {
        gain: f64,
        on: bool,
        offset: Vector3<f64>,
    }

    impl ForceElement for Bare {
        fn name(&self) -> &str {
            "bare"
        }
        fn apply(&self, _: &ForceContext, _: ElementState, _: &mut GeneralizedForces) {}
    }

    #[derive(Clone)]
    struct Named {
        inner: Bare,
    }

    impl ForceElement for Named {
        element_parameters!("gain" => inner.gain, "on" => inner.on, "offset_y" => inner.offset.y);
        fn name(&self) -> &str {
            "named"
        }
        fn apply(&self, _: &ForceContext, _: ElementState, _: &mut GeneralizedForces) {}
    }

    fn bare() -> Bare {
        Bare {
            gain: 2.5,
            on: true,
            offset: Vector3::new(1.0, -3.0, 4.0),
        }
    }

    #[test]
    fn the_trait_defaults_are_no_states_no_measure_no_energy_and_no_parameters() {
        let (s, inputs) = (states(), Inputs::default());
        let ctx = ForceContext {
            states: &s,
            time: 0.0,
            inputs: &inputs,
            bodies: &[],
        };
        let e = bare();
        assert_eq!(
            e.layout(),
            StateLayout {
                continuous: 0,
                discrete: 0,
                stiff: false
            }
        );
        assert_eq!(e.state_tolerance(0), 1e-10);
        assert!(e.measure(&ctx, ElementState::NONE).is_none());
        assert_eq!(e.potential_energy(&ctx, ElementState::NONE), 0.0);
        assert!(e.parameters().is_empty());
        assert!(e.parameter(0).is_nan());
        let mut e = e;
        assert_eq!(
            e.set_parameter(0, 1.0),
            Err(ParameterError("no parameter 0".into()))
        );
        assert_eq!(e.validate(0), Ok(()));
    }

    #[test]
    fn element_parameters_read_and_write_f64_and_bool_fields_by_index() {
        let mut e = Named { inner: bare() };
        assert_eq!(e.parameters(), ["gain", "on", "offset_y"]);
        assert_eq!(
            [e.parameter(0), e.parameter(1), e.parameter(2)],
            [2.5, 1.0, -3.0]
        );
        assert!(e.parameter(3).is_nan());
        assert_eq!(e.set_parameter(0, -7.0), Ok(()));
        assert_eq!(e.set_parameter(1, 0.0), Ok(()));
        assert_eq!(e.set_parameter(2, 0.25), Ok(()));
        assert_eq!(
            (e.inner.gain, e.inner.on, e.inner.offset),
            (-7.0, false, Vector3::new(1.0, 0.25, 4.0))
        );
        assert_eq!(e.parameter(1), 0.0);
        // Any non-zero value is true.
        for v in [0.5, -1.0] {
            e.inner.on = false;
            e.set_parameter(1, v).unwrap();
            assert!(e.inner.on, "{v}");
        }
        assert_eq!(
            e.set_parameter(3, 1.0),
            Err(ParameterError("no parameter 3".into()))
        );
    }

    #[test]
    fn a_boxed_element_clones_itself_and_downcasts_to_its_type() {
        let boxed: Box<dyn ForceElement> = Box::new(bare());
        let copy = boxed.clone();
        let b = copy.as_any().downcast_ref::<Bare>().expect("a Bare");
        assert_eq!(
            (b.gain, b.on, b.offset),
            (2.5, true, Vector3::new(1.0, -3.0, 4.0))
        );
        assert!(copy.as_any().downcast_ref::<Named>().is_none());
        assert_eq!(copy.name(), "bare");
    }
}
