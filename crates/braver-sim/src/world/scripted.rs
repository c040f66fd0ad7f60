//! In-memory devices for running the onboard loop ([`braver_flight::host::onboard::Onboard`])
//! without hardware and without allocating: per-cycle byte scripts recorded from the simulated
//! sensors, replayed one cycle per poll, and an output that keeps only the last pulses.
//!
//! The counting-allocator test and the `fly` cycle bench drive the real cycle function through
//! these.

use crate::world::sensors::{Home, SensorBytes, SensorNoise, SensorSuite, Truth};
use braver_dynamics::Aircraft;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_flight::core::log::FlightLog;
use braver_flight::host::config::FlyConfig;
use braver_flight::host::onboard::{Devices, Onboard};
use braver_flight::{CoreConfig, FlightCore, Start};
use braver_io::pitot::{PitotSample, PitotSource};
use braver_io::serial::{BytePort, PortError};
use nalgebra::Vector3;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The bytes each cycle of a script brings, packed.
#[derive(Debug, Default)]
pub struct Script {
    data: Vec<u8>,
    ends: Vec<usize>,
}

impl Script {
    /// The bytes of cycle `k` (cycling when it runs out).
    pub fn cycle(&self, k: usize) -> &[u8] {
        let k = k % self.ends.len().max(1);
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        self.data
            .get(start..self.ends.get(k).copied().unwrap_or(0))
            .unwrap_or(&[])
    }

    fn push(&mut self, bytes: &[u8]) {
        self.data.extend_from_slice(bytes);
        self.ends.push(self.data.len());
    }

    /// Cycles in the script.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// Whether it holds no cycle.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }
}

/// The three devices' bytes over `cycles` control cycles of 10 ms of a steady level flight at
/// 7 m/s, 50 m above home.
pub fn level_flight_scripts(cycles: usize) -> (Arc<Script>, Arc<Script>, Arc<Script>) {
    let mut suite = SensorSuite::new(Home::default(), SensorNoise::default(), 7);
    let mut bytes = SensorBytes::default();
    let (mut gps, mut ahrs, mut pitot) = (Script::default(), Script::default(), Script::default());
    for k in 0..cycles {
        let t = k as u64 * 10_000_000;
        let north = 7.0 * k as f64 * 0.01;
        suite.sample(
            &Truth {
                time_ns: t,
                pos_ned_m: Vector3::new(north, 0.0, -50.0),
                vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
                euler_rad: Vector3::new(0.0, 0.063, 0.0),
                omega_body_radps: Vector3::zeros(),
                specific_force_body_mps2: Vector3::new(0.6, 0.0, -9.78),
                dynamic_pressure_pa: 0.5 * 1.1549 * 49.0,
                temperature_k: 298.15,
                home_pressure_pa: 98_800.0,
                esc_current_a: 0.0,
            },
            &mut bytes,
        );
        gps.push(&bytes.gps[..bytes.gps_len]);
        ahrs.push(&bytes.ahrs[..bytes.ahrs_len]);
        pitot.push(bytes.pitot.as_ref().map_or(&[][..], |r| &r[..]));
    }
    (Arc::new(gps), Arc::new(ahrs), Arc::new(pitot))
}

/// A port that returns one cycle of its script per poll (cycling when it runs out) and
/// discards what is written.
#[derive(Debug)]
pub struct ScriptedPort {
    script: Arc<Script>,
    next: usize,
}

impl ScriptedPort {
    /// A port on `script`.
    pub fn new(script: Arc<Script>) -> Self {
        Self { script, next: 0 }
    }
}

impl BytePort for ScriptedPort {
    fn poll_read(&mut self, buf: &mut [u8]) -> Result<usize, PortError> {
        let bytes = self.script.cycle(self.next);
        self.next += 1;
        let n = bytes.len().min(buf.len());
        buf[..n].copy_from_slice(&bytes[..n]);
        Ok(n)
    }

