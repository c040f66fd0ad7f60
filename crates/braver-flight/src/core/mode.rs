//! The pilot's modes ([`Mode`]: level, cruise, a mission, loiter, return) and what one cycle
//! flies to ([`Targets`]): the set-points a mode holds, before the failsafes remove what the
//! sensors cannot support and the controller turns them into attitude commands for the paper's
//! law (15).

/// What the pilot asks for. Numbered for logs and the ground link ([`Mode::number`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// Hold wings level at the trim pitch and the given heading; trim throttle.
    Level {
        /// Heading to hold, rad.
        heading_rad: f64,
    },
    /// Hold an altitude, a heading and an airspeed.
    Cruise {
        /// Altitude above home, m.
        altitude_m: f64,
        /// Heading, rad.
        heading_rad: f64,
        /// True airspeed, m/s.
        airspeed_mps: f64,
    },
    /// Fly the mission ([`crate::core::mission`]) with L1 guidance, each item's altitude and
    /// airspeed (or this airspeed where an item gives none).
    Auto {
        /// Airspeed where an item gives none, m/s.
        airspeed_mps: f64,
    },
    /// Circle the point where the mode was entered (the guidance's loiter radius, clockwise).
    Loiter {
        /// Altitude above home, m.
        altitude_m: f64,
        /// True airspeed, m/s.
        airspeed_mps: f64,
    },
    /// Fly home and circle over it.
    Return {
        /// Altitude above home, m.
        altitude_m: f64,
        /// True airspeed, m/s.
        airspeed_mps: f64,
    },
}

impl Mode {
    /// The altitude above home and the airspeed the mode holds, where it has them: auto's
    /// items each give their own altitude, and level holds neither.
    pub fn held_altitude_airspeed(&self) -> (Option<f64>, Option<f64>) {
        match *self {
            Mode::Cruise {
                altitude_m,
                airspeed_mps,
                ..
            }
            | Mode::Loiter {
                altitude_m,
                airspeed_mps,
            }
            | Mode::Return {
                altitude_m,
                airspeed_mps,
            } => (Some(altitude_m), Some(airspeed_mps)),
            Mode::Auto { airspeed_mps } => (None, Some(airspeed_mps)),
            Mode::Level { .. } => (None, None),
        }
    }

    /// The mode's number in logs and the ground link's custom mode: 0 level, 1 cruise, 2 auto,
    /// 3 loiter, 4 return.
    pub fn number(&self) -> u8 {
        match self {
            Mode::Level { .. } => 0,
            Mode::Cruise { .. } => 1,
            Mode::Auto { .. } => 2,
            Mode::Loiter { .. } => 3,
            Mode::Return { .. } => 4,
        }
    }

    /// The mode's name: `level`, `cruise`, `auto`, `loiter` or `return`.
    pub fn name(&self) -> &'static str {
        MODE_NAMES[usize::from(self.number())]
    }

    /// The mode of a number with its set-points (`None` for an unknown number or a non-finite
    /// set-point the mode uses).
    pub fn from_number(
        number: u8,
        altitude_m: f64,
        heading_rad: f64,
        airspeed_mps: f64,
    ) -> Option<Mode> {
        let mode = match number {
            0 => Mode::Level { heading_rad },
            1 => Mode::Cruise {
                altitude_m,
                heading_rad,
                airspeed_mps,
            },
            2 => Mode::Auto { airspeed_mps },
            3 => Mode::Loiter {
                altitude_m,
                airspeed_mps,
            },
            4 => Mode::Return {
                altitude_m,
                airspeed_mps,
            },
            _ => return None,
        };
        mode.is_valid().then_some(mode)
    }

    /// Whether every set-point the mode uses is finite (and the airspeed positive).
    pub fn is_valid(&self) -> bool {
        match *self {
            Mode::Level { heading_rad } => heading_rad.is_finite(),
            Mode::Cruise {
                altitude_m,
                heading_rad,
                airspeed_mps,
            } => {
                altitude_m.is_finite()
                    && heading_rad.is_finite()
                    && airspeed_mps.is_finite()
                    && airspeed_mps > 0.0
            }
            Mode::Auto { airspeed_mps } => airspeed_mps.is_finite() && airspeed_mps > 0.0,
            Mode::Loiter {
                altitude_m,
                airspeed_mps,
            }
            | Mode::Return {
                altitude_m,
                airspeed_mps,
            } => altitude_m.is_finite() && airspeed_mps.is_finite() && airspeed_mps > 0.0,
        }
    }

    /// The targets the mode sets. The guided modes (auto, loiter, return) set their altitude
    /// and airspeed here (auto: none, its items give them) and steer by the bank the guidance
    /// asks ([`crate::core::autopilot`]); until then wings level.
    pub fn targets(&self) -> Targets {
        match *self {
            Mode::Level { heading_rad } => Targets {
                altitude_m: None,
                heading_rad,
                steer_heading: false,
                airspeed_mps: None,
                bank_rad: None,
                pitch_rad: None,
                throttle: None,
            },
            Mode::Cruise {
                altitude_m,
                heading_rad,
                airspeed_mps,
            } => Targets {
                altitude_m: Some(altitude_m),
                heading_rad,
                steer_heading: true,
                airspeed_mps: Some(airspeed_mps),
                bank_rad: None,
                pitch_rad: None,
                throttle: None,
            },
            Mode::Auto { airspeed_mps } => Targets {
                altitude_m: None,
                heading_rad: f64::NAN,
                steer_heading: false,
                airspeed_mps: Some(airspeed_mps),
                bank_rad: None,
                pitch_rad: None,
                throttle: None,
            },
            Mode::Loiter {
                altitude_m,
                airspeed_mps,
            }
            | Mode::Return {
                altitude_m,
                airspeed_mps,
            } => Targets {
                altitude_m: Some(altitude_m),
                heading_rad: f64::NAN,
                steer_heading: false,
                airspeed_mps: Some(airspeed_mps),
                bank_rad: None,
                pitch_rad: None,
                throttle: None,
            },
        }
    }
}

/// The modes' names by number ([`Mode::number`]).
pub const MODE_NAMES: [&str; 5] = ["level", "cruise", "auto", "loiter", "return"];

/// What one cycle flies to: a mode's set-points after the failsafes have removed what the
/// sensors cannot support (no altitude hold without the GPS, no airspeed hold without the
/// Pitot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// Altitude to hold, m; `None` holds the trim pitch instead.
    pub altitude_m: Option<f64>,
    /// Heading, rad.
    pub heading_rad: f64,
    /// Whether to steer to the heading (a coordinated turn); otherwise wings level.
    pub steer_heading: bool,
    /// Airspeed to hold, m/s; `None` gives the trim thrust.
    pub airspeed_mps: Option<f64>,
    /// Bank of a coordinated turn asked by the guidance, rad (within the bank limit); when set
    /// it takes the place of the heading hold.
    pub bank_rad: Option<f64>,
    /// Pitch to fly when no altitude is held, rad (within the pitch limit about the trim
    /// pitch); `None` flies the trim pitch. The RC pilot's stabilised mode sets it.
    pub pitch_rad: Option<f64>,
    /// Throttle flown as it is, 0..1, instead of the airspeed hold's or the trim thrust (the
    /// RC pilot's stabilised mode, the RC-loss glide).
    pub throttle: Option<f64>,
}
