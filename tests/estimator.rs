//! The navigation estimator against the simulation's truth, on the realistic sensor models:
//! accuracy against the raw GPS, wind convergence, consistency (NEES) over seeded
//! runs, a GPS glitch, a GPS outage, and the main job flown on it.

use braver_dynamics::Aircraft;
use braver_flight::Mode;
use braver_flight::core::estimator::idx;
use braver_sim::SimConfig;
use braver_sim::simulator::Simulator;
use braver_sim::world::sensor_models::{GpsModel, RealisticModel};
use braver_sim::world::sensors::{Home, SensorModel};
use nalgebra::Vector3;

/// What one run gives, at the control rate.
struct Track {
    t_s: Vec<f64>,
    /// Estimated minus true position, NED, m.
    pos_err: Vec<Vector3<f64>>,
    /// Estimated minus true velocity, NED, m/s.
    vel_err: Vec<Vector3<f64>>,
    /// Estimated wind north, east, m/s.
    wind: Vec<[f64; 2]>,
    /// NEES of position and velocity (6 degrees of freedom).
    nees: Vec<f64>,
    /// σ of the horizontal position from the covariance, m (√(P_nn + P_ee)).
    sigma_h: Vec<f64>,
    /// Raw GPS position minus the truth at each fix's arrival, NED, m.
    raw_gps_err: Vec<Vector3<f64>>,
    /// True wind north, east (mean and turbulence), m/s.
    true_wind: Vec<[f64; 2]>,
    /// The rms hold errors of the last 5 s: altitude (m), bank (rad), airspeed (m/s).
    holds: [f64; 3],
    /// GPS positions rejected so far, at each cycle.
    rejected_so_far: Vec<u64>,
    /// GPS positions rejected, re-initialisations.
    rejected: u64,
    resets: u64,
}

fn model(gps: GpsModel) -> SensorModel {
    SensorModel::Realistic(RealisticModel {
        gps,
        ..RealisticModel::default()
    })
}

/// Flies `config`, turning by 90° every `turn_every_s` (none if 0), and records the track.
fn fly(config: &SimConfig, turn_every_s: f64) -> Track {
    let aircraft = Aircraft::default();
    let mut sim = Simulator::new(&aircraft, config).unwrap();
    let home = Home::default();
    let mut tr = Track {
        t_s: vec![],
        pos_err: vec![],
        vel_err: vec![],
        wind: vec![],
        nees: vec![],
        sigma_h: vec![],
        raw_gps_err: vec![],
        true_wind: vec![],
        holds: [0.0; 3],
        rejected_so_far: vec![],
        rejected: 0,
        resets: 0,
    };
    let mut tail = [0.0; 3];
    let mut tail_n = 0;
    let rate = f64::from(config.physics_rate_hz);
    let steps = (config.duration_s * rate) as u64;
    let mut fixes = 0;
    let mut heading = 0.0;
    for k in 0..steps {
        if turn_every_s > 0.0 && k > 0 && k % (turn_every_s * rate) as u64 == 0 {
            heading = braver_control::attitude::wrap_pi(heading + std::f64::consts::FRAC_PI_2);
            sim.set_mode(Mode::Cruise {
                altitude_m: 50.0,
                heading_rad: heading,
                airspeed_mps: 7.0,
            });
        }
        let Some(sample) = sim.advance(None, &mut |_| {}).unwrap() else {
            continue;
        };
        tr.true_wind
            .push([sample.wind_ned_mps[0], sample.wind_ned_mps[1]]);
        if sample.t_s > config.duration_s - 5.0 {
            tail[0] += (-sample.pos_ned_m[2] - config.altitude_m).powi(2);
            tail[1] += sample.euler_rad[2].powi(2);
            tail[2] += (sample.airspeed_mps - config.airspeed_mps).powi(2);
            tail_n += 1;
        }
        let nav = sim.core().nav();
        let e = nav.estimator();
        let st = sim.state();
        let dp = e.pos_ned_m() - st.pos_ned_m;
        let dv = e.vel_ned_mps() - st.vel_ned_mps();
        let p = e.covariance();
        let mut x = nalgebra::SVector::<f64, 6>::zeros();
        let mut c = nalgebra::SMatrix::<f64, 6, 6>::zeros();
        for i in 0..6 {
            x[i] = if i < 3 { dp[i] } else { dv[i - 3] };
            for j in 0..6 {
                c[(i, j)] = p[(idx::POS + i, idx::POS + j)];
            }
        }
        tr.t_s.push(sim.time_s() - 1.0 / rate);
        tr.nees
            .push((x.transpose() * c.try_inverse().unwrap() * x)[(0, 0)]);
        tr.sigma_h.push((p[(0, 0)] + p[(1, 1)]).sqrt());
        tr.pos_err.push(dp);
        tr.vel_err.push(dv);
        tr.rejected_so_far.push(e.counters().gps_rejected);
        let w = e.wind_ne_mps();
        tr.wind.push([w.x, w.y]);
        if nav.counters().gps_fixes > fixes {
            fixes = nav.counters().gps_fixes;
            let fix = nav.last_fix().unwrap();
            let (n, e) = home.north_east_m(fix.lat_deg, fix.lon_deg);
            let raw = Vector3::new(n, e, home.h_msl_m - fix.h_msl_m);
            tr.raw_gps_err.push(raw - st.pos_ned_m);
        }
    }
    let c = sim.core().nav().estimator().counters();
    tr.rejected = c.gps_rejected;
    tr.resets = c.resets;
    tr.holds = tail.map(|x| (x / tail_n as f64).sqrt());
    tr
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (n, s) = v.fold((0usize, 0.0), |(n, s), x| (n + 1, s + x * x));
    (s / n as f64).sqrt()
}

