//! The physical range of every airframe field, the checks across fields, and the finiteness of
//! every coefficient derived from them (`aero.rs`, paper Section III-B).
//!
//! The ranges are those of a small fixed-wing UAV, from a hand-launched model of 10 g to an
//! airplane of 150 kg and 30 m span, in SI units (angles in degrees, as in the file). A value
//! outside is a typo (a unit, an exponent, a sign) rather than an airplane, and is refused at
//! load with the field named: inside the ranges every derived coefficient is finite, so no trim,
//! eigen-solver or integration later meets a NaN or a 1e307 it cannot name. The derived
//! coefficients are checked as well, and a non-finite one is traced back to the input that
//! makes it so.

use crate::aero::AeroDerivatives;
use crate::airframe::{Airframe, AtmosphereConfig, MASS_RANGE_KG};
use crate::toml_location::show_number as show;

/// A field's admissible interval: `[lo, hi]`, or `(lo, hi]` when `lo_open`.
struct Limit {
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    lo_open: bool,
    unit: &'static str,
}

const fn closed(field: &'static str, value: f64, lo: f64, hi: f64, unit: &'static str) -> Limit {
    Limit {
        field,
        value,
        lo,
        hi,
        lo_open: false,
        unit,
    }
}

const fn open(field: &'static str, value: f64, lo: f64, hi: f64, unit: &'static str) -> Limit {
    Limit {
        field,
        value,
        lo,
        hi,
        lo_open: true,
        unit,
    }
}

impl Limit {
    fn violation(&self) -> Option<String> {
        let inside = if self.lo_open {
            self.value > self.lo && self.value <= self.hi
        } else {
            self.value >= self.lo && self.value <= self.hi
        };
        if inside {
            return None;
        }
        let open = if self.lo_open { "(" } else { "[" };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        Some(format!(
            "must be within {open}{}, {}]{unit}, got {}",
            self.lo,
            self.hi,
            show(self.value)
        ))
    }
}

