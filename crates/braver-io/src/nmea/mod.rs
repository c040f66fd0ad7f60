//! NMEA 0183 sentences: framing, decoding of GGA, RMC, VTG and GSA (any talker id), encoding
//! (`encode.rs`).
//!
//! Sentence: `$` address `,` fields `*HH\r\n`, with HH the XOR of the bytes between `$` and
//! `*` as two hex digits; at most 82 characters. A line ending in LF alone (`*HH\n`, as some
//! loggers and converters write) is accepted too. Sentences without a checksum, with a byte
//! outside printable ASCII, or with a second `$` before the `*` are rejected at their `$`.
//!
//! Units: latitude, longitude and courses in degrees (`_deg`, as `foxglove.LocationFix`
//! expects), speeds converted from knots or km/h to m/s, altitudes in m, the UTC time of day as
//! integer milliseconds since midnight. Empty fields decode to `None`.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::framer::{DecodeError, Framer, Protocol, Reject, Verdict};

mod encode;
pub use encode::EncodeError;

/// Longest sentence, `$` through `\n`, per NMEA 0183.
pub const MAX_FRAME: usize = 82;
/// One knot in m/s.
pub const KNOT_MPS: f64 = 1852.0 / 3600.0;

fn talker_str<S: Serializer>(t: &[u8; 2], s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(core::str::from_utf8(t).unwrap_or("??"))
}

fn opt_char<S: Serializer>(c: &Option<u8>, s: S) -> Result<S::Ok, S::Error> {
    match c {
        Some(c) => s.serialize_char(*c as char),
        None => s.serialize_none(),
    }
}

fn talker_de<'de, D: Deserializer<'de>>(d: D) -> Result<[u8; 2], D::Error> {
    let s = String::deserialize(d)?;
    match s.as_bytes() {
        [a, b] => Ok([*a, *b]),
        _ => Err(serde::de::Error::custom("a talker id has two characters")),
    }
}

fn opt_char_de<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u8>, D::Error> {
    let s = Option::<String>::deserialize(d)?;
    match s.as_deref().map(str::as_bytes) {
        None => Ok(None),
        Some([c]) if c.is_ascii() => Ok(Some(*c)),
        Some(_) => Err(serde::de::Error::custom("expected one ASCII character")),
    }
}

/// A UTC date.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct NmeaDate {
    /// Year (two-digit years below 80 are 20xx, others 19xx).
    pub year: u16,
    /// Month, 1..12.
    pub month: u8,
    /// Day, 1..31.
    pub day: u8,
}

/// GGA: fix data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gga {
    /// Talker id, e.g. `GP`, `GN`.
    #[serde(serialize_with = "talker_str", deserialize_with = "talker_de")]
    pub talker: [u8; 2],
    /// UTC time of day, ms since midnight.
    pub utc_time_ms: Option<u32>,
    /// Latitude, degrees (north positive).
    pub lat_deg: Option<f64>,
    /// Longitude, degrees (east positive).
    pub lon_deg: Option<f64>,
    /// Fix quality: 0 invalid, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float, 6 dead reckoning.
    pub quality: u8,
    /// Satellites used.
    pub num_sv: Option<u8>,
    /// Horizontal dilution of precision.
    pub hdop: Option<f64>,
    /// Altitude above mean sea level, m.
    pub alt_msl_m: Option<f64>,
    /// Geoid separation (ellipsoid minus MSL), m.
    pub geoid_sep_m: Option<f64>,
    /// Age of differential corrections, s.
    pub diff_age_s: Option<f64>,
    /// Differential station id.
    pub diff_station: Option<u16>,
}

