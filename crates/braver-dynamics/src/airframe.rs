//! The airframe description: geometry, mass, surfaces and power plant, loaded from TOML.
//!
//! The Braver of the paper (Tables I–III) is embedded from `configs/braver.toml` and returned by
//! [`Airframe::default`]. Unpublished quantities (inertia, C.G., ailerons, motor and propeller)
//! are estimates documented in that file. Angles are degrees in the file and radians in code.
//!
//! Every field is required and unknown fields are rejected, so a typo cannot silently fall back
//! to a default. Physical validity (every field within the range of a small UAV, the fields
//! consistent with each other, a positive-definite inertia tensor, every derived coefficient
//! finite: `airframe_limits.rs`) is checked after parsing (`airframe_file.rs`), and each error
//! names the file, the line, the dotted field and the value.

use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The masses an airframe may have, kg: a small fixed-wing UAV, from a 10 g hand-launched model
/// to 150 kg (the range every mass given to the model or the paper's loop is checked against).
pub const MASS_RANGE_KG: (f64, f64) = (0.01, 150.0);

/// The Braver airframe file, embedded at compile time.
pub const BRAVER_TOML: &str = include_str!("../../../configs/braver.toml");

/// A complete airframe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Airframe {
    /// Human-readable name.
    pub name: String,
    /// Mass, inertia and C.G.
    pub mass: Mass,
    /// Main wing.
    pub wing: Wing,
    /// Parasitic and induced drag.
    pub drag: Drag,
    /// Horizontal stabiliser.
    pub horizontal_tail: Tail,
    /// Elevator on the horizontal tail.
    pub elevator: Surface,
    /// Fin.
    pub vertical_tail: Fin,
    /// Fuselage (its Munk moment in pitch and yaw).
    pub fuselage: Fuselage,
    /// Rudder on the fin.
    pub rudder: Surface,
    /// Ailerons on the wing.
    pub ailerons: Ailerons,
    /// Corrections shared by all control surfaces.
    pub control_surfaces: ControlSurfaces,
    /// Motor and propeller.
    pub propulsion: Propulsion,
    /// Air density model.
    pub atmosphere: AtmosphereConfig,
}

/// Mass properties about the C.G. in body axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mass {
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Moment of inertia about x, kg·m².
    pub ixx_kgm2: f64,
    /// Moment of inertia about y, kg·m².
    pub iyy_kgm2: f64,
    /// Moment of inertia about z, kg·m².
    pub izz_kgm2: f64,
    /// Product of inertia Ixz (the tensor holds −Ixz off the diagonal), kg·m².
    pub ixz_kgm2: f64,
    /// C.G. position behind the wing's leading edge, as a fraction of the chord.
    pub cg_chord_fraction: f64,
}

/// Rectangular main wing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wing {
    /// Reference area S, m².
    pub area_m2: f64,
    /// Span b, m.
    pub span_m: f64,
    /// Mean chord c, m.
    pub chord_m: f64,
    /// Wing-to-fuselage incidence, deg.
    pub incidence_deg: f64,
    /// Dihedral angle of the tip panels, deg.
    pub dihedral_deg: f64,
    /// Where the dihedral starts, as a fraction of the semi-span (0: the whole wing has
    /// dihedral; the Braver's is at the tips only).
    pub dihedral_start_span_fraction: f64,
    /// Wing angle of attack of the calibration point, deg.
    pub calibration_alpha_deg: f64,
    /// Wing lift coefficient at the calibration point.
    pub calibration_lift_coefficient: f64,
    /// Section (2-D) lift slope, 1/rad.
    pub section_lift_slope_per_rad: f64,
    /// Wing angle of attack at the stall (the maximum of the lift curve), deg.
    pub stall_alpha_deg: f64,
    /// Width of the angle-of-attack window over which attached lift blends into flat-plate
    /// lift, deg.
    pub stall_transition_deg: f64,
    /// Section pitching-moment coefficient about the aerodynamic centre.
    pub pitching_moment_coefficient: f64,
    /// Aerodynamic centre behind the leading edge, fraction of the chord.
    pub aerodynamic_centre_chord_fraction: f64,
}

/// Drag polar parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drag {
    /// Zero-lift drag coefficient of the whole airplane.
    pub zero_lift_coefficient: f64,
    /// Upper bound of the Oswald efficiency derived from the aspect ratio.
    pub max_oswald_efficiency: f64,
}

/// Horizontal tail.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tail {
    /// Chord, m.
    pub chord_m: f64,
    /// Span, m.
    pub span_m: f64,
    /// Distance from the C.G. back to the tail's aerodynamic centre, m.
    pub arm_m: f64,
    /// Height of the tail above the wing's chord plane (negative below), m; for the downwash.
    pub height_above_wing_m: f64,
    /// Tail setting relative to the fuselage datum, deg.
    pub incidence_deg: f64,
    /// Dynamic-pressure ratio at the tail.
    pub efficiency: f64,
}

/// Vertical tail.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fin {
    /// Chord, m.
    pub chord_m: f64,
    /// Span (height), m.
    pub span_m: f64,
    /// Distance from the C.G. back to the fin's aerodynamic centre, m.
    pub arm_m: f64,
    /// Height of the fin's aerodynamic centre above the C.G., m.
    pub height_m: f64,
    /// Dynamic-pressure ratio at the fin.
    pub efficiency: f64,
    /// Ratio of the fin's effective to geometric aspect ratio: the horizontal tail at its root
    /// acts as an end plate (DATCOM §5.3.1.1).
    pub end_plate_factor: f64,
}

