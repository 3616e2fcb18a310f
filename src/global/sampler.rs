//! The global methods' random numbers, in one place so that every method
//! draws them alike: SplitMix64, hashed from a key (the seed, the pixel, the
//! sample) so that no state is shared between pixels and an image is the
//! same on any number of threads.

const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64's step and output: a well-mixed 64-bit hash of `z`.
pub(crate) fn split_mix(z: u64) -> u64 {
    let mut z = z.wrapping_add(GOLDEN_GAMMA);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The top 53 bits of `z` as a number in `[0, 1)`.
pub(crate) fn unit_interval(z: u64) -> f64 {
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// A SplitMix64 stream started from a hash of `key`.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(key: [u64; 4]) -> Self {
        Rng(key.into_iter().fold(0, |h, v| split_mix(h ^ v)))
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        let out = split_mix(self.0);
        self.0 = self.0.wrapping_add(GOLDEN_GAMMA);
        out
    }

    /// Uniform in `[0, 1)`.
    pub(crate) fn next(&mut self) -> f64 {
        unit_interval(self.next_u64())
    }
}
