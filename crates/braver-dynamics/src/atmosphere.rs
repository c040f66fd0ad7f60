//! Air density: the paper's fixed ρ = 1.1549 kg/m³, or the ISA troposphere.
//!
//! ISA (ICAO Doc 7488): T = T₀ − L h, p = p₀ (T/T₀)^(g/(R L)), ρ = p / (R T), valid to 11 km.

use crate::airframe::AtmosphereConfig;

/// Standard gravity, m/s².
pub const G0_MPS2: f64 = 9.80665;
const T0_K: f64 = 288.15;
const P0_PA: f64 = 101_325.0;
const LAPSE_KPM: f64 = 0.0065;
const R_AIR: f64 = 287.052_87;

/// An air density model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Atmosphere {
    /// The same density everywhere, kg/m³.
    Fixed(f64),
    /// ISA troposphere; the NED origin sits at this altitude above mean sea level, m.
    Isa {
        /// Altitude of the NED origin, m.
        origin_altitude_m: f64,
    },
}

impl Atmosphere {
    /// The model an airframe file asks for.
    pub fn from_config(config: &AtmosphereConfig) -> Self {
        match *config {
            AtmosphereConfig::Fixed { density_kgpm3 } => Atmosphere::Fixed(density_kgpm3),
            AtmosphereConfig::Isa {
                sea_level_altitude_m,
            } => Atmosphere::Isa {
                origin_altitude_m: sea_level_altitude_m,
            },
        }
    }

    /// Density at a NED down coordinate `down_m` (altitude = origin − down), kg/m³.
    ///
    /// ISA altitudes are clamped to the troposphere [−500 m, 11 km].
    pub fn density_kgpm3(&self, down_m: f64) -> f64 {
        match *self {
            Atmosphere::Fixed(rho) => rho,
            Atmosphere::Isa { origin_altitude_m } => {
                let h = (origin_altitude_m - down_m).clamp(-500.0, 11_000.0);
                let t = T0_K - LAPSE_KPM * h;
                let p = P0_PA * (t / T0_K).powf(G0_MPS2 / (R_AIR * LAPSE_KPM));
                p / (R_AIR * t)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isa_matches_the_standard_table() {
        let isa = Atmosphere::Isa {
            origin_altitude_m: 0.0,
        };
        // ICAO standard atmosphere table values.
        assert!((isa.density_kgpm3(0.0) - 1.225).abs() < 1e-3);
        assert!((isa.density_kgpm3(-1000.0) - 1.1117).abs() < 1e-3);
        assert!((isa.density_kgpm3(-5000.0) - 0.7361).abs() < 1e-3);
        // The paper's density corresponds to an altitude of about 600 m (Monterrey).
        let monterrey = Atmosphere::Isa {
            origin_altitude_m: 600.0,
        };
        assert!((monterrey.density_kgpm3(0.0) - 1.1549).abs() < 0.01);
    }

    #[test]
    fn fixed_is_fixed() {
        assert_eq!(Atmosphere::Fixed(1.1549).density_kgpm3(-300.0), 1.1549);
    }
}
