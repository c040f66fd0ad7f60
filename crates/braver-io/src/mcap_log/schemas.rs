//! The JSON Schemas of the log's channels: `foxglove.LocationFix` and `foxglove.PoseInFrame` as
//! Foxglove defines them, `foxglove.FrameTransforms` for the 3D panel, and Braver's own for state, controller, actuators, timing, counters
//! and raw bytes.

const TIME_PROPS: &str = r#"{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}}"#;

fn vec3(desc: &str) -> String {
    format!(
        r#"{{"type":"array","items":{{"type":"number"}},"minItems":3,"maxItems":3,"description":"{desc}"}}"#
    )
}

fn number(desc: &str) -> String {
    format!(r#"{{"type":"number","description":"{desc}"}}"#)
}

/// A command a mode may not give: `null` then (the record's NaN, which JSON cannot write).
fn number_or_none(desc: &str) -> String {
    format!(
        r#"{{"type":["number","null"],"description":"{desc}; null when the mode commands none"}}"#
    )
}

fn integer(desc: &str) -> String {
    format!(r#"{{"type":"integer","minimum":0,"description":"{desc}"}}"#)
}

fn object(title: &str, desc: &str, props: &[(&str, String)]) -> String {
    let mut p = format!(r#""timestamp":{TIME_PROPS}"#);
    for (k, v) in props {
        p.push_str(&format!(r#","{k}":{v}"#));
    }
    format!(r#"{{"title":"{title}","description":"{desc}","type":"object","properties":{{{p}}}}}"#)
}

/// The (name, JSON Schema) of each schema.
pub fn schemas() -> [(&'static str, String); 12] {
    let location_fix = object(
        "foxglove.LocationFix",
        "A navigation satellite fix for any Global Navigation Satellite System",
        &[
            ("frame_id", r#"{"type":"string"}"#.into()),
            ("latitude", number("Latitude in degrees")),
            ("longitude", number("Longitude in degrees")),
            ("altitude", number("Altitude in meters")),
            (
                "position_covariance",
                r#"{"type":"array","items":{"type":"number"},"minItems":9,"maxItems":9}"#.into(),
            ),
            (
                "position_covariance_type",
                r#"{"type":"integer","oneOf":[{"title":"UNKNOWN","const":0},{"title":"APPROXIMATED","const":1},{"title":"DIAGONAL_KNOWN","const":2},{"title":"KNOWN","const":3}]}"#.into(),
            ),
            ("fix_type", integer("u-blox fix type")),
        ],
    );
    let xyz = |extra: &str| {
        format!(
            r#"{{"type":"object","properties":{{"x":{{"type":"number"}},"y":{{"type":"number"}},"z":{{"type":"number"}}{extra}}}}}"#
        )
    };
    let pose_in_frame = object(
        "foxglove.PoseInFrame",
        "A timestamped pose for an object or reference frame in 3D space",
        &[
            ("frame_id", r#"{"type":"string"}"#.into()),
            (
                "pose",
                format!(
                    r#"{{"type":"object","properties":{{"position":{},"orientation":{}}}}}"#,
                    xyz(""),
                    xyz(r#","w":{"type":"number"}"#)
                ),
            ),
        ],
    );
    let transform = object(
        "foxglove.FrameTransform",
        "A transform between two reference frames in 3D space",
        &[
            ("parent_frame_id", r#"{"type":"string"}"#.into()),
            ("child_frame_id", r#"{"type":"string"}"#.into()),
            ("translation", xyz("")),
            ("rotation", xyz(r#","w":{"type":"number"}"#)),
        ],
    );
    let transforms = format!(
        r#"{{"title":"foxglove.FrameTransforms","description":"An array of FrameTransform messages","type":"object","properties":{{"transforms":{{"type":"array","items":{transform}}}}}}}"#
    );
    let state = object(
        "braver.VehicleState",
        "Estimated vehicle state",
        &[
            ("t_ns", integer("time, ns")),
            ("position_ned_m", vec3("north, east, down, m")),
            ("velocity_ned_mps", vec3("north, east, down, m/s")),
            ("roll_pitch_yaw_rad", vec3("roll, pitch, yaw, rad")),
            ("body_rates_radps", vec3("p, q, r, rad/s")),
            ("airspeed_mps", number("true airspeed, m/s")),
        ],
    );
    let controller = object(
        "braver.ControllerOutput",
        "Flight controller outputs",
        &[
            ("t_ns", integer("time, ns")),
            ("mode", integer("flight mode")),
            ("roll_cmd_rad", number("commanded roll, rad")),
            ("pitch_cmd_rad", number("commanded pitch, rad")),
            ("heading_cmd_rad", number_or_none("commanded heading, rad")),
            (
                "airspeed_cmd_mps",
                number_or_none("commanded airspeed, m/s"),
            ),
            ("altitude_cmd_m", number_or_none("commanded altitude, m")),
            ("armed", r#"{"type":"boolean"}"#.into()),
            (
                "failsafe",
                integer(
                    "failsafe flags: 1 GPS lost, 2 AHRS lost, 4 Pitot lost, 8 terminated, 16 geofence",
                ),
            ),
        ],
    );
    let event = object(
        "braver.Event",
        "A flight event: sensor lost or healthy, arming, failsafe",
        &[
            ("t_ns", integer("time, ns")),
            ("event", r#"{"type":"string"}"#.into()),
            ("source", r#"{"type":"string"}"#.into()),
            ("value", number("the cause's figure, or null")),
        ],
    );
    let actuators = object(
        "braver.ActuatorCommands",
        "Actuator commands",
        &[
            ("t_ns", integer("time, ns")),
            ("aileron_rad", number("aileron, rad")),
            ("elevator_rad", number("elevator, rad")),
            ("rudder_rad", number("rudder, rad")),
            ("throttle", number("throttle, 0..1")),
        ],
    );
    let timing = object(
        "braver.LoopTiming",
        "Control loop timing",
        &[
            ("t_ns", integer("cycle start, ns")),
            ("cycle", integer("cycle number")),
            ("period_ns", integer("time since previous cycle, ns")),
            ("compute_ns", integer("compute time, ns")),
            (
                "lateness_ns",
                integer("wake-up lateness after the deadline, ns"),
            ),
            ("overrun", r#"{"type":"boolean"}"#.into()),
            ("missed_periods", r#"{"type":"integer","minimum":0}"#.into()),
        ],
    );
    let counter_names = [
        "messages",
        "checksum_errors",
        "bad_length",
        "unknown_messages",
        "malformed",
        "discarded_bytes",
    ];
    let mut cprops: Vec<(&str, String)> = vec![
        ("t_ns", integer("time, ns")),
        (
            "source",
            r#"{"type":"string","enum":["gps","ahrs","airspeed","rc","baro"]}"#.into(),
        ),
    ];
    cprops.extend(counter_names.iter().map(|n| (*n, integer(n))));
    let counters = object(
        "braver.ErrorCounters",
        "Parser error counters of one port",
        &cprops,
    );
    let raw = object(
        "braver.RawBytes",
        "Sensor bytes as received",
        &[
            (
                "sensor",
                r#"{"type":"string","enum":["gps","ahrs","airspeed","rc","baro"]}"#.into(),
            ),
            (
                "data",
                r#"{"type":"string","contentEncoding":"base64"}"#.into(),
            ),
        ],
    );
    let vecn = |n: usize, desc: &str| {
        format!(
            r#"{{"type":"array","items":{{"type":"number"}},"minItems":{n},"maxItems":{n},"description":"{desc}"}}"#
        )
    };
    let estimator = object(
        "braver.EstimatorState",
        "Navigation estimator: state, covariance diagonal, innovations",
        &[
            ("t_ns", integer("time, ns")),
            ("position_ned_m", vec3("north, east, down, m")),
            ("velocity_ned_mps", vec3("north, east, down, m/s")),
            ("wind_ne_mps", vecn(2, "wind north, east, m/s")),
            (
                "attitude_error_rad",
                vec3("correction of the AHRS attitude, rotation in NED, rad"),
            ),
            (
                "accel_bias_z_mps2",
                number("accelerometer body-z bias, m/s2"),
            ),
            ("pitot_scale", number("true over sensed airspeed")),
            ("gps_error_ned_m", vec3("GPS slow position error, m")),
            ("baro_bias_m", number("barometer altitude bias, m")),
            (
                "variances",
                vecn(
                    17,
                    "covariance diagonal: position 3, velocity 3, wind 2, attitude 3, accel bias z, pitot scale, GPS error 3, baro bias",
                ),
            ),
            ("gps_pos_innovation_m", vec3("GPS position innovation, m")),
            (
                "gps_vel_innovation_mps",
                vec3("GPS velocity innovation, m/s"),
            ),
            ("gps_pos_nis", number("normalised innovation squared")),
            (
                "airspeed_innovation_mps",
                number("Pitot airspeed innovation, m/s"),
            ),
            (
                "sideslip_innovation_rad",
                number("synthetic sideslip innovation, rad"),
            ),
            ("air_nis", number("normalised innovation squared")),
            (
                "baro_innovation_m",
                number("barometer altitude innovation, m"),
            ),
            ("baro_nis", number("normalised innovation squared")),
            ("gps_rejected", integer("GPS positions gated so far")),
            ("resets", integer("re-initialisations so far")),
        ],
    );
    let ground = object(
        "braver.GroundChange",
        "A ground station's change of the mission, its current item, the gains, the loiter circle or the home, replayed before the same cycle",
        &[
            ("t_ns", integer("time of the cycle it came before, ns")),
            (
                "change",
                r#"{"type":"string","enum":["mission_item","current_item","gains","loiter","home"]}"#.into(),
            ),
            ("index", integer("item index")),
            ("count", integer("items in the mission")),
            (
                "values",
                r#"{"type":"array","items":{"type":["number","null"]},"minItems":18,"maxItems":18,"description":"the kind's numbers (see the flight log's documentation); null: unused or NaN"}"#.into(),
            ),
        ],
    );
    [
        ("foxglove.LocationFix", location_fix),
        ("foxglove.PoseInFrame", pose_in_frame),
        ("foxglove.FrameTransforms", transforms),
        ("braver.VehicleState", state),
        ("braver.ControllerOutput", controller),
        ("braver.ActuatorCommands", actuators),
        ("braver.LoopTiming", timing),
        ("braver.ErrorCounters", counters),
        ("braver.RawBytes", raw),
        ("braver.Event", event),
        ("braver.EstimatorState", estimator),
        ("braver.GroundChange", ground),
    ]
}
