//! The full car of "Optimization of mechatronic systems: application to a modern car equipped
//! with a semi-active suspension" on a four-poster rig, built from `mechanisms/full_car.json`:
//! a free chassis on four double A-arm corners with tie rods, coil springs, CVSA dampers,
//! anti-roll bars and rig tyres, its parameters set by name.
//!
//! The road heights are inputs held over each communication step as z + ż τ + ½ z̈ τ²
//! ([`Car::set_road_hold`]), or signals the car follows exactly at every RK stage
//! ([`Car::follow_road`]); the valve currents are the dampers' `current` parameters.
//!
//! Signals per corner (FL, FR, RL, RR), as the car's specification defines them: `a_body` the
//! vertical acceleration of the chassis point S1 (the coil-over's upper mount), `v_rattle` the
//! rate of change of the coil-over length S1-S4 (extension positive), `rattle` its length minus the
//! design length, `f_tyre` the vertical tyre force. Body motion: heave (z of the CoG from its
//! design value), roll and pitch (Rxyz angles of the chassis), their rates and accelerations.
use super::damper::{CvsaDamperElement, DamperModel, DamperReading};
use super::tyre::Tyre;
use crate::mbs::TimeSignal;
use crate::mbs::body::{BodyRef, Marker, rxyz_accelerations, rxyz_angles, rxyz_rates};
use crate::mbs::file::{FileError, ForceEntry, MechanismFile};
use crate::mbs::system::{MbsError, Parameter, System};
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

/// The mechanism file, embedded.
pub const MECHANISM: &str = include_str!("../../mechanisms/full_car.json");
/// The corners, in signal order.
pub const CORNERS: [&str; 4] = ["FL", "FR", "RL", "RR"];
/// The largest |coil-over length − design length| of a static equilibrium [m]: each corner is
/// the quarter car's linkage, which moves its coil-over by −0.163 m at +0.27 m of wheel travel
/// (bump) and +0.158 m at −0.22 m (rebound), where it nears its rebound dead point: a design
/// whose springs push the wheel further rests at about +0.159 m with the arms, not the spring,
/// carrying the load.
pub const MAX_STATIC_RATTLE: f64 = 0.15;

/// The smallest radius of gyration √(I/m) of the chassis about each of its axes [m] a design may
/// have. A car body spans its track (about 1.5 m) and wheelbase (about 2.8 m): real cars' are
/// 0.5 to 0.7 m in roll and 1.1 to 1.5 m in pitch and yaw (the default 0.60, 1.30, 1.37 m). The
/// declared mass and inertia ranges, drawn independently, admit bodies of a few centimetres
/// (a 9530 kg chassis with I_yy = 11 kg m²): their pitch or roll modes lie far above a car's,
/// at the explicit step's stability limit, and such runs ended with corner accelerations of
/// 300 to 1500 m/s² on a 2 to 15 cm road.
pub const MIN_CHASSIS_GYRATION: f64 = 0.3;

/// A chassis whose radius of gyration about an axis is below [`MIN_CHASSIS_GYRATION`] is
/// refused, naming the axis; `values` override the mechanism's mass and inertia.
fn check_chassis_gyration(
    system: &System,
    chassis: usize,
    values: &[(&str, f64)],
) -> Result<(), FileError> {
    let body = &system.bodies()[chassis];
    let value = |path: &str, default: f64| {
        values
            .iter()
            .rev()
            .find(|(p, _)| *p == path)
            .map_or(default, |&(_, v)| v)
    };
    let mass = value("chassis.mass", body.mass);
    for (k, axis) in ["x (roll)", "y (pitch)", "z (yaw)"].iter().enumerate() {
        let path = [
            "chassis.inertia.xx",
            "chassis.inertia.yy",
            "chassis.inertia.zz",
        ][k];
        let radius = (value(path, body.inertia[(k, k)]) / mass).sqrt();
        if radius.is_nan() || radius < MIN_CHASSIS_GYRATION {
            return Err(FileError::Model(MbsError::Parameter {
                path: path.to_string(),
                reason: format!(
                    "the chassis' radius of gyration about {axis} is {radius:.3} m, below \
                     {MIN_CHASSIS_GYRATION} m: not a car body (a car's are 0.5 to 1.5 m), its \
                     body modes beyond what the multibody step integrates"
                ),
            }));
        }
    }
    Ok(())
}

