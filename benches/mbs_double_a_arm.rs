//! 12 s of the double A-arm quarter car on an ISO 8608 class C road at 20 m/s (harmonic
//! superposition, fixed seed) at the validated step h = 1 ms (classical RK4 + projection).
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use suspension_fmu::mbs::file::SignalEntry;
use suspension_fmu::vehicle::damper::DamperModel;
use suspension_fmu::vehicle::double_a_arm::{
    QuarterCar, QuarterCarParams, QuarterCarStructure, Road,
};
use suspension_fmu::vehicle::road::iso8608_entry;

const T_END: f64 = 12.0;
const H: f64 = 1e-3;

fn road() -> SignalEntry {
    iso8608_entry(20.0, 42, 256e-6, 1.0)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("double_a_arm_iso_c_12s");
    group.sample_size(10);
    // Road evaluated inside the model (200 harmonics at every RK stage time).
    let start = QuarterCar::new(&QuarterCarParams::default(), Road::Function(road())).unwrap();
    group.bench_function("road_function_h1ms", |b| {
        b.iter_batched(
            || QuarterCar::new(&QuarterCarParams::default(), Road::Function(road())).unwrap(),
            |mut car| {
                car.advance(T_END, H).unwrap();
                black_box(car.outputs())
            },
            criterion::BatchSize::LargeInput,
        )
    });
    drop(start);
    // FMU-like: the road is sampled beforehand and set from outside every step.
    let f = suspension_fmu::mbs::file::build::time_function(
        &road(),
        &suspension_fmu::vehicle::extensions(),
        "road",
    )
    .unwrap();
    let samples: Vec<[f64; 3]> = (0..=(T_END / H).round() as usize)
        .map(|k| f.eval(k as f64 * H))
        .collect();
    group.bench_function("road_input_h1ms", |b| {
        b.iter_batched(
            || QuarterCar::new(&QuarterCarParams::default(), Road::External { z0: 0.0 }).unwrap(),
            |mut car| {
                for s in &samples[..samples.len() - 1] {
                    car.set_road(s[0], s[1]);
                    car.advance(H, H).unwrap();
                }
                black_box(car.outputs())
            },
            criterion::BatchSize::LargeInput,
        )
    });
    group.finish();
}

/// The cost per step of the three damper models side by side: 1 s of the class C road with the
/// road sampled and set from outside every 1 ms step, as the FMU does.
fn damper_models(c: &mut Criterion) {
    let mut group = c.benchmark_group("damper_model_1s");
    group.sample_size(10);
    let f = suspension_fmu::mbs::file::build::time_function(
        &road(),
        &suspension_fmu::vehicle::extensions(),
        "road",
    )
    .unwrap();
    let samples: Vec<[f64; 3]> = (0..=1000).map(|k| f.eval(2.0 + k as f64 * H)).collect();
    for model in [
        DamperModel::Linear,
        DamperModel::Map,
        DamperModel::Hydraulic,
    ] {
        let params = QuarterCarParams::default();
        let structure = QuarterCarStructure {
            damper: model,
            ..params.structure()
        };
        group.bench_function(format!("{}_{}", model.index(), model.name()), |b| {
            b.iter_batched(
                || {
                    QuarterCar::build(&structure, &params.paths(), Road::External { z0: 0.0 })
                        .unwrap()
                },
                |mut car| {
                    for s in &samples[..samples.len() - 1] {
                        car.set_road_hold(s[0], s[1], s[2]);
                        car.advance(H, H).unwrap();
                        black_box(car.outputs());
                    }
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, bench, damper_models);
criterion_main!(benches);