/// The χ² quantile of `k` degrees of freedom at the standard normal quantile `z`
/// (Wilson–Hilferty; within 0.1 % at the 72 degrees of freedom used here).
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// The estimator's tests fly at 200 Hz physics (RK4 is stable and accurate there for the
/// Braver's fastest mode, the 30 1/s roll subsidence) to keep the file fast in debug builds;
/// the sensors and the control cycle run at their own rates as always.
fn fast(config: SimConfig) -> SimConfig {
    SimConfig {
        physics_rate_hz: 200,
        ..config
    }
}

/// The first time after which the 10 s trailing mean of the wind estimate stays within 0.5 m/s
/// of `mean` to the end, s (infinite if never), and the error of that mean at the end.
fn wind_converged_s(tr: &Track, mean: [f64; 2]) -> (f64, f64) {
    let window = 1000;
    let mean_err = |k: usize| {
        let m = tr.wind[k + 1 - window..=k].iter().fold([0.0; 2], |a, w| {
            [a[0] + w[0] / window as f64, a[1] + w[1] / window as f64]
        });
        (m[0] - mean[0]).hypot(m[1] - mean[1])
    };
    let last_bad = (window..tr.wind.len())
        .filter(|&k| mean_err(k) >= 0.5)
        .max()
        .unwrap_or(window - 1);
    let t = tr.t_s.get(last_bad + 1).copied().unwrap_or(f64::INFINITY);
    (t, mean_err(tr.wind.len() - 1))
}

/// 75 s of cruise in a 3 m/s wind from the west (blowing east), turning by 90° every 15 s.
fn windy_cruise(turbulence_w20_mps: Option<f64>) -> Track {
    fly(
        &fast(SimConfig {
            duration_s: 75.0,
            wind_ned_mps: Vector3::new(0.0, 3.0, 0.0),
            turbulence_w20_mps,
            ..SimConfig::default()
        }),
        15.0,
    )
}

