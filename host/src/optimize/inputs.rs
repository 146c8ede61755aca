//! The inputs of a run as values on its communication grid, computed once per road seed and
//! shared by every evaluation (and sent as they are to the workers of a Dask campaign, which
//! therefore feed the FMU the very same numbers).

use super::problem::RoadSpec;
use super::problem::check::{InputSource, Setup};
use suspension_fmu::vehicle::road::{HarmonicRoad, Iso8608};

/// Communication points start + k step (k = 0..), the last one exactly `stop`; a remainder
/// below 1e-9 steps is absorbed (the grid of [`crate::simulate`]).
pub fn grid(start: f64, stop: f64, step: f64) -> Vec<f64> {
    let mut times = vec![start];
    let mut k: u64 = 0;
    let mut t = start;
    while t < stop {
        k += 1;
        let mut next = start + k as f64 * step;
        if next >= stop || stop - next < 1e-9 * step {
            next = stop;
        }
        times.push(next);
        t = next;
    }
    times
}

/// The ISO 8608 road of `spec` with its seed replaced by `seed` (waviness 2, band
/// 0.011..2.83 cycles/m, 200 harmonics).
pub fn road(spec: &RoadSpec, seed: u64) -> HarmonicRoad {
    HarmonicRoad::iso8608(&Iso8608 {
        gd0: spec.gd0,
        fade_in: spec.fade_in,
        ..Iso8608::class_c(spec.speed, seed)
    })
}

/// Row k: the values of `setup.inputs` at communication point k (empty rows if no inputs).
/// `road_seed` replaces the road's seed.
pub fn series(setup: &Setup, times: &[f64], road_seed: Option<u64>) -> Vec<Vec<f64>> {
    match &setup.input_source {
        InputSource::None => vec![Vec::new(); times.len()],
        InputSource::Road(spec) => {
            let road = road(spec, road_seed.unwrap_or(spec.seed));
            times
                .iter()
                .map(|&t| {
                    let [z, dz, _] = road.eval(t);
                    if spec.rate.is_some() {
                        vec![z, dz]
                    } else {
                        vec![z]
                    }
                })
                .collect()
        }
        InputSource::Table(table) => times
            .iter()
            .map(|&t| {
                let row = table.at(t);
                if row.is_empty() {
                    vec![0.0; table.names.len()]
                } else {
                    row.into_iter().map(|(_, v)| v).collect()
                }
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::grid;

    #[test]
    fn grid_ends_exactly_at_stop() {
        let g = grid(0.0, 0.0105, 0.001);
        assert_eq!(g.len(), 12);
        assert_eq!(g[10], 10.0 * 0.001);
        assert_eq!(*g.last().unwrap(), 0.0105);
        assert_eq!(grid(0.0, 1.0, 0.1).len(), 11);
    }
}
