//! Deterministic randomness: a PCG32 stream for baking, and stateless integer hashes that the GPU mirrors bit for bit.
//!
//! Everything is integer arithmetic with wrapping, so the same seed gives the same
//! numbers on every machine; floats are made from the top 24 bits, exactly.

/// PCG32 (O'Neill 2014, XSH-RR), used for root placement.
#[derive(Clone, Debug)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

impl Pcg32 {
    /// A generator for `seed` on stream `stream`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = Pcg32 {
            state: 0,
            inc: (stream << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(seed);
        rng.next_u32();
        rng
    }

    /// The next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6364136223846793005).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1), 24-bit resolution.
    pub fn next_f32(&mut self) -> f32 {
        unit_f32(self.next_u32())
    }

    /// Uniform in [0, 1), 53-bit resolution.
    pub fn next_f64(&mut self) -> f64 {
        let hi = (self.next_u32() >> 5) as u64;
        let lo = (self.next_u32() >> 6) as u64;
        ((hi << 26) | lo) as f64 / (1u64 << 53) as f64
    }
}

/// The PCG hash (Jarzynski and Olano 2020): one u32 in, one well-mixed u32 out.
/// Mirrored in shaders/shared/hash.wgsl.
pub fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// Hash of (seed, guide, strand, salt): the per-strand random stream of interpolation.
pub fn strand_hash(seed: u32, guide: u32, strand: u32, salt: u32) -> u32 {
    pcg_hash(seed ^ pcg_hash(guide ^ pcg_hash(strand ^ pcg_hash(salt))))
}

/// Top 24 bits as a float in [0, 1), exactly representable.
pub fn unit_f32(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}
