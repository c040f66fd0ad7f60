//! The hard real-time path allocates nothing: a counting global allocator watches one RK4 step
//! of the full 6-DOF model, the derivative, and the loads.

use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::{Aircraft, Environment};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only the measuring thread counts: the test harness allocates on its own threads.
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator, which upholds the
// GlobalAlloc contract; the counter is a relaxed atomic and does not touch the memory.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same layout the caller gave us, forwarded to System.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr was allocated by System with this layout (through alloc above).
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: ptr and layout come from a previous System allocation, as the caller promises.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn six_dof_step_does_not_allocate() {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(8.0)).unwrap();
    let env = Environment {
        wind_ned_mps: nalgebra::Vector3::new(2.0, -1.0, 0.3),
    };
    let mut state = t.state;
    let n = allocations_during(|| {
        for i in 0..1000 {
            state = aircraft
                .step(i as f64 * 1e-3, &state, &t.controls, &env, 1e-3)
                .unwrap();
        }
        std::hint::black_box(aircraft.loads(&state, &t.controls, &env));
    });
    assert_eq!(n, 0, "the 6-DOF step allocated {n} times");
    // The counter itself works: a Vec allocates.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 64]))) > 0);
}

#[test]
fn flight_controller_cycle_does_not_allocate() {
    use braver::flight::{FlightController, Gains, Measurement, Mode};
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
    let mut fc = FlightController::new(aircraft, t, Gains::default());
    let mode = Mode::Cruise {
        altitude_m: 10.0,
        heading_rad: 0.3,
        airspeed_mps: 7.5,
    };
    let m = Measurement {
        euler_rad: nalgebra::Vector3::new(0.1, 0.05, 0.3),
        omega_body_radps: nalgebra::Vector3::new(0.1, -0.05, 0.02),
        altitude_m: 8.0,
        climb_rate_mps: 0.2,
        airspeed_mps: 7.2,
        rotor_speed_radps: 420.0,
        specific_force_body_mps2: nalgebra::Vector3::new(0.3, 0.05, -9.6),
        pos_ned_m: nalgebra::Vector3::new(100.0, 20.0, -8.0),
        vel_ned_mps: nalgebra::Vector3::new(7.0, 0.5, -0.2),
    };
    let n = allocations_during(|| {
        for _ in 0..1000 {
            std::hint::black_box(fc.update(&mode, std::hint::black_box(&m), 0.01));
        }
    });
    assert_eq!(n, 0, "the control cycle allocated {n} times");
}

#[test]
fn sensor_encoding_and_navigation_do_not_allocate() {
    use braver::flight::Measurement;
    use braver::nav::Navigator;
    use braver::sensors::{Home, SensorBytes, SensorNoise, SensorSuite, Truth};
    use nalgebra::Vector3;
    let home = Home::default();
    let mut suite = SensorSuite::new(home, SensorNoise::default(), 3);
    let initial = Measurement {
        euler_rad: Vector3::zeros(),
        omega_body_radps: Vector3::zeros(),
        altitude_m: 0.0,
        climb_rate_mps: 0.0,
        airspeed_mps: 7.0,
        rotor_speed_radps: 400.0,
        specific_force_body_mps2: Vector3::new(0.0, 0.0, -9.8),
        pos_ned_m: Vector3::zeros(),
        vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
    };
    let mut nav = Navigator::new(home, *suite.pitot(), &initial, 942.0, 0.08);
    let mut bytes = SensorBytes::default();
    let mut truth = Truth {
        time_ns: 0,
        pos_ned_m: Vector3::new(10.0, 5.0, -50.0),
        vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
        euler_rad: Vector3::new(0.1, 0.06, 0.0),
        omega_body_radps: Vector3::zeros(),
        specific_force_body_mps2: Vector3::new(0.2, 0.0, -9.8),
        dynamic_pressure_pa: 28.3,
        temperature_k: 298.15,
    };
    let n = allocations_during(|| {
        for k in 0..1000u64 {
            truth.time_ns = k * 10_000_000;
            suite.sample(&truth, &mut bytes);
            nav.feed_gps(&bytes.gps[..bytes.gps_len]);
            nav.feed_ahrs(&bytes.ahrs[..bytes.ahrs_len]);
            if let Some(read) = bytes.pitot {
                let _ = nav.feed_pitot(&read, 97_000.0);
            }
            nav.propagate(0.01, 0.5);
            std::hint::black_box(nav.measurement());
        }
    });
    assert_eq!(n, 0, "the sensor path allocated {n} times");
    assert_eq!(nav.counters().ahrs_samples, 1000);
}