/// RMC: recommended minimum data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rmc {
    /// Talker id.
    #[serde(serialize_with = "talker_str", deserialize_with = "talker_de")]
    pub talker: [u8; 2],
    /// UTC time of day, ms since midnight.
    pub utc_time_ms: Option<u32>,
    /// Status `A` (valid) is true, `V` is false.
    pub valid: bool,
    /// Latitude, degrees.
    pub lat_deg: Option<f64>,
    /// Longitude, degrees.
    pub lon_deg: Option<f64>,
    /// Speed over ground, m/s (from knots).
    pub speed_mps: Option<f64>,
    /// Course over ground (true), degrees.
    pub course_deg: Option<f64>,
    /// UTC date.
    pub date: Option<NmeaDate>,
    /// Magnetic variation, degrees (east positive).
    pub mag_var_deg: Option<f64>,
    /// Mode indicator (NMEA 2.3+): `A` autonomous, `D` differential, `N` invalid, ...
    #[serde(serialize_with = "opt_char", deserialize_with = "opt_char_de", default)]
    pub mode: Option<u8>,
}

/// VTG: course and speed over ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Vtg {
    /// Talker id.
    #[serde(serialize_with = "talker_str", deserialize_with = "talker_de")]
    pub talker: [u8; 2],
    /// Course over ground (true), degrees.
    pub course_true_deg: Option<f64>,
    /// Course over ground (magnetic), degrees.
    pub course_mag_deg: Option<f64>,
    /// Speed over ground, m/s (from the knots field, else the km/h field).
    pub speed_mps: Option<f64>,
    /// Mode indicator (NMEA 2.3+).
    #[serde(serialize_with = "opt_char", deserialize_with = "opt_char_de", default)]
    pub mode: Option<u8>,
}

/// GSA: DOP and active satellites.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gsa {
    /// Talker id.
    #[serde(serialize_with = "talker_str", deserialize_with = "talker_de")]
    pub talker: [u8; 2],
    /// Operation mode: `M` manual, `A` automatic.
    #[serde(serialize_with = "opt_char", deserialize_with = "opt_char_de", default)]
    pub op_mode: Option<u8>,
    /// Navigation mode: 1 no fix, 2 2D, 3 3D.
    pub nav_mode: u8,
    /// Satellite ids used (12 slots, `None` when empty).
    pub sv_ids: [Option<u16>; 12],
    /// Position dilution of precision.
    pub pdop: Option<f64>,
    /// Horizontal dilution of precision.
    pub hdop: Option<f64>,
    /// Vertical dilution of precision.
    pub vdop: Option<f64>,
    /// GNSS system id (NMEA 4.1+).
    pub system_id: Option<u8>,
}

/// A decoded NMEA sentence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type")]
pub enum NmeaSentence {
    /// GGA.
    Gga(Gga),
    /// RMC.
    Rmc(Rmc),
    /// VTG.
    Vtg(Vtg),
    /// GSA.
    Gsa(Gsa),
}

impl NmeaSentence {
    /// The sentence formatter, e.g. `"GGA"`.
    pub fn name(&self) -> &'static str {
        match self {
            NmeaSentence::Gga(_) => "GGA",
            NmeaSentence::Rmc(_) => "RMC",
            NmeaSentence::Vtg(_) => "VTG",
            NmeaSentence::Gsa(_) => "GSA",
        }
    }
}

fn hex_val(b: u8) -> Option<u8> {
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'A'..=b'F' => Some(b - b'A' + 10),
        b'a'..=b'f' => Some(b - b'a' + 10),
        _ => None,
    }
}

/// Malformed-field error inside the decoder.
struct Bad;

impl From<Bad> for DecodeError {
    fn from(_: Bad) -> Self {
        DecodeError::Malformed
    }
}

/// Parses a plain decimal number (digits, one optional sign and point): no `inf`, `nan`, exponent.
fn num(s: &str) -> Result<Option<f64>, Bad> {
    if s.is_empty() {
        return Ok(None);
    }
    let body = s.strip_prefix(['-', '+']).unwrap_or(s);
    let mut dots = 0;
    let mut digits = 0;
    for b in body.bytes() {
        match b {
            b'0'..=b'9' => digits += 1,
            b'.' => dots += 1,
            _ => return Err(Bad),
        }
    }
    if digits == 0 || dots > 1 {
        return Err(Bad);
    }
    s.parse::<f64>().map(Some).map_err(|_| Bad)
}

