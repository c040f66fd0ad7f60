//! Lateral guidance: L1 nonlinear guidance (S. Park, J. Deyst and J. P. How, "A New Nonlinear
//! Guidance Logic for Trajectory Tracking", AIAA GNC 2004) for straight tracks between
//! waypoints, and the circle-tracking form of it for loiters, in the formulation flown by
//! ArduPilot's `AP_L1_Control` (L1 distance from a period and damping).
//!
//! Park's law commands the lateral acceleration `a = 2 V² sin η / L1` toward a reference point
//! a distance `L1` ahead on the path, `η` the angle from the velocity to the line of sight to it.
//! With `L1 = ζ T V / π` and gain `K = 4 ζ²` (Park's 2 at ζ = 1/√2) the linearised cross-track
//! dynamics are a second-order system of period `T` and damping `ζ`, whatever the speed. The
//! acceleration becomes the bank of a coordinated turn, `φ = atan(a / g)`, which the flight
//! controller flies through its bank path, within its bank limit. Horizontal positions are
//! metres north and east of home (the paper's NED frame); a positive acceleration or bank turns
//! right.
//!
//! Every function here is a few floating-point operations: no allocation, no state.

use braver_dynamics::atmosphere::G0_MPS2;

/// L1 guidance parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L1Params {
    /// Period of the cross-track response, s.
    pub period_s: f64,
    /// Damping of the cross-track response.
    pub damping: f64,
    /// Loiter radius when an item or mode gives none, m (at least the turn radius).
    pub loiter_radius_m: f64,
    /// Acceptance radius of a waypoint that gives none, m.
    pub acceptance_radius_m: f64,
}

impl L1Params {
    /// The L1 distance at ground speed `speed_mps`, m (at least 1 m).
    pub fn l1_distance_m(&self, speed_mps: f64) -> f64 {
        (self.damping * self.period_s * speed_mps / std::f64::consts::PI).max(1.0)
    }

    fn gain(&self) -> f64 {
        4.0 * self.damping * self.damping
    }
}

/// The smallest turn radius at `airspeed_mps` in a coordinated turn at `bank_limit_rad`, m:
/// `R = V² / (g tan φ)` (7 m/s at 25°: 10.7 m).
pub fn turn_radius_m(airspeed_mps: f64, bank_limit_rad: f64) -> f64 {
    airspeed_mps * airspeed_mps / (G0_MPS2 * libm::tan(bank_limit_rad).max(1e-6))
}

/// The bank of a coordinated turn with lateral acceleration `accel_mps2` (positive right), rad.
pub fn bank_for_accel_rad(accel_mps2: f64) -> f64 {
    libm::atan(accel_mps2 / G0_MPS2)
}

/// What one guidance step asks, with the figures a ground station shows.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GuidanceOutput {
    /// Lateral acceleration demanded, m/s² (positive right).
    pub lateral_accel_mps2: f64,
    /// The course the guidance steers to, rad from north.
    pub nav_bearing_rad: f64,
    /// Bearing from the airplane to the current target point, rad from north.
    pub target_bearing_rad: f64,
    /// Cross-track error, m: for a track, positive left of it; for a circle, outside it.
    pub crosstrack_m: f64,
    /// Distance to the target point (waypoint or circle centre), m.
    pub distance_m: f64,
}

