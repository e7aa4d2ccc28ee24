//! Counter-based random numbers: every draw is a pure function of
//! (seed, step, particle index, stream), so the result does not depend on the order in which
//! particles are processed, hence not on the number of rayon threads.
//!
//! The hash is a chain of SplitMix64 finalisers (Steele, Lea & Flood 2014, "Fast splittable
//! pseudorandom number generators", OOPSLA; the finaliser is Stafford's "Mix13" variant of
//! MurmurHash3's fmix64). Each link `z ↦ mix(z ⊕ word)` is a bijection of 64-bit words, so two
//! counters that differ in one word give unrelated outputs. This is the same construction as
//! Philox/Threefry (Salmon et al. 2011, "Parallel random numbers: as easy as 1, 2, 3") with a
//! simpler round function; it passes the statistical tests of `tests/kpm_sampling.rs`, which is
//! all a particle method that averages over many draws needs.

/// Weyl increment of SplitMix64 (2⁶⁴/φ, odd).
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// Stafford's Mix13 finaliser of SplitMix64, applied after adding the Weyl increment.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(GOLDEN_GAMMA);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Which random number of a particle in a step is drawn. Distinct streams give independent
/// numbers for the same (step, particle).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// First uniform of the velocity sample.
    VelocityFirst = 1,
    /// Second uniform of the velocity sample (Box–Muller needs two).
    VelocitySecond = 2,
    /// The BGK decision "does this particle collide in this step".
    Collision = 3,
    /// First and second uniforms of the second velocity component's sample.
    VelocityYFirst = 4,
    VelocityYSecond = 5,
    /// First and second uniforms of the third velocity component's sample.
    VelocityZFirst = 6,
    VelocityZSecond = 7,
    /// DSMC (`dsmc.rs`): the randomised rounding of a cell's candidate count, keyed by cell.
    CandidateRounding = 8,
    /// DSMC: the first and second member of a candidate pair, keyed by (cell, candidate).
    PairFirst = 9,
    PairSecond = 10,
    /// DSMC: the acceptance test σg/(σg)_max of a candidate pair.
    Acceptance = 11,
    /// DSMC: the two angles of the post-collision relative velocity.
    ScatteringPolar = 12,
    ScatteringAzimuth = 13,
}

impl Stream {
    /// The two streams of velocity component `k` (0, 1, 2) of an equilibrium draw.
    pub const fn velocity_pair(k: usize) -> (Stream, Stream) {
        match k {
            0 => (Stream::VelocityFirst, Stream::VelocitySecond),
            1 => (Stream::VelocityYFirst, Stream::VelocityYSecond),
            _ => (Stream::VelocityZFirst, Stream::VelocityZSecond),
        }
    }
}

/// A seeded counter-based generator. Cheap to copy; it holds only the hashed seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CounterRng {
    key: u64,
}

impl CounterRng {
    pub fn new(seed: u64) -> Self {
        Self { key: mix(seed) }
    }

    /// 64 random bits for (step, particle, stream).
    #[inline]
    pub fn bits(&self, step: u64, particle: u64, stream: Stream) -> u64 {
        mix(mix(mix(self.key ^ step) ^ particle) ^ stream as u64)
    }

    /// A uniform number in the open interval (0, 1): the top 53 bits, offset by half a unit in
    /// the last place so that neither 0 (log 0 in Box–Muller) nor 1 can occur.
    #[inline]
    pub fn uniform(&self, step: u64, particle: u64, stream: Stream) -> f64 {
        ((self.bits(step, particle, stream) >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_counter_same_number_and_streams_differ() {
        let rng = CounterRng::new(7);
        assert_eq!(
            rng.bits(3, 11, Stream::Collision),
            CounterRng::new(7).bits(3, 11, Stream::Collision)
        );
        assert_ne!(
            rng.bits(3, 11, Stream::Collision),
            rng.bits(3, 11, Stream::VelocityFirst)
        );
        assert_ne!(
            rng.bits(3, 11, Stream::Collision),
            rng.bits(3, 12, Stream::Collision)
        );
        assert_ne!(
            rng.bits(3, 11, Stream::Collision),
            rng.bits(4, 11, Stream::Collision)
        );
        assert_ne!(
            rng.bits(3, 11, Stream::Collision),
            CounterRng::new(8).bits(3, 11, Stream::Collision)
        );
    }

    /// Mean 1/2 and variance 1/12 of n uniforms, each within 4 standard errors: the standard
    /// error of the mean is √(1/12)/√n, that of the mean of (U − 1/2)² is √(1/80 − 1/144)/√n.
    #[test]
    fn uniforms_have_the_moments_of_the_uniform_distribution() {
        let rng = CounterRng::new(2024);
        let n = 200_000u64;
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        for i in 0..n {
            let u = rng.uniform(5, i, Stream::VelocityFirst);
            assert!(u > 0.0 && u < 1.0);
            sum += u;
            sum_sq += (u - 0.5) * (u - 0.5);
        }
        let nf = n as f64;
        let mean_error = (sum / nf - 0.5).abs();
        let var_error = (sum_sq / nf - 1.0 / 12.0).abs();
        assert!(
            mean_error < 4.0 * (1.0f64 / 12.0).sqrt() / nf.sqrt(),
            "{mean_error}"
        );
        assert!(
            var_error < 4.0 * (1.0f64 / 80.0 - 1.0 / 144.0).sqrt() / nf.sqrt(),
            "{var_error}"
        );
    }

    /// Neighbouring particles are uncorrelated: the lag-1 correlation of 2·10⁵ uniforms is
    /// within 4/√n of zero (its standard error for independent draws is 1/√n).
    #[test]
    fn consecutive_particles_are_uncorrelated() {
        let rng = CounterRng::new(1);
        let n = 200_000u64;
        let mut c = 0.0;
        for i in 0..n {
            let a = rng.uniform(0, i, Stream::VelocityFirst) - 0.5;
            let b = rng.uniform(0, i + 1, Stream::VelocityFirst) - 0.5;
            c += a * b;
        }
        let correlation = c / n as f64 * 12.0;
        assert!(correlation.abs() < 4.0 / (n as f64).sqrt(), "{correlation}");
    }
}
