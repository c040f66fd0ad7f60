//! braver-control's run-time pieces allocate nothing: the range compensator (SOS cascade with
//! saturation and anti-windup, including non-finite inputs and a bumpless restart), a
//! Butterworth pre-filter, the attitude law with its allocation, and the outer loops.
//!
//! Only the measuring thread counts: the test harness allocates on its own threads.

use braver_control::attitude::{AttitudeGains, Surfaces, attitude_law};
use braver_control::butterworth::lowpass;
use braver_control::outer::{AirspeedHold, AltitudeHold, HeadingHold};
use braver_control::range::RangeController;
use braver_control::sos::SosFilter;
use braver_dynamics::Aircraft;
use nalgebra::Vector3;
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts every allocation and reallocation, forwarding to the system allocator.
struct CountingAllocator;

static COUNT: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if COUNTING.with(|c| c.get()) {
        COUNT.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: each call is forwarded unchanged to `System`, which upholds the contract.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's layout, forwarded.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        count();
        // SAFETY: `ptr` and `layout` come from an earlier `System` allocation.
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn control_loop_pieces_do_not_allocate() {
    // Set-up may allocate.
    let mut range = RangeController::new(100.0, 4.0).unwrap();
    let mut prefilter = SosFilter::<2>::new(&lowpass(4, 10.0, 100.0).unwrap()).unwrap();
    let aircraft = Aircraft::default();
    let inertia = *aircraft.inertia_body();
    let travel = aircraft.surface_travel_rad();
    let gains = AttitudeGains::default();
    let mut altitude = AltitudeHold::new(0.1, 0.02, 0.25, 0.05, 0.3);
    let mut heading = HeadingHold::new(0.4, 0.4);
    let mut airspeed = AirspeedHold::new(2.0, 1.0, 0.6, 4.0);

    let before = COUNT.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    let mut acc = 0.0;
    for k in 0..10_000 {
        let t = k as f64 * 0.01;
        let x = if k % 997 == 0 {
            f64::NAN
        } else {
            (t * 0.7).sin() * 3.0
        };
        let measured = prefilter.step(x);
        acc += range.step(7.0 * t + 2.0, 7.0 * t + measured);
        if k == 5000 {
            range.bumpless_start(1.0);
        }
        let surfaces = Surfaces {
            moment_per_rad: aircraft.surface_moment_per_rad(20.0 + (t * 0.1).sin()),
            travel_rad: travel,
        };
        let eta = Vector3::new(0.1 * t.sin(), 0.2 * t.cos(), 0.5 * (0.3 * t).sin());
        let out = attitude_law(
            &gains,
            black_box(&eta),
            &Vector3::new(0.1, -0.2, 0.3),
            &Vector3::new(0.0, altitude.pitch_setpoint(50.0, 49.0, 0.1, 0.01), 0.0),
            &inertia,
            &surfaces,
        );
        acc += out.aileron_rad + heading.roll_setpoint(1.0, eta[0], 7.0);
        acc += airspeed.thrust(7.0, 6.8, 0.01);
    }
    COUNTING.with(|c| c.set(false));
    let allocations = COUNT.load(Ordering::SeqCst) - before;
    assert!(black_box(acc).is_finite());
    assert_eq!(
        allocations, 0,
        "the control loop allocated {allocations} times"
    );
    assert_eq!(range.nonfinite_count(), 0);
    assert!(prefilter.nonfinite_count() > 0);
    // The counter works.
    let before = COUNT.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    drop(black_box(vec![0u8; 32]));
    assert!(COUNT.load(Ordering::SeqCst) > before);
}
