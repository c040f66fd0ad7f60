//! A long simulation runs in fixed memory: [`braver_sim::run_streamed`] hands each sample to
//! its sink and keeps none, so the heap it holds at its peak does not grow with the flight's
//! length; the samples it streams are those [`braver_sim::run`] keeps; keeping them is refused
//! past the in-memory limit, with an error naming `duration_s`.

use braver_dynamics::Aircraft;
use braver_flight::Mode;
use braver_sim::MAX_DURATION_S;
use braver_sim::{Pilot, Sample, SimConfig, SimError, run, run_streamed};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Measuring;

thread_local! {
    // Per thread, so that the harness and concurrent tests do not add to the measured heap.
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn grew(bytes: isize) {
    LIVE.with(|live| {
        let now = live.get() + bytes;
        live.set(now);
        PEAK.with(|p| p.set(p.get().max(now)));
    });
}

// SAFETY: every call is forwarded unchanged to the system allocator, which upholds the
// GlobalAlloc contract; the counters are const-initialised thread-locals without destructors,
// so touching them never allocates or re-enters the allocator.
unsafe impl GlobalAlloc for Measuring {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grew(layout.size() as isize);
        // SAFETY: the caller's layout, forwarded to System.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        grew(-(layout.size() as isize));
        // SAFETY: ptr was allocated by System with this layout (through alloc above).
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        grew(new_size as isize - layout.size() as isize);
        // SAFETY: ptr and layout come from a previous System allocation, as the caller promises.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Measuring = Measuring;

/// The heap this thread held at its peak while `f` ran, above what it held before, bytes.
fn peak_heap_during(f: impl FnOnce()) -> isize {
    let before = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(before));
    f();
    PEAK.with(|p| p.get()) - before
}

/// A level flight on the sensors at 20 Hz physics, 10 Hz control (a coarse step keeps the
/// long runs of this test quick in a debug build; RK4 is stable there: the fastest root,
/// the roll mode at about −30 1/s, gives λ·dt = −1.5, inside its −2.78).
fn long_flight(duration_s: f64) -> SimConfig {
    SimConfig {
        duration_s,
        physics_rate_hz: 20,
        control_rate_hz: 10,
        turbulence_w20_mps: None,
        pilot: Pilot::Controller(Mode::Cruise {
            altitude_m: 50.0,
            heading_rad: 0.0,
            airspeed_mps: 7.0,
        }),
        ..SimConfig::default()
    }
}

#[test]
fn the_heap_of_a_streamed_flight_does_not_grow_with_its_length() {
    let aircraft = Aircraft::default();
    let mut peaks = Vec::new();
    for duration_s in [100.0, 1000.0] {
        let mut streamed = 0u64;
        let mut last_t = 0.0;
        let peak = peak_heap_during(|| {
            let result = run_streamed(
                &aircraft,
                &long_flight(duration_s),
                |_| {},
                &mut (),
                |s: &Sample| {
                    streamed += 1;
                    last_t = s.t_s;
                },
            )
            .unwrap();
            assert!(result.samples.is_empty());
        });
        assert_eq!(streamed, (duration_s * 10.0) as u64);
        assert!((last_t - (duration_s - 0.1)).abs() < 1e-9);
        peaks.push(peak);
    }
    // Kept, the ten times longer flight's 9 000 more samples would be 9 000 × size_of::<Sample>()
    // (about 2 MB) more; streamed, its peak heap is the same to within 4 KiB.
    eprintln!(
        "peak heap: {} B over 100 s, {} B over 1000 s",
        peaks[0], peaks[1]
    );
    let kept_extra = 9_000 * std::mem::size_of::<Sample>() as isize;
    assert!(kept_extra > 2_000_000);
    assert!(
        (peaks[1] - peaks[0]).abs() <= 4096,
        "peak heap {} B for 100 s, {} B for 1000 s",
        peaks[0],
        peaks[1]
    );
}

#[test]
fn streamed_samples_are_the_kept_ones() {
    let aircraft = Aircraft::default();
    let config = SimConfig {
        duration_s: 5.0,
        ..SimConfig::default()
    };
    let kept = run(&aircraft, &config).unwrap();
    let mut streamed = Vec::new();
    let result = run_streamed(&aircraft, &config, |_| {}, &mut (), |s| streamed.push(*s)).unwrap();
    assert_eq!(streamed, kept.samples);
    assert_eq!(result.final_state, kept.final_state);
    assert_eq!(result.events, kept.events);
}

#[test]
fn keeping_the_samples_of_a_flight_past_the_limit_is_refused_by_name() {
    let aircraft = Aircraft::default();
    let too_long = long_flight(MAX_DURATION_S + 1.0);
    match run(&aircraft, &too_long) {
        Err(SimError::Config(m)) => {
            assert!(m.contains("duration_s") && m.contains("3600"), "{m}")
        }
        other => panic!("expected a configuration error, got {other:?}"),
    }
    // Streamed, the same flight is fine to start (it is not flown here: 3601 s).
    let mut first = None;
    let mut hooks = StopAfterOneSecond;
    let e = run_streamed(
        &aircraft,
        &too_long,
        |_| {},
        &mut hooks,
        |s| {
            first.get_or_insert(s.t_s);
        },
    )
    .unwrap_err();
    assert!(matches!(e, SimError::Interrupted { t_s, .. } if (t_s - 1.0).abs() < 1e-9));
    assert_eq!(first, Some(0.0));
}

/// Stops a run at its first once-a-second check.
struct StopAfterOneSecond;

impl braver_sim::RunHooks for StopAfterOneSecond {
    fn interrupted(&mut self) -> bool {
        true
    }
}
