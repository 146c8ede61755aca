//! The optimisers' random numbers: xoshiro256** seeded by SplitMix64 (Blackman and Vigna),
//! small and identical on every platform, so a seed fixes every design an algorithm asks for.

#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    pub fn new(seed: u64) -> Self {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        Self {
            s: [next(), next(), next(), next()],
        }
    }

    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n - 1)
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// A Latin hypercube of `count` points in [0, 1]^dim: each axis cut in `count` strata,
    /// one point per stratum, strata shuffled per axis.
    pub fn latin_hypercube(&mut self, count: usize, dim: usize) -> Vec<Vec<f64>> {
        let mut points = vec![vec![0.0; dim]; count];
        for k in 0..dim {
            let mut strata: Vec<usize> = (0..count).collect();
            for i in (1..count).rev() {
                strata.swap(i, self.below(i + 1));
            }
            for (point, stratum) in points.iter_mut().zip(strata) {
                point[k] = (stratum as f64 + self.uniform()) / count as f64;
            }
        }
        points
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    #[test]
    fn xoshiro_reference_sequence() {
        // xoshiro256** from the state (1, 2, 3, 4): the reference implementation's first outputs.
        let mut rng = Rng { s: [1, 2, 3, 4] };
        let first: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
        assert_eq!(first, [11520, 0, 1509978240]);
    }

    #[test]
    fn latin_hypercube_fills_every_stratum_once() {
        let points = Rng::new(7).latin_hypercube(10, 3);
        for k in 0..3 {
            let mut strata: Vec<usize> = points.iter().map(|p| (p[k] * 10.0) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..10).collect::<Vec<_>>());
        }
    }

    #[test]
    fn normal_samples_have_unit_variance() {
        let mut rng = Rng::new(3);
        let n = 200_000;
        let samples: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.01,
            "{mean} {var}"
        );
    }
}
