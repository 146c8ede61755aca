//! Initial conditions and linearisation support: dense Jacobian and mass matrix, assembly
//! (Newton on Φ = 0), the static equilibrium (Newton on h − Φ_qᵀ λ = 0 with the elements at their
//! steady states) and tangent matrices.
use super::{MbsError, System};
use crate::mbs::body::BodyState;
use crate::mbs::force::ForceContext;
use nalgebra::{DMatrix, DVector, Vector3};

impl System {
    // ----- initial conditions -----

    /// Dense constraint Jacobian Φ_q (nc × 6n, columns per body: v then ω) at the current state.
    pub fn constraint_jacobian(&mut self) -> DMatrix<f64> {
        self.evaluate_rows();
        let mut jac = DMatrix::zeros(self.ws.rows.len(), 6 * self.bodies.len());
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                let row = &self.ws.rows[r];
                for (b, e) in [(b1, &row.jac1), (b2, &row.jac2)] {
                    if let Some(b) = b {
                        for k in 0..3 {
                            jac[(r, 6 * b + k)] += e[0][k];
                            jac[(r, 6 * b + 3 + k)] += e[1][k];
                        }
                    }
                }
            }
        }
        jac
    }

    /// Block-diagonal mass matrix diag(m I, A J' Aᵀ) (6n × 6n) at the current state.
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        let n = self.bodies.len();
        let mut m = DMatrix::zeros(6 * n, 6 * n);
        for (i, (b, s)) in self
            .bodies
            .iter()
            .zip(self.state.bodies.as_slice())
            .enumerate()
        {
            let inertia = s.rotation() * b.inertia * s.rotation().transpose();
            for k in 0..3 {
                m[(6 * i + k, 6 * i + k)] = b.mass;
                for l in 0..3 {
                    m[(6 * i + 3 + k, 6 * i + 3 + l)] = inertia[(k, l)];
                }
            }
        }
        m
    }

    /// Newton corrections of the dense pseudo-inverse solves with round-off entries removed: a
    /// correction entry below 1e-13 of the largest carries no information, and dropping it keeps
    /// exactly decoupled coordinates (e.g. the out-of-plane ones of a planar suspension) exactly zero,
    /// which matters when they belong to a statically unstable mode.
    fn chopped(mut delta: DVector<f64>) -> DVector<f64> {
        let threshold = 1e-13 * delta.amax();
        delta
            .iter_mut()
            .filter(|x| x.abs() < threshold)
            .for_each(|x| *x = 0.0);
        delta
    }

    fn displace_all(&mut self, delta: &DVector<f64>) {
        for i in 0..self.bodies.len() {
            let dr = Vector3::new(delta[6 * i], delta[6 * i + 1], delta[6 * i + 2]);
            let dt = Vector3::new(delta[6 * i + 3], delta[6 * i + 4], delta[6 * i + 5]);
            Self::displace(self.state.bodies.body_mut(i), dr, dt);
        }
    }

    fn constraint_vector(&self) -> DVector<f64> {
        DVector::from_iterator(self.ws.rows.len(), self.ws.rows.iter().map(|r| r.phi))
    }

    /// Assembles the mechanism from approximate positions (Newton on Φ = 0 with minimum-norm
    /// corrections), then makes the velocities consistent (mass-weighted projection) and puts
    /// the elements' states at their steady state for that motion.
    pub fn assemble(&mut self) -> Result<(), MbsError> {
        const MAX_ITERATIONS: usize = 50;
        let tol = 0.1 * self.settings.projection_tolerance;
        let mut residual = f64::INFINITY;
        for iteration in 0..=MAX_ITERATIONS {
            let jac = self.constraint_jacobian();
            let phi = self.constraint_vector();
            residual = phi.norm();
            if residual <= tol {
                self.project()?;
                self.settle_elements();
                return Ok(());
            }
            if iteration == MAX_ITERATIONS || !residual.is_finite() {
                break;
            }
            let pinv = jac
                .pseudo_inverse(1e-12)
                .map_err(|_| MbsError::AssemblyFailed {
                    residual,
                    iterations: iteration,
                })?;
            self.displace_all(&Self::chopped(-(pinv * phi)));
        }
        Err(MbsError::AssemblyFailed {
            residual,
            iterations: MAX_ITERATIONS,
        })
    }

    /// Sets every element's states to their steady state at the current kinematics.
    pub fn settle_elements(&mut self) {
        let ctx = ForceContext {
            states: &self.state.bodies,
            time: self.state.time,
            inputs: &self.state.inputs,
            bodies: &self.bodies,
        };
        for (f, slot) in self.forces.iter().zip(&self.slots) {
            f.steady_state(
                &ctx,
                &mut self.state.continuous[slot.continuous.clone()],
                &mut self.state.discrete[slot.discrete.clone()],
            );
        }
    }

    /// Generalized force residual h(q, v) − Φ_qᵀ λ (6n) at the current state, with the elements
    /// at their steady states (quasi-static).
    fn force_residual(&mut self, lambda: &DVector<f64>) -> DVector<f64> {
        self.settle_elements();
        self.evaluate_applied_forces();
        let jac = self.constraint_jacobian();
        let n = self.bodies.len();
        let mut h = DVector::zeros(6 * n);
        for i in 0..n {
            let s = self.state.bodies.body(i);
            let w = s.angular_velocity();
            let inertia = s.rotation() * self.bodies[i].inertia * s.rotation().transpose();
            let torque = self.ws.forces.torque(i) - w.cross(&(inertia * w));
            for k in 0..3 {
                h[6 * i + k] = self.ws.forces.force(i)[k];
                h[6 * i + 3 + k] = torque[k];
            }
        }
        h - jac.transpose() * lambda
    }

    /// Tangent matrices at the current state for fixed λ by central differences:
    /// K = −∂(h − Φ_qᵀλ)/∂q (position perturbations: translations and global rotation vectors) and
    /// C = −∂h/∂v.
    pub fn tangent_matrices(&mut self, lambda: &DVector<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        (self.tangent(lambda, false), self.tangent(lambda, true))
    }

    /// One tangent matrix by central differences of the force residual: K with respect to the
    /// positions (`velocity` false) or C with respect to the velocities (true).
    fn tangent(&mut self, lambda: &DVector<f64>, velocity: bool) -> DMatrix<f64> {
        const EPS: f64 = 1e-6;
        let n6 = 6 * self.bodies.len();
        let saved: Vec<BodyState> = self.state.bodies.as_slice().to_vec();
        let mut matrix = DMatrix::zeros(n6, n6);
        for col in 0..n6 {
            let (body, dof) = (col / 6, col % 6);
            let eval = |sign: f64, sys: &mut Self| {
                if velocity {
                    let s = sys.state.bodies.body_mut(body);
                    let mut v = [s.velocity(), s.angular_velocity()];
                    v[dof / 3][dof % 3] += sign * EPS;
                    s.set_velocity(v[0]);
                    s.set_angular_velocity(v[1]);
                } else {
                    let mut delta = DVector::zeros(n6);
                    delta[col] = sign * EPS;
                    sys.displace_all(&delta);
                }
                let r = sys.force_residual(lambda);
                for (i, s) in saved.iter().enumerate() {
                    *sys.state.bodies.body_mut(i) = *s;
                }
                r
            };
            let plus = eval(1.0, self);
            let minus = eval(-1.0, self);
            matrix.set_column(col, &(-(plus - minus) / (2.0 * EPS)));
        }
        matrix
    }

    /// Static equilibrium at the current time: zero velocities, h(q) − Φ_qᵀ λ = 0 and Φ(q) = 0, by
    /// Newton with a finite-difference tangent and minimum-norm (pseudo-inverse) corrections, so
    /// neutral directions and redundant constraints are harmless. Leaves λ and accelerations current.
    ///
    /// Converged when |Φ| < 1e-11 and every force residual lies below 1e-11 of ten times the
    /// total weight or, where it is larger, below the rounding floor of the stiffest element:
    /// 64 ε times its stiffness (the tangent's largest diagonal entry) times the mechanism's
    /// reach (a position error of about 1e-14 m; a 47 MN/m tyre under 1.5 kg bodies cannot do
    /// better than 2.7e-11 of the weight). A Newton iteration that makes the residual a million
    /// times the first one ends the solve at once (it diverges).
    pub fn static_equilibrium(&mut self) -> Result<(), MbsError> {
        self.static_equilibrium_within(50, usize::MAX)
    }

    /// [`Self::static_equilibrium`] with at most `max_iterations` Newton iterations, given up
    /// when `patience` iterations in a row bring the residual below none before them (Newton
    /// that has stopped converging: it wanders about a plateau).
    pub(super) fn static_equilibrium_within(
        &mut self,
        max_iterations: usize,
        patience: usize,
    ) -> Result<(), MbsError> {
        const DIVERGED: f64 = 1e6;
        self.assemble()?;
        let n = self.bodies.len();
        for i in 0..n {
            let s = self.state.bodies.body_mut(i);
            s.set_velocity(Vector3::zeros());
            s.set_angular_velocity(Vector3::zeros());
        }
        self.settle_elements();
        self.evaluate_dynamics();
        let mut lambda = DVector::from_column_slice(&self.ws.lambda);
        let (n6, nc) = (6 * n, self.ws.rows.len());
        let scale = self.bodies.iter().map(|b| b.mass).sum::<f64>().max(1.0) * 10.0;
        let reach = self
            .state
            .bodies
            .as_slice()
            .iter()
            .map(|b| b.position().norm())
            .fold(1.0, f64::max);
        let mut force_tolerance = 1e-11 * scale;
        let mut first = f64::INFINITY;
        let mut residual = f64::INFINITY;
        let (mut best, mut since_best) = (f64::INFINITY, 0);
        let mut iterations = 0;
        for iteration in 0..=max_iterations {
            iterations = iteration;
            let r1 = self.force_residual(&lambda);
            let phi = self.constraint_vector();
            residual = (r1.amax() / scale).max(phi.amax());
            if r1.amax() < force_tolerance && phi.amax() < 1e-11 {
                self.project()?;
                self.settle_elements();
                self.evaluate_dynamics();
                return Ok(());
            }
            if iteration == 0 {
                first = residual;
            }
            if residual < best {
                (best, since_best) = (residual, 0);
            } else {
                since_best += 1;
            }
            if iteration == max_iterations
                || !residual.is_finite()
                || residual >= DIVERGED * first
                || since_best >= patience
            {
                break;
            }
            let jac = self.constraint_jacobian();
            let k = self.tangent(&lambda, false);
            let stiffest = k.diagonal().amax();
            force_tolerance = force_tolerance.max(64.0 * f64::EPSILON * stiffest * reach);
            let mut a = DMatrix::zeros(n6 + nc, n6 + nc);
            a.view_mut((0, 0), (n6, n6)).copy_from(&k);
            a.view_mut((0, n6), (n6, nc)).copy_from(&jac.transpose());
            a.view_mut((n6, 0), (nc, n6)).copy_from(&jac);
            let mut b = DVector::zeros(n6 + nc);
            b.rows_mut(0, n6).copy_from(&r1);
            b.rows_mut(n6, nc).copy_from(&(-phi));
            // K δ + Φ_qᵀ Δλ = r1 and Φ_q δ = −Φ (from r1 − K δ − Φ_qᵀ Δλ = 0).
            let pinv = a
                .pseudo_inverse(1e-12)
                .map_err(|_| MbsError::EquilibriumFailed {
                    residual,
                    iterations: iteration,
                })?;
            let x = Self::chopped(pinv * b);
            self.displace_all(&x.rows(0, n6).into_owned());
            lambda += x.rows(n6, nc);
        }
        Err(MbsError::EquilibriumFailed {
            residual,
            iterations,
        })
    }
}

