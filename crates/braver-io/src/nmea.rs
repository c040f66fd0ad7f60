//! NMEA 0183 sentences: framing, decoding of GGA, RMC, VTG and GSA (any talker id), encoding.
//!
//! Sentence: `$` address `,` fields `*HH\r\n`, with HH the XOR of the bytes between `$` and
//! `*` as two hex digits; at most 82 characters. A line ending in LF alone (`*HH\n`, as some
//! loggers and converters write) is accepted too. Sentences without a checksum, with a byte
//! outside printable ASCII, or with a second `$` before the `*` are rejected at their `$`.
//!
//! Units: latitude, longitude and courses in degrees (`_deg`, as `foxglove.LocationFix`
//! expects), speeds converted from knots or km/h to m/s, altitudes in m, the UTC time of day as
//! integer milliseconds since midnight. Empty fields decode to `None`.

use core::fmt::Write as _;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::framer::{DecodeError, Framer, Protocol, Reject, Verdict};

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

/// Errors of the NMEA encoder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    /// The sentence would be longer than `out` or than the 82 characters NMEA allows.
    #[error("NMEA sentence does not fit in {0} bytes")]
    TooLong(usize),
    /// A value cannot be written (e.g. a latitude beyond ±90°, a non-finite number).
    #[error("NMEA field {0} is out of range")]
    OutOfRange(&'static str),
}

/// A `core::fmt::Write` over a fixed buffer.
struct Buf<'a> {
    out: &'a mut [u8],
    n: usize,
}

impl core::fmt::Write for Buf<'_> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.n + s.len();
        if end > self.out.len() {
            return Err(core::fmt::Error);
        }
        self.out[self.n..end].copy_from_slice(s.as_bytes());
        self.n = end;
        Ok(())
    }
}

/// Largest magnitude of a speed, altitude, DOP or age the encoder writes: far past any GNSS
/// receiver's, and short enough to be written in full within the 82 characters.
const MAX_MAGNITUDE: f64 = 1e5;

/// Last millisecond of a day that ends in a leap second, 23:59:60.999.
const LAST_MS_OF_DAY: u32 = 86_400_999;

fn w_time(w: &mut Buf<'_>, t: Option<u32>) -> core::fmt::Result {
    if let Some(ms) = t {
        let cs = (ms % 1000) / 10;
        let s = ms / 1000;
        // A leap second is 23:59:60, not 24:00:00.
        let (h, m, sec) = if s >= 86_400 {
            (23, 59, s - 86_340)
        } else {
            (s / 3600, (s / 60) % 60, s % 60)
        };
        write!(w, "{h:02}{m:02}{sec:02}.{cs:02}")?;
    }
    Ok(())
}

/// Whether `c` can be a one-character field: printable, and none of NMEA's delimiters and
/// reserved characters (`$ * , ! \ ^ ~`).
fn field_char(c: Option<u8>) -> bool {
    c.is_none_or(|c| c.is_ascii_graphic() && !b"$*,!\\^~".contains(&c))
}

fn w_num(w: &mut Buf<'_>, v: Option<f64>, decimals: usize) -> core::fmt::Result {
    if let Some(v) = v {
        write!(w, "{v:.decimals$}")?;
    }
    Ok(())
}

fn w_angle(
    w: &mut Buf<'_>,
    v: Option<f64>,
    deg_digits: usize,
    pos: char,
    neg: char,
) -> core::fmt::Result {
    match v {
        Some(v) => {
            // Round to 1e-5 minute first so that 59.999996' carries into the degrees.
            let total = (v.abs() * 60.0 * 1e5).round() as u64;
            let (deg, min) = (total / (60 * 100_000), total % (60 * 100_000));
            write!(
                w,
                "{deg:0deg_digits$}{:02}.{:05},{}",
                min / 100_000,
                min % 100_000,
                if v < 0.0 { neg } else { pos }
            )
        }
        None => w.write_str(","),
    }
}

