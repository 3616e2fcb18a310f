//! The global methods' random numbers, in one place so that every method
//! draws them alike.
//!
//! Two samplers ([`SamplerKind`]): Owen-scrambled Sobol points (Burley,
//! "Practical Hash-based Owen Scrambling", 2020) and independent numbers
//! from SplitMix64. Either way every number is a hash of a key (the seed,
//! the pixel, the sample index and the [`Decision`]) so that no state is
//! shared between pixels and an image is the same on any number of
//! threads; and sample `k` of a pixel is the same whether it is taken in
//! one render or in pass `k` of a progressive one.
//!
//! Each decision of a path draws its own four dimensions (SPEC.md 8.4
//! lists them). Sobol's sets are *padded*: every decision takes the first
//! four dimensions of the sequence, its index shuffled and its values
//! scrambled by a seed hashed from the pixel and the decision, so that each
//! decision is stratified over a pixel's samples in its own four
//! dimensions and independent of the others. Padding has no last
//! dimension; but past [`SOBOL_VERTICES`] a path's decisions draw hashed
//! numbers instead, which cost a tenth and lose next to nothing. The
//! sequence is 2¹⁶ points long; sample indices past it start another
//! scramble (each block of 2¹⁶ samples stratified in itself).

use std::cell::OnceCell;

use sobol_burley::parts::{
    Int4, hash as hash32, hash_int4, owen_scramble_int4_rev, owen_scramble_rev,
};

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

/// A hash of every word of `key`, in order.
fn hash(key: &[u64]) -> u64 {
    key.iter().fold(0, |h, &v| split_mix(h ^ v))
}

/// A SplitMix64 stream started from a hash of `key`.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(key: [u64; 4]) -> Self {
        Rng(hash(&key))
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

/// Where the Monte Carlo methods' numbers come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SamplerKind {
    /// Owen-scrambled Sobol points: each decision stratified over a
    /// pixel's samples (lower error for the same samples).
    #[default]
    Sobol,
    /// Independent uniform numbers: plain Monte Carlo, whose error the
    /// samples' variance estimates exactly.
    Independent,
}

impl SamplerKind {
    pub const ALL: [Self; 2] = [Self::Sobol, Self::Independent];

    pub fn name(self) -> &'static str {
        match self {
            Self::Sobol => "Sobol (Owen-scrambled)",
            Self::Independent => "independent",
        }
    }

    /// Whether the samples' variance over their count, plain Monte Carlo's
    /// error, only bounds this sampler's error: with Sobol points the true
    /// error is below it; with independent numbers it is the error.
    pub fn error_is_bound(self) -> bool {
        self == Self::Sobol
    }
}

/// One set of four dimensions a sample draws (SPEC.md 8.4 lists them).
/// `vertex` counts a path's surfaces from the camera's first hit (0) on;
/// `draw` tells apart several draws of one kind at a vertex (the light
/// samples and gather rays that photon mapping and ray tracing average).
/// The pairs that decide the most (points on the lights, directions) are
/// a set's first two dimensions, Sobol's best stratified pair, or its
/// last two beside another such pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Decision {
    /// The point over the pixel, and the point on the lights seen from the
    /// first hit.
    Pixel,
    /// The path tracer's bounce at `vertex`: the BRDF's direction there,
    /// and the point on the lights seen from the next vertex (one set, so
    /// that the one-bounce light is stratified in all four).
    Bounce { vertex: u32 },
    /// The path tracer's choices at `vertex`: the lobe (BRDF, mirror or
    /// glass), the BRDF's lobe (diffuse or glossy), Russian roulette.
    Choices { vertex: u32 },
    /// The `draw`-th light sample of a vertex (photon mapping and ray
    /// tracing average several): the point on the lights, and the emitter
    /// picked by the first.
    Light { vertex: u32, draw: u32 },
    /// The `draw`-th scatter of a vertex (photon mapping): the three
    /// numbers of [`super::brdf::Brdf::sample`] (its direction, then its
    /// lobe), and the lobe beside mirror and glass.
    Scatter { vertex: u32, draw: u32 },
    /// A photon's start: the point on an emitter and the source (draw 0),
    /// and its direction (draw 1, two dimensions used).
    Emission { draw: u32 },
}