    fn write_all(&mut self, _data: &[u8]) -> Result<(), PortError> {
        Ok(())
    }
}

/// A Pitot sensor that gives each cycle's read of its script (4 bytes or none).
#[derive(Debug)]
pub struct ScriptedPitot {
    script: Arc<Script>,
    next: usize,
    polled_this_cycle: bool,
}

impl ScriptedPitot {
    /// A sensor on `script`.
    pub fn new(script: Arc<Script>) -> Self {
        Self {
            script,
            next: 0,
            polled_this_cycle: false,
        }
    }
}

impl PitotSource for ScriptedPitot {
    fn poll(&mut self) -> Option<PitotSample> {
        // The loop polls until None: one read per cycle, then None ends the cycle.
        if self.polled_this_cycle {
            self.polled_this_cycle = false;
            return None;
        }
        self.polled_this_cycle = true;
        let bytes = self.script.cycle(self.next);
        self.next += 1;
        match bytes {
            [a, b, c, d] => Some(PitotSample {
                t_ns: 0,
                bytes: [*a, *b, *c, *d],
            }),
            _ => {
                self.polled_this_cycle = false;
                None
            }
        }
    }
}

/// An output that counts writes and keeps nothing else (shared counter for the caller).
#[derive(Debug, Clone)]
pub struct CountingOutput {
    /// Writes so far.
    pub writes: Arc<AtomicUsize>,
}

impl braver_io::pwm::PwmOutput for CountingOutput {
    fn channels(&self) -> usize {
        24
    }

    fn write_pulses(&mut self, pulses_us: &[f64]) -> Result<(), braver_io::DeviceError> {
        braver_io::pwm::check_pulses(pulses_us, 24)?;
        self.writes.fetch_add(1, Ordering::Relaxed);
        Ok(())
    }
}

/// The `braver fly` program of the default configuration on scripted devices carrying
/// `cycles` cycles of level flight, disarmed at start and arming after `arm_after_s`, logging
/// to `log`; with the counter of output writes.
pub fn scripted_onboard(
    cycles: usize,
    log: Option<FlightLog>,
    arm_after_s: Option<f64>,
) -> (Onboard, Arc<AtomicUsize>) {
    let (gps, ahrs, pitot) = level_flight_scripts(cycles);
    let writes = Arc::new(AtomicUsize::new(0));
    let devices = Devices {
        gps: Box::new(ScriptedPort::new(gps)),
        ahrs: Box::new(ScriptedPort::new(ahrs)),
        pitot: Box::new(ScriptedPitot::new(pitot)),
        output: Box::new(CountingOutput {
            writes: writes.clone(),
        }),
        port_health: [None, None, None, None, None],
        output_health: None,
        watchdog: None,
        rc: None,
        baro: None,
    };
    (onboard_on(devices, log, arm_after_s), writes)
}

/// The `braver fly` program of the default configuration (trimmed at 7 m/s, 100 Hz, home at
/// the default point) on `devices`, disarmed at start and arming after `arm_after_s`.
pub fn onboard_on(devices: Devices, log: Option<FlightLog>, arm_after_s: Option<f64>) -> Onboard {
    let mut config = FlyConfig::default();
    // The scripts are of level flight: the tube is never at rest, so no zero is taken.
    config.failsafe.pitot.calibration_samples = 0;
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).expect("the Braver trims at 7 m/s");
    let rho = aircraft.atmosphere().density_kgpm3(0.0);
    let core = FlightCore::new(
        aircraft,
        t,
        CoreConfig {
            mode: config.mode(),
            gains: config.gains.gains().expect("the default gains are valid"),
            home: Home::default(),
            failsafe: config.failsafe,
            pitot: Default::default(),
            static_pressure_pa: braver_flight::core::cycle::static_pressure_pa(rho),
            period_ns: 10_000_000,
            start: Start::Disarmed,
            estimator: Default::default(),
            rc: None,
        },
    );
    Onboard::new(core, devices, &config, log, arm_after_s)
}