#[cfg(test)]
mod tests {
    //! The dense matrices against their definitions: Φ_q holds each joint row's Jacobian in
    //! the columns of its bodies (v then ω, 6 per body, none for the ground), and
    //! M = diag(m I, A J Aᵀ), by hand for a body turned a quarter turn about z (its x axis is
    //! global y, so the global inertia is diag(J_yy, J_xx, J_zz)). The tangent matrices of a
    //! stretched spring in a general direction and of a spinning body, an equilibrium off the design
    //! position, the assembly of a rod given the wrong length, and
    //! the chopping of Newton corrections, by hand.
    use crate::mbs::body::{BodyRef, BodyState, RigidBody};
    use crate::mbs::joint::{Joint, JointKind, Row};
    use crate::mbs::signal::Inputs;
    use crate::mbs::system::{Mechanism, System};
    use nalgebra::{DMatrix, Matrix3, UnitQuaternion, Vector3};

    /// Body a (2 kg, J = diag(1, 2, 3)) turned a quarter turn about z on a spherical joint to
    /// the ground at its centre; body b (5 kg, diag(4, 5, 6)) on a revolute joint about z to a
    /// at (0.5, 0.2, 0.1); both moving so that the rows' Jacobians are general.
    fn system() -> System {
        let mut m = Mechanism::default();
        let quarter =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let body = |mass: f64, j: [f64; 3]| RigidBody {
            name: String::new(),
            mass,
            inertia: Matrix3::from_diagonal(&Vector3::from(j)),
        };
        let a = m.add_body(
            body(2.0, [1.0, 2.0, 3.0]),
            BodyState::new(
                Vector3::zeros(),
                quarter,
                Vector3::zeros(),
                Vector3::new(0.3, -0.2, 0.5),
            ),
        );
        let b = m.add_body(
            body(5.0, [4.0, 5.0, 6.0]),
            BodyState::new(
                Vector3::new(1.0, 0.0, 0.0),
                UnitQuaternion::identity(),
                Vector3::new(0.1, 0.4, -0.2),
                Vector3::new(0.3, -0.2, 1.5),
            ),
        );
        let (origin, hinge, axes) = (
            Vector3::zeros(),
            Vector3::new(0.5, 0.2, 0.1),
            Matrix3::identity(),
        );
        m.joints = vec![
            Joint {
                name: "ball".into(),
                kind: JointKind::Spherical,
                marker1: m.marker(BodyRef::Ground, origin, axes),
                marker2: m.marker(a, origin, axes),
            },
            Joint {
                name: "hinge".into(),
                kind: JointKind::Revolute,
                marker1: m.marker(a, hinge, axes),
                marker2: m.marker(b, hinge, axes),
            },
        ];
        System::new(m).unwrap()
    }

