//! The one random generator of every simulated flight, and the one place it is seeded.
//!
//! A seed has to be the same flight on every machine the simulator runs on: the developer's
//! x86_64, the onboard computer's aarch64 or armv7. rand's `SmallRng` is not: it is
//! Xoshiro256++ on 64-bit targets and Xoshiro128++ on 32-bit ones, and rand may change it in
//! any release. [`SimRng`] names the algorithm instead: Xoshiro256++ (Blackman and Vigna,
//! "Scrambled linear pseudorandom number generators", ACM TOMS 2021) from `rand_xoshiro`, a
//! 64-bit generator whose output is defined on every target. It was chosen over PCG64 because it
//! is exactly what `SmallRng` was on 64-bit machines, seeded the same way (SplitMix64 expands the
//! `u64` seed), so every seed's flight on x86_64 is unchanged by the switch, and only the 32-bit
//! targets, which disagreed with it, move.
//!
//! ```
//! use braver_dynamics::seeded::sim_rng;
//! use rand::Rng;
//! let (mut a, mut b) = (sim_rng(7), sim_rng(7));
//! assert_eq!(a.random::<u64>(), b.random::<u64>());
//! ```

use rand::SeedableRng;

/// The simulator's random generator: Xoshiro256++, the same stream on every target.
pub type SimRng = rand_xoshiro::Xoshiro256PlusPlus;

/// The generator of a seed: SplitMix64 expands the seed into the 256-bit state (the method
/// the generator's authors recommend), so nearby seeds give unrelated streams.
pub fn sim_rng(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngCore;

    /// The first outputs of seed 0, checked against the reference: SplitMix64 from 0 gives the
    /// state, and Xoshiro256++'s first output is rotl(s0 + s3, 23) + s0.
    #[test]
    fn seed_zero_is_splitmix64_then_xoshiro256plusplus() {
        let mut sm = 0u64;
        let mut state = [0u64; 4];
        for s in &mut state {
            sm = sm.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = sm;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            *s = z ^ (z >> 31);
        }
        let first = state[0]
            .wrapping_add(state[3])
            .rotate_left(23)
            .wrapping_add(state[0]);
        assert_eq!(sim_rng(0).next_u64(), first);
    }

    /// The stream is a pure function of the seed, and nearby seeds differ.
    #[test]
    fn a_seed_is_one_stream() {
        let stream = |seed| {
            let mut rng = sim_rng(seed);
            [(); 8].map(|()| rng.next_u64())
        };
        assert_eq!(stream(1), stream(1));
        assert!(stream(1).iter().zip(&stream(2)).all(|(x, y)| x != y));
    }
}
