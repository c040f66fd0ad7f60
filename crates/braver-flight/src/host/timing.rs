//! The loop's timing report: every cycle's wake-up lateness and compute time into fixed-bucket
//! histograms (no allocation, constant time per sample), overruns counted, and percentiles at
//! the end.
//!
//! Buckets are 1 µs wide up to 1 ms and then 100 µs wide up to 100 ms (beyond is counted in the
//! last bucket with the true maximum kept apart), so p50/p99/p99.9 are exact to 1 µs where a
//! real-time loop lives, and the tail is still located.

const FINE_BUCKETS: usize = 1000; // 0..1 ms in 1 µs
const COARSE_BUCKETS: usize = 990; // 1..100 ms in 100 µs
const BUCKETS: usize = FINE_BUCKETS + COARSE_BUCKETS + 1;

/// A histogram of durations in nanoseconds.
#[derive(Debug, Clone)]
pub struct Histogram {
    counts: Box<[u64; BUCKETS]>,
    total: u64,
    max_ns: u64,
    sum_ns: u128,
}

impl Default for Histogram {
    fn default() -> Self {
        Self {
            counts: Box::new([0; BUCKETS]),
            total: 0,
            max_ns: 0,
            sum_ns: 0,
        }
    }
}

fn bucket(ns: u64) -> usize {
    let us = ns / 1000;
    if us < FINE_BUCKETS as u64 {
        us as usize
    } else {
        (FINE_BUCKETS + ((us - 1000) / 100) as usize).min(BUCKETS - 1)
    }
}

/// Upper edge of a bucket, ns.
fn upper_ns(b: usize) -> u64 {
    if b < FINE_BUCKETS {
        (b as u64 + 1) * 1000
    } else {
        1_000_000 + (b - FINE_BUCKETS + 1) as u64 * 100_000
    }
}

impl Histogram {
    /// Adds one sample (allocation-free).
    pub fn record(&mut self, ns: u64) {
        self.counts[bucket(ns)] += 1;
        self.total += 1;
        self.max_ns = self.max_ns.max(ns);
        self.sum_ns += u128::from(ns);
    }

    /// Samples recorded.
    pub fn count(&self) -> u64 {
        self.total
    }

    /// The largest sample, ns.
    pub fn max_ns(&self) -> u64 {
        self.max_ns
    }

    /// The mean, ns (0 when empty).
    pub fn mean_ns(&self) -> f64 {
        if self.total == 0 {
            0.0
        } else {
            self.sum_ns as f64 / self.total as f64
        }
    }

    /// The `q`-quantile (0..=1), ns: the upper edge of the bucket it falls in, never above the
    /// maximum (0 when empty).
    pub fn quantile_ns(&self, q: f64) -> u64 {
        if self.total == 0 {
            return 0;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.total as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (b, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                // The overflow bucket has no upper edge: its samples are told by the maximum.
                if b == BUCKETS - 1 {
                    return self.max_ns;
                }
                return upper_ns(b).min(self.max_ns);
            }
        }
        self.max_ns
    }

    /// The summary printed and logged: count, p50, p99, p99.9, max, in µs.
    pub fn summary(&self) -> Summary {
        let us = |ns: u64| ns as f64 / 1000.0;
        Summary {
            count: self.total,
            p50_us: us(self.quantile_ns(0.5)),
            p99_us: us(self.quantile_ns(0.99)),
            p999_us: us(self.quantile_ns(0.999)),
            max_us: us(self.max_ns),
        }
    }
}

/// Percentiles of a histogram, µs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Samples.
    pub count: u64,
    /// Median, µs.
    pub p50_us: f64,
    /// 99th percentile, µs.
    pub p99_us: f64,
    /// 99.9th percentile, µs.
    pub p999_us: f64,
    /// Largest, µs.
    pub max_us: f64,
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} cycles: p50 {:.0} µs, p99 {:.0} µs, p99.9 {:.0} µs, max {:.0} µs",
            self.count, self.p50_us, self.p99_us, self.p999_us, self.max_us
        )
    }
}

/// Timing of a run of the loop.
#[derive(Debug, Clone, Default)]
pub struct LoopTimingReport {
    /// Wake-up lateness: how long after its deadline each cycle started, ns.
    pub lateness: Histogram,
    /// Compute time of each cycle, ns.
    pub compute: Histogram,
    /// Cycles whose work ended past the next deadline.
    pub overruns: u64,
    /// Periods skipped because the loop woke too late for them.
    pub missed_periods: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_exact_to_a_microsecond_below_a_millisecond() {
        let mut h = Histogram::default();
        for us in 1..=1000u64 {
            h.record(us * 1000 - 500);
        }
        assert_eq!(h.count(), 1000);
        assert_eq!(h.quantile_ns(0.5), 500_000);
        assert_eq!(h.quantile_ns(0.99), 990_000);
        assert_eq!(h.quantile_ns(0.999), 999_000);
        assert_eq!(h.max_ns(), 999_500);
        assert_eq!(h.quantile_ns(1.0), 999_500);
    }

    #[test]
    fn the_tail_beyond_a_millisecond_is_located_and_the_max_kept() {
        let mut h = Histogram::default();
        for _ in 0..999 {
            h.record(40_000);
        }
        h.record(250_000_000); // a quarter-second stall, beyond the last bucket
        let s = h.summary();
        assert_eq!(s.p50_us, 41.0);
        assert_eq!(s.p99_us, 41.0);
        assert_eq!(s.max_us, 250_000.0);
        assert_eq!(h.quantile_ns(1.0), 250_000_000);
        let mut h = Histogram::default();
        h.record(1_234_567);
        assert_eq!(h.quantile_ns(0.5), 1_234_567); // the bucket's edge, capped by the max
        assert_eq!(Histogram::default().quantile_ns(0.5), 0);
    }
}
