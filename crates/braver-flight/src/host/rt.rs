//! Real-time set-up and the loop's clock: memory locked (mlockall), SCHED_FIFO at a priority,
//! optional CPU pinning, and periodic wake-ups at absolute deadlines on CLOCK_MONOTONIC
//! (clock_nanosleep with TIMER_ABSTIME), as cyclictest does.
//!
//! Absolute deadlines do not drift: a late wake-up shortens the next sleep instead of pushing
//! every later cycle. Without the privilege (CAP_SYS_NICE for the scheduler, CAP_IPC_LOCK or a
//! large enough RLIMIT_MEMLOCK for the lock) each step is reported once with the missing
//! capability, and the loop runs anyway at normal priority.

use nix::sys::mman::{MlockAllFlags, mlockall};
use nix::sys::time::TimeSpec;
use nix::time::{ClockId, ClockNanosleepFlags, clock_gettime, clock_nanosleep};

/// What the real-time set-up asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RtConfig {
    /// SCHED_FIFO priority 1..=99; 0 keeps the normal scheduler.
    pub priority: u8,
    /// CPU to pin the loop's thread to, if any.
    pub cpu: Option<u16>,
    /// Lock all current and future memory (no page faults in the loop).
    pub lock_memory: bool,
    /// Hold the CPUs out of deep idle states (PM QoS: 0 written to /dev/cpu_dma_latency for
    /// as long as the program runs), as cyclictest does; deep C-states add tens of µs to every
    /// wake-up.
    pub cpu_dma_latency_zero: bool,
    /// SCHED_FIFO priority of the I/O threads that serve the ports (below `priority`, so they
    /// never preempt the loop; above every normal thread, so a compile does not delay the
    /// data); 0 runs them at normal priority.
    pub io_priority: u8,
}

impl RtConfig {
    /// How the ports' I/O threads run.
    pub fn io_policy(&self) -> ThreadPolicy {
        if self.io_priority == 0 || self.priority == 0 {
            ThreadPolicy::Normal
        } else {
            ThreadPolicy::Fifo(self.io_priority.min(self.priority.saturating_sub(1)).max(1))
        }
    }
}

impl Default for RtConfig {
    fn default() -> Self {
        Self {
            io_priority: 70,
            priority: 80,
            cpu: None,
            lock_memory: true,
            cpu_dma_latency_zero: true,
        }
    }
}

/// What the set-up achieved, each step with why not.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct RtStatus {
    /// Memory locked, or why not.
    pub memory_locked: Result<(), String>,
    /// SCHED_FIFO at the priority, or why not.
    pub fifo: Result<u8, String>,
    /// Pinned to the CPU, or why not (Ok(None): not asked).
    pub pinned: Result<Option<u16>, String>,
    /// CPUs held out of deep idle (Ok(false): not asked), or why not.
    pub idle_states_held: Result<bool, String>,
}

impl RtStatus {
    /// One line per step that did not succeed, naming the missing capability.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if let Err(e) = &self.memory_locked {
            w.push(format!(
                "memory not locked ({e}): needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK; page faults may delay the loop"
            ));
        }
        if let Err(e) = &self.fifo {
            w.push(format!(
                "not real-time ({e}): SCHED_FIFO needs CAP_SYS_NICE (setcap cap_sys_nice,cap_ipc_lock+ep, or root); running at normal priority"
            ));
        }
        if let Err(e) = &self.pinned {
            w.push(format!("not pinned to a CPU ({e})"));
        }
        if let Err(e) = &self.idle_states_held {
            w.push(format!(
                "CPUs may enter deep idle states ({e}): writing /dev/cpu_dma_latency needs root; wake-ups may be later"
            ));
        }
        w
    }
}

