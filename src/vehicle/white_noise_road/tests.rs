use super::*;

/// The road of the paper's comfort runs: class C at 20 m/s, 1 ms noise, 20 Hz rig, 12 s, 4.2 cm.
fn paper_road(seed: u64) -> WhiteNoiseSpec {
    WhiteNoiseSpec {
        gd0: 256e-6,
        speed: 20.0,
        interval: 1e-3,
        rig_cutoff: 20.0,
        duration: 12.0,
        amplitude: 0.042,
        seed,
    }
}

fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let cov: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let vx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let vy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    cov / (vx * vy).sqrt()
}

#[test]
fn the_first_order_model_has_its_analytic_variance_and_correlation() {
    // Class C at 20 m/s: a = 2π 0.011 20 = 1.382 1/s, b²/(2a) = π n0² G_d / (2 n_min).
    let model = FirstOrderRoad::iso8608(256e-6, 20.0);
    let analytic = PI * N0 * N0 * 256e-6 / (2.0 * N_MIN);
    assert!((model.variance() - analytic).abs() < 1e-15);
    // 40 runs of 2000 s at 20 ms; the first 5 s (7 time constants) of each are dropped.
    let (dt, count, skip) = (0.02, 100_000, 250);
    let lag = 25; // 0.5 s
    let (mut sum_sq, mut sum_lag, mut n) = (0.0, 0.0, 0usize);
    for run in 0..40 {
        let u = model.samples(&mut Pcg32::new(1000 + run, 0), dt, count);
        for k in skip..count - lag {
            sum_sq += u[k] * u[k];
            sum_lag += u[k] * u[k + lag];
            n += 1;
        }
    }
    let variance = sum_sq / n as f64;
    let rho = sum_lag / sum_sq;
    // Correlation time 1/a = 0.72 s: about 55 000 independent stretches, standard error ~0.6 %.
    assert!(
        (variance / analytic - 1.0).abs() < 0.03,
        "variance {variance:e}, analytic {analytic:e}"
    );
    let expected_rho = (-model.corner * lag as f64 * dt).exp();
    assert!(
        (rho - expected_rho).abs() < 0.02,
        "lag-0.5 s correlation {rho}, analytic {expected_rho}"
    );
}

#[test]
fn the_scaled_road_peaks_exactly_at_the_amplitude() {
    let road = WhiteNoiseRoad::generate(&paper_road(4)).unwrap();
    assert!((road.peak().unwrap() - 0.042).abs() < 1e-15);
    // Densely sampled, the signal stays within the bound and comes within 0.1 % of it.
    let mut largest: f64 = 0.0;
    for k in 0..=240_000 {
        let z = road.eval(k as f64 * 5e-5);
        for wheel in z {
            largest = largest.max(wheel[0].abs());
        }
    }
    assert!(largest <= 0.042 * (1.0 + 1e-12), "max |z| {largest}");
    assert!(largest > 0.042 * 0.999, "max |z| {largest}");
}

#[test]
fn the_wheels_are_independent() {
    let spec = WhiteNoiseSpec {
        duration: 2000.0,
        interval: 0.01,
        amplitude: 0.0,
        ..paper_road(11)
    };
    let road = WhiteNoiseRoad::generate(&spec).unwrap();
    let samples: Vec<[[f64; 3]; 4]> = (0..200_000).map(|k| road.eval(k as f64 * 0.01)).collect();
    let wheel = |j: usize| -> Vec<f64> { samples.iter().map(|s| s[j][0]).collect() };
    let wheels: Vec<Vec<f64>> = (0..4).map(wheel).collect();
    // For two independent signals of correlation time 0.72 s over 2000 s the sample
    // correlation has a standard deviation of about √(2 · 0.72 / 2000) = 0.027.
    for i in 0..4 {
        for j in i + 1..4 {
            let r = correlation(&wheels[i], &wheels[j]);
            assert!(r.abs() < 0.12, "wheels {i} and {j}: correlation {r}");
        }
    }
    // Each wheel is perfectly correlated with itself, of course, and the variance is the
    // model's (the rig at 20 Hz removes almost nothing of a 0.22 Hz-corner spectrum).
    let variance = wheels[0].iter().map(|z| z * z).sum::<f64>() / wheels[0].len() as f64;
    let model = FirstOrderRoad::iso8608(spec.gd0, spec.speed);
    assert!(
        (variance / model.variance() - 1.0).abs() < 0.15,
        "{variance:e} vs {:e}",
        model.variance()
    );
}

