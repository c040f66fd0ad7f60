//! The estimator's unit tests.

use super::*;

fn fix(pos: Vector3<f64>, vel: Vector3<f64>) -> GpsFix {
    GpsFix {
        pos_ned_m: pos,
        vel_ned_mps: vel,
        h_acc_m: 2.0,
        v_acc_m: 3.2,
        s_acc_mps: 0.15,
    }
}

/// Straight and level at 7 m/s north with exact sensors: the specific force is −g.
fn fly(e: &mut Estimator, from_s: f64, to_s: f64, offset: Vector3<f64>) {
    let f = Vector3::new(0.0, 0.0, -GRAVITY_MPS2);
    let v = Vector3::new(7.0, 0.0, 0.0);
    let mut t = (from_s * 100.0).round() as u64;
    while (t as f64) < to_s * 100.0 {
        t += 1;
        let t_ns = t * 10_000_000;
        e.predict(t_ns, 0.01, &Vector3::zeros(), &f);
        if t % 20 == 0 {
            let then = (t_ns as f64 / 1e9 - 0.15) * 7.0;
            e.update_gps(t_ns, &fix(Vector3::new(then, 0.0, -50.0) + offset, v));
        }
        if t % 10 == 0 {
            e.update_airspeed(7.0);
        }
    }
}

#[test]
fn a_latent_fix_is_compensated() {
    let mut e = Estimator::new(EstimatorConfig::default());
    fly(&mut e, 0.0, 20.0, Vector3::zeros());
    // The fixes describe the airplane 0.15 s before they arrive (1.05 m at 7 m/s).
    assert!((e.pos_ned_m().x - 140.0).abs() < 0.05, "{}", e.pos_ned_m());
    assert!(e.vel_ned_mps().x - 7.0 < 0.01);
    assert_eq!(e.counters().gps_rejected, 0);
}

#[test]
fn a_50_m_jump_is_rejected_and_a_sustained_one_re_initialises() {
    let mut e = Estimator::new(EstimatorConfig::default());
    fly(&mut e, 0.0, 20.0, Vector3::zeros());
    fly(&mut e, 20.0, 22.0, Vector3::new(50.0, 0.0, 0.0));
    // 2 s of jumped fixes: 10 rejected, the estimate stays.
    assert_eq!(e.counters().gps_rejected, 10);
    assert!((e.pos_ned_m().x - 154.0).abs() < 0.1, "{}", e.pos_ned_m());
    fly(&mut e, 22.0, 30.0, Vector3::new(50.0, 0.0, 0.0));
    // After 5 s of rejected fixes (26 of them, at 20.2 … 25.2 s) it starts on the GPS.
    assert_eq!(e.counters().resets, 1);
    assert!((e.pos_ned_m().x - 260.0).abs() < 0.2, "{}", e.pos_ned_m());
}

#[test]
fn the_sparse_covariance_prediction_equals_the_dense_one() {
    let mut e = Estimator::new(EstimatorConfig::default());
    fly(&mut e, 0.0, 10.0, Vector3::zeros());
    // A full, well-conditioned covariance (every correlation present), symmetric.
    let mut x = 0.37f64;
    let l = Mat::from_fn(|_, _| {
        x = (x * 3.7 + 0.13).fract();
        x - 0.5
    });
    e.p = l * l.transpose() + Mat::identity() * 0.1;
    let p0 = e.p;
    let euler = Vector3::new(0.4, 0.1, -0.5);
    let f = Vector3::new(0.8, -1.5, -9.3);
    let dt = 0.01;
    e.predict(10_010_000_000, dt, &euler, &f);
    // The dense reference, built from the model as written in the module notes.
    let r = Rotation3::new(e.att_err_rad) * rotation(&euler);
    let f_ned = r * (f - Vector3::new(0.0, 0.0, e.accel_bias_z_mps2));
    let c = e.config;
    let decay = libm::exp(-dt / c.gps_markov_time_s);
    let mut phi = Mat::identity();
    let mut q = Mat::zeros();
    let dv_datt = -skew(&f_ned) * dt;
    let z = r * Vector3::z();
    let m = [
        c.gps_markov_horizontal_m,
        c.gps_markov_horizontal_m,
        c.gps_markov_vertical_m,
    ];
    for k in 0..3 {
        phi[(idx::POS + k, idx::VEL + k)] = dt;
        phi[(idx::VEL + k, idx::ACCEL_BIAS_Z)] = -z[k] * dt;
        phi[(idx::GPS_BIAS + k, idx::GPS_BIAS + k)] = decay;
        for j in 0..3 {
            phi[(idx::VEL + k, idx::ATT + j)] = dv_datt[(k, j)];
        }
        q[(idx::VEL + k, idx::VEL + k)] = c.accel_noise_mps2_per_rt_hz.powi(2) * dt;
        let walk = if k < 2 {
            c.tilt_walk_rad_per_rt_s
        } else {
            c.heading_walk_rad_per_rt_s
        };
        q[(idx::ATT + k, idx::ATT + k)] = walk.powi(2) * dt;
        q[(idx::GPS_BIAS + k, idx::GPS_BIAS + k)] = m[k] * m[k] * (1.0 - decay * decay);
    }
    for k in 0..2 {
        q[(idx::WIND + k, idx::WIND + k)] = c.wind_walk_mps_per_rt_s.powi(2) * dt;
    }
    q[(idx::ACCEL_BIAS_Z, idx::ACCEL_BIAS_Z)] = ACCEL_BIAS_WALK.powi(2) * dt;
    q[(idx::PITOT_SCALE, idx::PITOT_SCALE)] = PITOT_SCALE_WALK.powi(2) * dt;
    q[(idx::BARO_BIAS, idx::BARO_BIAS)] = c.baro_bias_walk_m_per_rt_s.powi(2) * dt;
    let dense = phi * p0 * phi.transpose() + q;
    let rel = (e.p - dense).abs().max() / dense.abs().max();
    assert!(rel < 1e-12, "relative difference {rel:e}");
    assert_eq!(e.p, e.p.transpose());
}