/// Every numeric field with its range.
fn limits(a: &Airframe) -> Vec<Limit> {
    let (m, w, ht, vt) = (&a.mass, &a.wing, &a.horizontal_tail, &a.vertical_tail);
    let (e, r, ail, p, f) = (
        &a.elevator,
        &a.rudder,
        &a.ailerons,
        &a.propulsion,
        &a.fuselage,
    );
    let mut v = vec![
        closed(
            "mass.mass_kg",
            m.mass_kg,
            MASS_RANGE_KG.0,
            MASS_RANGE_KG.1,
            "kg",
        ),
        closed("mass.ixx_kgm2", m.ixx_kgm2, 1e-6, 1e3, "kg m^2"),
        closed("mass.iyy_kgm2", m.iyy_kgm2, 1e-6, 1e3, "kg m^2"),
        closed("mass.izz_kgm2", m.izz_kgm2, 1e-6, 1e3, "kg m^2"),
        closed("mass.ixz_kgm2", m.ixz_kgm2, -1e3, 1e3, "kg m^2"),
        closed("mass.cg_chord_fraction", m.cg_chord_fraction, -0.5, 1.5, ""),
        closed("wing.area_m2", w.area_m2, 1e-3, 100.0, "m^2"),
        closed("wing.span_m", w.span_m, 0.05, 30.0, "m"),
        closed("wing.chord_m", w.chord_m, 0.01, 5.0, "m"),
        closed("wing.incidence_deg", w.incidence_deg, -15.0, 15.0, "deg"),
        closed("wing.dihedral_deg", w.dihedral_deg, -30.0, 30.0, "deg"),
        closed(
            "wing.dihedral_start_span_fraction",
            w.dihedral_start_span_fraction,
            0.0,
            1.0,
            "",
        ),
        closed(
            "wing.calibration_alpha_deg",
            w.calibration_alpha_deg,
            -10.0,
            20.0,
            "deg",
        ),
        closed(
            "wing.calibration_lift_coefficient",
            w.calibration_lift_coefficient,
            -1.0,
            2.5,
            "",
        ),
        closed(
            "wing.section_lift_slope_per_rad",
            w.section_lift_slope_per_rad,
            1.0,
            10.0,
            "1/rad",
        ),
        closed("wing.stall_alpha_deg", w.stall_alpha_deg, 2.0, 45.0, "deg"),
        closed(
            "wing.stall_transition_deg",
            w.stall_transition_deg,
            0.1,
            20.0,
            "deg",
        ),
        closed(
            "wing.pitching_moment_coefficient",
            w.pitching_moment_coefficient,
            -0.5,
            0.5,
            "",
        ),
        closed(
            "wing.aerodynamic_centre_chord_fraction",
            w.aerodynamic_centre_chord_fraction,
            0.0,
            1.0,
            "",
        ),
        closed(
            "drag.zero_lift_coefficient",
            a.drag.zero_lift_coefficient,
            0.0,
            1.0,
            "",
        ),
        open(
            "drag.max_oswald_efficiency",
            a.drag.max_oswald_efficiency,
            0.0,
            1.0,
            "",
        ),
        closed("horizontal_tail.chord_m", ht.chord_m, 0.005, 5.0, "m"),
        closed("horizontal_tail.span_m", ht.span_m, 0.01, 30.0, "m"),
        closed("horizontal_tail.arm_m", ht.arm_m, 0.05, 50.0, "m"),
        closed(
            "horizontal_tail.height_above_wing_m",
            ht.height_above_wing_m,
            -15.0,
            15.0,
            "m",
        ),
        closed(
            "horizontal_tail.incidence_deg",
            ht.incidence_deg,
            -15.0,
            15.0,
            "deg",
        ),
        open("horizontal_tail.efficiency", ht.efficiency, 0.0, 1.0, ""),
        closed("elevator.chord_m", e.chord_m, 0.001, 5.0, "m"),
        closed("elevator.span_m", e.span_m, 0.005, 30.0, "m"),
        closed("elevator.travel_deg", e.travel_deg, 1.0, 60.0, "deg"),
        closed("vertical_tail.chord_m", vt.chord_m, 0.005, 5.0, "m"),
        closed("vertical_tail.span_m", vt.span_m, 0.005, 15.0, "m"),
        closed("vertical_tail.arm_m", vt.arm_m, 0.05, 50.0, "m"),
        closed("vertical_tail.height_m", vt.height_m, -15.0, 15.0, "m"),
        open("vertical_tail.efficiency", vt.efficiency, 0.0, 1.0, ""),
        closed(
            "vertical_tail.end_plate_factor",
            vt.end_plate_factor,
            0.5,
            3.0,
            "",
        ),
        closed("fuselage.length_m", f.length_m, 0.05, 50.0, "m"),
        closed("fuselage.width_m", f.width_m, 0.005, 5.0, "m"),
        closed("fuselage.depth_m", f.depth_m, 0.005, 5.0, "m"),
        closed(
            "fuselage.nose_ahead_of_cg_m",
            f.nose_ahead_of_cg_m,
            0.005,
            50.0,
            "m",
        ),
        closed(
            "fuselage.wing_height_above_axis_m",
            f.wing_height_above_axis_m,
            -2.5,
            2.5,
            "m",
        ),
        closed("rudder.chord_m", r.chord_m, 0.001, 5.0, "m"),
        closed("rudder.span_m", r.span_m, 0.005, 15.0, "m"),
        closed("rudder.travel_deg", r.travel_deg, 1.0, 60.0, "deg"),
        closed("ailerons.chord_m", ail.chord_m, 0.001, 5.0, "m"),
        closed(
            "ailerons.inner_span_fraction",
            ail.inner_span_fraction,
            0.0,
            1.0,
            "",
        ),
        closed(
            "ailerons.outer_span_fraction",
            ail.outer_span_fraction,
            0.0,
            1.0,
            "",
        ),
        closed("ailerons.travel_deg", ail.travel_deg, 1.0, 60.0, "deg"),
        open(
            "control_surfaces.viscous_correction",
            a.control_surfaces.viscous_correction,
            0.0,
            1.0,
            "",
        ),
        closed(
            "propulsion.propeller_diameter_m",
            p.propeller_diameter_m,
            0.02,
            5.0,
            "m",
        ),
        open(
            "propulsion.static_thrust_coefficient",
            p.static_thrust_coefficient,
            0.0,
            0.5,
            "",
        ),
        closed(
            "propulsion.zero_thrust_advance_ratio",
            p.zero_thrust_advance_ratio,
            0.05,
            5.0,
            "",
        ),
        open(
            "propulsion.static_power_coefficient",
            p.static_power_coefficient,
            0.0,
            0.5,
            "",
        ),
        open(
            "propulsion.zero_thrust_power_coefficient",
            p.zero_thrust_power_coefficient,
            0.0,
            0.5,
            "",
        ),
        closed(
            "propulsion.battery_voltage_v",
            p.battery_voltage_v,
            1.0,
            100.0,
            "V",
        ),
        closed(
            "propulsion.motor_kv_rpm_per_v",
            p.motor_kv_rpm_per_v,
            10.0,
            1e5,
            "rpm/V",
        ),
        closed(
            "propulsion.motor_resistance_ohm",
            p.motor_resistance_ohm,
            1e-4,
            100.0,
            "ohm",
        ),
        closed(
            "propulsion.motor_no_load_current_a",
            p.motor_no_load_current_a,
            0.0,
            100.0,
            "A",
        ),
        closed(
            "propulsion.rotor_inertia_kgm2",
            p.rotor_inertia_kgm2,
            1e-9,
            1.0,
            "kg m^2",
        ),
    ];
    match a.atmosphere {
        AtmosphereConfig::Fixed { density_kgpm3 } => v.push(closed(
            "atmosphere.density_kgpm3",
            density_kgpm3,
            0.05,
            2.0,
            "kg/m^3",
        )),
        // The troposphere the ISA model holds.
        AtmosphereConfig::Isa {
            sea_level_altitude_m,
        } => v.push(closed(
            "atmosphere.sea_level_altitude_m",
            sea_level_altitude_m,
            -500.0,
            11_000.0,
            "m",
        )),
    }
    v
}

