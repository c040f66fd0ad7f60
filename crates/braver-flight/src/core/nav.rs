//! The navigator: sensor bytes in, the flight controller's [`Measurement`] out.
//!
//! It owns one streaming parser per port (braver-io) and the navigation estimator
//! ([`crate::core::estimator`]): attitude, body rates and specific force come from the CHR-6dm;
//! position, velocity and the wind come from the estimator, which predicts with the AHRS at
//! every cycle and fuses each GPS fix, Pitot read and barometer read (the barometer through its
//! zero and health checks, [`crate::core::baro_check`]). The controller flies the AHRS attitude
//! corrected by the estimator's attitude error, and the Pitot's own airspeed
//! (`fly_estimated_attitude`, `fly_estimated_airspeed` of [`EstimatorConfig`]). The CHR-6dm
//! leans in turns and keeps ~3° of the lean after one; flying it raw, the heading hold took
//! that lean for the bank it asked and flew straight 9° off the heading after the 60° turn of
//! `attitude-steps` (2° corrected); on the 8 seeded main jobs the correction changed the rms
//! bank by less than its spread (mean 0.50° raw, 0.48° corrected; altitude and airspeed
//! unchanged). The estimated Pitot scale, observable only in turns, wanders with the
//! along-track gusts in straight flight: flying on it made the mean rms airspeed error of the
//! same 8 main jobs 1.16 m/s against 0.32 m/s raw (no divergence; with the paper's law 5 of 8
//! diverged), so it is estimated and logged only. Before the first GPS fix the latest of
//! each quantity is given, the altitude propagated with the GPS climb rate. The rotor speed
//! follows the commanded throttle through the motor lag of the airframe model. Everything is
//! fixed-size: feeding bytes allocates nothing.
//!
//! Each good sample stamps its source with the loop time it arrived at
//! ([`Measurement::sources`]); a sample with a non-finite value is rejected and counted, so an
//! AHRS sending garbage ages out like a silent one.

use crate::core::baro_check::{BaroCheck, BaroCheckConfig, BaroState, BaroTransition, BaroUse};
use crate::core::estimator::{Estimator, EstimatorConfig, GpsFix, GpsOutcome};
use crate::core::home::Home;
use crate::core::measurement::{Measurement, Source, SourceTimes};
use crate::core::pitot_check::{PitotCheck, PitotCheckConfig};
use braver_dynamics::airframe::Propulsion;
use braver_dynamics::propulsion;
use braver_io::Counters;
use braver_io::airspeed::{Ms4525, true_airspeed_mps};
use braver_io::chr6dm::{Chr6dmMessage, Chr6dmParser};
use braver_io::gps::{GpsMessage, GpsParser};
use braver_io::ubx::{NavPvt, UbxMessage};
use nalgebra::Vector3;

/// Counts of what the navigator has taken in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NavCounters {
    /// NAV-PVT solutions used (3-D fix only).
    pub gps_fixes: u64,
    /// NAV-PVT solutions without a 3-D fix (ignored).
    pub gps_no_fix: u64,
    /// AHRS SENSOR_DATA packets used.
    pub ahrs_samples: u64,
    /// Pitot reads used.
    pub pitot_samples: u64,
    /// Pitot reads rejected (stale, fault, invalid counts).
    pub pitot_rejected: u64,
    /// AHRS packets rejected (angles missing or non-finite).
    pub ahrs_rejected: u64,
    /// Barometer reads that decoded.
    pub baro_samples: u64,
    /// Barometer reads that did not decode (blank trimming, skipped conversion).
    pub baro_rejected: u64,
}

/// The navigator of one airplane.
#[derive(Debug, Clone)]
pub struct Navigator {
    home: Home,
    gps: GpsParser,
    ahrs: Chr6dmParser,
    pitot: Ms4525,
    counters: NavCounters,
    sources: SourceTimes,
    t_ns: u64,
    euler_rad: Vector3<f64>,
    omega_body_radps: Vector3<f64>,
    specific_force_mps2: Vector3<f64>,
    altitude_m: f64,
    climb_rate_mps: f64,
    airspeed_mps: f64,
    rotor_speed_radps: f64,
    pos_ned_m: Vector3<f64>,
    vel_ned_mps: Vector3<f64>,
    last_fix: Option<NavPvt>,
    propulsion: Propulsion,
    density_kgpm3: f64,
    estimator: Estimator,
    gps_outcome: Option<GpsOutcome>,
    pitot_check: PitotCheck,
    /// The airspeed of the last Pitot read (calibrated, whether usable or not), m/s, and when.
    pitot_raw: Option<(u64, f64)>,
    baro: BaroCheck,
}

