//! Opening and starting the Braver's devices for `braver fly`: the u-blox GPS and the CHR-6dm
//! are configured (UBX NAV-PVT at 5 Hz with NMEA off; angles, gyros and accelerometers
//! broadcast at 100 Hz), then each must send a good frame within the start-up time-out; the
//! error names the port and what arrived instead (nothing, garbage, another protocol). Then each
//! port is handed to its own I/O thread ([`crate::host::port_thread`]), which also reopens it
//! after a failure and sends the start-up commands again; the outputs leave through the output
//! thread ([`crate::host::output_thread`]), to the output watchdog's process
//! ([`crate::host::watchdog`]) when it is on.

use crate::core::home::Home;
use crate::host::config::{FlyConfig, PitotDriver};
pub use crate::host::device_open::{DeviceError, OutputDevice, open_output};
use crate::host::device_open::{open_serial, port_thread};
use crate::host::output_thread::OutputHealth;
use crate::host::output_thread::OutputThread;
use crate::host::port_thread::{PortHealth, PortThread};
use crate::host::rt::monotonic_ns;
use crate::host::watchdog::WatchdogHealth;
use crate::host::watchdog::WatchdogLink;
use braver_io::baro::BaroSource;
use braver_io::chr6dm::{Chr6dmMessage, Chr6dmParser, channel_bit, startup_commands};
use braver_io::gps::{GpsMessage, GpsParser};
use braver_io::pitot::PitotSource;
use braver_io::pitot::{I2cPitotReader, PitotReaderConfig};
use braver_io::pitot_link::StandInPitot;
use braver_io::pwm::PwmOutput;
use braver_io::serial::{BytePort, SerialPort};
use braver_io::ubx::{UbxMessage, startup_config};
use std::sync::Arc;

/// The devices of one flight, behind their traits.
pub struct Devices {
    /// The GPS port.
    pub gps: Box<dyn BytePort + Send>,
    /// The AHRS port.
    pub ahrs: Box<dyn BytePort + Send>,
    /// The Pitot sensor.
    pub pitot: Box<dyn PitotSource + Send>,
    /// Servos and ESC.
    pub output: Box<dyn PwmOutput + Send>,
    /// Loss and reopen counters of the GPS, AHRS, Pitot, output and RC receiver ports, where
    /// they are served by an I/O thread of this process.
    pub port_health: [Option<Arc<PortHealth>>; 5],
    /// The output thread's counters.
    pub output_health: Option<Arc<OutputHealth>>,
    /// The output watchdog's counters, when it holds the outputs.
    pub watchdog: Option<Arc<WatchdogHealth>>,
    /// The RC receiver's port, if there is one.
    pub rc: Option<Box<dyn BytePort + Send>>,
    /// The barometer, if there is one.
    pub baro: Option<Box<dyn BaroSource + Send>>,
}

/// Active channels of the CHR-6dm: yaw, pitch, roll, the three gyros, the three accelerometers.
pub const AHRS_MASK: u16 = channel_bit(0)
    | channel_bit(1)
    | channel_bit(2)
    | channel_bit(9)
    | channel_bit(10)
    | channel_bit(11)
    | channel_bit(12)
    | channel_bit(13)
    | channel_bit(14);