impl Decision {
    /// A key no other decision has.
    fn key(self) -> u64 {
        let (kind, vertex, draw) = match self {
            Self::Pixel => (0, 0, 0),
            Self::Light { vertex, draw } => (1, vertex, draw),
            Self::Scatter { vertex, draw } => (2, vertex, draw),
            Self::Emission { draw } => (3, 0, draw),
            Self::Bounce { vertex } => (4, vertex, 0),
            Self::Choices { vertex } => (5, vertex, 0),
        };
        kind | u64::from(vertex) << 8 | u64::from(draw) << 36
    }
}

/// The numbers of one sample (of a pixel, or one photon): four for each
/// [`Decision`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sampler<'a> {
    kind: SamplerKind,
    /// A hash of the seed and the pixel (or the photon stream).
    key: u64,
    index: u32,
    /// The scrambles of the decisions [`Sequence`] keeps, where there is one.
    kept: Option<&'a [OnceCell<Scramble>; KEPT]>,
}

/// Sobol points a scramble: the longest sequence `sobol_burley` gives.
const SOBOL_POINTS: u32 = 1 << 16;

/// The path vertices whose decisions draw Sobol points; deeper ones draw
/// hashed numbers. A Sobol set costs about 50 ns, ten times a hash, and
/// stratifying what a deep bounce decides buys little: on the Cornell box
/// at 256 samples a pixel, Sobol at every vertex gave 0.53 of independent
/// sampling's MSE, at the first two 0.54, at the first alone 0.56.
pub const SOBOL_VERTICES: u32 = 2;

/// The decisions whose scrambles a [`Sequence`] keeps: the pixel, and the
/// path tracer's bounce and choices at each Sobol vertex.
const KEPT: usize = 1 + 2 * SOBOL_VERTICES as usize;

impl Decision {
    /// Where a [`Sequence`] keeps this decision's scramble, if it does.
    fn kept_at(self) -> Option<usize> {
        match self {
            Self::Pixel => Some(0),
            Self::Bounce { vertex } if vertex < SOBOL_VERTICES => Some(1 + vertex as usize),
            Self::Choices { vertex } if vertex < SOBOL_VERTICES => {
                Some((1 + SOBOL_VERTICES + vertex) as usize)
            }
            _ => None,
        }
    }

    /// Whether this decision is past the Sobol vertices (hashed numbers).
    fn is_deep(self) -> bool {
        match self {
            Self::Light { vertex, .. }
            | Self::Scatter { vertex, .. }
            | Self::Bounce { vertex }
            | Self::Choices { vertex } => vertex >= SOBOL_VERTICES,
            Self::Pixel | Self::Emission { .. } => false,
        }
    }
}

/// The samples of one pixel: its key hashed once, and the Sobol scrambles
/// of the decisions every path takes ([`KEPT`]), each made the first time
/// a sample asks for it and then kept for the pixel's other samples (a
/// scramble is most of a Sobol set's cost, and depends on the pixel and
/// the decision, not on the sample).
pub(crate) struct Sequence {
    kind: SamplerKind,
    key: u64,
    kept: [OnceCell<Scramble>; KEPT],
}

impl Sequence {
    pub(crate) fn new(kind: SamplerKind, key: [u64; 3]) -> Self {
        Self {
            kind,
            key: hash(&key),
            kept: Default::default(),
        }
    }

    /// Sample `index`: the numbers [`Sampler::new`] gives it.
    pub(crate) fn sample(&self, index: u32) -> Sampler<'_> {
        Sampler {
            kind: self.kind,
            key: self.key,
            index,
            kept: Some(&self.kept),
        }
    }
}

impl Sampler<'static> {
    /// Sample `index` of the sequence of `key` (the seed and the pixel).
    pub(crate) fn new(kind: SamplerKind, key: [u64; 3], index: u32) -> Self {
        Self {
            kind,
            key: hash(&key),
            index,
            kept: None,
        }
    }
}