impl Navigator {
    /// A navigator about `home`, for a Pitot sensor `pitot` and the power plant `propulsion`
    /// (whose rotor speed, not measured, it propagates from the throttle at the air density
    /// `density_kgpm3`), with the estimator tuned by `estimator`; `initial` seeds the estimate
    /// before the first samples.
    pub fn new(
        home: Home,
        pitot: Ms4525,
        initial: &Measurement,
        propulsion: Propulsion,
        density_kgpm3: f64,
        estimator: EstimatorConfig,
    ) -> Self {
        Self {
            home,
            gps: GpsParser::default(),
            ahrs: Chr6dmParser::default(),
            pitot,
            counters: NavCounters::default(),
            sources: SourceTimes::default(),
            t_ns: initial.t_ns,
            euler_rad: initial.euler_rad,
            omega_body_radps: initial.omega_body_radps,
            specific_force_mps2: initial.specific_force_body_mps2,
            altitude_m: initial.altitude_m,
            climb_rate_mps: initial.climb_rate_mps,
            airspeed_mps: initial.airspeed_mps,
            rotor_speed_radps: initial.rotor_speed_radps,
            pos_ned_m: initial.pos_ned_m,
            vel_ned_mps: initial.vel_ned_mps,
            last_fix: None,
            propulsion,
            density_kgpm3,
            estimator: Estimator::new(estimator),
            gps_outcome: None,
            pitot_check: PitotCheck::new(PitotCheckConfig::default(), false),
            pitot_raw: None,
            baro: BaroCheck::new(BaroCheckConfig::default(), None),
        }
    }

    /// Sets the barometer checks: `reference_pa` is the zero of a flight that starts in the
    /// air, `None` zeroes on the first reads (on the ground at home).
    pub fn set_baro_check(&mut self, config: BaroCheckConfig, reference_pa: Option<f64>) {
        self.baro = BaroCheck::new(config, reference_pa);
    }

    /// The barometer's zero and health.
    pub fn baro_check(&self) -> &BaroCheck {
        &self.baro
    }

    /// The barometer checks' last change, once (the core turns it into an event).
    pub fn take_baro_transition(&mut self) -> Option<BaroTransition> {
        self.baro.take_transition()
    }

    /// One barometer read (trimming and data registers) taken at `t_ns`. Returns whether
    /// its altitude was fused.
    pub fn feed_baro(&mut self, t_ns: u64, read: &braver_io::baro::BaroRead) -> bool {
        let Ok(r) = braver_io::baro::decode(read) else {
            self.counters.baro_rejected += 1;
            return false;
        };
        self.counters.baro_samples += 1;
        match self.baro.read(t_ns, &r) {
            BaroUse::Fuse(h) => {
                if self.baro.take_reanchor() {
                    self.estimator.reanchor_baro(h);
                }
                if !self.estimator.initialised() {
                    return false;
                }
                let used = self.estimator.update_baro(h);
                self.baro
                    .judged(t_ns, used, self.estimator.innovations().baro_m);
                used
            }
            BaroUse::Probe(h) => {
                if self.estimator.initialised() {
                    let nis = self.estimator.baro_nis(h);
                    let passed = nis <= self.estimator.config().baro_gate_chi2;
                    let nu = h - (-self.estimator.pos_ned_m().z + self.estimator.baro_bias_m());
                    self.baro.judged(t_ns, passed, nu);
                }
                false
            }
            BaroUse::Skip => false,
        }
    }

    /// Once per cycle at `t_ns`: the barometer's loss time-out.
    pub fn tick_baro(&mut self, t_ns: u64) {
        self.baro.tick(t_ns);
    }

    /// Whether the barometer is being fused.
    pub fn baro_healthy(&self) -> bool {
        self.baro.state() == BaroState::Healthy
    }

    /// Sets the Pitot checks: `calibrate` takes the zero offset from the first reads (a flight
    /// that starts on the ground), else none is taken.
    pub fn set_pitot_check(&mut self, config: PitotCheckConfig, calibrate: bool) {
        self.pitot_check = PitotCheck::new(config, calibrate);
    }

    /// The Pitot's calibration and plausibility.
    pub fn pitot_check(&self) -> &PitotCheck {
        &self.pitot_check
    }

    /// The Pitot checks' last change, once (the core turns it into an event).
    pub fn take_pitot_transition(&mut self) -> Option<crate::core::pitot_check::PitotTransition> {
        self.pitot_check.take_transition()
    }