/// Waits for the GPS's first 3-D NAV-PVT; returns it as a home point (used when the
/// configuration gives none). The bytes read meanwhile are discarded: the loop starts fresh.
pub fn wait_for_gps(
    port: &mut dyn BytePort,
    path: &str,
    timeout_s: f64,
) -> Result<Home, DeviceError> {
    let mut parser = GpsParser::default();
    let mut buf = [0u8; 512];
    let (mut bytes, mut nmea, mut no_fix) = (0usize, 0usize, 0usize);
    let end = monotonic_ns() + (timeout_s * 1e9) as u64;
    while monotonic_ns() < end {
        let n = port.poll_read(&mut buf).unwrap_or(0);
        bytes += n;
        let mut input = &buf[..n];
        while let Some(msg) = parser.next(&mut input) {
            match msg {
                GpsMessage::Ubx(UbxMessage::NavPvt(p)) if p.fix_type == 3 && p.flags & 1 == 1 => {
                    return Ok(Home {
                        lat_deg: p.lat_deg,
                        lon_deg: p.lon_deg,
                        h_msl_m: p.h_msl_m,
                    });
                }
                GpsMessage::Ubx(UbxMessage::NavPvt(_)) => no_fix += 1,
                GpsMessage::Nmea(_) => nmea += 1,
                _ => {}
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let arrived = if bytes == 0 {
        "nothing arrived (check the wiring, the baud rate and the receiver's power)".to_string()
    } else if no_fix > 0 {
        format!("{no_fix} NAV-PVT solutions without a 3-D fix (wait for satellites)")
    } else if nmea > 0 {
        format!(
            "{nmea} NMEA sentences but no UBX NAV-PVT (another protocol: the CFG commands were not taken)"
        )
    } else {
        format!(
            "{bytes} bytes of garbage ({:?}); wrong baud rate?",
            parser.counters()
        )
    };
    Err(DeviceError::Silent {
        what: "GPS",
        path: path.into(),
        timeout_s,
        arrived,
    })
}

/// Waits for the AHRS's first SENSOR_DATA packet.
pub fn wait_for_ahrs(
    port: &mut dyn BytePort,
    path: &str,
    timeout_s: f64,
) -> Result<(), DeviceError> {
    let mut parser = Chr6dmParser::default();
    let mut buf = [0u8; 512];
    let (mut bytes, mut other) = (0usize, 0usize);
    let end = monotonic_ns() + (timeout_s * 1e9) as u64;
    while monotonic_ns() < end {
        let n = port.poll_read(&mut buf).unwrap_or(0);
        bytes += n;
        let mut input = &buf[..n];
        while let Some(msg) = parser.next(&mut input) {
            match msg {
                Chr6dmMessage::SensorData(_) => return Ok(()),
                _ => other += 1,
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let arrived = if bytes == 0 {
        "nothing arrived (check the wiring and the baud rate)".to_string()
    } else if other > 0 {
        format!("{other} CHR-6dm replies but no SENSOR_DATA (broadcast mode not taken?)")
    } else {
        format!(
            "{bytes} bytes of garbage ({:?}); wrong baud rate or another device?",
            parser.counters()
        )
    };
    Err(DeviceError::Silent {
        what: "AHRS",
        path: path.into(),
        timeout_s,
        arrived,
    })
}

/// How the outputs reach their device.
pub enum OutputPath {
    /// Through the output watchdog's process, started by this command (which runs
    /// [`crate::host::watchdog::serve`] on the same configuration).
    Watchdog(std::process::Command),
    /// Written by this process (no watchdog: tests, or `watchdog_timeout_s = 0`).
    InProcess,
}

/// Opens and configures every device of `config`, waits for the GPS and AHRS, and returns the
/// devices and the home point (the configured one, or the first fix). The outputs go by
/// `outputs`, starting at `safe_pulses_us` (motor at minimum, surfaces at trim); with `dry_run`
/// they are computed and logged but not written to hardware.
pub fn open(
    config: &FlyConfig,
    dry_run: bool,
    outputs: OutputPath,
    safe_pulses_us: &[f64],
) -> Result<(Devices, Home), DeviceError> {
    let d = &config.devices;
    let io = config.rt.io_policy();
    // The outputs first: from here on the safe pulses are on the wire, whatever happens next.
    let (device, watchdog, output_port) = match outputs {
        OutputPath::Watchdog(command) => {
            let channels = safe_pulses_us.len();
            let link = WatchdogLink::spawn(command, channels, safe_pulses_us).map_err(|e| {
                DeviceError::Open {
                    what: "output watchdog",
                    path: "-".into(),
                    message: e.to_string(),
                }
            })?;
            let health = link.health();
            (
                Box::new(link) as Box<dyn PwmOutput + Send>,
                Some(health),
                None,
            )
        }
        OutputPath::InProcess => {
            let (out, port) = open_output(config, dry_run)?;
            (out, None, port)
        }
    };
    let output = OutputThread::spawn(device, io).map_err(|e| DeviceError::Open {
        what: "outputs",
        path: "-".into(),
        message: format!("starting the output thread: {e}"),
    })?;
    let mut gps = open_serial("GPS", &d.gps.path, d.gps.baud)?;
    let mut cmd = [0u8; 128];
    let n = startup_config(200, true, &mut cmd).unwrap_or(0);
    let gps_startup = cmd[..n].to_vec();
    gps.write_all(&cmd[..n]).map_err(|e| DeviceError::Open {
        what: "GPS",
        path: d.gps.path.clone(),
        message: format!("writing the start-up configuration: {e}"),
    })?;
    let mut ahrs = open_serial("AHRS", &d.ahrs.path, d.ahrs.baud)?;
    let n = startup_commands(AHRS_MASK, 100.0, &mut cmd).unwrap_or(0);
    let ahrs_startup = cmd[..n].to_vec();
    ahrs.write_all(&cmd[..n]).map_err(|e| DeviceError::Open {
        what: "AHRS",
        path: d.ahrs.path.clone(),
        message: format!("writing the start-up commands: {e}"),
    })?;
    let first_fix = wait_for_gps(&mut gps, &d.gps.path, d.startup_timeout_s)?;
    wait_for_ahrs(&mut ahrs, &d.ahrs.path, d.startup_timeout_s)?;
    let mut pitot_port = None;
    let pitot: Box<dyn braver_io::pitot::PitotSource + Send> = match d.pitot.driver {
        PitotDriver::I2c => {
            let path = format!("/dev/i2c-{}", d.pitot.bus);
            let reader = I2cPitotReader::linux(
                &path,
                u16::from(d.pitot.address),
                PitotReaderConfig {
                    rate_hz: d.pitot.rate_hz,
                    ..PitotReaderConfig::default()
                },
            )
            .map_err(|e| DeviceError::Open {
                what: "Pitot",
                path: path.clone(),
                message: e.to_string(),
            })?;
            Box::new(reader)
        }
        PitotDriver::Stream => {
            let path = d.pitot.path.clone().unwrap_or_default();
            let port = port_thread(
                "Pitot",
                open_serial("Pitot", &path, 115_200)?,
                &path,
                115_200,
                Vec::new(),
                io,
            )?;
            pitot_port = Some(port.health());
            Box::new(StandInPitot::new(port))
        }
    };
    // The barometer needs no start-up wait either: its worker opens, checks and configures the
    // chip (and reopens it after a failure) on its own thread, and until the reads come the
    // core zeroes nothing and the GPS holds the altitude.
    let baro: Option<Box<dyn braver_io::baro::BaroSource + Send>> = match &d.baro {
        Some(b) => {
            let path = format!("/dev/i2c-{}", b.bus);
            let reader = braver_io::baro::I2cBaroReader::linux(
                &path,
                u16::from(b.address),
                braver_io::baro::BaroReaderConfig {
                    rate_hz: b.rate_hz,
                    ..Default::default()
                },
            )
            .map_err(|e| DeviceError::Open {
                what: "barometer",
                path: path.clone(),
                message: e.to_string(),
            })?;
            Some(Box::new(reader))
        }
        None => None,
    };
    // The receiver needs no start-up wait: until its first frames the core counts the RC link
    // as lost (and may refuse to arm on it).
    // Its I/O thread reopens it with its own line settings (S.BUS is 8E2) after a loss.
    let mut rc_port = None;
    let rc: Option<Box<dyn braver_io::serial::BytePort + Send>> = match (&d.rc, &config.rc) {
        (Some(dev), Some(rc)) => {
            let open_err = |e: braver_io::serial::PortError| DeviceError::Open {
                what: "RC receiver",
                path: dev.path.clone(),
                message: e.to_string(),
            };
            let port = SerialPort::open_rc(&dev.path, rc.protocol).map_err(open_err)?;
            let (path, protocol) = (dev.path.clone(), rc.protocol);
            let reopen: crate::host::port_thread::Reopen = Box::new(move || {
                SerialPort::open_rc(&path, protocol)
                    .map(|p| Box::new(p) as Box<dyn crate::host::port_thread::BlockingPort>)
            });
            let thread = PortThread::spawn("braver-rc", Box::new(port), reopen, Vec::new(), io)
                .map_err(|e| DeviceError::Open {
                    what: "RC receiver",
                    path: dev.path.clone(),
                    message: format!("starting its I/O thread: {e}"),
                })?;
            rc_port = Some(thread.health());
            Some(Box::new(thread))
        }
        _ => None,
    };
    let home = config.home.unwrap_or(first_fix);
    let gps = port_thread("GPS", gps, &d.gps.path, d.gps.baud, gps_startup, io)?;
    let ahrs = port_thread("AHRS", ahrs, &d.ahrs.path, d.ahrs.baud, ahrs_startup, io)?;
    Ok((
        Devices {
            port_health: [
                Some(gps.health()),
                Some(ahrs.health()),
                pitot_port,
                output_port,
                rc_port,
            ],
            output_health: Some(output.health()),
            watchdog,
            gps: Box::new(gps),
            ahrs: Box::new(ahrs),
            pitot,
            output: Box::new(output),
            rc,
            baro,
        },
        home,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::home::Home;
    use braver_io::serial::ReplayPort;

    const GGA: &[u8] = b"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n";

    fn error(port: &mut ReplayPort, ahrs: bool) -> String {
        if ahrs {
            wait_for_ahrs(port, "/dev/ttyUSB0", 0.05)
                .unwrap_err()
                .to_string()
        } else {
            wait_for_gps(port, "/dev/ttyAMA0", 0.05)
                .unwrap_err()
                .to_string()
        }
    }

    #[test]
    fn startup_says_what_arrived_instead_of_a_good_frame() {
        let e = error(&mut ReplayPort::new(vec![], 0), false);
        assert!(
            e.starts_with("GPS on /dev/ttyAMA0: no good frame in 0.05 s: nothing arrived"),
            "{e}"
        );
        let e = error(&mut ReplayPort::new(GGA.repeat(3), 0), false);
        assert!(
            e.contains("3 NMEA sentences but no UBX NAV-PVT (another protocol"),
            "{e}"
        );
        let e = error(&mut ReplayPort::new(vec![0x55; 300], 0), false);
        assert!(e.contains("300 bytes of garbage"), "{e}");
        let e = error(&mut ReplayPort::new(GGA.to_vec(), 0), true);
        assert!(
            e.starts_with("AHRS on /dev/ttyUSB0: no good frame in 0.05 s:")
                && e.contains("garbage"),
            "{e}"
        );
    }

    #[test]
    fn the_first_fix_is_the_home_point() {
        use braver_io::ubx::{NavPvt, UbxMessage};
        let mut pvt = NavPvt {
            itow_ms: 0,
            year: 2014,
            month: 9,
            day: 29,
            hour: 12,
            min: 0,
            sec: 0,
            valid: 0x07,
            t_acc_ns: 50,
            nano_ns: 0,
            fix_type: 3,
            flags: 0x01,
            flags2: 0,
            num_sv: 9,
            lon_deg: -100.3,
            lat_deg: 25.7,
            height_m: 521.5,
            h_msl_m: 541.5,
            h_acc_m: 1.0,
            v_acc_m: 1.5,
            vel_n_mps: 0.0,
            vel_e_mps: 0.0,
            vel_d_mps: 0.0,
            g_speed_mps: 0.0,
            head_mot_deg: 0.0,
            s_acc_mps: 0.1,
            head_acc_deg: 1.0,
            p_dop: 1.2,
            reserved: [0; 6],
            head_veh_deg: Some(0.0),
            mag_dec_deg: Some(4.0),
            mag_acc_deg: Some(0.5),
        };
        let mut bytes = UbxMessage::NavPvt(pvt).to_bytes();
        pvt.fix_type = 2;
        let mut stream = UbxMessage::NavPvt(pvt).to_bytes();
        stream.append(&mut bytes);
        let home = wait_for_gps(&mut ReplayPort::new(stream, 7), "p", 1.0).unwrap();
        assert_eq!(
            home,
            Home {
                lat_deg: 25.7,
                lon_deg: -100.3,
                h_msl_m: 541.5
            }
        );
    }
}
