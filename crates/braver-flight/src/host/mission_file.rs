//! Mission files, as ground stations write them: QGroundControl's `.plan` JSON (its
//! `mission.items` of `SimpleItem`s, each with `command`, `frame` and the seven `params`; see
//! QGroundControl's "Plan File Format") and the plain MAVLink waypoint text format `QGC WPL 110`
//! (one item per line: index, current, frame, command, param1..4, latitude, longitude,
//! altitude, autocontinue; the line of index 0 is the home position, written by QGroundControl
//! and Mission Planner and not flown).
//!
//! Both become wire items ([`crate::core::mission::WireItem`]) folded into a [`Mission`] by the
//! [`MissionBuilder`]. Errors name the file, the line and the field, e.g.
//! `square.plan:14: mission.items[2].params[4] (latitude): must be within ±89°, got 91`. Files
//! are bounded: at most 1 MiB and [`crate::core::mission::MAX_MISSION_ITEMS`] items.

use crate::core::home::Home;
use crate::core::mission::{MAX_MISSION_ITEMS, Mission, MissionBuilder, WireItem};
use std::path::Path;

/// The largest mission file read, bytes.
pub const MAX_MISSION_FILE_BYTES: u64 = 1 << 20;

/// A mission file that cannot be flown: where and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {field}: {message}")]
pub struct MissionFileError {
    /// The file.
    pub file: String,
    /// Line, 1-based (0 when the whole file is at fault).
    pub line: usize,
    /// The field.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

/// Reads a mission file, `.plan` JSON or `QGC WPL 110` text (told apart by content).
pub fn load(path: &Path, home: &Home) -> Result<Mission, MissionFileError> {
    let file = path.display().to_string();
    let whole = |message: String| MissionFileError {
        file: file.clone(),
        line: 0,
        field: "file".into(),
        message,
    };
    // Read to one byte past the limit, never more: a device or a FIFO given as the file (whose
    // size the file system does not know) cannot make the reader hold what it sends.
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| {
            use std::io::Read;
            f.take(MAX_MISSION_FILE_BYTES + 1).read_to_end(&mut bytes)
        })
        .map_err(|e| whole(format!("cannot read: {e}")))?;
    if bytes.len() as u64 > MAX_MISSION_FILE_BYTES {
        return Err(whole(format!(
            "more than the {MAX_MISSION_FILE_BYTES} bytes a mission file may have"
        )));
    }
    let text = String::from_utf8(bytes).map_err(|e| whole(format!("not UTF-8 text: {e}")))?;
    parse(&text, &file, home)
}

/// Parses the text of a mission file named `file` (for the errors).
pub fn parse(text: &str, file: &str, home: &Home) -> Result<Mission, MissionFileError> {
    if text.trim_start().starts_with('{') {
        parse_plan(text, file, home)
    } else {
        parse_wpl(text, file, home)
    }
}

fn err(
    file: &str,
    line: usize,
    field: impl Into<String>,
    message: impl Into<String>,
) -> MissionFileError {
    MissionFileError {
        file: file.into(),
        line,
        field: field.into(),
        message: message.into(),
    }
}

