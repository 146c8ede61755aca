//! The quarter car's static equilibrium at the edges of its parameter space: a design whose
//! equilibrium the continuation reaches only at the linkage's dead point is refused naming it.

use suspension_fmu::models::double_wishbone::BINDINGS;
use suspension_fmu::vehicle::damper::DamperModel;
use suspension_fmu::vehicle::double_a_arm::{JointA, QuarterCar, QuarterCarStructure, Road};

/// The map damper with lift-off, as the parameter-space sweep's design that stepped 11x its
/// default run.
const STRUCTURE: QuarterCarStructure = QuarterCarStructure {
    joint_a: JointA::Revolute,
    damper: DamperModel::Map,
    valve_time_constant: 0.0,
};

fn build(bound: [f64; 9]) -> Result<QuarterCar, String> {
    let mut values: Vec<(&str, f64)> = BINDINGS
        .iter()
        .zip(bound)
        .map(|(&(_, path), v)| (path, v))
        .collect();
    values.push(("tyre.unilateral", 1.0));
    QuarterCar::build(&STRUCTURE, &values, Road::External { z0: 0.0 }).map_err(|e| e.to_string())
}

#[test]
fn an_equilibrium_at_the_rebound_dead_point_is_refused_naming_it() {
    // m1..m4, Ks, Ns, Kt, Nt, Ls0: a 0.96 m spring of 928 kN/m (free length twice the 0.453 m
    // it has at the design position) under a 343 kg wheel pushes the wheel down to -0.223 m of
    // travel, where the arms line up and carry 323 kN of spring force.
    let dead = [
        342.68, 0.2323, 342.57, 3.8306, 928_118.0, 504.12, 30_866.0, 4171.8, 0.96029,
    ];
    let error = build(dead).err().expect("refused");
    assert!(
        error.contains("dead point") && error.contains("nearly dependent"),
        "{error}"
    );
    // The same car with the design's spring (72 kN/m, 0.542 m) stands clear of it.
    let mut nominal = dead;
    nominal[4] = 72_000.0;
    nominal[8] = 0.5419536576057864;
    let car = build(nominal).expect("the design's spring carries it");
    assert!(car.system().pivot_ratio() > 1e-2);
}
