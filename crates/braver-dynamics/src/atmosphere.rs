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
                let p = P0_PA * libm::pow(t / T0_K, G0_MPS2 / (R_AIR * LAPSE_KPM));
                p / (R_AIR * t)
            }
        }
    }

    /// Density at `down_m` and its derivative with respect to `down_m`, kg/m³ and kg/m³ per m:
    /// ρ(down) ≈ ρ + ρ′ (down − down_m) near it, with an error of ½ ρ″ d² ≈ 4e-9 ρ per m² of
    /// the square of the distance d (ISA's curvature): 4e-13 of the density over the
    /// centimetre an airplane climbs in one millisecond's step, which lets the step evaluate
    /// the power law once instead of in each of its stages. Zero slope where ISA is clamped.
    pub fn density_and_slope(&self, down_m: f64) -> (f64, f64) {
        match *self {
            Atmosphere::Fixed(rho) => (rho, 0.0),
            Atmosphere::Isa { origin_altitude_m } => {
                let h = origin_altitude_m - down_m;
                let rho = self.density_kgpm3(down_m);
                if !(-500.0..11_000.0).contains(&h) {
                    return (rho, 0.0);
                }
                // ρ ∝ T^(n − 1) with n = g/(R L) and T = T₀ − L h, h = origin − down:
                // dρ/d(down) = ρ (n − 1) L / T.
                let t = T0_K - LAPSE_KPM * h;
                let n = G0_MPS2 / (R_AIR * LAPSE_KPM);
                (rho, rho * (n - 1.0) * LAPSE_KPM / t)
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
    fn the_slope_is_the_density_gradient_and_its_line_is_exact_to_second_order() {
        let isa = Atmosphere::Isa {
            origin_altitude_m: 540.0,
        };
        for down in [-2000.0, -50.0, 0.0, 300.0] {
            let (rho, slope) = isa.density_and_slope(down);
            assert_eq!(rho, isa.density_kgpm3(down));
            let h = 1e-2;
            let fd = (isa.density_kgpm3(down + h) - isa.density_kgpm3(down - h)) / (2.0 * h);
            assert!((slope - fd).abs() < 1e-9 * rho, "{slope} {fd}");
            // The line's error is the curvature's ½ ρ″ dz², ρ″/ρ = (n − 1)(n − 2)(L/T)², 7.1e-9
            // to 7.9e-9 per m² at these altitudes: 4e-7 of the density over 10 m, 4e-13 over
            // the centimetre an airplane climbs in a millisecond's step.
            let t = T0_K - LAPSE_KPM * (540.0 - down);
            let n = G0_MPS2 / (R_AIR * LAPSE_KPM);
            let curvature = (n - 1.0) * (n - 2.0) * (LAPSE_KPM / t).powi(2);
            assert!((7.0e-9..8.0e-9).contains(&curvature), "{curvature}");
            for dz in [1e-2, 10.0] {
                let error = isa.density_kgpm3(down + dz) - (rho + slope * dz);
                let predicted = 0.5 * curvature * rho * dz * dz;
                assert!(
                    (error - predicted).abs() < 0.01 * predicted + 1e-15,
                    "{dz}: {error} {predicted}"
                );
            }
        }
        // Denser air below: down grows downwards.
        assert!(isa.density_and_slope(0.0).1 > 0.0);
        assert_eq!(Atmosphere::Fixed(1.2).density_and_slope(5.0), (1.2, 0.0));
        let top = Atmosphere::Isa {
            origin_altitude_m: 0.0,
        };
        assert_eq!(top.density_and_slope(-12_000.0).1, 0.0);
    }

    #[test]
    fn fixed_is_fixed() {
        assert_eq!(Atmosphere::Fixed(1.1549).density_kgpm3(-300.0), 1.1549);
    }
}