#[test]
fn height_and_rate_are_continuous_and_consistent() {
    let road = WhiteNoiseRoad::generate(&paper_road(5)).unwrap();
    // Across a sample instant: z and z' continuous.
    for k in [1usize, 17, 5000, 11_999] {
        let t = k as f64 * 1e-3;
        let (before, after) = (road.eval(t - 1e-9), road.eval(t + 1e-9));
        for j in 0..4 {
            assert!((before[j][0] - after[j][0]).abs() < 1e-9, "z jumps at {t}");
            assert!((before[j][1] - after[j][1]).abs() < 1e-5, "z' jumps at {t}");
        }
    }
    // z' is the derivative of z and z'' that of z', inside an interval.
    let (t, h) = (3.2305, 1e-7);
    let (m, c, p) = (road.eval(t - h), road.eval(t), road.eval(t + h));
    for j in 0..4 {
        let dz = (p[j][0] - m[j][0]) / (2.0 * h);
        let ddz = (p[j][1] - m[j][1]) / (2.0 * h);
        assert!((dz - c[j][1]).abs() < 1e-6 * c[j][1].abs().max(1e-3), "z'");
        assert!((ddz - c[j][2]).abs() < 1e-4 * c[j][2].abs().max(1.0), "z''");
    }
}

#[test]
fn the_road_starts_flat_at_rest_and_settles_after_the_run() {
    let road = WhiteNoiseRoad::generate(&paper_road(6)).unwrap();
    assert_eq!(road.eval(0.0), [[0.0; 3]; 4]);
    assert_eq!(road.eval(-1.0), [[0.0; 3]; 4]);
    let late = road.eval(100.0);
    let later = road.eval(200.0);
    for j in 0..4 {
        assert!(late[j][1].abs() < 1e-12 && (late[j][0] - later[j][0]).abs() < 1e-15);
    }
}

#[test]
fn the_rig_filter_is_minus_3_db_at_its_cutoff() {
    // |ω²/(jΩ + ω)²| at Ω = 2π 20 Hz.
    let f = RigFilter::with_cutoff(20.0);
    let omega = 2.0 * PI * 20.0;
    let gain = f.omega * f.omega / (omega * omega + f.omega * f.omega);
    assert!((gain - 0.5f64.sqrt()).abs() < 1e-12, "{gain}");
}

#[test]
fn a_seed_gives_one_road_and_another_seed_another() {
    let a = WhiteNoiseRoad::generate(&paper_road(9)).unwrap();
    let b = WhiteNoiseRoad::generate(&paper_road(9)).unwrap();
    let c = WhiteNoiseRoad::generate(&paper_road(10)).unwrap();
    for k in 0..1200 {
        let t = k as f64 * 0.01 + 0.0037;
        assert_eq!(a.eval(t), b.eval(t));
    }
    assert_ne!(a.eval(6.0), c.eval(6.0));
}

#[test]
fn impossible_specifications_are_refused() {
    let too_long = WhiteNoiseSpec {
        duration: 3600.0,
        interval: 1e-4,
        ..paper_road(1)
    };
    assert!(WhiteNoiseRoad::generate(&too_long).is_err());
    let no_speed = WhiteNoiseSpec {
        speed: 0.0,
        ..paper_road(1)
    };
    assert!(WhiteNoiseRoad::generate(&no_speed).is_err());
}

#[test]
fn height_and_rate_at_a_node_do_not_depend_on_the_rounding_of_the_time() {
    // Hosts reach the node 0.044 s one rounding error early or late; the car's tyres read the
    // wheels' z and z' there, which are continuous, so either interval gives them to rounding.
    let road = WhiteNoiseRoad::generate(&paper_road(4)).unwrap();
    let node: f64 = 44e-3;
    let (early, late): (f64, f64) = (node - 7e-18, node + 7e-18);
    assert!(early < node && late > node && (node / 1e-3).floor() != (early / 1e-3).floor());
    let reference = road.eval(node);
    for t in [early, node, late] {
        for (wheel, r) in reference.iter().enumerate() {
            let w = road.eval_wheel(wheel, t);
            assert!(
                (w[0] - r[0]).abs() < 1e-15 && (w[1] - r[1]).abs() < 1e-12,
                "wheel {wheel} at {t:e}: {w:?} vs {r:?}"
            );
        }
    }
    // One rounding error early is on the interval before, whose z'' differs: the test is
    // one of continuity, not of picking the same interval.
    let before = road.eval(early);
    assert!((0..4).any(|j| (before[j][2] - reference[j][2]).abs() > 1.0));
    // A wheel alone is that wheel of the four.
    for t in [0.0, 0.0123, 5.5, 100.0] {
        let all = road.eval(t);
        assert!((0..4).all(|j| road.eval_wheel(j, t) == all[j]));
    }
}

