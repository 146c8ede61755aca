//! One communication step of the full car (13 bodies, 68 constraint equations) as the
//! SemiActiveCar FMU takes it, without the FMI layer: the four-poster road (followed exactly at
//! every RK stage), the valve currents (held at 1 A), 1 ms of the engine (one RK4 or ARK3 step and the projection)
//! and the signals (one more dynamics evaluation for the accelerations). Map, hydraulic and
//! linear dampers; 1000 steps per iteration, from the static equilibrium at t = 2 s of the road.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;
use suspension_fmu::vehicle::car::{Car, CarStructure};
use suspension_fmu::vehicle::damper::DamperModel;
use suspension_fmu::vehicle::four_poster::{FourPosterRoad, FourPosterSpec, RoadPost};

const H: f64 = 1e-3;
const STEPS: usize = 1000;

fn run(car: &mut Car, start: usize) {
    for k in start..start + STEPS {
        car.system_mut().set_time(k as f64 * H);
        for corner in 0..4 {
            car.set_valve_current(corner, 1.0).unwrap();
        }
        car.advance(H, H).unwrap();
        black_box(car.signals());
    }
}

fn bench(c: &mut Criterion) {
    let road = Arc::new(FourPosterRoad::new(&FourPosterSpec::PAPER).unwrap());
    let mut group = c.benchmark_group("car_1000_steps_1ms");
    group.sample_size(10);
    for (name, damper) in [
        ("map", DamperModel::Map),
        ("hydraulic", DamperModel::Hydraulic),
        ("linear", DamperModel::Linear),
    ] {
        let structure = CarStructure {
            damper,
            valve_time_constant: 0.0,
        };
        let mut warm = Car::build(&structure, &[], road.eval(0.0).map(|[z, _, _]| z)).unwrap();
        for post in 0..4 {
            let signal = RoadPost {
                road: Arc::clone(&road),
                post,
                start: 0.0,
            };
            warm.follow_road(post, Some(Arc::new(signal)));
        }
        run(&mut warm, 0);
        run(&mut warm, STEPS);
        group.bench_function(name, |b| {
            b.iter_batched_ref(
                || warm.clone(),
                |car| run(car, 2 * STEPS),
                criterion::BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
