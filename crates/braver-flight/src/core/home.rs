//! The home point: the geodetic origin of the local NED frame the controller flies in
//! (flat earth about home, WGS-84 radii of curvature at its latitude).
//!
//! The GPS reports latitude, longitude and height; the flight controller works in metres north,
//! east and down of home (the paper's inertial frame, Section III). Over the kilometres a mini
//! airplane flies, the flat-earth offset is exact to millimetres.

/// WGS-84 semi-major axis, m.
const WGS84_A_M: f64 = 6_378_137.0;
/// WGS-84 first eccentricity squared.
const WGS84_E2: f64 = 6.694_379_990_14e-3;

/// The geodetic point the NED origin sits on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Home {
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Height above mean sea level, m.
    pub h_msl_m: f64,
}

impl Default for Home {
    /// Monterrey, where the paper's airplane was built (CIIIA, UANL), about 540 m above sea level.
    fn default() -> Self {
        Self {
            lat_deg: 25.7250,
            lon_deg: -100.3130,
            h_msl_m: 540.0,
        }
    }
}

impl Home {
    /// Meridian and prime-vertical radii of curvature at the home latitude, m.
    fn radii_m(&self) -> (f64, f64) {
        let s = libm::sin(self.lat_deg.to_radians());
        let w = (1.0 - WGS84_E2 * s * s).sqrt();
        (WGS84_A_M * (1.0 - WGS84_E2) / (w * w * w), WGS84_A_M / w)
    }

    /// Latitude and longitude (degrees) of a NED offset (flat earth, exact enough over km).
    pub fn lat_lon_deg(&self, north_m: f64, east_m: f64) -> (f64, f64) {
        let (rm, rn) = self.radii_m();
        let lat = self.lat_deg + (north_m / rm).to_degrees();
        let lon =
            self.lon_deg + (east_m / (rn * libm::cos(self.lat_deg.to_radians()))).to_degrees();
        (lat, lon)
    }

    /// North and east offsets (m) of a latitude and longitude (the inverse of
    /// [`Home::lat_lon_deg`]).
    pub fn north_east_m(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let (rm, rn) = self.radii_m();
        let north = (lat_deg - self.lat_deg).to_radians() * rm;
        let east =
            (lon_deg - self.lon_deg).to_radians() * rn * libm::cos(self.lat_deg.to_radians());
        (north, east)
    }

    /// Whether this is a usable home: finite, latitude within ±89° (the flat-earth offset
    /// degenerates at the poles), height within −500..9000 m.
    pub fn is_valid(&self) -> bool {
        self.first_violation().is_none()
    }

    /// The first coordinate out of range, as (its name, why), each reported against itself.
    pub fn first_violation(&self) -> Option<(&'static str, String)> {
        let show = braver_dynamics::toml_location::show_number;
        for (name, v, lo, hi, unit) in [
            ("lat_deg", self.lat_deg, -89.0, 89.0, "deg"),
            ("lon_deg", self.lon_deg, -180.0, 180.0, "deg"),
            ("h_msl_m", self.h_msl_m, -500.0, 9000.0, "m"),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((
                    name,
                    format!("must be within {lo}..={hi} {unit}, got {}", show(v)),
                ));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_round_trip() {
        let home = Home::default();
        let (lat, lon) = home.lat_lon_deg(1234.5, -678.9);
        let (n, e) = home.north_east_m(lat, lon);
        assert!((n - 1234.5).abs() < 1e-6 && (e + 678.9).abs() < 1e-6);
        // One degree of latitude is about 110.8 km at 25.7° N.
        let (lat1, _) = home.lat_lon_deg(110_800.0, 0.0);
        assert!((lat1 - home.lat_deg - 1.0).abs() < 0.005);
    }
}
