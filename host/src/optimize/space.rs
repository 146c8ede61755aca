//! The design space as the unit cube: every algorithm works on u in [0, 1]^n; a design is
//! decoded to physical values (linear or logarithmic between the bounds, whole numbers
//! rounded) only to be evaluated.

use super::problem::DesignVariable;

#[derive(Clone, Debug, PartialEq)]
pub struct Space {
    pub names: Vec<String>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    log: Vec<bool>,
    integer: Vec<bool>,
}

impl Space {
    /// `integer[k]`: round variable k (from the checked problem, which adds Integer variables).
    pub fn new(variables: &[DesignVariable], integer: &[bool]) -> Self {
        Self {
            names: variables.iter().map(|v| v.name.clone()).collect(),
            lower: variables.iter().map(|v| v.lower).collect(),
            upper: variables.iter().map(|v| v.upper).collect(),
            log: variables.iter().map(|v| v.log).collect(),
            integer: integer.to_vec(),
        }
    }

    /// A space of plain linear variables (for algorithm tests on analytic functions).
    pub fn linear(bounds: &[(f64, f64)]) -> Self {
        Self {
            names: (0..bounds.len()).map(|k| format!("x{}", k + 1)).collect(),
            lower: bounds.iter().map(|b| b.0).collect(),
            upper: bounds.iter().map(|b| b.1).collect(),
            log: vec![false; bounds.len()],
            integer: vec![false; bounds.len()],
        }
    }

    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// Physical values of a unit point (clamped into the cube first).
    pub fn decode(&self, u: &[f64]) -> Vec<f64> {
        (0..self.dim())
            .map(|k| {
                let (l, h) = (self.lower[k], self.upper[k]);
                let u = u[k].clamp(0.0, 1.0);
                let x = if self.log[k] {
                    l * (h / l).powf(u)
                } else {
                    l + u * (h - l)
                };
                if self.integer[k] {
                    x.round().clamp(l.ceil(), h.floor())
                } else {
                    x.clamp(l, h)
                }
            })
            .collect()
    }

    /// The unit point of physical values.
    pub fn encode(&self, x: &[f64]) -> Vec<f64> {
        (0..self.dim())
            .map(|k| {
                let (l, h) = (self.lower[k], self.upper[k]);
                let u = if self.log[k] {
                    (x[k] / l).ln() / (h / l).ln()
                } else {
                    (x[k] - l) / (h - l)
                };
                u.clamp(0.0, 1.0)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::Space;
    use crate::optimize::problem::DesignVariable;

    fn variable(lower: f64, upper: f64, log: bool) -> DesignVariable {
        DesignVariable {
            name: "v".into(),
            lower,
            upper,
            log,
            integer: false,
            standard: None,
            line: 1,
        }
    }

    #[test]
    fn linear_log_and_integer_decoding() {
        let vars = [
            variable(10.0, 20.0, false),
            variable(1.0, 100.0, true),
            variable(0.2, 3.7, false),
        ];
        let space = Space::new(&vars, &[false, false, true]);
        let x = space.decode(&[0.25, 0.5, 0.6]);
        assert_eq!(x[0], 12.5);
        assert!((x[1] - 10.0).abs() < 1e-12);
        // 0.2 + 0.6 * 3.5 = 2.3 rounds to 2; the ends clamp to the whole numbers inside.
        assert_eq!(x[2], 2.0);
        assert_eq!(space.decode(&[0.0, 0.0, 0.0])[2], 1.0);
        assert_eq!(space.decode(&[1.0, 1.0, 1.0])[2], 3.0);
        let u = space.encode(&[12.5, 10.0, 2.0]);
        assert!((u[0] - 0.25).abs() < 1e-15 && (u[1] - 0.5).abs() < 1e-15);
        assert_eq!(space.decode(&[-3.0, 7.0, 0.5])[..2], [10.0, 100.0]);
    }
}
