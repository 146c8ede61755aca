//! A large mechanism on the block-sparse factorisation: the chain of 40 parallel four-bar loops
//! of `mechanisms/four_bar_chain_40.json` (81 bodies, 121 revolute joints, 605 equations of which
//! 120 are redundant), released from rest at 60 degrees from hanging. Its exact motion is the
//! rigid pendulum of the common crank angle (see `bench/four_bar_chain.py`).
use std::path::Path;
use suspension_fmu::mbs::file::MechanismFile;

mod four_bar;

#[test]
fn chain_of_forty_loops_on_the_sparse_factorisation_follows_the_exact_motion() {
    let file = MechanismFile::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("mechanisms/four_bar_chain_40.json"),
    )
    .unwrap();
    let mut sys = file.build_system().unwrap();
    assert_eq!(sys.bodies().len(), 81);
    assert_eq!(sys.constraint_count(), 605);
    let cranks: Vec<usize> = (0..=40)
        .map(|k| sys.body_index(&format!("crank{k}")).unwrap())
        .collect();
    let (interval, steps) = (0.01, 200);
    let reference = four_bar::crank_angle(40, [-30f64.to_radians(), 0.0], interval, steps, 1000);
    let e0 = sys.kinetic_energy() + sys.potential_energy();
    let (mut worst, mut worst_energy, mut worst_violation): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let start = std::time::Instant::now();
    for theta in &reference[1..] {
        sys.advance(interval, file.solver.max_step).unwrap();
        for &c in &cranks {
            let r = sys.states().body(c).rotation();
            worst = worst.max((r[(1, 0)].atan2(r[(0, 0)]) - theta).abs());
        }
        let e = sys.kinetic_energy() + sys.potential_energy();
        worst_energy = worst_energy.max((e - e0).abs());
        let (p, v) = sys.violation();
        worst_violation = worst_violation.max(p).max(v);
    }
    println!(
        "40 loops, 2 s: angle error {worst:.3e} rad, energy error {worst_energy:.3e} J, violation {worst_violation:.2e}, {:.1} us per step, smallest pivot ratio {:.2e}, {:?}",
        start.elapsed().as_secs_f64() * 1e6 / 2000.0,
        sys.pivot_ratio(),
        sys.solver_stats()
    );
    // RK4 at 1 ms: 1e-9 rad is four orders below what the step could hide.
    assert!(worst < 1e-8, "angle error {worst:e}");
    assert!(
        worst_energy < 1e-7 * e0.abs(),
        "energy error {worst_energy:e}"
    );
    assert!(worst_violation < 1e-9, "violation {worst_violation:e}");
    // Each stage's solve starts from its predictor plus the predictor's error extrapolated from
    // the last steps (src/mbs/integrator/guess.rs): 2.6 refinement sweeps per step here, against
    // 10 when a stage started from the previous stage's λ alone, and no solve stalls.
    let stats = sys.solver_stats();
    assert!(
        stats.refinements < 4 * 2000 && stats.refactorizations == 0,
        "refinement sweeps {} and stalled solves {} in 2000 steps",
        stats.refinements,
        stats.refactorizations
    );
}
