//! The outside air the flight core assumes: its temperature and, with the airframe's density,
//! the static pressure that the Pitot's true airspeed and the barometer's altitude are computed
//! with (the ideal-gas law, p = ρ R T).

/// Outside air temperature assumed by the Pitot conversion and the barometer's altitude, K (a
/// warm day at Monterrey). The Braver has no outside-air thermometer (the barometer's die runs
/// warmer than the air): with the airframe's density this fixes the static pressure the true
/// airspeed is computed with.
pub const AIR_TEMPERATURE_K: f64 = 298.15;
/// The specific gas constant of dry air, J/(kg K).
pub const R_AIR: f64 = 287.052_87;

/// Static pressure at a density, Pa (ideal gas at [`AIR_TEMPERATURE_K`]).
pub fn static_pressure_pa(density_kgpm3: f64) -> f64 {
    density_kgpm3 * R_AIR * AIR_TEMPERATURE_K
}