/// The first physically invalid field, as (dotted path, message): a value outside its range,
/// then a contradiction between fields, then a derived coefficient that is not finite.
pub(crate) fn first_violation(a: &Airframe) -> Option<(String, String)> {
    if let Some(l) = limits(a).iter().find(|l| l.violation().is_some()) {
        return Some((l.field.to_string(), l.violation().unwrap_or_default()));
    }
    if let Some(v) = cross_field_violation(a) {
        return Some(v);
    }
    first_non_finite_derived(a)
}

/// Contradictions between fields that each lie in their own range.
fn cross_field_violation(a: &Airframe) -> Option<(String, String)> {
    let b = a.wing.span_m;
    let fail = |field: &str, message: String| Some((field.to_string(), message));
    let ar = a.aspect_ratio();
    if !(1.0..=40.0).contains(&ar) {
        return fail(
            "wing.span_m",
            format!(
                "the aspect ratio span^2/area is {ar:.4}, outside [1, 40] (span {b} m, area {} m^2)",
                a.wing.area_m2
            ),
        );
    }
    if a.wing.calibration_alpha_deg >= a.wing.stall_alpha_deg {
        return fail(
            "wing.calibration_alpha_deg",
            format!(
                "must be below wing.stall_alpha_deg ({} deg), got {} deg",
                a.wing.stall_alpha_deg, a.wing.calibration_alpha_deg
            ),
        );
    }
    // The downwash model (DATCOM) and the fin's strip arms hold for surfaces within the span.
    for (field, value, limit, what) in [
        (
            "horizontal_tail.span_m",
            a.horizontal_tail.span_m,
            b,
            "the wing span",
        ),
        (
            "vertical_tail.span_m",
            a.vertical_tail.span_m,
            b,
            "the wing span",
        ),
        (
            "horizontal_tail.height_above_wing_m",
            a.horizontal_tail.height_above_wing_m.abs(),
            0.5 * b,
            "half the wing span",
        ),
        (
            "vertical_tail.height_m",
            a.vertical_tail.height_m.abs(),
            a.vertical_tail.span_m + a.fuselage.depth_m,
            "the fin span plus the fuselage depth",
        ),
        (
            "elevator.span_m",
            a.elevator.span_m,
            1.05 * a.horizontal_tail.span_m,
            "the tail span (5 % allowed for the horn)",
        ),
        (
            "rudder.span_m",
            a.rudder.span_m,
            1.05 * a.vertical_tail.span_m,
            "the fin span (5 % allowed for the horn)",
        ),
        (
            "propulsion.propeller_diameter_m",
            a.propulsion.propeller_diameter_m,
            b,
            "the wing span",
        ),
    ] {
        if value > limit {
            return fail(
                field,
                format!("{} m is more than {what} ({} m)", show(value), show(limit)),
            );
        }
    }
    if a.ailerons.inner_span_fraction >= a.ailerons.outer_span_fraction {
        return fail(
            "ailerons.inner_span_fraction",
            "must be smaller than outer_span_fraction".into(),
        );
    }
    if a.ailerons.chord_m > a.wing.chord_m {
        return fail("ailerons.chord_m", "longer than the wing chord".into());
    }
    if a.elevator.chord_m > a.horizontal_tail.chord_m {
        return fail("elevator.chord_m", "longer than the tail chord".into());
    }
    if a.rudder.chord_m > a.vertical_tail.chord_m {
        return fail("rudder.chord_m", "longer than the fin chord".into());
    }
    let f = &a.fuselage;
    if f.nose_ahead_of_cg_m >= f.length_m {
        return fail(
            "fuselage.nose_ahead_of_cg_m",
            format!(
                "must be shorter than the fuselage's length {} m, got {}",
                f.length_m, f.nose_ahead_of_cg_m
            ),
        );
    }
    // DATCOM's wing–body terms are for a wing root on the body.
    if f.wing_height_above_axis_m.abs() > 0.5 * f.depth_m {
        return fail(
            "fuselage.wing_height_above_axis_m",
            format!(
                "must be within half the fuselage's depth ({} m) of its axis, got {}",
                0.5 * f.depth_m,
                f.wing_height_above_axis_m
            ),
        );
    }
    let eig = a.inertia_body().symmetric_eigenvalues();
    let min = eig.min();
    if min <= 0.0 {
        return fail(
            "mass.ixz_kgm2",
            format!(
                "inertia tensor is not positive definite (smallest eigenvalue {min:.3e} kg m^2)"
            ),
        );
    }
    // A rigid body's principal moments obey the triangle inequality.
    let (p, q, r) = (eig[0], eig[1], eig[2]);
    if p > q + r || q > p + r || r > p + q {
        return fail(
            "mass.izz_kgm2",
            "principal moments violate the triangle inequality (no rigid body has them)".into(),
        );
    }
    None
}

