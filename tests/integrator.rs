//! The physics integrator is an option of every flight (`[rates] integrator`, `--integrator`,
//! `integrator=`): the main job flown with Adams–Bashforth 3, one evaluation of the loads a step,
//! is the RK4 flight to within what a third-order method at 1 kHz leaves.

use braver_dynamics::Aircraft;
use braver_dynamics::multistep::Integrator;
use braver_sim::{SimConfig, run};

#[test]
fn the_main_job_with_adams_bashforth_3_is_the_rk4_flight() {
    let aircraft = Aircraft::default();
    let rk4 = run(&aircraft, &SimConfig::default()).expect("flies");
    let ab3 = run(
        &aircraft,
        &SimConfig {
            integrator: Integrator::AdamsBashforth3,
            ..SimConfig::default()
        },
    )
    .expect("flies");
    assert_eq!(rk4.samples.len(), ab3.samples.len());
    let mut worst_m: f64 = 0.0;
    let mut worst_deg: f64 = 0.0;
    for (a, b) in rk4.samples.iter().zip(&ab3.samples) {
        let d = (0..3)
            .map(|i| (a.pos_ned_m[i] - b.pos_ned_m[i]).powi(2))
            .sum::<f64>();
        worst_m = worst_m.max(d.sqrt());
        for i in 0..3 {
            worst_deg = worst_deg.max((a.euler_rad[i] - b.euler_rad[i]).abs().to_degrees());
        }
    }
    // Measured: 0.0094 m and 0.027° at worst (0.0085 m and 0.028° when the estimator's tilt
    // walked as slowly as its heading; 0.021 m and 0.063° with the barometer and the
    // strip-theory lateral derivatives; 0.0145 m and 0.033° before the barometer)
    // over the 30 s closed loop with sensors and
    // turbulence (about 210 m flown; 0.040 m and 0.053° while the rudder still flew the
    // attitude law's yaw row, to full travel at the start). The commands change every 10 ms and the turbulence every
    // step, which the method's history spans, so it is not third order here; still 2e-4 of
    // the distance flown.
    assert!(
        (worst_m - 0.0094).abs() < 0.0005 && (worst_deg - 0.027).abs() < 0.002,
        "{worst_m} m, {worst_deg} deg"
    );
}