fn w_opt<T: core::fmt::Display>(w: &mut Buf<'_>, v: Option<T>) -> core::fmt::Result {
    if let Some(v) = v {
        write!(w, "{v}")?;
    }
    Ok(())
}

fn w_char(w: &mut Buf<'_>, c: Option<u8>) -> core::fmt::Result {
    if let Some(c) = c {
        w.write_char(c as char)?;
    }
    Ok(())
}

impl NmeaSentence {
    /// Every field the parser would not read back is an error naming the field.
    fn check(&self) -> Result<(), EncodeError> {
        let at_least_0 = |v: Option<f64>| v.is_none_or(|v| v.is_finite() && v >= 0.0);
        let degrees = |v: Option<f64>, lo: f64, hi: f64| {
            v.is_none_or(|v| v.is_finite() && (lo..=hi).contains(&v))
        };
        // Magnitudes the fields are written in full (no exponent): past these the digits would
        // overrun the 82 characters, or (a speed in knots) overflow to "inf".
        let at_most = |v: Option<f64>, hi: f64| v.is_none_or(|v| v.is_finite() && v.abs() <= hi);
        let at_least_0 = |v: Option<f64>| at_least_0(v) && at_most(v, MAX_MAGNITUDE);
        let finite = |v: Option<f64>| at_most(v, MAX_MAGNITUDE);
        // Up to 23:59:60.999, a leap second (the only way a second of 60 is written).
        let time = |t: Option<u32>| t.is_none_or(|t| t <= LAST_MS_OF_DAY);
        let fail = |what| Err(EncodeError::OutOfRange(what));
        match self {
            NmeaSentence::Gga(g) => {
                if !time(g.utc_time_ms) {
                    return fail("utc_time_ms");
                }
                // 0 invalid … 8 simulation (NMEA 0183 4.11): one digit.
                if g.quality > 8 {
                    return fail("quality");
                }
                if !at_least_0(g.hdop) {
                    return fail("hdop");
                }
                if !finite(g.alt_msl_m) {
                    return fail("alt_msl_m");
                }
                if !finite(g.geoid_sep_m) {
                    return fail("geoid_sep_m");
                }
                if !at_least_0(g.diff_age_s) {
                    return fail("diff_age_s");
                }
                if g.diff_station.is_some_and(|s| s > 1023) {
                    return fail("diff_station");
                }
            }
            NmeaSentence::Rmc(r) => {
                if !time(r.utc_time_ms) {
                    return fail("utc_time_ms");
                }
                // A leap second is inserted at the end of 30 June or 31 December only.
                if let (Some(t), Some(d)) = (r.utc_time_ms, r.date)
                    && t >= 86_400_000
                    && !matches!((d.month, d.day), (6, 30) | (12, 31))
                {
                    return fail("utc_time_ms");
                }
                if !at_least_0(r.speed_mps) {
                    return fail("speed_mps");
                }
                if !degrees(r.course_deg, 0.0, 360.0) {
                    return fail("course_deg");
                }
                if !degrees(r.mag_var_deg, -180.0, 180.0) {
                    return fail("mag_var_deg");
                }
                if let Some(d) = r.date
                    && !((1..=12).contains(&d.month)
                        && (1980..=2079).contains(&d.year)
                        && (1..=crate::args::days_in_month(d.year, d.month)).contains(&d.day))
                {
                    return fail("date");
                }
                if !field_char(r.mode) {
                    return fail("mode");
                }
            }
            NmeaSentence::Vtg(v) => {
                if !degrees(v.course_true_deg, 0.0, 360.0) {
                    return fail("course_true_deg");
                }
                if !degrees(v.course_mag_deg, 0.0, 360.0) {
                    return fail("course_mag_deg");
                }
                if !at_least_0(v.speed_mps) {
                    return fail("speed_mps");
                }
                if !field_char(v.mode) {
                    return fail("mode");
                }
            }
            NmeaSentence::Gsa(g) => {
                if !field_char(g.op_mode) {
                    return fail("op_mode");
                }
                for (v, what) in [(g.pdop, "pdop"), (g.hdop, "hdop"), (g.vdop, "vdop")] {
                    if !at_least_0(v) {
                        return fail(what);
                    }
                }
                // 1 no fix, 2 2D, 3 3D.
                if !(1..=3).contains(&g.nav_mode) {
                    return fail("nav_mode");
                }
                // The ids NMEA 4.11 defines (1 GPS … 6 NavIC) and room for more, in the one
                // digit the field has (written in hex, read back in decimal: the same to 9).
                if g.system_id.is_some_and(|id| !(1..=9).contains(&id)) {
                    return fail("system_id");
                }
            }
        }
        let (lat, lon) = match self {
            NmeaSentence::Gga(g) => (g.lat_deg, g.lon_deg),
            NmeaSentence::Rmc(r) => (r.lat_deg, r.lon_deg),
            _ => (None, None),
        };
        if !finite(lat) || lat.is_some_and(|v| v.abs() > 90.0) {
            return Err(EncodeError::OutOfRange("latitude"));
        }
        if !finite(lon) || lon.is_some_and(|v| v.abs() > 180.0) {
            return Err(EncodeError::OutOfRange("longitude"));
        }
        let talker = match self {
            NmeaSentence::Gga(g) => g.talker,
            NmeaSentence::Rmc(r) => r.talker,
            NmeaSentence::Vtg(v) => v.talker,
            NmeaSentence::Gsa(g) => g.talker,
        };
        if !talker.iter().all(u8::is_ascii_uppercase) || talker[0] == b'P' {
            return Err(EncodeError::OutOfRange("talker"));
        }
        Ok(())
    }