    #[test]
    fn the_constraint_jacobian_places_each_rows_jacobian_in_its_bodies_columns() {
        let mut sys = system();
        let jac = sys.constraint_jacobian();
        let mut expected = DMatrix::zeros(8, 12);
        let (mut ball, mut hinge) = ([Row::default(); 3], [Row::default(); 5]);
        let (states, inputs) = (sys.states().clone(), Inputs::default());
        sys.joints[0].evaluate(&states, 0.0, &inputs, &mut ball);
        sys.joints[1].evaluate(&states, 0.0, &inputs, &mut hinge);
        let mut put = |r: usize, body: usize, e: &[Vector3<f64>; 2]| {
            for k in 0..3 {
                expected[(r, 6 * body + k)] = e[0][k];
                expected[(r, 6 * body + 3 + k)] = e[1][k];
            }
        };
        for (r, row) in ball.iter().enumerate() {
            put(r, 0, &row.jac2);
        }
        for (r, row) in hinge.iter().enumerate() {
            put(3 + r, 0, &row.jac1);
            put(3 + r, 1, &row.jac2);
        }
        assert_eq!(jac, expected);
        assert!(
            expected.iter().filter(|x| x.abs() > 0.05).count() > 20,
            "{expected}"
        );
    }

    #[test]
    fn the_mass_matrix_is_m_i_and_the_inertia_in_global_axes_per_body() {
        let mut expected = DMatrix::zeros(12, 12);
        let diagonal = [2.0, 2.0, 2.0, 2.0, 1.0, 3.0, 5.0, 5.0, 5.0, 4.0, 5.0, 6.0];
        for (i, d) in diagonal.into_iter().enumerate() {
            expected[(i, i)] = d;
        }
        let m = system().mass_matrix();
        assert!((m - expected).norm() < 1e-14, "{}", system().mass_matrix());
    }