/// The road generated whole, as the definition reads (and as the generator did before it
/// generated by chunks): every sample of every wheel, filtered, then all scaled by one factor.
fn whole_road(spec: &WhiteNoiseSpec) -> Vec<[Node; 4]> {
    let intervals = spec.check().unwrap();
    let model = FirstOrderRoad::iso8608(spec.gd0, spec.speed);
    let filter = RigFilter::with_cutoff(spec.rig_cutoff);
    let tracks: [Vec<Node>; 4] = std::array::from_fn(|wheel| {
        let inputs = model.samples(
            &mut Pcg32::new(spec.seed, wheel as u64),
            spec.interval,
            intervals + 1,
        );
        let mut node = Node::default();
        (0..=intervals)
            .map(|k| {
                if k > 0 {
                    let [z, dz, _] = filter.eval(&node, spec.interval);
                    node = Node {
                        input: inputs[k],
                        z,
                        dz,
                    };
                }
                node
            })
            .collect()
    });
    let mut nodes: Vec<[Node; 4]> = (0..=intervals)
        .map(|k| std::array::from_fn(|wheel| tracks[wheel][k]))
        .collect();
    let mut peak: f64 = 0.0;
    for (k, wheels) in nodes.iter().enumerate() {
        let span = if k == intervals {
            f64::INFINITY
        } else {
            spec.interval
        };
        for node in wheels {
            peak = peak.max(filter.peak(node, span));
        }
    }
    if spec.amplitude > 0.0 && peak > 0.0 {
        let scale = spec.amplitude / peak;
        for node in nodes.iter_mut().flatten() {
            *node = Node {
                input: node.input * scale,
                z: node.z * scale,
                dz: node.dz * scale,
            };
        }
    }
    nodes
}

#[test]
fn the_road_generated_by_chunks_is_bitwise_the_whole_generation() {
    // Scaled and unscaled; runs of less than a chunk, of a few chunks ending inside one, and
    // of a whole number of chunks; evaluated forward, backward across chunks and at random.
    for spec in [
        paper_road(3),
        WhiteNoiseSpec {
            amplitude: 0.0,
            ..paper_road(3)
        },
        WhiteNoiseSpec {
            duration: 0.5,
            ..paper_road(8)
        },
        WhiteNoiseSpec {
            duration: 4.0 * CHUNK as f64 * 1e-3,
            amplitude: 0.0,
            ..paper_road(12)
        },
    ] {
        let whole = whole_road(&spec);
        let filter = RigFilter::with_cutoff(spec.rig_cutoff);
        let expected = |t: f64| -> [[f64; 3]; 4] {
            let k = ((t.max(0.0) / spec.interval).floor() as usize).min(whole.len() - 1);
            let tau = t.max(0.0) - k as f64 * spec.interval;
            std::array::from_fn(|j| filter.eval(&whole[k][j], tau))
        };
        let road = WhiteNoiseRoad::generate(&spec).unwrap();
        let last = (whole.len() - 1) as f64 * spec.interval;
        let mut times: Vec<f64> = (0..whole.len()).map(|k| k as f64 * spec.interval).collect();
        times.extend(times.clone().iter().rev().map(|t| t + 0.3 * spec.interval));
        let mut rng = Pcg32::new(77, 0);
        times.extend((0..3000).map(|_| (rng.uniform() * 1.2 - 0.1) * last));
        for t in times {
            assert_eq!(road.eval(t), expected(t), "{spec:?} at {t}");
            assert_eq!(road.eval_wheel(2, t), expected(t)[2], "{spec:?} at {t}");
        }
    }
}

#[test]
fn an_unscaled_road_generates_nothing_before_it_is_evaluated() {
    // 3.6e8 samples per wheel (an hour at 10 µs, the declared ranges' longest run): built
    // and evaluated in its first second at once, holding the checkpoints reached only.
    let spec = WhiteNoiseSpec {
        duration: 3600.0,
        interval: 1e-5,
        amplitude: 0.0,
        ..paper_road(2)
    };
    let road = WhiteNoiseRoad::generate(&spec).unwrap();
    assert_eq!(road.lock().checkpoints.len(), 1);
    let z = road.eval(0.5);
    assert!(z.iter().all(|w| w[0].is_finite() && w[0] != 0.0));
    // Those of the chunks up to the one of t = 0.5 s and of the next one, each generated once.
    assert_eq!(road.lock().checkpoints.len(), 0.5e5 as usize / CHUNK + 2);
    // Back to the start: generated again from the first checkpoint, the same values.
    let early = road.eval(0.001);
    assert_eq!(road.eval(0.5), z);
    assert_eq!(road.eval(0.001), early);
}