    fn write_body(&self, w: &mut Buf<'_>) -> core::fmt::Result {
        match self {
            NmeaSentence::Gga(g) => {
                write!(w, "{}{}GGA,", g.talker[0] as char, g.talker[1] as char)?;
                w_time(w, g.utc_time_ms)?;
                w.write_char(',')?;
                w_angle(w, g.lat_deg, 2, 'N', 'S')?;
                w.write_char(',')?;
                w_angle(w, g.lon_deg, 3, 'E', 'W')?;
                write!(w, ",{},", g.quality)?;
                if let Some(n) = g.num_sv {
                    write!(w, "{n:02}")?;
                }
                w.write_char(',')?;
                w_num(w, g.hdop, 2)?;
                w.write_char(',')?;
                w_num(w, g.alt_msl_m, 1)?;
                w.write_str(if g.alt_msl_m.is_some() { ",M," } else { ",," })?;
                w_num(w, g.geoid_sep_m, 1)?;
                w.write_str(if g.geoid_sep_m.is_some() { ",M," } else { ",," })?;
                w_num(w, g.diff_age_s, 1)?;
                w.write_char(',')?;
                w_opt(w, g.diff_station)
            }
            NmeaSentence::Rmc(r) => {
                write!(w, "{}{}RMC,", r.talker[0] as char, r.talker[1] as char)?;
                w_time(w, r.utc_time_ms)?;
                w.write_str(if r.valid { ",A," } else { ",V," })?;
                w_angle(w, r.lat_deg, 2, 'N', 'S')?;
                w.write_char(',')?;
                w_angle(w, r.lon_deg, 3, 'E', 'W')?;
                w.write_char(',')?;
                w_num(w, r.speed_mps.map(|v| v / KNOT_MPS), 3)?;
                w.write_char(',')?;
                w_num(w, r.course_deg, 2)?;
                w.write_char(',')?;
                if let Some(d) = r.date {
                    write!(w, "{:02}{:02}{:02}", d.day, d.month, d.year % 100)?;
                }
                w.write_char(',')?;
                w_num(w, r.mag_var_deg.map(f64::abs), 1)?;
                w.write_char(',')?;
                if let Some(v) = r.mag_var_deg {
                    w.write_char(if v < 0.0 { 'W' } else { 'E' })?;
                }
                w.write_char(',')?;
                w_char(w, r.mode)
            }
            NmeaSentence::Vtg(v) => {
                write!(w, "{}{}VTG,", v.talker[0] as char, v.talker[1] as char)?;
                w_num(w, v.course_true_deg, 2)?;
                w.write_str(",T,")?;
                w_num(w, v.course_mag_deg, 2)?;
                w.write_str(",M,")?;
                w_num(w, v.speed_mps.map(|s| s / KNOT_MPS), 3)?;
                w.write_str(",N,")?;
                w_num(w, v.speed_mps.map(|s| s * 3.6), 3)?;
                w.write_str(",K,")?;
                w_char(w, v.mode)
            }
            NmeaSentence::Gsa(g) => {
                write!(w, "{}{}GSA,", g.talker[0] as char, g.talker[1] as char)?;
                w_char(w, g.op_mode)?;
                write!(w, ",{}", g.nav_mode)?;
                for s in &g.sv_ids {
                    w.write_char(',')?;
                    if let Some(s) = s {
                        write!(w, "{s:02}")?;
                    }
                }
                w.write_char(',')?;
                w_num(w, g.pdop, 2)?;
                w.write_char(',')?;
                w_num(w, g.hdop, 2)?;
                w.write_char(',')?;
                w_num(w, g.vdop, 2)?;
                if let Some(id) = g.system_id {
                    write!(w, ",{id:X}")?;
                }
                Ok(())
            }
        }
    }

