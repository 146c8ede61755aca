//! Modal transform of the four body corners into heave, roll and pitch.
//!
//! A corner i at (x_i, y_i) from the body centre of gravity (ISO 8855: x forward, y left)
//! moves, for small angles, by z_i = z + y_i φ − x_i θ: roll φ about +x lifts the left side,
//! pitch θ about +y lowers the nose. Stacked, z_corner = G q with rows G_i = [1, y_i, −x_i]
//! and q = (z, φ, θ).
//! - Corner accelerations to modal ones, least squares: q̈ = G⁺ a, G⁺ = (GᵀG)⁻¹Gᵀ. The fourth
//!   corner pattern (warp, which a rigid body cannot have) is discarded.
//! - A modal demand Q = (F, M_x, M_y) to corner forces: f = G (GᵀG)⁻¹ Q, the forces of least
//!   norm with Gᵀ f = Q, i.e. Σ f_i = F, Σ y_i f_i = M_x, Σ −x_i f_i = M_y (a vertical force
//!   f at (x, y) has the moment (y f, −x f, 0) about the centre of gravity).
//!
//! Both maps use the one 3×4 matrix P = G⁺: q̈ = P a and f = Pᵀ Q.

use nalgebra::{Matrix3, Matrix3x4, Matrix4x3, Vector3, Vector4};

/// Corner positions (the damper top mounts) relative to the body centre of gravity [m], in the
/// order FL, FR, RL, RR.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerGeometry {
    /// Forward distance of each corner from the centre of gravity.
    pub x: [f64; 4],
    /// Leftward distance of each corner from the centre of gravity.
    pub y: [f64; 4],
}

impl CornerGeometry {
    /// The project's sedan (`mechanisms/full_car.json`): upper damper mounts S1 at x = 0 (front)
    /// and −2.843 m (rear), y = ±0.53 m (front) and ±0.54 m (rear), chassis centre of gravity
    /// at x = −1.271643072 m, y = 0.
    pub const REFERENCE: CornerGeometry = CornerGeometry {
        x: [1.271643072, 1.271643072, -1.571356928, -1.571356928],
        y: [0.53, -0.53, 0.54, -0.54],
    };
}

/// G⁺ of a corner geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModalTransform {
    pseudo_inverse: Matrix3x4<f64>,
}

impl ModalTransform {
    /// The transform of `geometry`; `None` when the corners do not span heave, roll and pitch
    /// (all on one line, so GᵀG is singular).
    pub fn new(geometry: &CornerGeometry) -> Option<Self> {
        let g = Matrix4x3::from_fn(|i, j| match j {
            0 => 1.0,
            1 => geometry.y[i],
            _ => -geometry.x[i],
        });
        let normal: Matrix3<f64> = g.transpose() * g;
        // Singular up to round-off: the determinant against the cube of the mean diagonal.
        let scale = normal.trace() / 3.0;
        let determinant = normal.determinant();
        if determinant.is_nan() || determinant.abs() <= 1e-9 * scale * scale * scale {
            return None;
        }
        let inverse = normal.try_inverse()?;
        let pseudo_inverse = inverse * g.transpose();
        pseudo_inverse
            .iter()
            .all(|v| v.is_finite())
            .then_some(Self { pseudo_inverse })
    }

    /// (heave [m/s²], roll [rad/s²], pitch [rad/s²]) of the corner accelerations, least squares.
    pub fn modal(&self, corner: &[f64; 4]) -> [f64; 3] {
        (self.pseudo_inverse * Vector4::from(*corner)).into()
    }

    /// The least-norm vertical corner forces [N] (positive upward on the body) that realise a
    /// modal demand (force [N], roll moment [N m], pitch moment [N m]).
    pub fn corner_forces(&self, demand: &[f64; 3]) -> [f64; 4] {
        (self.pseudo_inverse.transpose() * Vector3::from(*demand)).into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: CornerGeometry = CornerGeometry::REFERENCE;

    /// Rigid-body corner values of a modal motion: z_i = h + y_i r − x_i p.
    fn rigid(h: f64, r: f64, p: f64) -> [f64; 4] {
        std::array::from_fn(|i| h + G.y[i] * r - G.x[i] * p)
    }

    fn assert_close(a: &[f64], b: &[f64], tol: f64) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= tol, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn pure_heave_roll_and_pitch_accelerations_are_recovered_exactly() {
        let t = ModalTransform::new(&G).unwrap();
        assert_close(&t.modal(&rigid(1.0, 0.0, 0.0)), &[1.0, 0.0, 0.0], 1e-14);
        assert_close(&t.modal(&rigid(0.0, 2.5, 0.0)), &[0.0, 2.5, 0.0], 1e-14);
        assert_close(&t.modal(&rigid(0.0, 0.0, -0.7)), &[0.0, 0.0, -0.7], 1e-14);
        assert_close(&t.modal(&rigid(0.3, -1.1, 0.4)), &[0.3, -1.1, 0.4], 1e-14);
    }

    #[test]
    fn the_discarded_warp_is_orthogonal_to_heave_roll_and_pitch() {
        // Least squares: the residual a − G q̈ has no component along any column of G.
        let t = ModalTransform::new(&G).unwrap();
        let a = [0.9, -0.2, 0.4, 1.3];
        let q = t.modal(&a);
        let residual: Vec<f64> = (0..4).map(|i| a[i] - rigid(q[0], q[1], q[2])[i]).collect();
        let dots = [
            residual.iter().sum::<f64>(),
            (0..4).map(|i| residual[i] * G.y[i]).sum::<f64>(),
            (0..4).map(|i| -residual[i] * G.x[i]).sum::<f64>(),
        ];
        assert_close(&dots, &[0.0; 3], 1e-14);
    }

    #[test]
    fn corner_forces_realise_the_modal_demand() {
        let t = ModalTransform::new(&G).unwrap();
        let demand = [1200.0, -350.0, 800.0];
        let f = t.corner_forces(&demand);
        let realised = [
            f.iter().sum::<f64>(),
            (0..4).map(|i| G.y[i] * f[i]).sum::<f64>(),
            (0..4).map(|i| -G.x[i] * f[i]).sum::<f64>(),
        ];
        assert_close(&realised, &demand, 1e-9);
        // Least norm: f lies in the column space of G (f = G c for some c).
        let c = t.modal(&f);
        assert_close(&f, &rigid(c[0], c[1], c[2]), 1e-9);
    }

    #[test]
    fn corners_on_one_line_are_refused() {
        let line = CornerGeometry {
            x: [1.0, 1.0, -1.0, -1.0],
            y: [0.0; 4],
        };
        assert_eq!(ModalTransform::new(&line), None);
        assert!(ModalTransform::new(&G).is_some());
    }
}
