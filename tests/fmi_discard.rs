//! A step the model cannot complete: fmi2Discard, the instance stays usable at the time
//! fmi2GetRealStatus(fmi2LastSuccessfulTime) reports, and a saved FMU state recovers it.
//! DoubleWishbone with a far too long internal step (RK4 at h = 0.1 s against its 13.8 Hz
//! wheel-hop mode) diverges on a road step: the multibody engine reports it, the model rolls
//! back to the start of the step.
mod common;

use suspension_fmu_host::{FmuState, Status, StatusKind};

#[test]
fn a_diverging_step_is_discarded_and_the_instance_recovers() {
    let fmu = common::open_model("DoubleWishbone").expect("DoubleWishbone is packed");
    // Logging on: a discard is not an error, so it is only reported to a listening host.
    let instance = fmu.instantiate("discard", true).expect("instantiate");
    let max_step = fmu.vr("max_step").unwrap();
    assert_eq!(instance.set_real(&[max_step], &[0.1]), Status::Ok);
    assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(instance.enter_initialization_mode(), Status::Ok);
    assert_eq!(instance.exit_initialization_mode(), Status::Ok);
    let mut saved = FmuState::null();
    assert_eq!(instance.get_fmu_state(&mut saved), Status::Ok);
    let (z_road, z1) = (fmu.vr("z_road").unwrap(), fmu.vr("z1").unwrap());
    assert_eq!(instance.set_real(&[z_road], &[0.05]), Status::Ok);

    let outputs: Vec<u32> = common::vrs(&common::real_outputs(&fmu));
    let mut t = 0.0;
    let mut discarded_at = None;
    let mut before_the_failed_step = instance.get_real(&outputs).1;
    for _ in 0..200 {
        match instance.do_step(t, 0.1, false) {
            Status::Ok => {
                t += 0.1;
                before_the_failed_step = instance.get_real(&outputs).1;
            }
            Status::Discard => {
                discarded_at = Some(t);
                break;
            }
            other => panic!("doStep at t = {t} returned {other:?}"),
        }
    }
    let t_fail = discarded_at.expect("the diverging run was never discarded");
    let (status, last) = instance.get_real_status(StatusKind::LastSuccessfulTime);
    assert_eq!(status, Status::Ok);
    assert_eq!(
        last, t_fail,
        "LastSuccessfulTime is the start of the failed step"
    );
    assert!(
        instance.log().iter().any(|r| r.status == Status::Discard),
        "the discard was logged"
    );
    // Rolled back: every output is exactly what it was at the start of the failed step.
    let (status, after) = instance.get_real(&outputs);
    assert_eq!(status, Status::Ok);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&after),
        bits(&before_the_failed_step),
        "the discarded step was not rolled back"
    );
    // Still usable: values are readable, further steps are refused until recovery.
    let (status, values) = instance.get_real(&[z1]);
    assert_eq!(status, Status::Ok);
    assert!(values[0].is_finite());
    assert_eq!(instance.do_step(t_fail, 0.1, false), Status::Error);
    // Recover from the saved state and continue.
    assert_eq!(instance.set_fmu_state(saved), Status::Ok);
    assert_eq!(instance.set_real(&[z_road], &[0.0]), Status::Ok);
    assert_eq!(instance.do_step(0.0, 0.1, false), Status::Ok);
    assert_eq!(instance.terminate(), Status::Ok);
}
