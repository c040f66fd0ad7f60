//! Every entry of the parameter table, with nothing named by hand: a value other than its
//! default goes through the fly configuration's `[gains]` table, the ground link's parameter
//! service (PARAM_SET by id, then PARAM_REQUEST_READ by id and by index, and the list) and the
//! flight log's gains record, and comes back; a value out of its range is refused by each of
//! them with an error naming the parameter.

use braver_flight::Gains;
use braver_flight::core::log::{gains_of_values, gains_values};
use braver_flight::core::mission::Mission;
use braver_flight::core::params::{PARAMS, Param, Place, Setpoint};
use braver_flight::host::config::FlyConfig;
use braver_flight::host::ground::GroundCommand;
use braver_flight::{Home, host::config::GainsConfig};
use braver_io::mcap_log::{Encoder, GroundChange, LogRecord};
use braver_link::params::Params;
use braver_link::protocol::{Ground, Out, Received, Sender};
use braver_link::telemetry::Rates;
use mavlink::common::*;
use std::path::Path;

/// A value within the range, other than the default, that a MAVLink float carries exactly.
fn other_value(p: &Param) -> f64 {
    let (lo, hi) = p.range.bounds();
    [0.375, 0.625, 0.875]
        .iter()
        .map(|f| f64::from((lo + (hi - lo) * f) as f32))
        .find(|&v| v != p.default && p.range.contains(v))
        .unwrap_or_else(|| panic!("{}: no other value in {}", p.name, p.range))
}

/// Values out of the range.
fn bad_values(p: &Param) -> [f64; 3] {
    let (lo, hi) = p.range.bounds();
    let bad = [lo - 1.0, hi + 1.0, f64::NAN];
    for v in bad {
        assert!(
            !p.range.contains(v),
            "{}: {v} is within {}",
            p.name,
            p.range
        );
    }
    bad
}

/// The default configuration as `--print-config` writes it, with `name = value` in `[gains]`
/// (replacing the line that gives it, or added after the header); the line it is on.
fn fly_config_with(name: &str, value: &str) -> (String, usize) {
    let mut lines: Vec<String> = FlyConfig::defaults_toml()
        .lines()
        .map(String::from)
        .collect();
    let header = lines.iter().position(|l| l == "[gains]").unwrap();
    let given = lines[header..]
        .iter()
        .position(|l| l.starts_with(&format!("{name} = ")))
        .map(|i| header + i);
    let line = format!("{name} = {value}");
    let at = match given {
        Some(i) => {
            lines[i] = line;
            i
        }
        None => {
            lines.insert(header + 1, line);
            header + 1
        }
    };
    (lines.join("\n"), at + 1)
}

fn ground() -> Ground {
    Ground::new(
        Home::default(),
        Params {
            gains: Gains::default(),
            airspeed_mps: 7.0,
            altitude_m: 50.0,
        },
        Mission::new(),
        Rates::default(),
        0.0,
    )
}

const GCS: Sender = Sender {
    system: 255,
    component: 190,
};

fn param_id(id: &str) -> mavlink::types::CharArray<16> {
    let mut b = [0u8; 16];
    b[..id.len()].copy_from_slice(id.as_bytes());
    mavlink::types::CharArray::new(b)
}

fn param_set(id: &str, v: f32) -> MavMessage {
    MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: v,
        target_system: 1,
        target_component: 1,
        param_id: param_id(id),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    })
}

fn read(ground: &mut Ground, id: &str, index: i16) -> PARAM_VALUE_DATA {
    let mut out = Out::default();
    let request = MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
        param_index: index,
        target_system: 1,
        target_component: 1,
        param_id: param_id(id),
    });
    ground.handle(&Received::new(GCS, request), 0.0, &mut out);
    match out.messages.as_slice() {
        [MavMessage::PARAM_VALUE(v)] => v.clone(),
        m => panic!("{id} ({index}): {m:?}"),
    }
}

/// What the PARAM_VALUE says: id, index and value.
fn said(v: &PARAM_VALUE_DATA) -> (String, u16, f32) {
    (
        v.param_id.to_str().unwrap().to_string(),
        v.param_index,
        v.param_value,
    )
}