/// Every derived coefficient by name, in the order `AeroDerivatives` declares them.
fn derived(a: &Airframe) -> Vec<(String, f64)> {
    let d = AeroDerivatives::from_airframe(a);
    let Ok(toml::Value::Table(t)) = toml::Value::try_from(d) else {
        return Vec::new();
    };
    t.into_iter()
        .filter_map(|(k, v)| v.as_float().map(|x| (k, x)))
        .collect()
}

/// A derived coefficient that is not finite, named with the input that makes it so: the first
/// field whose value, put back to the Braver's, makes that coefficient finite.
pub(crate) fn first_non_finite_derived(a: &Airframe) -> Option<(String, String)> {
    let (name, value) = derived(a).into_iter().find(|(_, x)| !x.is_finite())?;
    let reference = Airframe::default();
    let mine = toml::Value::try_from(a).ok()?;
    let theirs = toml::Value::try_from(&reference).ok()?;
    let culprit = limits(a).into_iter().map(|l| l.field).find(|field| {
        let (table, key) = field.split_once('.').unwrap_or(("", field));
        let (Some(mut probe), Some(good)) = (
            mine.as_table().cloned(),
            theirs.get(table).and_then(|t| t.get(key)).cloned(),
        ) else {
            return false;
        };
        if let Some(toml::Value::Table(t)) = probe.get_mut(table) {
            t.insert(key.to_string(), good);
        }
        toml::Value::Table(probe)
            .try_into::<Airframe>()
            .is_ok_and(|fixed| {
                derived(&fixed)
                    .iter()
                    .any(|(n, x)| *n == name && x.is_finite())
            })
    });
    let field = culprit.unwrap_or("wing.span_m");
    Some((
        field.to_string(),
        format!("makes the derived coefficient {name} {value}, not a finite number"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_braver_is_inside_every_range() {
        assert_eq!(first_violation(&Airframe::default()), None);
    }

    #[test]
    fn out_of_range_values_name_the_field_and_the_value() {
        type Change = fn(&mut Airframe);
        let cases: [(Change, &str, &str); 7] = [
            (
                |a| a.vertical_tail.height_m = 1e308,
                "vertical_tail.height_m",
                "got 1e308",
            ),
            (
                |a| a.wing.dihedral_deg = 45.0,
                "wing.dihedral_deg",
                "within [-30, 30] deg, got 45",
            ),
            (|a| a.wing.span_m = 5e-324, "wing.span_m", "got 5e-324"),
            (|a| a.wing.span_m = 9000.0, "wing.span_m", "got 9000"),
            (
                |a| a.vertical_tail.height_m = 5.0,
                "vertical_tail.height_m",
                "more than the fin span plus the fuselage depth",
            ),
            (
                |a| a.vertical_tail.span_m = 2.0,
                "vertical_tail.span_m",
                "more than the wing span",
            ),
            (|a| a.wing.span_m = 10.0, "wing.span_m", "aspect ratio"),
        ];
        for (change, field, want) in cases {
            let mut a = Airframe::default();
            change(&mut a);
            let (f, m) = first_violation(&a).expect(field);
            assert_eq!(f, field, "{m}");
            assert!(m.contains(want), "{field}: {m}");
        }
    }

    #[test]
    fn a_non_finite_coefficient_is_traced_to_its_input() {
        // Past the ranges (which refuse it first), a span of 5e-324 makes the aspect ratio
        // and every coefficient divided by the span infinite or NaN.
        let mut a = Airframe::default();
        a.wing.span_m = 5e-324;
        let (field, message) = first_non_finite_derived(&a).unwrap();
        assert_eq!(field, "wing.span_m", "{message}");
        assert!(message.contains("not a finite number"), "{message}");
        let mut a = Airframe::default();
        a.vertical_tail.height_m = 1e308;
        let (field, message) = first_non_finite_derived(&a).unwrap();
        assert_eq!(field, "vertical_tail.height_m", "{message}");
        assert_eq!(first_non_finite_derived(&Airframe::default()), None);
    }
}