#[test]
fn the_altitude_follows_the_barometer_and_the_gps_offset_goes_to_its_slow_error() {
    // The GPS says 3 m higher than the truth (its slow vertical error), the barometer 0.1 m
    // higher (its bias after the zero): 20 s of level flight at 50 m.
    let mut e = Estimator::new(EstimatorConfig::default());
    let f = Vector3::new(0.0, 0.0, -GRAVITY_MPS2);
    let v = Vector3::new(7.0, 0.0, 0.0);
    let gps_offset = Vector3::new(0.0, 0.0, -3.0);
    for t in 1..=2000u64 {
        let t_ns = t * 10_000_000;
        e.predict(t_ns, 0.01, &Vector3::zeros(), &f);
        if t % 20 == 0 {
            let then = (t_ns as f64 / 1e9 - 0.15) * 7.0;
            e.update_gps(t_ns, &fix(Vector3::new(then, 0.0, -50.0) + gps_offset, v));
        }
        if t % 5 == 0 {
            assert!(e.update_baro(50.1) || t < 25, "gated at {t}");
        }
    }
    let alt = -e.pos_ned_m().z;
    // Within 0.4 m of the truth although the GPS starts the state 3 m off: the barometer's
    // bias prior (σ 0.25 m) against the GPS's (σ 3 m) puts the offset on the GPS.
    assert!((alt - 50.0).abs() < 0.4, "{alt}");
    assert!((e.gps_bias_m().z - -3.0).abs() < 0.5, "{}", e.gps_bias_m());
    assert!(e.counters().baro_fused >= 390, "{:?}", e.counters());
    // Without the barometer the altitude is the GPS's.
    let mut g = Estimator::new(EstimatorConfig::default());
    fly(&mut g, 0.0, 20.0, gps_offset);
    assert!((-g.pos_ned_m().z - 53.0).abs() < 0.3, "{}", g.pos_ned_m());
}

#[test]
fn the_pitot_update_s_jacobian_equals_finite_differences() {
    // A climbing, banked, yawed airplane in a cross wind with a scale off 1: every entry of H
    // that the error state moves, against central differences of the innovation.
    let mut e = Estimator::new(EstimatorConfig::default());
    e.start_on(
        &fix(
            Vector3::new(10.0, -5.0, -50.0),
            Vector3::new(5.0, 4.0, -0.6),
        ),
        false,
    );
    e.wind_ne_mps = Vector2::new(-1.5, 0.8);
    e.pitot_scale = 0.93;
    e.ahrs_rot = rotation(&Vector3::new(0.9, 0.12, 0.45));
    let airspeed = 7.4;
    let (nu, h) = e.air_innovation(airspeed).unwrap();
    assert!(nu.y.abs() > 0.05, "a sideslip to measure: {nu}");
    let step = 1e-6;
    for j in 0..N {
        let mut dx = VecN::zeros();
        dx[j] = step;
        let (mut plus, mut minus) = (e.clone(), e.clone());
        plus.inject(&dx);
        minus.inject(&-dx);
        let (nu_p, _) = plus.air_innovation(airspeed).unwrap();
        let (nu_m, _) = minus.air_innovation(airspeed).unwrap();
        // ν = −h(x), so ∂h/∂x = −∂ν/∂x.
        let numeric = -(nu_p - nu_m) / (2.0 * step);
        for i in 0..2 {
            assert!(
                (numeric[i] - h[(i, j)]).abs() < 1e-7,
                "H[{i}, {j}] = {} against {}",
                h[(i, j)],
                numeric[i]
            );
        }
    }
}

