use rand::rngs::SmallRng;
use rand::SeedableRng;

use super::Distribution;

/// SplitMix64 finaliser: a bijective 64-bit mixer.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Counter-based sampling: sample `k` of a run with seed `seed` is drawn from
/// a generator keyed by `(seed, k)` alone, so it is the same sample whoever
/// computes it, in whatever order, on however many threads or workers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CounterSampler {
    pub seed: u64,
}

impl CounterSampler {
    pub fn new(seed: u64) -> Self {
        Self { seed }
    }

    /// The generator of sample `k`.
    pub fn rng(&self, k: u64) -> SmallRng {
        SmallRng::seed_from_u64(mix64(
            mix64(self.seed) ^ k.wrapping_mul(0xD6E8_FEB8_6659_FD93),
        ))
    }

    /// Fills `out` with sample `k` of the parameters, drawn in their declared order.
    pub fn sample_into(&self, k: u64, dists: &[Distribution], out: &mut [f64]) {
        let mut rng = self.rng(k);
        for (o, d) in out.iter_mut().zip(dists) {
            *o = d.sample(&mut rng);
        }
    }

    /// Sample `k` of the parameters as a new vector.
    pub fn sample(&self, k: u64, dists: &[Distribution]) -> Vec<f64> {
        let mut out = vec![0.0; dists.len()];
        self.sample_into(k, dists, &mut out);
        out
    }
}