#[test]
fn position_and_altitude_beat_the_raw_gps_and_the_wind_converges_in_turns() {
    // In the main job's light turbulence.
    let tr = windy_cruise(Some(3.0));
    // After the upset (5 s): horizontal and vertical rms errors, estimate against raw fixes
    // (the raw fix as it arrives, so its latency counts against it, as it would in flight).
    let from = 500;
    let est_h = rms(tr.pos_err[from..].iter().map(|e| e.xy().norm()));
    let raw_h = rms(tr.raw_gps_err[25..].iter().map(|e| e.xy().norm()));
    let est_v = rms(tr.pos_err[from..].iter().map(|e| e.z));
    let raw_v = rms(tr.raw_gps_err[25..].iter().map(|e| e.z));
    println!("horizontal rms: estimate {est_h:.3} m, raw GPS {raw_h:.3} m");
    println!("vertical rms: estimate {est_v:.3} m, raw GPS {raw_v:.3} m");
    // Measured 1.91 m against 2.76 m, and 1.00 m against 2.45 m.
    assert!(est_h < 0.8 * raw_h, "{est_h} vs {raw_h}");
    assert!(est_v < 0.6 * raw_v, "{est_v} vs {raw_v}");
    let (t, end) = wind_converged_s(&tr, [0.0, 3.0]);
    println!(
        "turbulent wind: converged at {t:.2} s, error of the 10 s mean at the end {end:.3} m/s"
    );
    // Measured 10.2 s, about the first full window (49.4 s with the paper's law flying).
    assert!(t < 15.0, "{t}");
    // In the steady wind alone it converges at once (measured 10.0 s, the first full window).
    let (t, end) = wind_converged_s(&windy_cruise(None), [0.0, 3.0]);
    println!("steady wind: converged at {t:.2} s, error of the 10 s mean at the end {end:.3} m/s");
    assert!(t < 60.0, "{t}");
    assert!(end < 0.3, "{end}");
}

#[test]
fn the_nees_of_position_and_velocity_stays_inside_its_chi2_bounds_over_12_seeds() {
    let runs = 12;
    let tracks: Vec<Track> = (1..=runs)
        .map(|seed| {
            fly(
                &fast(SimConfig {
                    duration_s: 25.0,
                    seed,
                    ..SimConfig::default()
                }),
                0.0,
            )
        })
        .collect();
    // The mean over the runs of the 6-state NEES, every 0.1 s from 5 s on, against the
    // two-sided 95 % interval of χ²(6·12)/12.
    let dof = 6.0 * runs as f64;
    let lo = chi2_quantile(dof, -1.959964) / runs as f64;
    let hi = chi2_quantile(dof, 1.959964) / runs as f64;
    let n = tracks[0].nees.len();
    let means: Vec<f64> = (500..n)
        .step_by(10)
        .map(|k| tracks.iter().map(|t| t.nees[k]).sum::<f64>() / runs as f64)
        .collect();
    let inside = means.iter().filter(|m| (lo..=hi).contains(*m)).count();
    let overall = means.iter().sum::<f64>() / means.len() as f64;
    println!(
        "NEES bounds [{lo:.3}, {hi:.3}]; {inside} of {} instants inside; mean {overall:.3}",
        means.len()
    );
    // 95 % bounds: about 5 % of the instants may fall outside by chance (they are
    // correlated in time, so allow 10 %).
    assert!(inside as f64 >= 0.9 * means.len() as f64);
    assert!((lo..=hi).contains(&overall));
}