fn uint<T: core::str::FromStr>(s: &str) -> Result<Option<T>, Bad> {
    if s.is_empty() {
        return Ok(None);
    }
    if !s.bytes().all(|b| b.is_ascii_digit()) {
        return Err(Bad);
    }
    s.parse::<T>().map(Some).map_err(|_| Bad)
}

fn single(s: &str) -> Result<Option<u8>, Bad> {
    match s.as_bytes() {
        [] => Ok(None),
        [c] => Ok(Some(*c)),
        _ => Err(Bad),
    }
}

/// `hhmmss[.sss]` to ms since midnight.
fn time(s: &str) -> Result<Option<u32>, Bad> {
    if s.is_empty() {
        return Ok(None);
    }
    let b = s.as_bytes();
    if b.len() < 6 || !b[..6].iter().all(u8::is_ascii_digit) {
        return Err(Bad);
    }
    let d = |i: usize| (b[i] - b'0') as u32;
    let (h, m, sec) = (d(0) * 10 + d(1), d(2) * 10 + d(3), d(4) * 10 + d(5));
    if h > 23 || m > 59 || sec > 60 {
        return Err(Bad);
    }
    let mut ms = 0u32;
    if b.len() > 6 {
        if b[6] != b'.' || b.len() == 7 || !b[7..].iter().all(u8::is_ascii_digit) {
            return Err(Bad);
        }
        // Milliseconds, rounded half up from the fraction's digits.
        let frac = &b[7..];
        let mut scaled = 0u64;
        let mut k = 0;
        for &c in frac.iter().take(4) {
            scaled = scaled * 10 + (c - b'0') as u64;
            k += 1;
        }
        while k < 4 {
            scaled *= 10;
            k += 1;
        }
        ms = ((scaled + 5) / 10) as u32;
    }
    Ok(Some(((h * 60 + m) * 60 + sec) * 1000 + ms))
}

/// `ddmmyy` to a date.
fn date(s: &str) -> Result<Option<NmeaDate>, Bad> {
    if s.is_empty() {
        return Ok(None);
    }
    let b = s.as_bytes();
    if b.len() != 6 || !b.iter().all(u8::is_ascii_digit) {
        return Err(Bad);
    }
    let d = |i: usize| (b[i] - b'0') * 10 + (b[i + 1] - b'0');
    let (day, month, yy) = (d(0), d(2), d(4));
    if !(1..=31).contains(&day) || !(1..=12).contains(&month) {
        return Err(Bad);
    }
    let year = if yy < 80 { 2000 } else { 1900 } + yy as u16;
    Ok(Some(NmeaDate { year, month, day }))
}

/// `(d)ddmm.mmmm` plus hemisphere to signed degrees.
fn angle(v: &str, hemi: &str, pos: u8, neg: u8, max_deg: f64) -> Result<Option<f64>, Bad> {
    if v.is_empty() && hemi.is_empty() {
        return Ok(None);
    }
    let b = v.as_bytes();
    let dot = b.iter().position(|&c| c == b'.').unwrap_or(b.len());
    if dot < 3 || !b[..dot].iter().all(u8::is_ascii_digit) {
        return Err(Bad);
    }
    let deg: f64 = v[..dot - 2].parse().map_err(|_| Bad)?;
    let min = num(&v[dot - 2..])?.ok_or(Bad)?;
    if min >= 60.0 {
        return Err(Bad);
    }
    let mag = deg + min / 60.0;
    if mag > max_deg {
        return Err(Bad);
    }
    match hemi.as_bytes() {
        [c] if *c == pos => Ok(Some(mag)),
        [c] if *c == neg => Ok(Some(-mag)),
        _ => Err(Bad),
    }
}

/// The comma-separated fields of a sentence body, padded with empty fields past the end.
struct Fields<'a> {
    it: core::str::Split<'a, char>,
    count: usize,
}

impl<'a> Fields<'a> {
    fn next(&mut self) -> &'a str {
        match self.it.next() {
            Some(f) => {
                self.count += 1;
                f
            }
            None => "",
        }
    }
}

