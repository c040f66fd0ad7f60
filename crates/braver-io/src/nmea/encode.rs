//! The NMEA encoder: a sentence checked field by field (each value one the parser reads back,
//! or an error naming the field), written into a fixed buffer with its checksum, no allocation.

use core::fmt::Write as _;

use super::{KNOT_MPS, MAX_FRAME, NmeaSentence};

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