#[test]
fn a_50_m_glitch_is_rejected_then_a_30_s_outage_dead_reckons() {
    let config = fast(SimConfig {
        duration_s: 52.0,
        sensors: Some(model(GpsModel {
            glitch_start_s: 12.0,
            glitch_duration_s: 2.0,
            glitch_ned_m: [50.0, 0.0, 0.0],
            outage_start_s: 20.0,
            outage_duration_s: 30.0,
            ..GpsModel::default()
        })),
        ..SimConfig::default()
    });
    let tr = fly(&config, 0.0);
    // 2 s of fixes at 5 Hz jumped by 50 m: every one rejected, the estimate stays.
    let at = |t: f64| tr.rejected_so_far[tr.t_s.iter().position(|&x| x >= t).unwrap()];
    println!(
        "rejected by 11.9 s {}, by 13.9 s {}, by 16 s {}, by 19.9 s {}, in all {} of {:.1} s; resets {}",
        at(11.9),
        at(13.9),
        at(16.0),
        at(19.9),
        tr.rejected,
        tr.t_s.last().copied().unwrap_or(0.0),
        tr.resets
    );
    // Every jumped fix (12.0 … 13.8 s) rejected; of the 240-odd good ones, a 99.9 % gate
    // may reject one by chance (here one, at 15.8 s).
    assert_eq!(at(13.9) - at(11.9), 10);
    assert_eq!(at(19.9), 11);
    // Nothing but the glitch is gated: the dead reckoning below stays within its covariance,
    // so the fixes after the outage are fused at once (18 were rejected, 7 of them good fixes
    // after the outage, when the filter took the air velocity along the body x axis: the
    // heading drifted 14° in the GPS-loss loiter to explain the sideslip and the AHRS's lean).
    assert_eq!(tr.rejected, 11, "{}", tr.rejected);
    assert_eq!(tr.resets, 0);
    let during: f64 = (1200..1450)
        .map(|k| tr.pos_err[k].xy().norm())
        .fold(0.0, f64::max);
    println!("largest horizontal error during the glitch {during:.2} m");
    assert!(during < 6.0, "{during}");
    // 30 s of dead reckoning from airspeed, heading and the wind estimate, to the last cycle
    // before the first fix after the outage (generated at 50 s) is fused.
    let k = tr.t_s.iter().position(|&t| t >= 50.0).unwrap() - 1;
    let err = tr.pos_err[k].xy().norm();
    let sigma = tr.sigma_h[k];
    let sigma_start = tr.sigma_h[tr.t_s.iter().position(|&t| t >= 20.0).unwrap()];
    println!(
        "after 30 s without GPS: horizontal error {err:.2} m, predicted σ {sigma:.2} m (from {sigma_start:.2} m)"
    );
    // Measured 16.3 m against a predicted σ of 13.5 m (2.2 m when the GPS went), 1.2 σ,
    // inside the radial 99 % bound of a circular normal (3.03 σ per axis = 2.15 √(σn² + σe²)).
    // Most of it is the wind estimate's error when the GPS went (0.5 m/s), held through the
    // 30 s: after 20 s of straight flight the wind is known only as well as the Pitot's scale
    // and the heading let it be, and the covariance says so.
    // Before the tilt had a random walk of its own and the air velocity its sideslip and angle
    // of attack: 37.9 m against 12.8 m, 3.0 σ; with the tilt walk alone 18.5 m against 13.4 m,
    // with the air-velocity model alone 30.5 m against 13.0 m.
    assert!(err < 2.15 * sigma, "{err} vs {sigma}");
    assert!((err - 16.3).abs() < 0.5, "{err} vs {sigma}");
    assert!((sigma - 13.5).abs() < 0.3, "{sigma}");
    assert!(
        sigma > sigma_start,
        "the covariance grew: {sigma_start} → {sigma}"
    );
}

#[test]
fn a_sustained_50_m_disagreement_re_initialises_on_the_gps() {
    let config = fast(SimConfig {
        duration_s: 20.0,
        sensors: Some(model(GpsModel {
            glitch_start_s: 10.0,
            glitch_duration_s: 100.0,
            glitch_ned_m: [50.0, 0.0, 0.0],
            ..GpsModel::default()
        })),
        ..SimConfig::default()
    });
    let aircraft = Aircraft::default();
    let mut sim = Simulator::new(&aircraft, &config).unwrap();
    for _ in 0..(20 * 200) {
        sim.advance(None, &mut |_| {}).unwrap();
    }
    let resets: Vec<_> = sim
        .events()
        .iter()
        .filter(|e| e.kind == braver_flight::core::health::EventKind::NavReset)
        .collect();
    assert_eq!(resets.len(), 1);
    // Rejected from the first jumped fix (10.0 s) for 5 s: reset at the fix of 15.0 s, which
    // arrives then; the position jumps by about the 50 m.
    let t = resets[0].t_ns as f64 / 1e9;
    assert!((t - 15.0).abs() < 0.21, "{t}");
    assert!((resets[0].value - 50.0).abs() < 5.0, "{}", resets[0].value);
    let e = sim.core().nav().estimator();
    assert!((e.pos_ned_m() - sim.state().pos_ned_m).x > 45.0);
}

#[test]
fn the_main_job_flies_on_the_realistic_sensors_and_the_estimator() {
    // The README's main job as it is (1 kHz physics), on the default (realistic) sensors.
    let config = SimConfig::default();
    assert!(matches!(config.sensors, Some(SensorModel::Realistic(_))));
    let tr = fly(&config, 0.0);
    let [alt, bank, speed] = tr.holds;
    println!(
        "main job, last 5 s: rms altitude error {alt:.3} m, bank {:.3}°, airspeed error {speed:.3} m/s",
        bank.to_degrees()
    );
    // Measured 0.34 m, 0.37°, 0.47 m/s (seed 1; 0.34° when the estimator's tilt walked as
    // slowly as its heading; 1.19 m, 0.33°, 0.48 m/s without the
    // barometer, when the altitude was the GPS's slow vertical error, σ 3 m). What is left is
    // the barometer's: the zero's error, the static-port error of the dynamic pressure and the
    // die's temperature drift, which the GPS pulls out only over minutes; the airspeed error is
    // the Pitot's (scale 0.95 and a +4.8 Pa offset drawn for this seed).
    assert!((alt - 0.34).abs() < 0.05, "{alt}");
    assert!((bank.to_degrees() - 0.37).abs() < 0.03, "{bank}");
    assert!((speed - 0.47).abs() < 0.05, "{speed}");
}