/// The length S1-S4 of the coil-over whose damper is force `damper` (NaN if it is none).
fn coil_over_length(system: &System, damper: usize) -> f64 {
    system
        .element::<CvsaDamperElement>(damper)
        .map_or(f64::NAN, |d| {
            d.reading(&system.context(), system.element_state(damper).continuous)
                .length
        })
}

/// What changes the car's structure (which states its dampers own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarStructure {
    pub damper: DamperModel,
    /// Valve-current lag [s]: 0 (none) or positive.
    pub valve_time_constant: f64,
}

impl Default for CarStructure {
    fn default() -> Self {
        Self {
            damper: DamperModel::Map,
            valve_time_constant: 0.0,
        }
    }
}

/// One corner's handles.
#[derive(Debug, Clone)]
struct Corner {
    /// The chassis-fixed upper coil-over mount S1.
    s1: Marker,
    damper: usize,
    tyre: usize,
    current: Parameter,
    road: usize,
    design_length: f64,
}

/// The car's signals at the current time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarSignals {
    pub a_body: [f64; 4],
    pub v_rattle: [f64; 4],
    pub rattle: [f64; 4],
    pub f_tyre: [f64; 4],
    pub damper: [DamperReading; 4],
    /// Heave, roll, pitch; their first and second derivatives.
    pub body: [f64; 3],
    pub body_rate: [f64; 3],
    pub body_acceleration: [f64; 3],
    /// Vertical acceleration of the chassis CoG.
    pub a_cog: f64,
    pub violation: (f64, f64),
}

impl CarSignals {
    /// Length of [`Self::to_values`].
    pub const VALUES_LEN: usize = 4 * 4 + 4 * 7 + 3 * 3 + 1 + 2;

    /// The signals as a flat list (for serialised states): a_body, v_rattle, rattle, f_tyre,
    /// the four dampers' readings (length, velocity, force, current, the two chamber pressures,
    /// gas force), body, its rate and acceleration, a_cog, the violation.
    pub fn to_values(&self) -> [f64; Self::VALUES_LEN] {
        let mut v = [0.0; Self::VALUES_LEN];
        let damper = self.damper.iter().flat_map(|d| {
            [
                d.length,
                d.velocity,
                d.force,
                d.current,
                d.p_rebound,
                d.p_compression,
                d.gas_force,
            ]
        });
        let all = self.a_body.iter().chain(&self.v_rattle).chain(&self.rattle);
        let all = all.chain(&self.f_tyre).copied().chain(damper);
        let all = all.chain(self.body).chain(self.body_rate);
        let all = all.chain(self.body_acceleration).chain([self.a_cog]);
        for (slot, x) in v
            .iter_mut()
            .zip(all.chain([self.violation.0, self.violation.1]))
        {
            *slot = x;
        }
        v
    }

    /// The signals back from [`Self::to_values`]; `None` for numbers no signals have (anything
    /// infinite or NaN, except the chamber pressures, which are NaN without the hydraulic model).
    pub fn from_values(v: &[f64; Self::VALUES_LEN]) -> Option<Self> {
        let pressure = |i: usize| (i - 16) % 7 == 4 || (i - 16) % 7 == 5;
        let valid = v
            .iter()
            .enumerate()
            .all(|(i, x)| x.is_finite() || ((16..44).contains(&i) && pressure(i) && x.is_nan()));
        if !valid {
            return None;
        }
        let four = |k: usize| [v[k], v[k + 1], v[k + 2], v[k + 3]];
        let three = |k: usize| [v[k], v[k + 1], v[k + 2]];
        let damper = std::array::from_fn(|c| {
            let d = &v[16 + 7 * c..23 + 7 * c];
            DamperReading {
                length: d[0],
                velocity: d[1],
                force: d[2],
                current: d[3],
                p_rebound: d[4],
                p_compression: d[5],
                gas_force: d[6],
            }
        });
        Some(Self {
            a_body: four(0),
            v_rattle: four(4),
            rattle: four(8),
            f_tyre: four(12),
            damper,
            body: three(44),
            body_rate: three(47),
            body_acceleration: three(50),
            a_cog: v[53],
            violation: (v[54], v[55]),
        })
    }
}

