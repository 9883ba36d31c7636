//! FNV-1a (Fowler, Noll, Vo) over 64-bit words, little-endian bytes: the bit fingerprint
//! into which the solver tests fold every bit of a run (states, times, counters), so that
//! one pinned number per run shows that a refactoring changed no bit.

/// The hash so far; `Fnv::default()` starts at the offset basis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Folds in the eight bytes of `w`, low byte first.
    pub fn push(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// Folds in the bits of `v`.
    pub fn f(&mut self, v: f64) {
        self.push(v.to_bits())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_is_fnv1a_64_of_the_little_endian_bytes() {
        // The published FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c; of the eight bytes of the
        // word 0x61 ("a" and seven zeros), the same by hand from the definition.
        let mut by_hand: u64 = 0xcbf2_9ce4_8422_2325;
        by_hand = (by_hand ^ 0x61).wrapping_mul(0x100_0000_01b3);
        assert_eq!(by_hand, 0xaf63_dc4c_8601_ec8c);
        for _ in 0..7 {
            by_hand = by_hand.wrapping_mul(0x100_0000_01b3);
        }
        let mut h = Fnv::default();
        h.push(0x61);
        assert_eq!(h.0, by_hand);
        let mut g = Fnv::default();
        g.f(1.5);
        let mut k = Fnv::default();
        k.push(1.5f64.to_bits());
        assert_eq!(g, k);
    }
}