    /// Compares the last Pitot airspeed (times the estimated scale) with the GPS velocity less
    /// the estimated wind (both as they were before any doubt,
    /// [`PitotCheck::reference_wind`]), after a fix at `t_ns` (only in flight, `armed`: on the ground the wind on the tube is not the
    /// airplane's airspeed). A read older than half a second is not compared.
    pub fn check_pitot(&mut self, t_ns: u64, armed: bool) {
        let Some((t, v)) = self.pitot_raw else {
            return;
        };
        if !armed || !self.estimator.initialised() || t_ns.saturating_sub(t) > 500_000_000 {
            return;
        }
        let now = self.estimator.wind_ne_mps();
        let [wn, we, scale] =
            self.pitot_check
                .reference_wind([now.x, now.y, self.estimator.pitot_scale()]);
        let ground = self.vel_ned_mps;
        let expected = libm::hypot(ground.x - wn, ground.y - we);
        self.pitot_check.compare(scale * v, expected);
    }

    /// Bytes from the GPS port, received at `t_ns`.
    pub fn feed_gps(&mut self, t_ns: u64, bytes: &[u8]) {
        let mut input = bytes;
        while let Some(msg) = self.gps.next(&mut input) {
            if let GpsMessage::Ubx(UbxMessage::NavPvt(pvt)) = msg {
                let finite = [
                    pvt.lat_deg,
                    pvt.lon_deg,
                    pvt.h_msl_m,
                    pvt.vel_n_mps,
                    pvt.vel_e_mps,
                    pvt.vel_d_mps,
                ]
                .iter()
                .all(|x| x.is_finite());
                if pvt.fix_type != 3 || pvt.flags & 1 == 0 || !finite {
                    self.counters.gps_no_fix += 1;
                    continue;
                }
                self.counters.gps_fixes += 1;
                self.sources.last_good_ns[Source::Gps.index()] = Some(t_ns);
                self.altitude_m = pvt.h_msl_m - self.home.h_msl_m;
                self.climb_rate_mps = -pvt.vel_d_mps;
                let (north, east) = self.home.north_east_m(pvt.lat_deg, pvt.lon_deg);
                self.pos_ned_m = Vector3::new(north, east, -self.altitude_m);
                self.vel_ned_mps = Vector3::new(pvt.vel_n_mps, pvt.vel_e_mps, pvt.vel_d_mps);
                self.gps_outcome = Some(self.estimator.update_gps(
                    t_ns,
                    &GpsFix {
                        pos_ned_m: self.pos_ned_m,
                        vel_ned_mps: self.vel_ned_mps,
                        h_acc_m: pvt.h_acc_m,
                        v_acc_m: pvt.v_acc_m,
                        s_acc_mps: pvt.s_acc_mps,
                    },
                ));
                self.last_fix = Some(pvt);
            }
        }
    }

    /// Bytes from the AHRS port, received at `t_ns`.
    pub fn feed_ahrs(&mut self, t_ns: u64, bytes: &[u8]) {
        let mut input = bytes;
        while let Some(msg) = self.ahrs.next(&mut input) {
            if let Chr6dmMessage::SensorData(d) = msg {
                let (Some(yaw), Some(pitch), Some(roll)) =
                    (d.yaw_rad(), d.pitch_rad(), d.roll_rad())
                else {
                    self.counters.ahrs_rejected += 1;
                    continue;
                };
                let rates = (d.value(9), d.value(10), d.value(11));
                let accel = (d.value(12), d.value(13), d.value(14));
                let all_finite = [yaw, pitch, roll]
                    .into_iter()
                    .chain(
                        [rates.0, rates.1, rates.2, accel.0, accel.1, accel.2]
                            .into_iter()
                            .flatten(),
                    )
                    .all(f64::is_finite);
                if !all_finite {
                    self.counters.ahrs_rejected += 1;
                    continue;
                }
                self.counters.ahrs_samples += 1;
                self.sources.last_good_ns[Source::Ahrs.index()] = Some(t_ns);
                self.euler_rad = Vector3::new(yaw, pitch, roll);
                if let (Some(p), Some(q), Some(r)) = rates {
                    self.omega_body_radps = Vector3::new(p, q, r);
                }
                if let (Some(x), Some(y), Some(z)) = accel {
                    self.specific_force_mps2 = Vector3::new(x, y, z);
                }
            }
        }
    }

