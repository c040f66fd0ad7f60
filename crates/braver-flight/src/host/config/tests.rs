//! The fly configuration's tests: the example and the defaults, errors naming file, line,
//! column and field, and the pulse mapping.

use super::*;

fn example() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/flight-example.toml"
    ))
    .expect("configs/flight-example.toml")
}

#[test]
fn the_example_and_the_printed_defaults_parse() {
    let c = FlyConfig::from_toml_str(&example(), Path::new("flight-example.toml")).unwrap();
    assert_eq!(c.control.rate_hz, 100);
    let d = FlyConfig::from_toml_str(&FlyConfig::defaults_toml(), Path::new("defaults")).unwrap();
    assert_eq!(d, FlyConfig::default());
}

#[test]
fn an_attitude_gain_left_out_is_the_laws_own() {
    let table = |t: &str| toml::from_str::<GainsConfig>(t).unwrap();
    let value = |c: &GainsConfig, name| c.get(name).unwrap();
    let paper = table("attitude_law = \"paper\"\nroll_ks2 = 5.0\n");
    assert_eq!(
        (
            value(&paper, "roll_ks1"),
            value(&paper, "roll_ks2"),
            value(&paper, "pitch_ks1"),
            value(&paper, "pitch_ks2")
        ),
        (9.0, 5.0, 9.0, 4.8)
    );
    assert_eq!(paper.gains().unwrap().attitude.ks1[2], 9.0);
    let natural = table("bank_limit_deg = 20.0\n");
    assert_eq!(
        (
            value(&natural, "roll_ks1"),
            value(&natural, "pitch_ks1"),
            value(&natural, "bank_limit_deg")
        ),
        (100.0, 20.0, 20.0)
    );
    assert_eq!(table(""), GainsConfig::default());
    // Written out and read back, a table is itself.
    let text = toml::to_string(&paper).unwrap();
    assert_eq!(table(&text), paper);
    let e = toml::from_str::<GainsConfig>("roll_ks3 = 1.0\n").unwrap_err();
    assert!(e.message().contains("unknown field `roll_ks3`"), "{e}");
}

#[test]
fn errors_name_file_line_column_and_field() {
    let text = example().replace("rate_hz = 100", "rate_hz = 5000");
    let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("f.toml:")
            && e.contains(": control.rate_hz: must be within 1..=1000 Hz, got 5000"),
        "{e}"
    );
    let line = text
        .lines()
        .position(|l| l.starts_with("rate_hz = 5000"))
        .unwrap()
        + 1;
    assert!(e.starts_with(&format!("f.toml:{line}:11:")), "{e}");
    let text = example().replace("[control]", "[control]\nrate_hx = 3");
    let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("control.rate_hx") && e.contains("unknown field"),
        "{e}"
    );
    let text = example().replace("roll_ks1 = 100.0", "roll_ks1 = -9.0");
    let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("gains.roll_ks1: roll gains must be"), "{e}");
    for (from, to, msg) in [
        (
            "reset_after_s = 5.0",
            "reset_after_s = 0.0",
            "estimator.reset_after_s: must be within 0.2..=600, got 0",
        ),
        (
            "attitude_law = \"natural-damping\"",
            "attitude_law = \"cancel\"",
            "gains.attitude_law: unknown variant `cancel`",
        ),
        (
            "io_priority = 70",
            "io_priority = 90",
            "rt.io_priority: must be below rt.priority (80) or 0 (normal scheduler), got 90",
        ),
        (
            "watchdog_timeout_s = 0.1",
            "watchdog_timeout_s = nan",
            "actuators.watchdog_timeout_s: must be within 0..=10 s (0: no watchdog), got NaN",
        ),
        (
            "watchdog_timeout_s = 0.1",
            "watchdog_timeout_s = -1.0",
            "actuators.watchdog_timeout_s: must be within 0..=10 s (0: no watchdog), got -1",
        ),
        (
            "watchdog_timeout_s = 0.1",
            "watchdog_timeout_s = 0.01",
            "actuators.watchdog_timeout_s: 0.01 s is shorter than two control periods at 100 Hz",
        ),
        (
            "index = 3",
            "index = 200",
            "actuators.channel.index: channel 3: index must be within 0..=23, got 200",
        ),
        (
            "address = 40",
            "address = 200",
            "devices.pitot.address: must be a 7-bit I²C address within 0x08..=0x77, got 0xc8",
        ),
    ] {
        let e = FlyConfig::from_toml_str(&example().replace(from, to), Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(msg), "{e}");
    }
    // The [mavlink] table, documented commented out in the example: it reads, and a bad
    // rate is named with its line and column.
    let with_link: String = example()
        .lines()
        .map(|l| {
            let after = l.strip_prefix("# ").unwrap_or(l);
            if after.starts_with("[mavlink]")
                || after.starts_with("url = \"udpout")
                || after.contains("_hz = ")
                || after.starts_with("link_loss")
            {
                after.to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let c = FlyConfig::from_toml_str(&with_link, Path::new("f.toml")).unwrap();
    assert_eq!(
        c.mavlink,
        Some(crate::host::link_config::MavlinkConfig::default())
    );
    let bad = with_link.replace("attitude_hz = 10.0", "attitude_hz = 1e308");
    let line = bad
        .lines()
        .position(|l| l.starts_with("attitude_hz"))
        .unwrap()
        + 1;
    let e = FlyConfig::from_toml_str(&bad, Path::new("f.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!(
            "f.toml:{line}:15: mavlink.attitude_hz: must be within"
        )),
        "{e}"
    );
    let text = example().replace("gps_timeout_s = 1.0", "gps_timeout_s = nan");
    let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("failsafe.gps_timeout_s: must be within"), "{e}");
}