/// 60 s without GPS in a steady 20° right turn at 7 m/s (0.51 rad/s) after 20 s of straight
/// flight, at angle of attack `alpha` and sideslip `beta` (rad), the accelerometers and the
/// barometer exact, the AHRS exact but for `lean` (rad, roll and pitch), which it takes within
/// 3 s of the turn's start and holds. The heading correction at the end (degrees) and the wind
/// estimate (the true wind is zero).
fn steady_turn_without_gps(alpha: f64, beta: f64, lean: f64) -> (f64, Vector2<f64>) {
    let mut e = Estimator::new(EstimatorConfig::default());
    fly(&mut e, 0.0, 20.0, Vector3::zeros());
    let (v_air, bank) = (7.0, 20f64.to_radians());
    let rate = GRAVITY_MPS2 * libm::tan(bank) / v_air;
    let mut heading = 0.0f64;
    for t in 2001..=8000u64 {
        heading += rate * 0.01;
        let t_ns = t * 10_000_000;
        // Wind axes banked about the flight path, the body yawed by β and pitched by α from
        // them: R = R_wind · R_z(−β) · R_y(α), so a_body = V (cos α cos β, sin β, sin α cos β).
        let r = rotation(&Vector3::new(heading, 0.0, bank))
            * Rotation3::from_euler_angles(0.0, 0.0, -beta)
            * Rotation3::from_euler_angles(0.0, alpha, 0.0);
        let (roll, pitch, yaw) = r.euler_angles();
        let euler = Vector3::new(yaw, pitch, roll);
        let a_ned = Vector3::new(libm::cos(heading), libm::sin(heading), 0.0) * v_air;
        let centripetal =
            Vector3::new(-libm::sin(heading), libm::cos(heading), 0.0) * (rate * v_air);
        let f_body = r.inverse() * (centripetal - Vector3::new(0.0, 0.0, GRAVITY_MPS2));
        if t == 2001 {
            let u = r.inverse() * a_ned / v_air;
            let want = Vector3::new(
                libm::cos(alpha) * libm::cos(beta),
                libm::sin(beta),
                libm::sin(alpha) * libm::cos(beta),
            );
            assert!((u - want).norm() < 1e-12, "{u} against {want}");
        }
        let ramp = ((t - 2000) as f64 / 300.0).min(1.0);
        let ahrs = euler + Vector3::new(0.0, lean, -lean) * ramp;
        e.predict(t_ns, 0.01, &ahrs, &f_body);
        if t % 10 == 0 {
            e.update_airspeed(a_ned.norm());
        }
        if t % 5 == 0 {
            e.update_baro(50.0);
        }
    }
    assert_eq!(e.counters().pitot_rejected, 0);
    (e.att_err_rad.z.to_degrees(), e.wind_ne_mps)
}

#[test]
fn the_angle_of_attack_in_a_banked_turn_does_not_turn_the_heading() {
    // At 6° angle of attack, no sideslip, exact sensors: the angle of attack is not measured,
    // so the heading correction stays at 0.0014° and the wind within 0.001 m/s of the truth
    // (measured). Taking the horizontal air velocity along the body x axis, as the filter first
    // did, reads the flight path's α sin φ = 2° off the nose's horizontal projection as a
    // heading and wind error: 0.80° and 0.10 m/s there.
    let (heading_err, wind) = steady_turn_without_gps(6f64.to_radians(), 0.0, 0.0);
    assert!(
        (heading_err - 0.0014).abs() < 0.0005,
        "heading correction {heading_err}°"
    );
    assert!(wind.norm() < 0.001, "wind {wind}");
}

#[test]
fn what_a_steady_sideslip_and_a_held_lean_cost_without_gps() {
    // The synthetic sideslip is a soft constraint: a steady 4° of sideslip (this airframe's in
    // the GPS-loss loiter) pulls the heading correction by 2.11° over the 60 s (measured; 0.84°
    // with the air velocity along the body x axis, which the angle of attack costs instead).
    let (sideslip, _) = steady_turn_without_gps(6f64.to_radians(), 4f64.to_radians(), 0.0);
    assert!((sideslip - 2.11).abs() < 0.05, "{sideslip}°");
    // An AHRS that leans 3.5° in roll and pitch and holds it through the whole turn is beyond
    // the tilt's random walk: its error goes into the velocity the filter integrates, and the
    // heading drifts 20.9° (measured; 33° with the old air model and one slow walk). The cure
    // is a filter that integrates the gyros itself rather than correcting the AHRS's attitude.
    let (lean, _) =
        steady_turn_without_gps(6f64.to_radians(), 4f64.to_radians(), 3.5f64.to_radians());
    assert!((lean - 20.9).abs() < 0.5, "{lean}°");
}

#[test]
fn a_setting_out_of_range_is_named_with_its_value_as_written() {
    for (v, shown) in [
        (1e300, "1e300"),
        (f64::NAN, "NaN"),
        (-1.0, "-1"),
        (5e-324, "5e-324"),
    ] {
        let c = EstimatorConfig {
            sideslip_sigma_rad: v,
            ..EstimatorConfig::default()
        };
        let (name, why) = c.first_violation().unwrap();
        assert_eq!(name, "estimator.sideslip_sigma_rad");
        assert_eq!(why, format!("must be within 0.001..=1, got {shown}"));
    }
    for tilt in [f64::INFINITY, -0.1, 2.0] {
        let c = EstimatorConfig {
            tilt_walk_rad_per_rt_s: tilt,
            ..EstimatorConfig::default()
        };
        assert_eq!(
            c.first_violation().unwrap().0,
            "estimator.tilt_walk_rad_per_rt_s"
        );
    }
    assert_eq!(EstimatorConfig::default().first_violation(), None);
}