/// The main job's rms altitude error over its last 5 s for seeds 1..=8, two flights at a time.
fn main_job_altitude_errors(config: &SimConfig) -> Vec<f64> {
    let seeds: Vec<u64> = (1..=8).collect();
    let mut out = vec![0.0; seeds.len()];
    std::thread::scope(|s| {
        for (chunk, slots) in seeds.chunks(4).zip(out.chunks_mut(4)) {
            s.spawn(move || {
                for (seed, slot) in chunk.iter().zip(slots.iter_mut()) {
                    let c = SimConfig {
                        seed: *seed,
                        ..config.clone()
                    };
                    *slot = fly(&c, 0.0).holds[0];
                }
            });
        }
    });
    out
}

#[test]
fn over_eight_seeds_the_barometer_holds_the_altitude_within_0_6_m_mean_and_1_m_worst() {
    // The main job at 200 Hz physics (as the other flights of this file, for a debug build's
    // time), seeds 1..8: the goal is at most 0.6 m mean and 1.0 m worst. Measured 0.38 m mean
    // and 0.76 m worst (seeds 4 and 6; 2.4 m and 4.2 m without the barometer). What limits it
    // is the barometer's slow error (its zero against home's pressure now, the static-port
    // error of the dynamic pressure, the die's drift), which no other sensor on board
    // separates from the altitude within a flight.
    let errs = main_job_altitude_errors(&fast(SimConfig::default()));
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    let worst = errs.iter().cloned().fold(0.0, f64::max);
    println!("rms altitude errors, seeds 1..8: {errs:.3?}; mean {mean:.3} m, worst {worst:.3} m");
    assert!(mean <= 0.6 && worst <= 1.0, "mean {mean}, worst {worst}");
    assert!(
        (mean - 0.38).abs() < 0.03 && (worst - 0.76).abs() < 0.05,
        "{mean} {worst}"
    );
}

#[test]
fn a_30_s_outage_in_turns_dead_reckons_within_its_covariance() {
    // The outage of the straight flight above, flown turning by 90° every 10 s (three turns
    // without the GPS), in the main job's turbulence and a 2 m/s wind from the south.
    let config = fast(SimConfig {
        duration_s: 52.0,
        wind_ned_mps: Vector3::new(-2.0, 0.0, 0.0),
        sensors: Some(model(GpsModel {
            outage_start_s: 20.0,
            outage_duration_s: 30.0,
            ..GpsModel::default()
        })),
        ..SimConfig::default()
    });
    let tr = fly(&config, 10.0);
    // The last cycle before the first fix after the outage (generated at 50 s) is fused.
    let k = tr.t_s.iter().position(|&t| t >= 50.0).unwrap() - 1;
    let err = tr.pos_err[k].xy().norm();
    let sigma = tr.sigma_h[k];
    let worst = (2000..=k)
        .map(|i| tr.pos_err[i].xy().norm() / tr.sigma_h[i])
        .fold(0.0, f64::max);
    println!(
        "after 30 s without GPS in turns: horizontal error {err:.2} m, predicted σ {sigma:.2} m; largest error/σ during the outage {worst:.2}"
    );
    // The outage is flown as the GPS-loss loiter (a steady 15° turn) after the turns before
    // it. Measured 3.85 m against a predicted σ of 9.65 m, the largest error/σ of the outage
    // 1.04 (3.73 m, 9.57 m and 0.77 when the air velocity was taken along the body x axis); the
    // covariance, grown by the wind's random walk, is pessimistic: the wind the filter holds is
    // what made airspeed and heading agree with the GPS through the turns before the outage.
    assert!(err < 2.15 * sigma, "{err} vs {sigma}");
    assert!((err - 3.85).abs() < 0.2, "{err}");
    assert!((sigma - 9.65).abs() < 0.2, "{sigma}");
    assert!(worst < 2.15 && (worst - 1.04).abs() < 0.05, "{worst}");
}