    /// Writes the sentence, `$` through `\r\n`, into `out` and returns its length.
    ///
    /// Numbers are written at u-blox precision (minutes of arc to 1e-5, time to 0.01 s, speed
    /// in knots to 1e-3, DOP to 0.01, altitude to 0.1 m), so decoding gives back the values to
    /// that precision.
    ///
    /// ```
    /// use braver_io::nmea::{NmeaParser, NmeaSentence, Vtg};
    /// let vtg = NmeaSentence::Vtg(Vtg {
    ///     talker: *b"GN", course_true_deg: Some(77.52), course_mag_deg: None,
    ///     speed_mps: Some(0.5), mode: Some(b'A'),
    /// });
    /// let mut out = [0u8; 82];
    /// let n = vtg.encode(&mut out).unwrap();
    /// assert!(out[..n].starts_with(b"$GNVTG,77.52,T,,M,0.972,N,1.800,K,A*"));
    /// let mut input = &out[..n];
    /// let Some(NmeaSentence::Vtg(back)) = NmeaParser::default().next(&mut input) else { panic!() };
    /// assert!((back.speed_mps.unwrap() - 0.5).abs() < 1e-3);
    /// ```
    pub fn encode(&self, out: &mut [u8]) -> Result<usize, EncodeError> {
        self.check()?;
        let mut tmp = [0u8; MAX_FRAME];
        let mut w = Buf {
            out: &mut tmp,
            n: 0,
        };
        w.write_char('$')
            .map_err(|_| EncodeError::TooLong(MAX_FRAME))?;
        self.write_body(&mut w)
            .map_err(|_| EncodeError::TooLong(MAX_FRAME))?;
        let x = w.out[1..w.n].iter().fold(0u8, |a, &b| a ^ b);
        write!(w, "*{x:02X}\r\n").map_err(|_| EncodeError::TooLong(MAX_FRAME))?;
        let n = w.n;
        if out.len() < n {
            return Err(EncodeError::TooLong(out.len()));
        }
        out[..n].copy_from_slice(&tmp[..n]);
        Ok(n)
    }

    /// Encodes into a new vector (convenience for tests and tools).
    pub fn to_bytes(&self) -> Result<Vec<u8>, EncodeError> {
        let mut out = [0u8; MAX_FRAME];
        let n = self.encode(&mut out)?;
        Ok(out[..n].to_vec())
    }
}