#[test]
fn the_examples_rc_tables_are_the_defaults_and_need_each_other() {
    // Uncomment the example's [devices.rc] and [rc] tables (every line after them up to
    // the next blank line).
    let mut on = false;
    let text: String = example()
        .lines()
        .map(|l| {
            let after = l.strip_prefix("# ");
            if matches!(after, Some("[devices.rc]") | Some("[rc]")) {
                on = true;
            }
            if l.is_empty() {
                on = false;
            }
            match after {
                Some(a) if on => a.to_string(),
                _ => l.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let c = FlyConfig::from_toml_str(&text, Path::new("f.toml")).unwrap();
    assert_eq!(c.rc, Some(crate::core::rc::RcConfig::default()));
    assert_eq!(c.devices.rc.as_ref().unwrap().path, "/dev/ttyAMA1");
    // Either alone is an error naming the other.
    let no_port = text.replace("[devices.rc]\npath = \"/dev/ttyAMA1\"", "");
    let e = FlyConfig::from_toml_str(&no_port, Path::new("f.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("rc: an [rc] table needs its port, devices.rc.path"),
        "{e}"
    );
    let bad = text.replace("mode_channel = 8", "mode_channel = 0");
    let e = FlyConfig::from_toml_str(&bad, Path::new("f.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("rc.mode_channel: must be within 1..=16, got 0"),
        "{e}"
    );
    // Printed and read back, the tables are themselves.
    let again = FlyConfig::from_toml_str(&c.to_toml(), Path::new("again")).unwrap();
    assert_eq!(again, c);
}

#[test]
fn pulses_map_travel_to_the_configured_range_both_ways() {
    let c = FlyConfig::default();
    let ail = *c.channel(Function::Aileron).unwrap();
    assert_eq!(ail.pulse_us(0.0), 1500.0);
    assert_eq!(ail.pulse_us(ail.travel_rad), 2000.0);
    assert_eq!(ail.pulse_us(-2.0 * ail.travel_rad), 1000.0);
    assert_eq!(ail.pulse_us(f64::NAN), 1500.0);
    let rev = Channel {
        reversed: true,
        center_us: 1400.0,
        ..ail
    };
    assert_eq!(rev.pulse_us(ail.travel_rad / 2.0), 1200.0);
    assert!((rev.command(1200.0) - ail.travel_rad / 2.0).abs() < 1e-12);
    let thr = *c.channel(Function::Throttle).unwrap();
    assert_eq!(thr.pulse_us(0.25), 1250.0);
    assert_eq!(thr.command(1250.0), 0.25);
    assert_eq!(thr.pulse_us(7.0), 2000.0);
    // NaN is minimum throttle whatever the (unused) centre, reversed or not.
    let thr = Channel {
        center_us: 1500.0,
        ..thr
    };
    assert_eq!(thr.pulse_us(f64::NAN), 1000.0);
    let rev = Channel {
        reversed: true,
        ..thr
    };
    assert_eq!(rev.pulse_us(f64::NAN), 2000.0);
    assert_eq!(rev.pulse_us(0.0), 2000.0);
}