/// Parses `QGC WPL 110` text.
pub fn parse_wpl(text: &str, file: &str, home: &Home) -> Result<Mission, MissionFileError> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, header)) if header.trim().starts_with("QGC WPL 110") => {}
        Some((_, header)) => {
            return Err(err(
                file,
                1,
                "header",
                format!(
                    "expected \"QGC WPL 110\" or a .plan JSON object, got {:?}",
                    header.chars().take(40).collect::<String>()
                ),
            ));
        }
        None => return Err(err(file, 0, "file", "empty")),
    }
    const FIELDS: [&str; 12] = [
        "index",
        "current",
        "frame",
        "command",
        "param1",
        "param2",
        "param3",
        "param4",
        "latitude",
        "longitude",
        "altitude",
        "autocontinue",
    ];
    let mut builder = MissionBuilder::default();
    let mut count = 0usize;
    for (k, line) in lines {
        let n = k + 1;
        if line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split_whitespace().collect();
        if cols.len() != FIELDS.len() {
            return Err(err(
                file,
                n,
                "line",
                format!("expected {} columns, got {}", FIELDS.len(), cols.len()),
            ));
        }
        let mut v = [0.0f64; 12];
        for (i, c) in cols.iter().enumerate() {
            v[i] = c
                .parse::<f64>()
                .map_err(|_| err(file, n, FIELDS[i], format!("not a number: {c:?}")))?;
            // NaN in param1..4 is "unchanged" (a waypoint's yaw, for one), as the MAVLink
            // mission protocol defines it and as Braver and MAVProxy write it.
            let nan_allowed = (4..=7).contains(&i) && v[i].is_nan();
            if !v[i].is_finite() && !nan_allowed {
                return Err(err(file, n, FIELDS[i], format!("must be finite, got {c}")));
            }
        }
        let int = |i: usize, max: f64| {
            if v[i].fract() == 0.0 && (0.0..=max).contains(&v[i]) {
                Ok(v[i])
            } else {
                Err(err(
                    file,
                    n,
                    FIELDS[i],
                    format!("must be an integer within 0..={max}, got {}", cols[i]),
                ))
            }
        };
        let index = int(0, 65_535.0)?;
        let frame = int(2, 255.0)? as u8;
        let command = int(3, 65_535.0)? as u16;
        if index == 0.0 {
            // The home position: Braver flies about its own home.
            continue;
        }
        count += 1;
        if count > MAX_MISSION_ITEMS {
            return Err(err(
                file,
                n,
                "index",
                format!("more than {MAX_MISSION_ITEMS} mission items"),
            ));
        }
        let w = WireItem {
            command,
            frame,
            params: [v[4], v[5], v[6], v[7]],
            lat_deg: v[8],
            lon_deg: v[9],
            altitude_m: v[10],
        };
        builder
            .push(&w, home.h_msl_m)
            .map_err(|m| field_of(file, n, &m, wpl_field))?;
    }
    Ok(builder.finish())
}

/// Splits a builder message `"field: what"` into the file's own field name.
fn field_of(file: &str, line: usize, message: &str, name: fn(&str) -> String) -> MissionFileError {
    let (field, what) = message.split_once(": ").unwrap_or(("item", message));
    err(file, line, name(field), what)
}

fn wpl_field(field: &str) -> String {
    match field {
        "acceptance radius" => "param2 (acceptance radius)".into(),
        "loiter radius" => "param3 (loiter radius)".into(),
        "loiter time" => "param1 (loiter time)".into(),
        f => f.into(),
    }
}

/// Parses a QGroundControl `.plan` file.
pub fn parse_plan(text: &str, file: &str, home: &Home) -> Result<Mission, MissionFileError> {
    let root: serde_json::Value =
        serde_json::from_str(text).map_err(|e| err(file, e.line(), "json", format!("{e}")))?;
    let items_line = line_of(text, text.find("\"items\"").unwrap_or(0));
    let items = root
        .get("mission")
        .and_then(|m| m.get("items"))
        .and_then(|i| i.as_array())
        .ok_or_else(|| err(file, items_line, "mission.items", "missing or not an array"))?;
    if items.len() > MAX_MISSION_ITEMS {
        return Err(err(
            file,
            items_line,
            "mission.items",
            format!("{} items, more than {MAX_MISSION_ITEMS}", items.len()),
        ));
    }
    let starts = element_starts(text, items.len());
    let mut builder = MissionBuilder::default();
    for (k, item) in items.iter().enumerate() {
        let line = starts.get(k).map_or(items_line, |&o| line_of(text, o));
        let name = |f: &str| format!("mission.items[{k}].{f}");
        let kind = item.get("type").and_then(|t| t.as_str()).unwrap_or("");
        if kind != "SimpleItem" {
            return Err(err(
                file,
                line,
                name("type"),
                format!(
                    "{kind:?} is not a SimpleItem (complex items such as surveys are not flown)"
                ),
            ));
        }
        let int = |f: &str, max: u64| {
            item.get(f)
                .and_then(|v| v.as_u64())
                .filter(|&v| v <= max)
                .ok_or_else(|| {
                    err(
                        file,
                        line,
                        name(f),
                        format!("must be an integer within 0..={max}"),
                    )
                })
        };
        let command = int("command", 65_535)? as u16;
        let frame = int("frame", 255)? as u8;
        let params = item
            .get("params")
            .and_then(|p| p.as_array())
            .filter(|p| p.len() == 7)
            .ok_or_else(|| {
                err(
                    file,
                    line,
                    name("params"),
                    "must be an array of 7 numbers or nulls",
                )
            })?;
        let mut v = [f64::NAN; 7];
        for (i, p) in params.iter().enumerate() {
            v[i] = match p {
                serde_json::Value::Null => f64::NAN,
                p => p.as_f64().ok_or_else(|| {
                    err(
                        file,
                        line,
                        name(&format!("params[{i}]")),
                        "must be a number or null",
                    )
                })?,
            };
        }
        let w = WireItem {
            command,
            frame,
            params: [v[0], v[1], v[2], v[3]],
            lat_deg: v[4],
            lon_deg: v[5],
            altitude_m: v[6],
        };
        builder.push(&w, home.h_msl_m).map_err(|m| {
            let (field, what) = m.split_once(": ").unwrap_or(("item", &m));
            let field = match field {
                "latitude" => "params[4] (latitude)".to_string(),
                "longitude" => "params[5] (longitude)".to_string(),
                "altitude" => "params[6] (altitude)".to_string(),
                "acceptance radius" => "params[1] (acceptance radius)".to_string(),
                "loiter radius" => "params[2] (loiter radius)".to_string(),
                "loiter time" => "params[0] (loiter time)".to_string(),
                "param1 (speed type)" => "params[0] (speed type)".to_string(),
                "param2 (speed)" => "params[1] (speed)".to_string(),
                f => f.to_string(),
            };
            err(file, line, name(&field), what)
        })?;
    }
    Ok(builder.finish())
}

