//! What the pilot of a simulation does over time: steps of the flight controller's set-points
//! (altitude, heading, airspeed), or, for an open-loop pilot, steps of the surfaces and the
//! throttle away from trim. Steps take effect at the first control instant at or after their
//! time and hold until the next step changes them.

use braver_dynamics::Controls;
use braver_flight::Mode;
pub use braver_flight::core::schedule::SetPointStep;

/// A change of the open-loop controls away from trim at a time; fields left `None` keep their
/// value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlStep {
    /// When, s.
    pub t_s: f64,
    /// Aileron away from trim, rad.
    pub aileron_delta_rad: Option<f64>,
    /// Elevator away from trim, rad.
    pub elevator_delta_rad: Option<f64>,
    /// Rudder away from trim, rad.
    pub rudder_delta_rad: Option<f64>,
    /// Throttle away from trim.
    pub throttle_delta: Option<f64>,
}

/// Both schedules, each in time order. The default changes nothing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Schedule {
    /// Set-point steps (a controller pilot).
    pub setpoints: Vec<SetPointStep>,
    /// Control steps (the open-loop pilot).
    pub controls: Vec<ControlStep>,
}

/// Where a flight is in its schedule.
#[derive(Debug, Clone, Copy, Default)]
pub struct Cursor {
    next_setpoint: usize,
    next_control: usize,
    offsets: [f64; 4],
}

impl Cursor {
    /// The set-point steps due by `t_s` that were not yet applied, folded into `mode`; `None`
    /// when none is due.
    pub fn setpoints_due(&mut self, schedule: &Schedule, t_s: f64, mode: Mode) -> Option<Mode> {
        braver_flight::core::schedule::setpoints_due(
            &schedule.setpoints,
            &mut self.next_setpoint,
            t_s,
            mode,
        )
    }

    /// The open-loop controls at `t_s`: `trim` plus the offsets of every step due by then,
    /// each surface within `travel_rad`, the throttle within 0..=1.
    pub fn controls_at(
        &mut self,
        schedule: &Schedule,
        t_s: f64,
        trim: &Controls,
        travel_rad: [f64; 3],
    ) -> Controls {
        while let Some(step) = schedule.controls.get(self.next_control) {
            if step.t_s > t_s {
                break;
            }
            for (slot, v) in self.offsets.iter_mut().zip([
                step.aileron_delta_rad,
                step.elevator_delta_rad,
                step.rudder_delta_rad,
                step.throttle_delta,
            ]) {
                if let Some(v) = v {
                    *slot = v;
                }
            }
            self.next_control += 1;
        }
        let o = self.offsets;
        Controls {
            aileron_rad: (trim.aileron_rad + o[0]).clamp(-travel_rad[0], travel_rad[0]),
            elevator_rad: (trim.elevator_rad + o[1]).clamp(-travel_rad[1], travel_rad[1]),
            rudder_rad: (trim.rudder_rad + o[2]).clamp(-travel_rad[2], travel_rad[2]),
            throttle: (trim.throttle + o[3]).clamp(0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_fold_in_time_order_and_hold() {
        let s = Schedule {
            setpoints: vec![
                SetPointStep {
                    t_s: 1.0,
                    altitude_m: Some(60.0),
                    heading_rad: None,
                    airspeed_mps: None,
                },
                SetPointStep {
                    t_s: 2.0,
                    altitude_m: None,
                    heading_rad: Some(0.5),
                    airspeed_mps: None,
                },
            ],
            controls: vec![],
        };
        let mode = Mode::Cruise {
            altitude_m: 50.0,
            heading_rad: 0.0,
            airspeed_mps: 7.0,
        };
        let mut c = Cursor::default();
        assert_eq!(c.setpoints_due(&s, 0.99, mode), None);
        let m1 = c.setpoints_due(&s, 1.0, mode).unwrap();
        assert_eq!(
            m1,
            Mode::Cruise {
                altitude_m: 60.0,
                heading_rad: 0.0,
                airspeed_mps: 7.0
            }
        );
        assert_eq!(c.setpoints_due(&s, 1.5, m1), None);
        assert_eq!(
            c.setpoints_due(&s, 5.0, m1).unwrap(),
            Mode::Cruise {
                altitude_m: 60.0,
                heading_rad: 0.5,
                airspeed_mps: 7.0
            }
        );
    }

    #[test]
    fn control_offsets_hold_and_stay_within_travel() {
        let s = Schedule {
            setpoints: vec![],
            controls: vec![
                ControlStep {
                    t_s: 1.0,
                    aileron_delta_rad: None,
                    elevator_delta_rad: Some(-0.05),
                    rudder_delta_rad: None,
                    throttle_delta: Some(5.0),
                },
                ControlStep {
                    t_s: 2.0,
                    aileron_delta_rad: Some(1.0),
                    elevator_delta_rad: None,
                    rudder_delta_rad: None,
                    throttle_delta: None,
                },
            ],
        };
        let trim = Controls {
            aileron_rad: 0.0,
            elevator_rad: -0.02,
            rudder_rad: 0.0,
            throttle: 0.4,
        };
        let mut c = Cursor::default();
        let travel = [0.3; 3];
        assert_eq!(c.controls_at(&s, 0.5, &trim, travel), trim);
        let a = c.controls_at(&s, 1.0, &trim, travel);
        assert!((a.elevator_rad + 0.07).abs() < 1e-12);
        assert_eq!(a.throttle, 1.0);
        let b = c.controls_at(&s, 3.0, &trim, travel);
        assert_eq!(b.aileron_rad, 0.3);
        assert!((b.elevator_rad + 0.07).abs() < 1e-12);
    }
}
