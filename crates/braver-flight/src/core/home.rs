//! The home point: the geodetic origin of the local NED frame the controller flies in
//! (flat earth about home, WGS-84 radii of curvature at its latitude).
//!
//! The GPS reports latitude, longitude and height; the flight controller works in metres north,
//! east and down of home (the paper's inertial frame, Section III). Over the kilometres a mini
//! airplane flies, the flat-earth offset is exact to millimetres.
//!
//! The point the flight starts about is the **navigation origin** and stays fixed: the
//! estimator's position and every altitude the controller holds are about it. The **home**
//! (the return point, the geofence's centre, the reference of the missions' altitudes) starts
//! there and a ground station may move it in flight ([`HomeOffset`]), as ArduPilot keeps its
//! home apart from the EKF origin and refuses a home more than 50 km from it.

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

/// The farthest a home may be from the navigation origin, m (ArduPilot's limit between home
/// and the EKF origin): beyond it the flat-earth offset loses its millimetres and the point is
/// no field a mini airplane returns to.
pub const MAX_HOME_DISTANCE_M: f64 = 50_000.0;

/// Why a home was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HomeRefusal {
    /// Not finite, or out of the ranges of [`Home::is_valid`].
    #[error(
        "home ({lat_deg}, {lon_deg}, {h_msl_m} m) is no position (latitude within ±89°, longitude ±180°, height -500..=9000 m)"
    )]
    Invalid {
        /// Latitude, degrees.
        lat_deg: f64,
        /// Longitude, degrees.
        lon_deg: f64,
        /// Height above mean sea level, m.
        h_msl_m: f64,
    },
    /// Farther than [`MAX_HOME_DISTANCE_M`] from the navigation origin.
    #[error("home {distance_m:.0} m from the flight's origin (at most 50000 m)")]
    TooFar {
        /// Its horizontal distance from the origin, m.
        distance_m: f64,
    },
}

/// Where home is in the navigation frame: metres north and east of the origin, and how far
/// above it (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HomeOffset {
    /// North and east of the origin, m.
    pub ne_m: [f64; 2],
    /// Height above the origin, m.
    pub up_m: f64,
}

impl HomeOffset {
    /// The offset of `home` from `origin`, if it may be a home: a valid position within
    /// [`MAX_HOME_DISTANCE_M`] of the origin.
    pub fn of(home: &Home, origin: &Home) -> Result<Self, HomeRefusal> {
        if !home.is_valid() {
            return Err(HomeRefusal::Invalid {
                lat_deg: home.lat_deg,
                lon_deg: home.lon_deg,
                h_msl_m: home.h_msl_m,
            });
        }
        let (n, e) = origin.north_east_m(home.lat_deg, home.lon_deg);
        let distance_m = libm::hypot(n, e);
        if !distance_m.is_finite() || distance_m > MAX_HOME_DISTANCE_M {
            return Err(HomeRefusal::TooFar { distance_m });
        }
        Ok(Self {
            ne_m: [n, e],
            up_m: home.h_msl_m - origin.h_msl_m,
        })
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

    #[test]
    fn a_home_is_refused_when_absurd_or_far_from_the_origin() {
        let origin = Home::default();
        let (lat, lon) = origin.lat_lon_deg(300.0, -400.0);
        let near = Home {
            lat_deg: lat,
            lon_deg: lon,
            h_msl_m: 560.0,
        };
        let o = HomeOffset::of(&near, &origin).unwrap();
        assert!((o.ne_m[0] - 300.0).abs() < 1e-6 && (o.ne_m[1] + 400.0).abs() < 1e-6);
        assert_eq!(o.up_m, 20.0);
        let nan = Home {
            lat_deg: f64::NAN,
            ..near
        };
        assert!(matches!(
            HomeOffset::of(&nan, &origin),
            Err(HomeRefusal::Invalid { .. })
        ));
        let (lat, lon) = origin.lat_lon_deg(50_100.0, 0.0);
        let far = Home {
            lat_deg: lat,
            lon_deg: lon,
            h_msl_m: 540.0,
        };
        let e = HomeOffset::of(&far, &origin).unwrap_err();
        assert_eq!(
            e.to_string(),
            "home 50100 m from the flight's origin (at most 50000 m)"
        );
    }
}