/// Applies `config` to the calling thread (and the process's memory).
pub fn set_up(config: &RtConfig) -> RtStatus {
    // The process's CPU set before this thread is pinned: what the other threads get back.
    let _ = allowed_cpus();
    let memory_locked = if config.lock_memory {
        mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE)
            .map_err(|e| e.desc().to_string())
    } else {
        Ok(())
    };
    let fifo = if config.priority == 0 {
        Err("priority 0 asked".to_string())
    } else {
        set_fifo(config.priority)
    };
    let pinned = match config.cpu {
        None => Ok(None),
        Some(cpu) => pin(cpu).map(|()| Some(cpu)),
    };
    let idle_states_held = if config.cpu_dma_latency_zero {
        hold_idle_states().map(|()| true)
    } else {
        Ok(false)
    };
    RtStatus {
        memory_locked,
        fifo,
        pinned,
        idle_states_held,
    }
}

/// The PM QoS request stays in force while its file is open: for the rest of the process.
static PM_QOS: std::sync::OnceLock<std::fs::File> = std::sync::OnceLock::new();

fn hold_idle_states() -> Result<(), String> {
    use std::io::Write;
    if PM_QOS.get().is_some() {
        return Ok(());
    }
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/cpu_dma_latency")
        .map_err(|e| e.to_string())?;
    // The kernel reads a binary 32-bit latency in µs.
    f.write_all(&0i32.to_ne_bytes())
        .map_err(|e| e.to_string())?;
    let _ = PM_QOS.set(f);
    Ok(())
}

/// Back to the normal scheduler for the calling thread (for `--timing-test`'s comparison).
pub fn set_normal() -> Result<(), String> {
    set_scheduler(libc::SCHED_OTHER, 0)
}

/// The calling thread's scheduling policy and priority. pthread_setschedparam, not
/// sched_setscheduler: musl's sched_setscheduler always fails with ENOSYS (Linux's system call
/// acts on one thread, not the process POSIX names), and the static onboard binaries are musl;
/// on the thread itself both C libraries make the same system call.
fn set_scheduler(policy: libc::c_int, priority: libc::c_int) -> Result<(), String> {
    // SAFETY: sched_param is plain integers (on musl also SCHED_SPORADIC's timespecs of
    // integers, which Linux ignores), for which all-zero bytes are a valid value.
    let mut param: libc::sched_param = unsafe { std::mem::zeroed() };
    param.sched_priority = priority;
    // SAFETY: `param` is a valid, initialised sched_param that outlives the call, and
    // pthread_self() names the calling thread, which is alive; the call only reads the struct.
    let r = unsafe { libc::pthread_setschedparam(libc::pthread_self(), policy, &param) };
    if r == 0 {
        Ok(())
    } else {
        // pthread functions return the error number instead of setting errno.
        Err(nix::errno::Errno::from_raw(r).desc().to_string())
    }
}

fn set_fifo(priority: u8) -> Result<u8, String> {
    let priority = priority.clamp(1, 99);
    set_scheduler(libc::SCHED_FIFO, i32::from(priority)).map(|()| priority)
}

fn pin(cpu: u16) -> Result<(), String> {
    let mut set = nix::sched::CpuSet::new();
    set.set(usize::from(cpu))
        .map_err(|e| format!("CPU {cpu}: {}", e.desc()))?;
    nix::sched::sched_setaffinity(nix::unistd::Pid::from_raw(0), &set)
        .map_err(|e| format!("CPU {cpu}: {}", e.desc()))
}

/// Now on CLOCK_MONOTONIC, ns.
pub fn monotonic_ns() -> u64 {
    // CLOCK_MONOTONIC cannot fail on Linux with a valid clock id.
    clock_gettime(ClockId::CLOCK_MONOTONIC).map_or(0, |t| {
        (t.tv_sec() as u64).saturating_mul(1_000_000_000) + t.tv_nsec() as u64
    })
}

/// Sleeps until the absolute CLOCK_MONOTONIC time `deadline_ns` (returns at once if it has
/// passed; a signal interrupts the sleep, which the caller sees as an early return).
pub fn sleep_until(deadline_ns: u64) {
    let ts = TimeSpec::new(
        (deadline_ns / 1_000_000_000) as libc::time_t,
        (deadline_ns % 1_000_000_000) as libc::c_long,
    );
    let _ = clock_nanosleep(
        ClockId::CLOCK_MONOTONIC,
        ClockNanosleepFlags::TIMER_ABSTIME,
        &ts,
    );
}

