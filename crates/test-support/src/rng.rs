//! Small seeded generators (deterministic, no dependency; not for cryptography): the same
//! seed gives the same draws on every run and platform, so a test's cases are fixed and a
//! failure is reproducible. The state is the seed itself, as in the tests' former copies,
//! so their draws are unchanged.

/// xorshift64* (Vigna 2016): the state is shifted and multiplied; a zero state stays zero,
/// so seed it with a non-zero value.
#[derive(Debug, Clone)]
pub struct XorShift64Star(pub u64);

impl XorShift64Star {
    /// The next 64 random bits.
    // The name the tests' copies used; an (endless) Iterator would add nothing.
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A whole number in `0..n` (`0..1` for `n = 0`), by the remainder.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// One of `items` (panics on an empty slice).
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        assert!(!items.is_empty(), "pick from an empty slice");
        &items[self.below(items.len())]
    }
}

/// The linear congruential generator with Knuth's MMIX constants; a draw is the top 53
/// bits of the new state.
#[derive(Debug, Clone)]
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xorshift64star_gives_the_published_sequence() {
        // Vigna's xorshift64* (shifts 12, 25, 27; multiplier 2685821657736338717), by hand
        // for the seed 1: state 1 -> 1 ^ (1 << 25) = 33554433 -> 33554433 ^ (33554433 >> 27) =
        // 33554433 (nothing above bit 26); the output is that times the multiplier.
        let mut g = XorShift64Star(1);
        assert_eq!(g.next(), 33554433u64.wrapping_mul(2685821657736338717));
        assert_eq!(g.0, 33554433);
        // A zero state is a fixed point (why the seed must not be 0).
        let mut z = XorShift64Star(0);
        assert_eq!((z.next(), z.next()), (0, 0));
    }

    #[test]
    fn draws_stay_in_their_ranges_and_cover_them() {
        let mut g = XorShift64Star(20261222);
        let mut seen = [0usize; 7];
        let (mut lo, mut hi) = (1.0f64, 0.0f64);
        for _ in 0..7000 {
            seen[g.below(7)] += 1;
            let u = g.unit();
            assert!((0.0..1.0).contains(&u));
            (lo, hi) = (lo.min(u), hi.max(u));
            let x = g.uniform(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&x));
        }
        assert!(seen.iter().all(|&n| (800..1200).contains(&n)), "{seen:?}");
        assert!(lo < 0.01 && hi > 0.99);
        assert_eq!(g.below(0), 0);
    }

    #[test]
    fn the_lcg_steps_with_the_mmix_constants() {
        let mut g = Lcg(0);
        let x = g.uniform(0.0, 1.0);
        assert_eq!(g.0, 1442695040888963407);
        assert_eq!(
            x,
            (1442695040888963407u64 >> 11) as f64 / (1u64 << 53) as f64
        );
        let mut a = Lcg(5);
        let mut b = Lcg(5);
        for _ in 0..100 {
            let y = a.uniform(-3.0, 4.0);
            assert!((-3.0..4.0).contains(&y));
            assert_eq!(y.to_bits(), b.uniform(-3.0, 4.0).to_bits());
        }
    }
}