/// The fuselage, as the ellipsoid of its length, width and depth (for its moments), and where
/// the wing sits on it (for the wing–body interference in sideslip).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fuselage {
    /// Overall length, m.
    pub length_m: f64,
    /// Largest width, m.
    pub width_m: f64,
    /// Largest depth, m.
    pub depth_m: f64,
    /// Distance of the nose ahead of the C.G., m.
    pub nose_ahead_of_cg_m: f64,
    /// Height of the wing's root chord above the fuselage's axis, m: +depth/2 for a high wing
    /// on top of it, 0 for a mid wing, −depth/2 for a low wing.
    pub wing_height_above_axis_m: f64,
}

/// A hinged control surface on a tail.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    /// Surface chord, m.
    pub chord_m: f64,
    /// Surface span, m.
    pub span_m: f64,
    /// Maximum deflection either way, deg.
    pub travel_deg: f64,
}

/// Strip ailerons on the outer wing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ailerons {
    /// Aileron chord, m.
    pub chord_m: f64,
    /// Inner end as a fraction of the semi-span.
    pub inner_span_fraction: f64,
    /// Outer end as a fraction of the semi-span.
    pub outer_span_fraction: f64,
    /// Maximum deflection either way, deg.
    pub travel_deg: f64,
}

/// Corrections common to the control surfaces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSurfaces {
    /// Factor applied to thin-airfoil flap effectiveness.
    pub viscous_correction: f64,
}

/// Motor and propeller.
///
/// The propeller is two linear coefficient curves in the advance ratio J = V / (n D); the
/// motor is a brushed-equivalent DC machine (the usual model of a brushless outrunner behind
/// its ESC): the throttle sets the average voltage δt V_batt, the winding (with the ESC and
/// battery) has resistance R, and the torque and back-EMF constants are K_t = K_e = 1 / K_v.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Propulsion {
    /// Propeller diameter D, m.
    pub propeller_diameter_m: f64,
    /// Thrust coefficient C_T = T / (ρ n² D⁴) at zero advance ratio.
    pub static_thrust_coefficient: f64,
    /// Advance ratio J = V / (n D) at which the thrust vanishes.
    pub zero_thrust_advance_ratio: f64,
    /// Power coefficient C_P = P / (ρ n³ D⁵) at zero advance ratio.
    pub static_power_coefficient: f64,
    /// Power coefficient at the zero-thrust advance ratio (C_P is linear in J between the two).
    pub zero_thrust_power_coefficient: f64,
    /// Battery voltage at full throttle, V.
    pub battery_voltage_v: f64,
    /// Motor speed constant K_v, rpm per volt.
    pub motor_kv_rpm_per_v: f64,
    /// Resistance of the winding, ESC and battery in series, Ω.
    pub motor_resistance_ohm: f64,
    /// No-load current (friction and iron losses), A.
    pub motor_no_load_current_a: f64,
    /// Rotor (propeller and motor bell) inertia about its axis, kg·m².
    pub rotor_inertia_kgm2: f64,
    /// Which way the propeller turns, seen from behind.
    pub rotation: PropellerRotation,
}

/// Sense of rotation of the propeller, seen from behind the airplane looking forward.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PropellerRotation {
    /// Clockwise seen from behind: the standard tractor propeller; its angular momentum points
    /// forward, along +x_B.
    ClockwiseFromBehind,
    /// Counter-clockwise seen from behind: angular momentum along −x_B, the sense the paper's
    /// Γ_gyro = (0, r I_r ω_r, −q I_r ω_r) assumes.
    CounterClockwiseFromBehind,
}

impl PropellerRotation {
    /// The x_B component of the rotor's spin axis: +1 or −1.
    pub fn axis_sign(self) -> f64 {
        match self {
            PropellerRotation::ClockwiseFromBehind => 1.0,
            PropellerRotation::CounterClockwiseFromBehind => -1.0,
        }
    }
}

/// Air density model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "model", rename_all = "snake_case")]
pub enum AtmosphereConfig {
    /// A fixed density, kg/m³.
    Fixed {
        /// Density, kg/m³.
        density_kgpm3: f64,
    },
    /// The ISA troposphere, with the NED origin at the given altitude above mean sea level.
    Isa {
        /// Altitude of the NED origin above mean sea level, m.
        sea_level_altitude_m: f64,
    },
}

impl Airframe {
    /// The same airplane with its C.G. moved `shift_chord` chords aft (a load, a battery moved):
    /// the tail and fin stay where they are on the airframe, so their arms from the C.G.
    /// shorten by the shift. (The arms of a file are measured from that file's C.G.)
    pub fn with_cg_shift(&self, shift_chord: f64) -> Airframe {
        let mut af = self.clone();
        let dx_m = shift_chord * af.wing.chord_m;
        af.mass.cg_chord_fraction += shift_chord;
        af.horizontal_tail.arm_m -= dx_m;
        af.vertical_tail.arm_m -= dx_m;
        af.fuselage.nose_ahead_of_cg_m += dx_m;
        af
    }

    /// The inertia tensor about the C.G. in body axes, kg·m².
    pub fn inertia_body(&self) -> Matrix3<f64> {
        let m = &self.mass;
        Matrix3::new(
            m.ixx_kgm2,
            0.0,
            -m.ixz_kgm2,
            0.0,
            m.iyy_kgm2,
            0.0,
            -m.ixz_kgm2,
            0.0,
            m.izz_kgm2,
        )
    }

    /// Aspect ratio b²/S of the wing.
    pub fn aspect_ratio(&self) -> f64 {
        self.wing.span_m * self.wing.span_m / self.wing.area_m2
    }
}

/// Origin name used for airframes parsed from a string in tests and bindings.
pub fn string_origin() -> PathBuf {
    PathBuf::from("<string>")
}