/// A periodic schedule of absolute deadlines.
#[derive(Debug, Clone, Copy)]
pub struct Periodic {
    period_ns: u64,
    next_ns: u64,
}

impl Periodic {
    /// Deadlines every `period_ns`, the first one period after `start_ns`.
    pub fn new(start_ns: u64, period_ns: u64) -> Self {
        Self {
            period_ns,
            next_ns: start_ns + period_ns,
        }
    }

    /// The next deadline, ns.
    pub fn next_deadline_ns(&self) -> u64 {
        self.next_ns
    }

    /// Sleeps to the next deadline and says how it went. A cycle so late that whole periods
    /// were missed skips them rather than running a burst of catch-up cycles, and counts them
    /// in [`Wake::missed`], so that the caller's overrun accounting sees a stall.
    pub fn wait(&mut self) -> Wake {
        sleep_until(self.next_ns);
        let now = monotonic_ns();
        let deadline_ns = self.next_ns;
        let late_ns = now.saturating_sub(deadline_ns);
        self.next_ns += self.period_ns;
        let mut missed = 0;
        if now >= self.next_ns {
            missed = (now - self.next_ns) / self.period_ns + 1;
            self.next_ns += missed * self.period_ns;
        }
        Wake {
            deadline_ns,
            late_ns,
            missed,
        }
    }
}

/// One wake-up of [`Periodic::wait`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Wake {
    /// The deadline this wake-up serves, ns on CLOCK_MONOTONIC.
    pub deadline_ns: u64,
    /// How long after it the thread woke, ns.
    pub late_ns: u64,
    /// Whole periods after this one that had passed by the wake-up and are skipped (no cycle
    /// runs for them).
    pub missed: u64,
}

/// How a thread other than the control loop's is scheduled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThreadPolicy {
    /// The normal time-sharing scheduler (SCHED_OTHER), on every CPU the process may use.
    Normal,
    /// SCHED_FIFO at a priority below the loop's, for a thread that must be timely (the I/O
    /// threads that feed and drain the loop).
    Fifo(u8),
}

/// Sets the calling thread's scheduler and CPU set to `policy`. A thread inherits both from
/// the thread that spawned it, so every thread of the onboard program says explicitly what it
/// runs at instead of inheriting the loop's SCHED_FIFO priority and CPU pin.
pub fn apply(policy: ThreadPolicy) -> Result<(), String> {
    let all = allowed_cpus();
    if let Some(set) = all {
        nix::sched::sched_setaffinity(nix::unistd::Pid::from_raw(0), &set)
            .map_err(|e| format!("CPU set: {}", e.desc()))?;
    }
    match policy {
        ThreadPolicy::Normal => set_normal(),
        ThreadPolicy::Fifo(p) => set_fifo(p).map(|_| ()),
    }
}

/// The CPUs the process was allowed when first asked (before any pinning).
fn allowed_cpus() -> Option<nix::sched::CpuSet> {
    static CPUS: std::sync::OnceLock<Option<nix::sched::CpuSet>> = std::sync::OnceLock::new();
    *CPUS.get_or_init(|| {
        // The process's own mask: the main thread's, read from the kernel by pid.
        let pid = nix::unistd::Pid::from_raw(std::process::id() as i32);
        nix::sched::sched_getaffinity(pid).ok()
    })
}

/// One thread of this process and how it is scheduled.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct ThreadInfo {
    /// The thread's id.
    pub tid: i32,
    /// Its name (at most 15 bytes, as the kernel keeps it).
    pub name: String,
    /// `fifo`, `rr`, `other`, `batch` or `idle`.
    pub policy: &'static str,
    /// Its real-time priority (0 for the normal policies).
    pub priority: i32,
}

