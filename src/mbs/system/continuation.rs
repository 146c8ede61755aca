//! Static equilibrium by continuation: from the equilibrium of the current parameters to the
//! equilibrium of others along the straight (or, for positive values, geometric) path between
//! them, each step solved from the last. Newton from the design position alone converges, for
//! a design far from it, to whatever equilibrium is nearest in its own metric, which can be on
//! another assembly branch of the linkage (the arms folded through); followed in steps, the
//! mechanism stays on its branch, and where the branch ends (the linkage reaches a kinematic
//! limit before it carries the load) the continuation stalls and says so.
use super::{MbsError, Parameter, System};

/// A step may rotate no body by more than this [rad]; a branch change folds an arm through
/// far more.
const MAX_ROTATION: f64 = 0.5;
/// The continuation gives up when its step shrinks below this fraction of the way.
const MIN_STEP: f64 = 1.0 / 4096.0;
/// At most this many equilibrium solves.
const MAX_SOLVES: usize = 400;
/// At most this many Newton iterations per step: a step starts from the last equilibrium and
/// converges in a few quadratic iterations or, mostly, not at all (then the step is halved). A
/// full 50-iteration solve of every failed step made stalled continuations cost seconds; 20
/// keep all but 6 of the 187 quarter-car designs of 532 that 50 complete, at 70 % of the cost
/// (12 kept 175).
const STEP_ITERATIONS: usize = 20;
/// A step's Newton solve gives up after this many iterations in a row that reach no smaller
/// residual than the ones before: converging steps do so in at most 7 iterations, with at most
/// two setbacks, while the steps that fail wander about a plateau (1e-3 to 1e-7 of the weight)
/// for all their iterations, which made a stalled continuation of 35 solves cost 25 x 20.
const STEP_PATIENCE: usize = 3;

/// The value of a parameter at fraction `s` of the way from `from` to `to`.
fn along(from: f64, to: f64, s: f64) -> f64 {
    if s >= 1.0 {
        to
    } else if from > 0.0 && to > 0.0 {
        from * (to / from).powf(s)
    } else {
        from + s * (to - from)
    }
}

/// The largest rotation of a body between two orientations.
fn rotation_angle(a: &nalgebra::Matrix3<f64>, b: &nalgebra::Matrix3<f64>) -> f64 {
    let cos = (((a.transpose() * b).trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
    cos.acos()
}

impl System {
    /// From a static equilibrium of the current parameters (see
    /// [`System::static_equilibrium`]), the static equilibrium with `targets` (parameter, its
    /// path for messages, value) on the same assembly branch. Flags (start and target both 0
    /// or 1) switch at once. A step that does not converge or rotates a body by more than
    /// 0.5 rad is halved; below 1/4096 of the way the continuation fails with
    /// [`MbsError::Parameter`] naming the parameters and how far it got. `admissible` judges
    /// every equilibrium on the way (e.g. within the suspension's travel); its refusal ends the
    /// continuation with that reason at once.
    pub fn continue_equilibrium(
        &mut self,
        targets: &[(Parameter, &str, f64)],
        admissible: impl Fn(&System) -> Result<(), String>,
    ) -> Result<(), MbsError> {
        let mut path = Vec::new();
        for &(p, name, to) in targets {
            let from = self.get_parameter(p);
            if from == to {
                continue;
            }
            if matches!(from, 0.0 | 1.0) && matches!(to, 0.0 | 1.0) {
                self.set_parameter(p, to)?;
            } else {
                path.push((p, name, from, to));
            }
        }
        if path.is_empty() {
            self.static_equilibrium()?;
            return admissible(self).map_err(|reason| MbsError::InvalidModel { reason });
        }
        let (mut s, mut ds): (f64, f64) = (0.0, 0.25);
        let mut last_error = String::new();
        for _ in 0..MAX_SOLVES {
            let next = (s + ds).min(1.0);
            let before = self.snapshot();
            let rotations: Vec<_> = self
                .state
                .bodies
                .as_slice()
                .iter()
                .map(|b| *b.rotation())
                .collect();
            for &(p, _, from, to) in &path {
                self.set_parameter(p, along(from, to, next))?;
            }
            let outcome = self
                .static_equilibrium_within(STEP_ITERATIONS, STEP_PATIENCE)
                .and_then(|()| {
                    let turned = self
                        .state
                        .bodies
                        .as_slice()
                        .iter()
                        .zip(&rotations)
                        .map(|(b, r)| rotation_angle(r, b.rotation()))
                        .fold(0.0, f64::max);
                    if turned <= MAX_ROTATION {
                        Ok(())
                    } else {
                        Err(MbsError::InvalidModel {
                            reason: format!("a body turned by {turned:.3} rad in one step"),
                        })
                    }
                });
            if outcome.is_ok()
                && let Err(reason) = admissible(self)
            {
                let names: Vec<&str> = path.iter().map(|&(_, name, _, _)| name).collect();
                return Err(MbsError::Parameter {
                    path: names.join(", "),
                    reason: format!(
                        "at {:.1} % of the way from the design to these values: {reason}",
                        100.0 * next
                    ),
                });
            }
            match outcome {
                Ok(()) if next >= 1.0 => return Ok(()),
                Ok(()) => {
                    s = next;
                    ds = (2.0 * ds).min(0.5);
                }
                Err(e) => {
                    last_error = e.to_string();
                    self.restore(&before)?;
                    ds /= 2.0;
                    if ds < MIN_STEP {
                        break;
                    }
                }
            }
        }
        for &(p, _, from, to) in &path {
            self.set_parameter(p, along(from, to, s))?;
        }
        let names: Vec<String> = path
            .iter()
            .map(|&(_, name, from, to)| {
                format!("{name} {from} -> {to} (reached {})", along(from, to, s))
            })
            .collect();
        Err(MbsError::Parameter {
            path: names.join(", "),
            reason: format!(
                "no static equilibrium on the design's assembly branch: the continuation from \
                 the design stalled at {:.1} % of the way (last attempt: {last_error}); the \
                 linkage reaches a kinematic limit or the equilibrium leaves the range of the \
                 model before it carries this design",
                100.0 * s
            ),
        })
    }
}
