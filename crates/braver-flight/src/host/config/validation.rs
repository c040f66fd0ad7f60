//! Every field of the fly configuration checked against its range and the others, naming
//! the first one out of range (`table.field`) and why.

use super::*;

impl FlyConfig {
    /// The first field out of range, with why.
    pub fn first_violation(&self) -> Option<(String, String)> {
        if let Err(v) = self.setpoints() {
            return Some(v);
        }
        let c = &self.control;
        if !(1..=1000).contains(&c.rate_hz) {
            return Some((
                "control.rate_hz".into(),
                format!("must be within 1..=1000 Hz, got {}", c.rate_hz),
            ));
        }
        for (name, v, lo, hi) in [
            ("control.trim_airspeed_mps", c.trim_airspeed_mps, 1.0, 60.0),
            ("control.airspeed_mps", c.airspeed_mps, 1.0, 60.0),
            ("control.altitude_m", c.altitude_m, -100.0, 3000.0),
            ("control.heading_deg", c.heading_deg, -360.0, 360.0),
            (
                "devices.startup_timeout_s",
                self.devices.startup_timeout_s,
                0.1,
                600.0,
            ),
            (
                "devices.pitot.rate_hz",
                self.devices.pitot.rate_hz,
                1.0,
                200.0,
            ),
            (
                "devices.baro.rate_hz",
                self.devices.baro.as_ref().map_or(20.0, |b| b.rate_hz),
                1.0,
                23.0,
            ),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((
                    name.into(),
                    format!(
                        "must be within {lo}..={hi}, got {}",
                        braver_dynamics::toml_location::show_number(v)
                    ),
                ));
            }
        }
        for (name, d) in [
            ("devices.gps", &self.devices.gps),
            ("devices.ahrs", &self.devices.ahrs),
        ] {
            if d.path.is_empty() {
                return Some((format!("{name}.path"), "must not be empty".into()));
            }
            if !(1200..=4_000_000).contains(&d.baud) {
                return Some((
                    format!("{name}.baud"),
                    format!("must be within 1200..=4000000, got {}", d.baud),
                ));
            }
        }
        if self.devices.pitot.driver == PitotDriver::Stream && self.devices.pitot.path.is_none() {
            return Some((
                "devices.pitot.path".into(),
                "the stream driver needs a path".into(),
            ));
        }
        if let Err(e) = self.gains.gains() {
            return Some(e);
        }
        if let Some((field, message)) = self.home.as_ref().and_then(|h| h.first_violation()) {
            return Some((format!("home.{field}"), message));
        }
        if let Some((field, message)) = self.estimator.first_violation() {
            return Some((field.into(), message));
        }
        if let Some((field, message)) = self.failsafe.first_violation() {
            return Some((field.into(), message));
        }
        match (&self.rc, &self.devices.rc) {
            (Some(rc), Some(dev)) => {
                if let Some(v) = rc.first_violation() {
                    return Some(v);
                }
                if dev.path.is_empty() {
                    return Some(("devices.rc.path".into(), "must not be empty".into()));
                }
            }
            (Some(_), None) => {
                return Some((
                    "rc".into(),
                    "an [rc] table needs its port, devices.rc.path".into(),
                ));
            }
            (None, Some(_)) => {
                return Some((
                    "devices.rc".into(),
                    "a receiver port needs its [rc] table (protocol, channels)".into(),
                ));
            }
            (None, None) => {}
        }
        if let Some((field, message)) = self.mavlink.as_ref().and_then(|m| m.first_violation()) {
            return Some((format!("mavlink.{field}"), message));
        }
        if let Some(Err(message)) = self.foxglove.as_ref().map(|f| f.host_port()) {
            return Some(("foxglove.address".into(), message));
        }
        let a = &self.actuators;
        if !(a.watchdog_timeout_s.is_finite() && (0.0..=10.0).contains(&a.watchdog_timeout_s)) {
            return Some((
                "actuators.watchdog_timeout_s".into(),
                format!(
                    "must be within 0..=10 s (0: no watchdog), got {}",
                    a.watchdog_timeout_s
                ),
            ));
        }
        if a.watchdog_timeout_s > 0.0
            && a.watchdog_timeout_s < 2.0 / f64::from(self.control.rate_hz.max(1))
        {
            return Some((
                "actuators.watchdog_timeout_s".into(),
                format!(
                    "{} s is shorter than two control periods at {} Hz: the watchdog would trip on every late cycle",
                    a.watchdog_timeout_s, self.control.rate_hz
                ),
            ));
        }
        if a.driver == OutputDriver::Maestro && a.path.is_none() {
            return Some((
                "actuators.path".into(),
                "the maestro driver needs a path".into(),
            ));
        }
        for f in [
            Function::Aileron,
            Function::Elevator,
            Function::Rudder,
            Function::Throttle,
        ] {
            let n = a.channel.iter().filter(|c| c.function == f).count();
            if n != 1 {
                return Some((
                    "actuators.channel".into(),
                    format!("needs exactly one {f:?} channel, got {n}").to_lowercase(),
                ));
            }
        }
        for (k, ch) in a.channel.iter().enumerate() {
            let ok_pulse = |p: f64| p.is_finite() && (500.0..=2500.0).contains(&p);
            let ordered = if ch.function == Function::Throttle {
                ch.min_us < ch.max_us
            } else {
                ch.min_us < ch.center_us && ch.center_us < ch.max_us
            };
            if !(ok_pulse(ch.min_us) && ok_pulse(ch.max_us) && ok_pulse(ch.center_us) && ordered) {
                return Some((
                    "actuators.channel.min_us".into(),
                    format!(
                        "channel {k}: pulses must be within 500..=2500 µs with min < centre < max, got {} / {} / {}",
                        ch.min_us, ch.center_us, ch.max_us
                    ),
                ));
            }
            if ch.function != Function::Throttle
                && !(ch.travel_rad.is_finite() && ch.travel_rad > 0.0 && ch.travel_rad < 1.6)
            {
                return Some((
                    "actuators.channel.travel_rad".into(),
                    format!(
                        "channel {k}: must be within (0, 1.6) rad, got {}",
                        ch.travel_rad
                    ),
                ));
            }
            // Beyond the largest output (a Mini Maestro 24, a PCA9685's 16 are checked when it
            // opens) a channel would never be driven.
            if ch.index > 23 {
                return Some((
                    "actuators.channel.index".into(),
                    format!("channel {k}: index must be within 0..=23, got {}", ch.index),
                ));
            }
            if a.channel.iter().filter(|c| c.index == ch.index).count() > 1 {
                return Some((
                    "actuators.channel.index".into(),
                    format!("channel index {} used twice", ch.index),
                ));
            }
        }
        // 7-bit I²C addresses outside the reserved blocks.
        for (field, addr) in [
            ("devices.pitot.address", self.devices.pitot.address),
            (
                "devices.baro.address",
                self.devices.baro.as_ref().map_or(0x76, |b| b.address),
            ),
            ("actuators.address", a.address),
        ] {
            if !(0x08..=0x77).contains(&addr) {
                return Some((
                    field.into(),
                    format!("must be a 7-bit I²C address within 0x08..=0x77, got {addr:#04x}"),
                ));
            }
        }
        if self.rt.priority > 99 {
            return Some((
                "rt.priority".into(),
                format!("must be within 0..=99, got {}", self.rt.priority),
            ));
        }
        let rt = &self.rt;
        if rt.io_priority != 0 && rt.priority != 0 && rt.io_priority >= rt.priority {
            // An I/O thread at or above the loop's priority could delay the loop it serves.
            return Some((
                "rt.io_priority".into(),
                format!(
                    "must be below rt.priority ({}) or 0 (normal scheduler), got {}",
                    rt.priority, rt.io_priority
                ),
            ));
        }
        None
    }
}