/// Every thread of this process, read from `/proc/self/task`.
pub fn threads() -> Vec<ThreadInfo> {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return Vec::new();
    };
    let mut out: Vec<ThreadInfo> = dir
        .flatten()
        .filter_map(|e| {
            let tid: i32 = e.file_name().to_str()?.parse().ok()?;
            let name = std::fs::read_to_string(e.path().join("comm")).ok()?;
            let (policy, priority) = policy_of(tid)?;
            Some(ThreadInfo {
                tid,
                name: name.trim_end().to_string(),
                policy: match policy {
                    libc::SCHED_FIFO => "fifo",
                    libc::SCHED_RR => "rr",
                    libc::SCHED_BATCH => "batch",
                    libc::SCHED_IDLE => "idle",
                    _ => "other",
                },
                priority,
            })
        })
        .collect();
    out.sort_by_key(|t| t.tid);
    out
}

/// Thread `tid`'s scheduler policy (`libc::SCHED_OTHER`, `libc::SCHED_FIFO`, …) and real-time
/// priority, of this process or any other (0: the calling thread), from its `/proc` stat line
/// (fields 41 and 40): musl has no sched_getscheduler, and the kernel's own record needs none.
pub fn policy_of(tid: i32) -> Option<(i32, i32)> {
    let path = if tid == 0 {
        "/proc/thread-self/stat".to_string()
    } else {
        format!("/proc/{tid}/stat")
    };
    let stat = std::fs::read_to_string(path).ok()?;
    // The command may hold spaces and parentheses: the fields start after the last ')'.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    // `fields[0]` is field 3 (the state).
    let priority = fields.get(40 - 3)?.parse().ok()?;
    let policy = fields.get(41 - 3)?.parse().ok()?;
    Some((policy, priority))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_thread_reads_back_its_policy() {
        let t = std::thread::Builder::new()
            .name("rt-probe".into())
            .spawn(|| {
                let me = policy_of(0);
                let listed = threads().into_iter().find(|t| t.name == "rt-probe");
                (me, listed)
            })
            .unwrap();
        let (me, listed) = t.join().unwrap();
        assert_eq!(me, Some((libc::SCHED_OTHER, 0)));
        let listed = listed.expect("the probe among the process's threads");
        assert_eq!((listed.policy, listed.priority), ("other", 0));
    }

    #[test]
    fn deadlines_are_absolute_and_missed_periods_are_skipped() {
        let start = monotonic_ns();
        let mut p = Periodic::new(start, 1_000_000);
        let mut last = start;
        for k in 1..=20u64 {
            let deadline = p.wait().deadline_ns;
            assert!(monotonic_ns() >= deadline);
            // Either the next period, or a later one after a missed stretch: never drifted off
            // the grid.
            assert_eq!((deadline - start) % 1_000_000, 0, "cycle {k}");
            assert!(deadline > last || k == 1);
            last = deadline;
        }
        // A deadline far in the past: one wait returns at once and skips ahead onto the grid.
        let mut p = Periodic::new(start, 1_000_000);
        std::thread::sleep(std::time::Duration::from_millis(5));
        let w = p.wait();
        // At least the four whole periods after the first one had passed, and they are
        // counted, not hidden.
        assert!(w.missed >= 4, "{w:?}");
        assert_eq!(w.deadline_ns, start + 1_000_000);
        assert_eq!(p.next_deadline_ns(), start + (w.missed + 2) * 1_000_000);
        assert!(p.next_deadline_ns() > monotonic_ns() - 1_000_000);
        assert_eq!((p.next_deadline_ns() - start) % 1_000_000, 0);
    }

    #[test]
    fn set_up_reports_each_step_and_names_the_capability() {
        let status = set_up(&RtConfig {
            priority: 0,
            cpu: Some(0),
            lock_memory: false,
            cpu_dma_latency_zero: false,
            io_priority: 0,
        });
        assert_eq!(status.memory_locked, Ok(()));
        assert!(status.fifo.is_err());
        assert_eq!(status.pinned, Ok(Some(0)));
        assert_eq!(status.idle_states_held, Ok(false));
        let w = status.warnings();
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("CAP_SYS_NICE"), "{w:?}");
        // A CPU that does not exist is an error, not a panic.
        let status = set_up(&RtConfig {
            priority: 0,
            cpu: Some(4095),
            lock_memory: false,
            cpu_dma_latency_zero: false,
            io_priority: 0,
        });
        assert!(status.pinned.is_err());
    }
}