/// Decodes the text between `$` and `*`.
fn decode_body(body: &str) -> Result<NmeaSentence, DecodeError> {
    let mut f = Fields {
        it: body.split(','),
        count: 0,
    };
    let addr = f.next().as_bytes();
    if addr.len() != 5 || !addr.iter().all(|c| c.is_ascii_uppercase()) || addr[0] == b'P' {
        return Err(DecodeError::Unknown);
    }
    let talker = [addr[0], addr[1]];
    let kind = &addr[2..5];
    // Minimum number of fields (address included) for each sentence.
    let need = match kind {
        b"GGA" => 15,
        b"RMC" => 12,
        b"VTG" => 9,
        b"GSA" => 18,
        _ => return Err(DecodeError::Unknown),
    };
    let msg = match kind {
        b"GGA" => {
            let t = time(f.next())?;
            let (la, ns) = (f.next(), f.next());
            let (lo, ew) = (f.next(), f.next());
            let quality = uint::<u8>(f.next())?.ok_or(Bad)?;
            let num_sv = uint(f.next())?;
            let hdop = num(f.next())?;
            let alt = num(f.next())?;
            let alt_unit = f.next();
            let sep = num(f.next())?;
            let sep_unit = f.next();
            if !matches!(alt_unit, "" | "M") || !matches!(sep_unit, "" | "M") {
                return Err(Bad.into());
            }
            let diff_age_s = num(f.next())?;
            let diff_station = uint(f.next())?;
            NmeaSentence::Gga(Gga {
                talker,
                utc_time_ms: t,
                lat_deg: angle(la, ns, b'N', b'S', 90.0)?,
                lon_deg: angle(lo, ew, b'E', b'W', 180.0)?,
                quality,
                num_sv,
                hdop,
                alt_msl_m: alt,
                geoid_sep_m: sep,
                diff_age_s,
                diff_station,
            })
        }
        b"RMC" => {
            let t = time(f.next())?;
            let valid = match f.next() {
                "A" => true,
                "V" => false,
                _ => return Err(Bad.into()),
            };
            let (la, ns) = (f.next(), f.next());
            let (lo, ew) = (f.next(), f.next());
            let speed = num(f.next())?;
            let course = num(f.next())?;
            let d = date(f.next())?;
            let mv = num(f.next())?;
            let mv_dir = f.next();
            let mag_var_deg = match (mv, mv_dir) {
                // Receivers send the letter with an empty value (`,,E,`): no variation.
                (None, "" | "E" | "W") => None,
                (Some(v), "E") => Some(v),
                (Some(v), "W") => Some(-v),
                (Some(v), "") => Some(v),
                _ => return Err(Bad.into()),
            };
            let mode = single(f.next())?;
            NmeaSentence::Rmc(Rmc {
                talker,
                utc_time_ms: t,
                valid,
                lat_deg: angle(la, ns, b'N', b'S', 90.0)?,
                lon_deg: angle(lo, ew, b'E', b'W', 180.0)?,
                speed_mps: speed.map(|k| k * KNOT_MPS),
                course_deg: course,
                date: d,
                mag_var_deg,
                mode,
            })
        }
        b"VTG" => {
            let course_true_deg = num(f.next())?;
            let _t = f.next();
            let course_mag_deg = num(f.next())?;
            let _m = f.next();
            let knots = num(f.next())?;
            let _n = f.next();
            let kmh = num(f.next())?;
            let _k = f.next();
            let mode = single(f.next())?;
            NmeaSentence::Vtg(Vtg {
                talker,
                course_true_deg,
                course_mag_deg,
                speed_mps: knots.map(|k| k * KNOT_MPS).or(kmh.map(|v| v / 3.6)),
                mode,
            })
        }
        _ => {
            let op_mode = single(f.next())?;
            let nav_mode = uint::<u8>(f.next())?.ok_or(Bad)?;
            let mut sv_ids = [None; 12];
            for s in sv_ids.iter_mut() {
                *s = uint(f.next())?;
            }
            let pdop = num(f.next())?;
            let hdop = num(f.next())?;
            let vdop = num(f.next())?;
            let system_id = uint(f.next())?;
            NmeaSentence::Gsa(Gsa {
                talker,
                op_mode,
                nav_mode,
                sv_ids,
                pdop,
                hdop,
                vdop,
                system_id,
            })
        }
    };
    if f.count < need {
        return Err(DecodeError::Malformed);
    }
    Ok(msg)
}