    /// One read of the Pitot sensor taken at `t_ns`, with the static pressure (Pa) for the
    /// true airspeed. Returns whether the read was used; a rejected one is counted and the last
    /// airspeed kept.
    pub fn feed_pitot(&mut self, t_ns: u64, read: &[u8], static_pressure_pa: f64) -> bool {
        match self.pitot.decode(read) {
            Ok(r) => {
                let temp_k = r.temp_k.unwrap_or(288.15);
                let Some(dp_pa) = self.pitot_check.correct(r.dp_pa) else {
                    // Taken for the zero offset (or the calibration failed): no airspeed.
                    return false;
                };
                let v = true_airspeed_mps(dp_pa.max(0.0), static_pressure_pa, temp_k);
                if !v.is_finite() {
                    self.counters.pitot_rejected += 1;
                    return false;
                }
                self.pitot_raw = Some((t_ns, v));
                if !self.pitot_check.usable() {
                    // Implausible: compared at each fix, neither flown nor fused.
                    self.counters.pitot_rejected += 1;
                    return false;
                }
                self.counters.pitot_samples += 1;
                self.sources.last_good_ns[Source::Pitot.index()] = Some(t_ns);
                self.airspeed_mps = v;
                self.estimator.update_airspeed(v);
                true
            }
            Err(_) => {
                self.counters.pitot_rejected += 1;
                false
            }
        }
    }

    /// Advances the propagated quantities to `t_ns`, `dt_s` after the last call, with the
    /// throttle that was commanded.
    pub fn propagate(&mut self, t_ns: u64, dt_s: f64, throttle: f64) {
        self.t_ns = t_ns;
        self.estimator
            .predict(t_ns, dt_s, &self.euler_rad, &self.specific_force_mps2);
        self.altitude_m += self.climb_rate_mps * dt_s;
        self.pos_ned_m += self.vel_ned_mps * dt_s;
        // The motor model with the measured airspeed as the axial flow; the rotor's time
        // constant (≥ 0.09 s) is many control periods, so one Euler step is stable.
        let (accel, _) = propulsion::rotor_dynamics(
            &self.propulsion,
            throttle,
            self.rotor_speed_radps,
            self.airspeed_mps,
            self.density_kgpm3,
        );
        self.rotor_speed_radps = (self.rotor_speed_radps + accel * dt_s).max(0.0);
    }

    /// The estimate for the flight controller: the estimator's once it has started.
    pub fn measurement(&self) -> Measurement {
        let e = &self.estimator;
        if e.initialised() {
            let pos = e.pos_ned_m();
            let vel = e.vel_ned_mps();
            let c = e.config();
            let euler_rad = if c.fly_estimated_attitude {
                e.corrected_euler_rad(&self.euler_rad)
            } else {
                self.euler_rad
            };
            let airspeed_mps = if c.fly_estimated_airspeed {
                self.airspeed_mps * e.pitot_scale()
            } else {
                self.airspeed_mps
            };
            return Measurement {
                t_ns: self.t_ns,
                sources: self.sources,
                euler_rad,
                omega_body_radps: self.omega_body_radps,
                altitude_m: -pos.z,
                climb_rate_mps: -vel.z,
                airspeed_mps,
                rotor_speed_radps: self.rotor_speed_radps,
                specific_force_body_mps2: self.specific_force_mps2,
                pos_ned_m: pos,
                vel_ned_mps: vel,
            };
        }
        Measurement {
            t_ns: self.t_ns,
            sources: self.sources,
            euler_rad: self.euler_rad,
            omega_body_radps: self.omega_body_radps,
            altitude_m: self.altitude_m,
            climb_rate_mps: self.climb_rate_mps,
            airspeed_mps: self.airspeed_mps,
            rotor_speed_radps: self.rotor_speed_radps,
            specific_force_body_mps2: self.specific_force_mps2,
            pos_ned_m: self.pos_ned_m,
            vel_ned_mps: self.vel_ned_mps,
        }
    }

    /// The navigation estimator.
    pub fn estimator(&self) -> &Estimator {
        &self.estimator
    }

    /// What became of the last GPS fix fed, once (the core turns a reset into an event).
    pub fn take_gps_outcome(&mut self) -> Option<GpsOutcome> {
        self.gps_outcome.take()
    }

    /// The last GPS solution used, as decoded.
    pub fn last_fix(&self) -> Option<&NavPvt> {
        self.last_fix.as_ref()
    }

    /// The latest specific force from the AHRS, body axes, m/s².
    pub fn specific_force_body_mps2(&self) -> Vector3<f64> {
        self.specific_force_mps2
    }

    /// What the navigator has used and rejected.
    pub fn counters(&self) -> &NavCounters {
        &self.counters
    }

    /// The framing counters of the GPS and AHRS parsers.
    pub fn parser_counters(&self) -> (&Counters, &Counters) {
        (self.gps.counters(), self.ahrs.counters())
    }
}