/// The 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Byte offsets of the first `n` elements of the array after the first `"items"` key (a scan
/// that respects strings and nesting), for the errors' line numbers.
fn element_starts(text: &str, n: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(n);
    let Some(key) = text.find("\"items\"") else {
        return out;
    };
    let bytes = text.as_bytes();
    let Some(open) = bytes[key..]
        .iter()
        .position(|&b| b == b'[')
        .map(|p| p + key)
    else {
        return out;
    };
    let (mut depth, mut in_string, mut escaped, mut expect) = (0usize, false, false, true);
    for (i, &b) in bytes.iter().enumerate().skip(open + 1) {
        if in_string {
            match (escaped, b) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => in_string = false,
                _ => {}
            }
            continue;
        }
        match b {
            b' ' | b'\t' | b'\r' | b'\n' => continue,
            _ if expect && depth == 0 && b != b']' => {
                out.push(i);
                expect = false;
            }
            _ => {}
        }
        match b {
            b'"' => in_string = true,
            b'{' | b'[' => depth += 1,
            b'}' => depth = depth.saturating_sub(1),
            b']' if depth == 0 => break,
            b']' => depth -= 1,
            b',' if depth == 0 => expect = true,
            _ => {}
        }
        if out.len() == n && !expect && depth == 0 && b == b'}' {
            break;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::mission::NavCommand;

    const PLAN: &str = r#"{
    "fileType": "Plan",
    "version": 1,
    "mission": {
        "plannedHomePosition": [25.725, -100.313, 540],
        "items": [
            {"type": "SimpleItem", "command": 178, "frame": 2, "autoContinue": true,
             "params": [0, 8, -1, 0, 0, 0, 0]},
            {"type": "SimpleItem", "command": 16, "frame": 3, "autoContinue": true,
             "params": [0, 12, 0, null, 25.7263, -100.313, 60]},
            {"type": "SimpleItem", "command": 19, "frame": 0, "autoContinue": true,
             "params": [30, 0, -40, null, 25.7263, -100.3115, 600]},
            {"type": "SimpleItem", "command": 20, "frame": 2, "autoContinue": true,
             "params": [0, 0, 0, 0, 0, 0, 0]}
        ]
    }
}"#;

    #[test]
    fn a_plan_file_becomes_its_nav_items_with_the_speed_folded_in() {
        let m = parse(PLAN, "t.plan", &Home::default()).unwrap();
        let items = m.items();
        assert_eq!(items.len(), 3);
        assert_eq!(items[0].command, NavCommand::Waypoint);
        assert_eq!(items[0].acceptance_radius_m, 12.0);
        assert_eq!(items[0].altitude_m, 60.0);
        assert_eq!(items[0].airspeed_mps, 8.0);
        assert_eq!(items[1].command, NavCommand::LoiterTime);
        assert_eq!(items[1].loiter_time_s, 30.0);
        assert_eq!(items[1].loiter_radius_m, -40.0);
        // MAV_FRAME_GLOBAL: 600 m above sea level is 60 m above the 540 m home.
        assert_eq!(items[1].altitude_m, 60.0);
        assert_eq!(items[2].command, NavCommand::ReturnToLaunch);
    }

    #[test]
    fn a_wpl_file_takes_nan_params_as_unchanged() {
        let text = "QGC WPL 110\n\
                    0\t1\t0\t16\t0\t0\t0\t0\t25.725\t-100.313\t540\t1\n\
                    1\t0\t3\t16\t0\t5\t0\tnan\t25.726\t-100.313\t50\t1\n";
        let m = parse(text, "t.txt", &Home::default()).unwrap();
        assert_eq!(m.len(), 1);
        assert_eq!(m.items()[0].acceptance_radius_m, 5.0);
        // Not in a position.
        let bad = text.replace("25.726", "nan");
        let e = parse(&bad, "t.txt", &Home::default()).unwrap_err();
        assert_eq!(e.to_string(), "t.txt:3: latitude: must be finite, got nan");
    }

    #[test]
    fn a_wpl_file_skips_its_home_line() {
        let text = "QGC WPL 110\n\
            0\t1\t0\t16\t0\t0\t0\t0\t25.725\t-100.313\t540\t1\n\
            1\t0\t3\t16\t0\t10\t0\t0\t25.7263\t-100.313\t50\t1\n\
            2\t0\t3\t17\t0\t0\t35\t0\t25.7263\t-100.3115\t50\t1\n";
        let m = parse(text, "t.waypoints", &Home::default()).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m.items()[0].acceptance_radius_m, 10.0);
        assert_eq!(m.items()[1].command, NavCommand::LoiterUnlimited);
        assert_eq!(m.items()[1].loiter_radius_m, 35.0);
    }

    #[test]
    fn errors_name_the_file_line_and_field() {
        let home = Home::default();
        let cases: [(String, &str); 10] = [
            (
                PLAN.replace("25.7263, -100.3115", "91, -100.3115"),
                "t.plan:11: mission.items[2].params[4] (latitude): must be within ±89°, got 91",
            ),
            (
                PLAN.replace("\"command\": 20", "\"command\": 22"),
                "t.plan:13: mission.items[3].command: 22 is not one Braver flies",
            ),
            (
                PLAN.replace("[0, 8, -1", "[0, 1e308, -1"),
                "t.plan:7: mission.items[0].params[1] (speed): must be within 1..=60 m/s",
            ),
            (
                PLAN.replace("\"frame\": 3", "\"frame\": 10"),
                "t.plan:9: mission.items[1].frame: 10 is not a global frame",
            ),
            (
                PLAN.replace(
                    "null, 25.7263, -100.313, 60",
                    "null, 25.7263, -100.313, \"x\"",
                ),
                "t.plan:9: mission.items[1].params[6]: must be a number or null",
            ),
            (
                PLAN.replace(
                    "SimpleItem\", \"command\": 16",
                    "ComplexItem\", \"command\": 16",
                ),
                "t.plan:9: mission.items[1].type: \"ComplexItem\" is not a SimpleItem",
            ),
            (
                PLAN.replace("\"version\": 1,", "\"version\": 1"),
                "t.plan:4: json:",
            ),
            (
                "QGC WPL 110\n1\t0\t3\t16\t0\t0\t0\t0\tnan\t-100.313\t50\t1\n".into(),
                "t.plan:2: latitude: must be finite, got nan",
            ),
            (
                "QGC WPL 110\n1\t0\t3\t16\t0\t-5\t0\t0\t25\t-100.313\t50\t1\n".into(),
                "t.plan:2: param2 (acceptance radius): must be within 0..=10000 m, got -5",
            ),
            (
                "waypoints\n".into(),
                "t.plan:1: header: expected \"QGC WPL 110\"",
            ),
        ];
        for (text, want) in cases {
            let e = parse(&text, "t.plan", &home).unwrap_err().to_string();
            assert!(e.starts_with(want), "{want}\n got {e}");
        }
        // Too many items, in both formats.
        let mut wpl = String::from("QGC WPL 110\n");
        for k in 1..=MAX_MISSION_ITEMS + 1 {
            wpl += &format!("{k}\t0\t3\t16\t0\t0\t0\t0\t25.7\t-100.3\t50\t1\n");
        }
        let e = parse(&wpl, "t", &home).unwrap_err().to_string();
        assert_eq!(e, "t:66: index: more than 64 mission items");
        let item = r#"{"type": "SimpleItem", "command": 16, "frame": 3, "params": [0,0,0,0,25.7,-100.3,50]}"#;
        let plan = format!(
            "{{\"mission\": {{\"items\": [{}]}}}}",
            vec![item; MAX_MISSION_ITEMS + 1].join(",")
        );
        let e = parse(&plan, "t", &home).unwrap_err().to_string();
        assert_eq!(e, "t:1: mission.items: 65 items, more than 64");
    }
}