/// The least-squares circle (Kåsa) through horizontal points: centre north, east and radius, m.
fn fit_circle(points: &[[f64; 2]]) -> (f64, f64, f64) {
    // x² + y² = 2 a x + 2 b y + c, linear in (a, b, c); r² = c + a² + b².
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut v = nalgebra::Vector3::<f64>::zeros();
    for p in points {
        let row = nalgebra::Vector3::new(2.0 * p[0], 2.0 * p[1], 1.0);
        m += row * row.transpose();
        v += row * (p[0] * p[0] + p[1] * p[1]);
    }
    let s = m.lu().solve(&v).unwrap();
    (s.x, s.y, (s.z + s.x * s.x + s.y * s.y).sqrt())
}

/// Loiters for 90 s (from straight and level at the start point, the main job's turbulence);
/// the circles fitted to the true and the estimated track over 30..90 s, (radius, centre
/// north, centre east) each, m.
fn loiter(gains: braver_flight::Gains, fly_estimated_attitude: bool) -> ([f64; 3], [f64; 3]) {
    let config = fast(SimConfig {
        duration_s: 90.0,
        initial_roll_rad: 0.0,
        initial_pitch_offset_rad: 0.0,
        pilot: braver_sim::Pilot::Controller(Mode::Loiter {
            altitude_m: 50.0,
            airspeed_mps: 7.0,
        }),
        gains,
        estimator: braver_flight::core::estimator::EstimatorConfig {
            fly_estimated_attitude,
            ..Default::default()
        },
        ..SimConfig::default()
    });
    let aircraft = Aircraft::default();
    let mut sim = Simulator::new(&aircraft, &config).unwrap();
    let (mut truth, mut est) = (vec![], vec![]);
    for k in 0..(90 * 200) {
        sim.advance(None, &mut |_| {}).unwrap();
        if k >= 30 * 200 && k % 20 == 0 {
            let t = sim.state().pos_ned_m;
            let e = sim.core().nav().estimator().pos_ned_m();
            truth.push([t.x, t.y]);
            est.push([e.x, e.y]);
        }
    }
    let (tn, te, tr) = fit_circle(&truth);
    let (en, ee, er) = fit_circle(&est);
    ([tr, tn, te], [er, en, ee])
}

#[test]
fn loiter_flies_its_radius_on_the_estimate() {
    // The 30 m loiter. The estimated track's circle has the true one's radius to 0.1 m, its
    // centre ~2 m away (the receiver's slow error): the position estimate does not lag in the
    // turn. What makes the true circle smaller than 30 m is the bank tracking: measured
    // 29.27 m (estimated 29.24 m; 28.30 m when the estimator's tilt walked as slowly as its
    // heading, so the corrected attitude kept more of the AHRS's lean; 27.73 m with the
    // strip-theory lateral derivatives) with the natural-damping law and the corrected
    // attitude, 24.63 m (24.74 m; 24.55 m before) with the paper's law on the raw AHRS, the
    // 22–25 m first seen with the estimator in the loop.
    let paper = braver_flight::Gains {
        law: braver_flight::AttitudeLaw::Paper,
        attitude: braver_flight::AttitudeLaw::Paper.default_gains(),
        ..Default::default()
    };
    for (name, want_m, t, e) in [
        (
            "natural-damping law",
            braver_flight::Gains::default(),
            true,
            29.27,
        ),
        ("paper's law, raw AHRS", paper, false, 24.63),
    ]
    .map(|(name, gains, corrected, want_m)| {
        let (t, e) = loiter(gains, corrected);
        println!(
            "loiter, {name}: true r {:.2} m about ({:.2}, {:.2}); estimated r {:.2} m about ({:.2}, {:.2})",
            t[0], t[1], t[2], e[0], e[1], e[2]
        );
        (name, want_m, t, e)
    }) {
        assert!((t[0] - e[0]).abs() < 0.2, "{name}: {t:?} {e:?}");
        assert!((t[0] - want_m).abs() < 0.05, "{name}: {t:?}");
        assert!(
            (t[1] - e[1]).hypot(t[2] - e[2]) < 4.0,
            "{name}: {t:?} {e:?}"
        );
    }
}