impl GuidanceOutput {
    /// The bank of the coordinated turn it asks for, rad.
    pub fn bank_rad(&self) -> f64 {
        bank_for_accel_rad(self.lateral_accel_mps2)
    }
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn norm(a: [f64; 2]) -> f64 {
    libm::hypot(a[0], a[1])
}

fn unit(a: [f64; 2]) -> [f64; 2] {
    let n = norm(a).max(1e-9);
    [a[0] / n, a[1] / n]
}

fn bearing(a: [f64; 2]) -> f64 {
    libm::atan2(a[1], a[0])
}

/// The ground velocity to steer with: the measured one, or, below 1 m/s of ground speed (a
/// strong head wind, or no GPS yet), the airspeed along the heading.
pub fn steering_velocity(vel_ne_mps: [f64; 2], heading_rad: f64, airspeed_mps: f64) -> [f64; 2] {
    if norm(vel_ne_mps) >= 1.0 {
        vel_ne_mps
    } else {
        let v = airspeed_mps.max(1.0);
        [v * libm::cos(heading_rad), v * libm::sin(heading_rad)]
    }
}

/// L1 guidance along the track from `from_ne_m` to `to_ne_m` at `pos_ne_m` with ground
/// velocity `vel_ne_mps`. Far behind the start of the track (farther than L1 and more than 45°
/// behind it) it steers to the start first; beyond the end, to the end.
pub fn track(
    p: &L1Params,
    from_ne_m: [f64; 2],
    to_ne_m: [f64; 2],
    pos_ne_m: [f64; 2],
    vel_ne_mps: [f64; 2],
) -> GuidanceOutput {
    let speed = norm(vel_ne_mps);
    let l1 = p.l1_distance_m(speed);
    let to_target = sub(to_ne_m, pos_ne_m);
    let distance_m = norm(to_target);
    let mut ab = sub(to_ne_m, from_ne_m);
    if norm(ab) < 1e-3 {
        // A degenerate track: fly straight at the point.
        ab = to_target;
    }
    let ab = unit(ab);
    let a_air = sub(pos_ne_m, from_ne_m);
    let along = dot(a_air, ab);
    let crosstrack_m = cross(a_air, ab);
    let steer_to = |point: [f64; 2]| {
        let los = unit(sub(point, pos_ne_m));
        (
            libm::atan2(cross(vel_ne_mps, los), dot(vel_ne_mps, los)),
            bearing(los),
        )
    };
    let (nu, nav_bearing_rad) =
        if norm(a_air) > l1 && along < -std::f64::consts::FRAC_1_SQRT_2 * norm(a_air) {
            steer_to(from_ne_m)
        } else if dot(sub(pos_ne_m, to_ne_m), ab) > l1 {
            steer_to(to_ne_m)
        } else {
            let nu2 = libm::atan2(cross(vel_ne_mps, ab), dot(vel_ne_mps, ab));
            let nu1 = libm::asin((crosstrack_m / l1).clamp(
                -std::f64::consts::FRAC_1_SQRT_2,
                std::f64::consts::FRAC_1_SQRT_2,
            ));
            (nu1 + nu2, bearing(ab) + nu1)
        };
    let nu = nu.clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
    GuidanceOutput {
        lateral_accel_mps2: p.gain() * speed * speed / l1 * libm::sin(nu),
        nav_bearing_rad,
        target_bearing_rad: bearing(to_target),
        crosstrack_m,
        distance_m,
    }
}

/// L1 circle tracking about `center_ne_m` at `radius_m`, clockwise seen from above if
/// `clockwise`: from outside it flies toward the centre (the L1 capture) until the circle's own
/// command (a PD on the radial error with the period and damping of `p`, plus the centripetal
/// acceleration of the circle) takes over, whichever turns less toward the centre.
pub fn circle(
    p: &L1Params,
    center_ne_m: [f64; 2],
    radius_m: f64,
    clockwise: bool,
    pos_ne_m: [f64; 2],
    vel_ne_mps: [f64; 2],
) -> GuidanceOutput {
    let dir = if clockwise { 1.0 } else { -1.0 };
    let speed = norm(vel_ne_mps);
    let l1 = p.l1_distance_m(speed);
    let omega = 2.0 * std::f64::consts::PI / p.period_s;
    let (kx, kv) = (omega * omega, 2.0 * p.damping * omega);
    let a_air = sub(pos_ne_m, center_ne_m);
    let distance_m = norm(a_air);
    let a_unit = if distance_m > 0.1 {
        unit(a_air)
    } else {
        // At the centre: any radial will do; take the one behind the velocity.
        unit([-vel_ne_mps[0], -vel_ne_mps[1]])
    };
    // Capture: steer at the centre.
    let xtrack_vel_cap = cross(a_unit, vel_ne_mps);
    let ltrack_vel_cap = -dot(vel_ne_mps, a_unit);
    let nu = libm::atan2(xtrack_vel_cap, ltrack_vel_cap)
        .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
    let accel_capture = p.gain() * speed * speed / l1 * libm::sin(nu);
    // Circle: PD on the radial error, plus the centripetal acceleration of the tangential speed.
    let radial_vel = -ltrack_vel_cap;
    let radial_err = distance_m - radius_m;
    let mut pd = radial_err * kx + radial_vel * kv;
    let tangential = xtrack_vel_cap * dir;
    if ltrack_vel_cap < 0.0 && tangential < 0.0 {
        // Flying outward the wrong way round: do not let the PD turn the long way.
        pd = pd.max(0.0);
    }
    let centripetal = tangential * tangential / (0.5 * radius_m).max(radius_m + radial_err);
    let accel_circle = dir * (pd + centripetal);
    let capture = radial_err > 0.0 && dir * accel_capture < dir * accel_circle;
    let tangent = [-dir * a_unit[1], dir * a_unit[0]];
    GuidanceOutput {
        lateral_accel_mps2: if capture { accel_capture } else { accel_circle },
        nav_bearing_rad: if capture {
            bearing([-a_unit[0], -a_unit[1]])
        } else {
            bearing(tangent)
        },
        target_bearing_rad: bearing([-a_air[0], -a_air[1]]),
        crosstrack_m: radial_err,
        distance_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point-mass airplane at constant speed flying the commanded lateral acceleration
    /// (bank-limited), integrated at 100 Hz.
    fn fly(
        mut guide: impl FnMut([f64; 2], [f64; 2]) -> GuidanceOutput,
        mut pos: [f64; 2],
        mut course: f64,
        speed: f64,
        seconds: f64,
        mut each: impl FnMut([f64; 2], &GuidanceOutput),
    ) {
        let dt = 0.01;
        let a_max = G0_MPS2 * libm::tan(25f64.to_radians());
        for _ in 0..(seconds / dt) as usize {
            let vel = [speed * libm::cos(course), speed * libm::sin(course)];
            let out = guide(pos, vel);
            each(pos, &out);
            let a = out.lateral_accel_mps2.clamp(-a_max, a_max);
            course += a / speed * dt;
            pos = [pos[0] + vel[0] * dt, pos[1] + vel[1] * dt];
        }
    }

    #[test]
    fn the_braver_turns_in_ten_point_seven_metres() {
        let r = turn_radius_m(7.0, 25f64.to_radians());
        assert!((r - 10.7153).abs() < 1e-4, "{r}");
        assert!((bank_for_accel_rad(G0_MPS2) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert!((L1Params::default().l1_distance_m(7.0) - 25.07).abs() < 0.01);
    }

    #[test]
    fn on_the_track_it_asks_nothing_and_it_turns_toward_the_track() {
        let p = L1Params::default();
        let out = track(&p, [0.0, 0.0], [100.0, 0.0], [10.0, 0.0], [7.0, 0.0]);
        assert!(out.lateral_accel_mps2.abs() < 1e-12);
        assert!((out.distance_m - 90.0).abs() < 1e-12);
        // East of a northbound track (right of it): turn left, cross-track negative.
        let out = track(&p, [0.0, 0.0], [100.0, 0.0], [10.0, 5.0], [7.0, 0.0]);
        assert!(out.lateral_accel_mps2 < 0.0 && out.crosstrack_m == -5.0);
        // Heading east across a northbound track: turn left (toward north).
        let out = track(&p, [0.0, 0.0], [100.0, 0.0], [10.0, 0.0], [0.0, 7.0]);
        assert!(out.lateral_accel_mps2 < 0.0);
    }

    #[test]
    fn an_offset_track_is_captured_with_the_designed_damping() {
        // 20 m off a long track, parallel to it: the error decays with at most a small
        // overshoot (ζ = 0.75 gives 3 %; the bank limit adds a little) and is gone after 2 T.
        let p = L1Params::default();
        let mut worst_overshoot: f64 = 0.0;
        let mut last = 0.0;
        let mut t = 0.0;
        fly(
            |pos, vel| track(&p, [0.0, 0.0], [10_000.0, 0.0], pos, vel),
            [0.0, 20.0],
            0.0,
            7.0,
            40.0,
            |pos, _| {
                t += 0.01;
                worst_overshoot = worst_overshoot.max(-pos[1]);
                last = pos[1];
            },
        );
        assert!(worst_overshoot < 0.05 * 20.0, "overshoot {worst_overshoot}");
        assert!(last.abs() < 0.5, "after 40 s: {last}");
    }

    #[test]
    fn a_circle_is_captured_and_held_both_ways_round() {
        let p = L1Params::default();
        for clockwise in [true, false] {
            let mut radii = Vec::new();
            let mut turning = Vec::new();
            fly(
                |pos, vel| circle(&p, [200.0, 0.0], 40.0, clockwise, pos, vel),
                [0.0, 0.0],
                0.0,
                7.0,
                200.0,
                |pos, out| {
                    radii.push(libm::hypot(pos[0] - 200.0, pos[1]));
                    turning.push(out.lateral_accel_mps2);
                },
            );
            // The last 60 s: on the circle within 0.5 m, turning the asked way.
            let tail = radii.len() - 6000;
            let worst = radii[tail..]
                .iter()
                .map(|r| (r - 40.0).abs())
                .fold(0.0, f64::max);
            assert!(worst < 0.5, "clockwise {clockwise}: {worst}");
            let sign = if clockwise { 1.0 } else { -1.0 };
            assert!(turning[tail..].iter().all(|a| a * sign > 0.0));
        }
    }

    #[test]
    fn far_behind_the_track_it_flies_to_its_start() {
        let p = L1Params::default();
        let out = track(&p, [0.0, 0.0], [100.0, 0.0], [-200.0, 0.0], [-7.0, 0.0]);
        // Flying away from the start, facing it over the tail: turn hard (either way, ±90°).
        assert!(out.lateral_accel_mps2.abs() > 3.0);
        assert!((out.nav_bearing_rad).abs() < 1e-9);
    }
}