#[test]
fn every_parameter_round_trips_through_toml_mavlink_and_the_log() {
    for (index, p) in PARAMS.iter().enumerate() {
        let v = other_value(p);

        // (a) The [gains] table: written, parsed, read back by name and flown.
        let (text, _) = fly_config_with(p.name, &format!("{v:?}"));
        let parsed = FlyConfig::from_toml_str(&text, Path::new("f.toml"));
        if p.in_gains_table() {
            let config = parsed.unwrap_or_else(|e| panic!("{}: {e}", p.name));
            assert_eq!(config.gains.get(p.name), Some(v), "{}", p.name);
            let gains = config.gains.gains().unwrap();
            assert_eq!(p.stored(&gains), Some(p.unit.to_stored(v)), "{}", p.name);
            // And as `--print-config` writes it back.
            let again = FlyConfig::from_toml_str(&config.to_toml(), Path::new("f.toml")).unwrap();
            assert_eq!(again.gains, config.gains, "{}", p.name);
            let mut set = GainsConfig::default();
            set.set(p.name, v).unwrap();
            assert_eq!(set.gains().unwrap(), gains, "{}", p.name);
        } else {
            // The guidance's and the set-points are not the [gains] table's.
            let e = parsed.unwrap_err().to_string();
            assert!(
                e.contains(&format!("gains.{}: unknown field", p.name)),
                "{}: {e}",
                p.name
            );
        }

        // (b) The ground link: set by id, then read back by id, by index and in the list.
        let mut g = ground();
        let mut out = Out::default();
        g.handle(
            &Received::new(GCS, param_set(p.id, v as f32)),
            0.0,
            &mut out,
        );
        let want = (p.id.to_string(), index as u16, v as f32);
        match out.messages.as_slice() {
            [MavMessage::PARAM_VALUE(back)] => assert_eq!(said(back), want),
            m => panic!("{}: {m:?}", p.id),
        }
        match (out.commands.as_slice(), p.place) {
            (
                [(_, GroundCommand::SetGains(gains))],
                Place::Gains { .. } | Place::Guidance { .. },
            ) => {
                assert_eq!(p.stored(gains), Some(p.unit.to_stored(v)), "{}", p.id);
                let mut expected = Gains::default();
                p.set(&mut expected, v);
                assert_eq!(*gains, expected, "{}: only it changed", p.id);
            }
            ([(_, GroundCommand::ChangeAirspeed(x))], Place::Setpoint(Setpoint::Airspeed))
            | ([(_, GroundCommand::ChangeAltitude(x))], Place::Setpoint(Setpoint::Altitude)) => {
                assert_eq!(*x, v, "{}", p.id)
            }
            (c, _) => panic!("{}: {c:?}", p.id),
        }
        assert_eq!(said(&read(&mut g, p.id, -1)), want, "by id");
        assert_eq!(said(&read(&mut g, "", index as i16)), want, "by index");
        let mut out = Out::default();
        let list = MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
            target_system: 1,
            target_component: 1,
        });
        g.handle(&Received::new(GCS, list), 0.0, &mut out);
        assert_eq!(out.messages.len(), PARAMS.len());
        let MavMessage::PARAM_VALUE(listed) = &out.messages[index] else {
            panic!("{:?}", out.messages[index])
        };
        assert_eq!(said(listed), want, "listed");

        // (c) The log's gains record: encoded as the log writes it, decoded as replay reads it.
        match p.log_slot {
            Some(slot) => {
                let mut gains = Gains::default();
                p.set(&mut gains, v);
                let record = GroundChange {
                    t_ns: 1,
                    change: "gains",
                    index: 0,
                    count: 0,
                    values: gains_values(&gains),
                };
                assert_eq!(record.values[slot], p.unit.to_stored(v), "{}", p.name);
                let mut encoder = Encoder::default();
                let bytes = encoder.encode(&LogRecord::Ground(record)).unwrap();
                let decoded: GroundChange = serde_json::from_slice(bytes).unwrap();
                assert_eq!(decoded, record, "{}", p.name);
                assert_eq!(gains_of_values(&decoded.values), Ok(gains), "{}", p.name);
            }
            // The set-points are the `/controller` channel's, every cycle.
            None => assert!(matches!(p.place, Place::Setpoint(_)), "{}", p.name),
        }
    }
}

#[test]
fn every_parameter_out_of_range_is_refused_by_name() {
    for (index, p) in PARAMS.iter().enumerate() {
        for bad in bad_values(p) {
            // (a) The [gains] table: the file, line and column of the value, and its field.
            if p.in_gains_table() {
                let (text, line) = fly_config_with(p.name, &format!("{bad:?}").to_lowercase());
                let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
                    .unwrap_err()
                    .to_string();
                let column = p.name.len() + 4;
                let at = format!("f.toml:{line}:{column}: gains.{}: ", p.name);
                assert!(e.starts_with(&at), "{e} (expected {at}…)");
                let mut table = GainsConfig::default();
                table.set(p.name, bad).unwrap();
                let (field, _) = table.gains().unwrap_err();
                assert_eq!(field, format!("gains.{}", p.name));
            }

            // (b) The ground link: refused with a STATUSTEXT naming it, the value unchanged.
            let mut g = ground();
            let before = said(&read(&mut g, p.id, -1));
            let mut out = Out::default();
            g.handle(
                &Received::new(GCS, param_set(p.id, bad as f32)),
                0.0,
                &mut out,
            );
            assert!(out.commands.is_empty(), "{} = {bad}", p.id);
            // The reason whole (in STATUSTEXT chunks when longer than 50 characters), then
            // the value as it stands.
            match out.messages.as_slice() {
                [texts @ .., MavMessage::PARAM_VALUE(v)] if !texts.is_empty() => {
                    let text: String = texts
                        .iter()
                        .map(|m| match m {
                            MavMessage::STATUSTEXT(t) => t.text.to_str().unwrap().to_string(),
                            m => panic!("{m:?}"),
                        })
                        .collect();
                    assert!(text.starts_with(&format!("{}: ", p.id)), "{text}");
                    assert!(text.contains("got "), "{text}");
                    assert_eq!(said(v), before);
                }
                m => panic!("{} = {bad}: {m:?}", p.id),
            }
            assert_eq!(said(&read(&mut g, "", index as i16)), before);
        }
    }
}