/// The NMEA protocol for the [`Framer`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Nmea;

impl Nmea {
    pub(crate) fn classify_frame(w: &[u8]) -> Verdict {
        let mut x = 0u8;
        for (i, &b) in w.iter().enumerate().skip(1) {
            if b == b'*' {
                // The limit is on the line as it is: "*HH\n" ends a line one byte shorter than
                // "*HH\r\n", so an LF-only line may end one byte later.
                if i + 4 > MAX_FRAME {
                    return Verdict::Reject(Reject::BadLength);
                }
                let total = i + 5;
                // "*HH\n" is the shortest ending; "*HH\r\n" the standard one.
                if w.len() < i + 4 {
                    return Verdict::NeedMore(i + 4);
                }
                let (Some(h), Some(l)) = (hex_val(w[i + 1]), hex_val(w[i + 2])) else {
                    return Verdict::Reject(Reject::NotAFrame);
                };
                let total = match w[i + 3] {
                    b'\n' => i + 4,
                    b'\r' if total > MAX_FRAME => return Verdict::Reject(Reject::BadLength),
                    b'\r' if w.len() < total => return Verdict::NeedMore(total),
                    b'\r' if w[i + 4] == b'\n' => total,
                    _ => return Verdict::Reject(Reject::NotAFrame),
                };
                if (h << 4 | l) != x {
                    return Verdict::Reject(Reject::Checksum);
                }
                return Verdict::Frame(total);
            }
            if b == b'$' || !(0x20..=0x7e).contains(&b) {
                return Verdict::Reject(Reject::NotAFrame);
            }
            // A body byte here leaves no room for "*HH\n" (the shorter ending) within the 82.
            if i + 5 > MAX_FRAME {
                return Verdict::Reject(Reject::BadLength);
            }
            x ^= b;
        }
        Verdict::NeedMore(w.len() + 1)
    }

    pub(crate) fn decode_frame(frame: &[u8]) -> Result<NmeaSentence, DecodeError> {
        // The frame ends "*HH\r\n" or "*HH\n" (see `classify_frame`).
        let end = if frame.ends_with(b"\r\n") { 5 } else { 4 };
        let body = &frame[1..frame.len() - end];
        let body = core::str::from_utf8(body).map_err(|_| DecodeError::Malformed)?;
        decode_body(body)
    }
}

impl Protocol for Nmea {
    type Message = NmeaSentence;
    const MAX_FRAME: usize = MAX_FRAME;

    fn is_sync(b: u8) -> bool {
        b == b'$'
    }

    fn classify(window: &[u8]) -> Verdict {
        Self::classify_frame(window)
    }

    fn decode(&self, frame: &[u8]) -> Result<NmeaSentence, DecodeError> {
        Self::decode_frame(frame)
    }
}

/// A streaming NMEA parser: feed bytes, take out [`NmeaSentence`]s.
///
/// ```
/// use braver_io::nmea::{NmeaParser, NmeaSentence};
/// let line = b"$GPGGA,092725.00,4717.11399,N,00833.91590,E,1,08,1.01,499.6,M,48.0,M,,*5B\r\n";
/// let mut parser = NmeaParser::default();
/// let mut input = &line[..];
/// let Some(NmeaSentence::Gga(gga)) = parser.next(&mut input) else { panic!("no GGA") };
/// assert_eq!(gga.num_sv, Some(8));
/// assert!((gga.lat_deg.unwrap() - (47.0 + 17.11399 / 60.0)).abs() < 1e-12);
/// ```
pub type NmeaParser = Framer<Nmea, MAX_FRAME>;