    #[test]
    fn tangents_of_a_stretched_spring_are_its_axial_and_lateral_stiffness_and_its_damping() {
        // A free body whose centre is held by a spring-damper from the origin along
        // e = (2, 3, 6) / 7, 7 m long, free length 5 m: tension F = 100 · 2 N. At the centre the
        // spring makes no torque and takes none from a turn, so K = k e eᵀ + F / L (I − e eᵀ)
        // and C = c e eᵀ in the translations, zero elsewhere.
        let json = r#"{ "name": "spring", "gravity": [0.0, 0.0, 0.0],
            "bodies": [{ "name": "b", "mass": 1.0, "inertia": [1.0, 2.0, 3.0], "position": [2.0, 3.0, 6.0] }],
            "forces": [{ "type": "spring_damper", "name": "s", "body1": "ground", "point1": [0.0, 0.0, 0.0],
                "body2": "b", "point2": [2.0, 3.0, 6.0], "stiffness": 100.0, "damping": 3.0, "free_length": 5.0 }] }"#;
        let mut system = crate::mbs::file::MechanismFile::from_json(json)
            .unwrap()
            .build_system()
            .unwrap();
        let (k, c) = system.tangent_matrices(&nalgebra::DVector::zeros(0));
        let e = Vector3::new(2.0, 3.0, 6.0) / 7.0;
        let axial = e * e.transpose();
        let lateral = Matrix3::identity() - axial;
        let mut expected_k = DMatrix::zeros(6, 6);
        let mut expected_c = DMatrix::zeros(6, 6);
        expected_k
            .view_mut((0, 0), (3, 3))
            .copy_from(&(100.0 * axial + 200.0 / 7.0 * lateral));
        expected_c
            .view_mut((0, 0), (3, 3))
            .copy_from(&(3.0 * axial));
        assert!((&k - &expected_k).amax() < 1e-6, "{k}");
        assert!((&c - &expected_c).amax() < 1e-6, "{c}");
    }

    #[test]
    fn the_damping_tangent_of_a_spinning_body_is_its_gyroscopic_matrix() {
        // h = −ω × A J Aᵀ ω for J = diag(1, 2, 3) spinning at ω = (0, 0, 1) about its z axis (at
        // A = I): C = ∂(ω × J ω)/∂ω = [ω]× J − [J ω]× = [[0, 1, 0], [−2, 0, 0], [0, 0, 0]]
        // (exact for central differences of a quadratic), and a turn δθ changes J ω by
        // (2 δθ_y, −δθ_x, 0), so K = diag(1, 2, 0) in the rotations.
        let json = r#"{ "name": "top", "gravity": [0.0, 0.0, 0.0],
            "bodies": [{ "name": "b", "mass": 1.0, "inertia": [1.0, 2.0, 3.0], "position": [0.0, 0.0, 0.0],
                "angular_velocity": [0.0, 0.0, 1.0] }] }"#;
        let mut system = crate::mbs::file::MechanismFile::from_json(json)
            .unwrap()
            .build_system()
            .unwrap();
        let (k, c) = system.tangent_matrices(&nalgebra::DVector::zeros(0));
        let (mut expected_k, mut expected_c) = (DMatrix::zeros(6, 6), DMatrix::zeros(6, 6));
        expected_k[(3, 3)] = 1.0;
        expected_k[(4, 4)] = 2.0;
        expected_c[(3, 4)] = 1.0;
        expected_c[(4, 3)] = -2.0;
        assert!((&k - &expected_k).amax() < 1e-6, "{k}");
        assert!((&c - &expected_c).amax() < 1e-9, "{c}");
    }

    #[test]
    fn a_pendulum_on_a_torsion_spring_settles_where_the_torques_balance() {
        // 1 kg, CoM 1 m below the pivot, a torsion spring of 20 N m/rad wound to 0.5 rad: at
        // rest m g L sin θ = k (0.5 − θ), solved here by bisection. The Newton iterations must
        // turn the bob off the circle's tangent back onto it and change the pivot's reaction.
        let json = r#"{ "name": "torsion", "gravity": [0.0, -9.81, 0.0],
            "bodies": [{ "name": "bob", "mass": 1.0, "inertia": [0.01, 0.01, 0.01], "position": [0.0, -1.0, 0.0] }],
            "joints": [{ "type": "revolute", "name": "pivot", "body1": "ground", "body2": "bob",
                "point": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0] }],
            "forces": [{ "type": "rotational_spring_damper", "name": "spring", "body1": "ground", "body2": "bob",
                "point": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0], "stiffness": 20.0, "damping": 0.0,
                "free_angle": 0.5 }] }"#;
        let mut system = crate::mbs::file::MechanismFile::from_json(json)
            .unwrap()
            .build_system()
            .unwrap();
        system.static_equilibrium().unwrap();
        let balance = |t: f64| 9.81 * t.sin() - 20.0 * (0.5 - t);
        let (mut lo, mut hi) = (0.0, 0.5);
        while hi - lo > 1e-15 {
            let mid = 0.5 * (lo + hi);
            if balance(mid) > 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        let p = system.states().body(0).position();
        let expected = Vector3::new(lo.sin(), -lo.cos(), 0.0);
        assert!((p - expected).amax() < 1e-10, "{p} vs {expected}");
    }

    #[test]
    fn assembly_splits_the_correction_evenly_and_the_velocity_by_mass() {
        // Free bodies of 1 kg at (−0.5, 0, 0) and 3 kg at (0.5, 0, 0), the latter moving with
        // (1, 1, 0), on a 2 m rod between their centres. The minimum-norm Newton corrections
        // move both equally along the rod, to −1 and 1 (a mass-weighted correction would move
        // the light one three times as far); the mass-weighted velocity projection removes the
        // relative radial velocity keeping the momentum: both move with 0.75 along x.
        let json = r#"{ "name": "rod", "gravity": [0.0, 0.0, 0.0],
            "bodies": [
                { "name": "a", "mass": 1.0, "inertia": [1.0, 1.0, 1.0], "position": [-0.5, 0.0, 0.0] },
                { "name": "b", "mass": 3.0, "inertia": [1.0, 1.0, 1.0], "position": [0.5, 0.0, 0.0],
                  "velocity": [1.0, 1.0, 0.0] }],
            "joints": [{ "type": "distance", "name": "rod", "body1": "a", "point1": [-0.5, 0.0, 0.0],
                "body2": "b", "point2": [0.5, 0.0, 0.0], "length": 2.0 }] }"#;
        let mut system = crate::mbs::file::MechanismFile::from_json(json)
            .unwrap()
            .build_system()
            .unwrap();
        system.assemble().unwrap();
        let (a, b) = (system.states().body(0), system.states().body(1));
        let near = |x: Vector3<f64>, e: [f64; 3]| (x - Vector3::from(e)).amax() < 1e-10;
        assert!(near(a.position(), [-1.0, 0.0, 0.0]), "{}", a.position());
        assert!(near(b.position(), [1.0, 0.0, 0.0]), "{}", b.position());
        assert!(near(a.velocity(), [0.75, 0.0, 0.0]), "{}", a.velocity());
        assert!(near(b.velocity(), [0.75, 1.0, 0.0]), "{}", b.velocity());
        let (p, v) = system.violation();
        assert!(p < 1e-11 && v < 1e-11, "{p}, {v}");
    }

    #[test]
    fn corrections_below_1e_13_of_the_largest_are_zeroed() {
        // Largest 4: the threshold is 4e-13; 3.9e-13 and −1e-14 are dropped, 4.1e-13, −5e-13
        // and the threshold itself (not below it) kept, zero stays zero.
        let at = 1e-13 * 4.0;
        let delta =
            nalgebra::DVector::from_vec(vec![-4.0, 3.9e-13, -1e-14, 4.1e-13, -5e-13, at, 0.0]);
        let chopped = System::chopped(delta);
        assert_eq!(
            chopped.as_slice(),
            [-4.0, 0.0, 0.0, 4.1e-13, -5e-13, at, 0.0]
        );
    }
}