/// The car, ready to step.
#[derive(Clone)]
pub struct Car {
    system: System,
    chassis: usize,
    chassis_design_z: f64,
    corners: [Corner; 4],
    /// Tyre loads in the static equilibrium the car was built in.
    static_loads: [f64; 4],
}

fn missing(what: &str) -> FileError {
    FileError::Model(MbsError::InvalidModel {
        reason: format!("car mechanism lacks {what}"),
    })
}

/// The car's mechanism file with `structure` applied to every damper.
pub fn mechanism(structure: &CarStructure) -> Result<MechanismFile, FileError> {
    let mut file = MechanismFile::from_json(MECHANISM)?;
    for corner in CORNERS {
        let name = format!("{corner}.damper");
        let Some(ForceEntry::Extension(damper)) = file.force_mut(&name) else {
            return Err(missing(&name));
        };
        damper
            .fields
            .insert("model".into(), structure.damper.name().into());
        damper.fields.insert(
            "valve_time_constant".into(),
            structure.valve_time_constant.into(),
        );
    }
    Ok(file)
}

impl Car {
    /// Builds the car with the numeric parameters `values` (paths and values), the road heights
    /// `road` (held constant) and brings it to its static equilibrium: first that of the
    /// mechanism file's design, then, by continuation, that of `values` on the same assembly
    /// branch ([`System::continue_equilibrium`]), every coil-over within
    /// [`MAX_STATIC_RATTLE`] of its design length on the way; a design that leaves it, or whose
    /// equilibrium the branch does not reach, is an error naming the cause.
    pub fn build(
        structure: &CarStructure,
        values: &[(&str, f64)],
        road: [f64; 4],
    ) -> Result<Self, FileError> {
        let file = mechanism(structure)?;
        let system = System::new(file.build_model_with(&super::extensions())?)?;
        let targets = values
            .iter()
            .map(|&(path, value)| Ok((system.parameter(path)?, path, value)))
            .collect::<Result<Vec<_>, MbsError>>()?;
        let chassis = system
            .body_index("chassis")
            .ok_or_else(|| missing("a body \"chassis\""))?;
        check_chassis_gyration(&system, chassis, values)?;
        let point = |name: &str| {
            file.points
                .get(name)
                .map(|p| Vector3::from(*p))
                .ok_or_else(|| missing(name))
        };
        let chassis_state = *system.states().body(chassis);
        let mut corners = Vec::with_capacity(4);
        for corner in CORNERS {
            let find = |n: String| system.force_index(&n).ok_or_else(|| missing(&n));
            let damper = find(format!("{corner}.damper"))?;
            let tyre = find(format!("{corner}.tyre"))?;
            let element = system
                .element::<CvsaDamperElement>(damper)
                .ok_or_else(|| missing(&format!("a CVSA damper {corner}.damper")))?;
            system
                .element::<Tyre>(tyre)
                .ok_or_else(|| missing(&format!("a tyre {corner}.tyre")))?;
            let s1 = point(&format!("{corner}.S1"))?;
            let input = format!("{corner}.z_road");
            corners.push(Corner {
                s1: Marker {
                    body: BodyRef::Body(chassis),
                    point: chassis_state.rotation().transpose() * (s1 - chassis_state.position()),
                    frame: Matrix3::identity(),
                },
                design_length: element.design_length,
                damper,
                tyre,
                current: system.parameter(&format!("{corner}.damper.current"))?,
                road: system
                    .inputs()
                    .index_of(&input)
                    .ok_or_else(|| missing(&input))?,
            });
        }
        let corners: [Corner; 4] = corners.try_into().map_err(|_| missing("four corners"))?;
        let mut car = Self {
            system,
            chassis,
            chassis_design_z: chassis_state.position().z,
            corners,
            static_loads: [0.0; 4],
        };
        for (k, &z) in road.iter().enumerate() {
            car.set_road_hold(k, z, 0.0, 0.0);
        }
        car.system.static_equilibrium()?;
        let coil_overs: [(usize, f64); 4] =
            std::array::from_fn(|k| (car.corners[k].damper, car.corners[k].design_length));
        car.system.continue_equilibrium(&targets, |system| {
            for (corner, &(damper, design_length)) in CORNERS.iter().zip(&coil_overs) {
                let rattle = coil_over_length(system, damper) - design_length;
                if rattle.abs() > MAX_STATIC_RATTLE {
                    return Err(format!(
                        "the static equilibrium puts the {corner} coil-over {rattle:.3} m from \
                         its design length, beyond the suspension travel: the corner's linkage \
                         carries the car through ±{MAX_STATIC_RATTLE} m of coil-over travel (the \
                         spring cannot carry the corner load within it)"
                    ));
                }
            }
            Ok(())
        })?;
        car.static_loads = car.signals().f_tyre;
        Ok(car)
    }

