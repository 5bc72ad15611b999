//! Running checksum of the plant state's bits (FNV-1a over the IEEE-754 words): two runs with the
//! same parameters and the same commands give the same digest, bit for bit.

/// FNV-1a 64-bit accumulator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Digest(pub u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    /// Mix in one 64-bit word.
    pub fn add_u64(&mut self, x: u64) {
        for b in x.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Mix in the bits of an f64.
    pub fn add_f64(&mut self, x: f64) {
        self.add_u64(x.to_bits());
    }
}