impl Sampler<'_> {
    /// The four numbers in `[0, 1)` of `decision`.
    pub(crate) fn get(&self, decision: Decision) -> [f64; 4] {
        // Hashed only where needed: a kept scramble does not need it.
        let key = || split_mix(self.key ^ decision.key());
        match self.kind {
            SamplerKind::Sobol if !decision.is_deep() => {
                let block = self.index / SOBOL_POINTS;
                let scramble = || Scramble::new((split_mix(key() ^ u64::from(block)) >> 32) as u32);
                let index = self.index % SOBOL_POINTS;
                let point = match (self.kept, decision.kept_at()) {
                    // Kept for the first block, where nearly every sample is.
                    (Some(kept), Some(at)) if block == 0 => {
                        kept[at].get_or_init(scramble).point(index)
                    }
                    _ => scramble().point(index),
                };
                point.map(f64::from)
            }
            _ => {
                let mut rng = Rng(split_mix(key() ^ u64::from(self.index)));
                [rng.next(), rng.next(), rng.next(), rng.next()]
            }
        }
    }

    /// The `draw`-th of `draws` draws of one decision within this sample
    /// (the light samples or gather rays of one hit): sample
    /// `index · draws + draw` of the same sequence, so that the draws are
    /// stratified among themselves, not only each over the pixel's samples.
    pub(crate) fn nested(&self, draw: u32, draws: u32) -> Self {
        Self {
            index: self.index * draws + draw,
            ..*self
        }
    }

    /// Hashed numbers for draws that have no decision of their own (as
    /// many as they like, independent of every decision's).
    pub(crate) fn stream(&self, decision: Decision) -> Rng {
        Rng::new([self.key, decision.key(), self.index.into(), !0])
    }
}

/// `sobol_burley::sample_4d(index, 0, seed)`'s shuffle and scramble of
/// one seed: what its points depend on beside the index.
#[derive(Clone, Copy, Debug)]
struct Scramble {
    shuffle: u32,
    lanes: Int4,
}

impl Scramble {
    fn new(seed: u32) -> Self {
        // The crate's constants: the shuffle's and the scramble's seeds.
        let lanes_seed = seed.wrapping_mul(0x9c8f_2d3b);
        let lanes =
            [0x912f_69ba, 0x174f_18ab, 0x691e_72ca, 0xb40c_c1b8].map(|c: u32| lanes_seed ^ c);
        Self {
            shuffle: hash32(seed ^ 0x79c6_8e4a),
            lanes: hash_int4(lanes.into()),
        }
    }

    /// `sobol_burley::sample_4d(index, 0, seed)`, bit for bit, with the
    /// Sobol point of the shuffled index read from two tables instead of a
    /// loop over its bits: the loop was most of a path's sampling time.
    /// The point is linear (over XOR) in the index bits, so the top and
    /// the next byte of the 16-bit reversed index each index a table of
    /// 256 points.
    fn point(&self, index: u32) -> [f32; 4] {
        let shuffled = owen_scramble_rev(index.reverse_bits(), self.shuffle);
        let tables = sobol_tables();
        let (high, low) = (
            tables[0][(shuffled >> 24) as usize],
            tables[1][((shuffled >> 16) & 0xff) as usize],
        );
        let sobol: Int4 = [0, 1, 2, 3].map(|k| high[k] ^ low[k]).into();
        owen_scramble_int4_rev(sobol, self.lanes)
            .reverse_bits()
            .to_f32_norm()
    }
}