    pub fn system(&self) -> &System {
        &self.system
    }
    pub fn system_mut(&mut self) -> &mut System {
        &mut self.system
    }
    pub fn time(&self) -> f64 {
        self.system.time()
    }
    /// The corner points S1 relative to the chassis CoG (x forward, y left) at the current pose:
    /// the controller's modal geometry.
    pub fn corner_geometry(&self) -> crate::control::CornerGeometry {
        let states = self.system.states();
        let chassis = states.body(self.chassis).position();
        let at = |k: usize| states.marker_position(&self.corners[k].s1) - chassis;
        crate::control::CornerGeometry {
            x: std::array::from_fn(|k| at(k).x),
            y: std::array::from_fn(|k| at(k).y),
        }
    }

    /// The tyre loads of the static equilibrium the car was built in.
    pub fn static_loads(&self) -> [f64; 4] {
        self.static_loads
    }

    /// Road height, rate and curvature under wheel `corner` at the current time.
    pub fn set_road_hold(&mut self, corner: usize, z: f64, dz: f64, ddz: f64) {
        let t = self.system.time();
        let input = self.corners[corner].road;
        self.system
            .inputs_mut()
            .set_with_acceleration(input, t, z, dz, ddz);
    }

    /// Wheel `corner`'s road follows `road` (its height and rate at every time the dynamics are
    /// evaluated at) instead of the hold; `None`: held again.
    pub fn follow_road(&mut self, corner: usize, road: Option<Arc<dyn TimeSignal>>) {
        let input = self.corners[corner].road;
        self.system.inputs_mut().follow(input, road);
    }

    /// The commanded valve current of corner `corner`'s damper [A].
    pub fn set_valve_current(&mut self, corner: usize, current: f64) -> Result<(), MbsError> {
        self.system
            .set_parameter(self.corners[corner].current, current)
    }

    /// Advances one communication interval `dt` with internal steps of at most `max_step`.
    pub fn advance(&mut self, dt: f64, max_step: f64) -> Result<(), MbsError> {
        self.system.advance(dt, max_step)
    }

    /// The signals at the current state (evaluates the dynamics once for the accelerations).
    pub fn signals(&mut self) -> CarSignals {
        self.system.evaluate_dynamics();
        let system = &self.system;
        let ctx = system.context();
        let chassis = system.states().body(self.chassis);
        let angles = rxyz_angles(chassis.rotation());
        let rates = rxyz_rates(&angles, &chassis.angular_velocity());
        let [acc, alpha] = system.acceleration(self.chassis);
        let angle_acc = rxyz_accelerations(&angles, &chassis.angular_velocity(), &alpha);
        let (mut a_body, mut v_rattle, mut rattle, mut f_tyre) =
            ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
        let mut damper = [DamperReading {
            length: 0.0,
            velocity: 0.0,
            force: 0.0,
            current: 0.0,
            p_rebound: f64::NAN,
            p_compression: f64::NAN,
            gas_force: 0.0,
        }; 4];
        for (k, c) in self.corners.iter().enumerate() {
            a_body[k] = system.marker_acceleration(&c.s1).z;
            if let Some(d) = system.element::<CvsaDamperElement>(c.damper) {
                damper[k] = d.reading(&ctx, system.element_state(c.damper).continuous);
            }
            v_rattle[k] = damper[k].velocity;
            rattle[k] = damper[k].length - c.design_length;
            f_tyre[k] = system.measure(c.tyre).map_or(f64::NAN, |m| m.force);
        }
        CarSignals {
            a_body,
            v_rattle,
            rattle,
            f_tyre,
            damper,
            body: [
                chassis.position().z - self.chassis_design_z,
                angles.x,
                angles.y,
            ],
            body_rate: [chassis.velocity().z, rates.x, rates.y],
            body_acceleration: [acc.z, angle_acc.x, angle_acc.y],
            a_cog: acc.z,
            violation: system.violation(),
        }
    }
}