/// The first four Sobol dimensions of each byte of a reversed index: its
/// top byte (`[0]`) and the next (`[1]`), as `sobol_burley` computes them.
fn sobol_tables() -> &'static [[[u32; 4]; 256]; 2] {
    static TABLES: std::sync::OnceLock<[[[u32; 4]; 256]; 2]> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let point = |bits: u32| sobol_burley::parts::sobol_int4_rev(bits, 0).into();
        let mut tables = [[[0; 4]; 256]; 2];
        for b in 0..256u32 {
            tables[0][b as usize] = point(b << 24);
            tables[1][b as usize] = point(b << 16);
        }
        tables
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_give_sobol_burleys_points_bit_for_bit() {
        let mut rng = Rng::new([1, 2, 3, 4]);
        for index in (0..SOBOL_POINTS).step_by(7).chain([SOBOL_POINTS - 1]) {
            let seed = rng.next_u64() as u32;
            assert_eq!(
                Scramble::new(seed).point(index).map(f32::to_bits),
                sobol_burley::sample_4d(index, 0, seed).map(f32::to_bits),
                "index {index}, seed {seed}"
            );
        }
    }

    /// How many of `n` points of one decision fall in each of `n` equal
    /// cells of `[0, 1)²` (its first two dimensions).
    fn cells(kind: SamplerKind, n: u32) -> Vec<u32> {
        let side = (n as f64).sqrt() as usize;
        let mut counts = vec![0; side * side];
        for k in 0..n {
            let [u, v, ..] = Sampler::new(kind, [7, 3, 4], k).get(Decision::Pixel);
            counts[(v * side as f64) as usize * side + (u * side as f64) as usize] += 1;
        }
        counts
    }

    #[test]
    fn sobol_puts_one_point_in_each_cell_and_independent_numbers_do_not() {
        assert!(cells(SamplerKind::Sobol, 256).iter().all(|&c| c == 1));
        assert!(cells(SamplerKind::Independent, 256).iter().any(|&c| c != 1));
    }

    #[test]
    fn decisions_and_pixels_draw_different_numbers_and_a_sample_is_its_key_alone() {
        for kind in SamplerKind::ALL {
            let s = Sampler::new(kind, [1, 2, 3], 5);
            let light = s.get(Decision::Light { vertex: 0, draw: 0 });
            assert_ne!(light, s.get(Decision::Scatter { vertex: 0, draw: 0 }));
            assert_ne!(light, s.get(Decision::Light { vertex: 1, draw: 0 }));
            assert_ne!(light, s.get(Decision::Light { vertex: 0, draw: 1 }));
            let other_pixel = Sampler::new(kind, [1, 2, 4], 5);
            assert_ne!(
                light,
                other_pixel.get(Decision::Light { vertex: 0, draw: 0 })
            );
            assert_eq!(
                light,
                Sampler::new(kind, [1, 2, 3], 5).get(Decision::Light { vertex: 0, draw: 0 })
            );
            assert!(light.iter().all(|u| (0.0..1.0).contains(u)));
        }
    }

    #[test]
    fn a_pixels_sequence_gives_each_sample_the_numbers_a_sampler_of_its_own_does() {
        let decisions = [
            Decision::Pixel,
            Decision::Bounce { vertex: 0 },
            Decision::Choices { vertex: 1 },
            Decision::Bounce {
                vertex: SOBOL_VERTICES,
            },
            Decision::Light { vertex: 0, draw: 2 },
        ];
        for kind in SamplerKind::ALL {
            let sequence = Sequence::new(kind, [9, 4, 2]);
            // Past the first block too, where nothing is kept.
            for index in [0, 1, 2, 77, SOBOL_POINTS + 3, 1] {
                for decision in decisions {
                    assert_eq!(
                        sequence.sample(index).get(decision),
                        Sampler::new(kind, [9, 4, 2], index).get(decision),
                        "{kind:?}, sample {index}, {decision:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_draws_of_one_sample_are_stratified_among_themselves() {
        let sample = Sampler::new(SamplerKind::Sobol, [5, 6, 7], 3);
        let mut cells = [0; 16];
        for draw in 0..16 {
            let [u, v, ..] = sample
                .nested(draw, 16)
                .get(Decision::Light { vertex: 0, draw: 0 });
            cells[(v * 4.0) as usize * 4 + (u * 4.0) as usize] += 1;
        }
        assert_eq!(cells, [1; 16]);
        // Another sample's draws are others.
        let next = Sampler::new(SamplerKind::Sobol, [5, 6, 7], 4).nested(0, 16);
        assert_ne!(
            next.get(Decision::Light { vertex: 0, draw: 0 }),
            sample
                .nested(0, 16)
                .get(Decision::Light { vertex: 0, draw: 0 })
        );
    }

    #[test]
    fn past_the_sequence_another_scramble_begins() {
        let at = |k| Sampler::new(SamplerKind::Sobol, [0, 0, 0], k).get(Decision::Pixel);
        assert_ne!(at(3), at(3 + SOBOL_POINTS));
        // Each decision's numbers average a half over a block.
        let mean: f64 = (SOBOL_POINTS..SOBOL_POINTS + 1024)
            .map(|k| at(k)[2])
            .sum::<f64>()
            / 1024.0;
        assert!((mean - 0.5).abs() < 1e-3, "{mean}");
    }
}
