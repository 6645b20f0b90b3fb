//! A small, fast, seedable random number generator (SplitMix64, Steele, Lea & Flood 2014),
//! so that benchmarks and tests draw the same states on every machine.
//!
//! # Examples
//!
//! ```
//! use nullspace::rng::SplitMix64;
//! let model = nullspace::builtin::load("panda").unwrap();
//! let mut rng = SplitMix64::new(2024);
//! let q = model.random_configuration(&mut rng);
//! assert_eq!(q.len(), model.nq());
//! // the same seed draws the same configuration, on every machine
//! assert_eq!(q, model.random_configuration(&mut SplitMix64::new(2024)));
//! ```

/// SplitMix64: 64-bit state, full period, passes BigCrush; not cryptographic.
///
/// `state += 0x9E3779B97F4A7C15`, then the output is the state through the variant-13
/// mixer `z ^= z >> 30; z *= 0xBF58476D1CE4E5B9; z ^= z >> 27; z *= 0x94D049BB133111EB;
/// z ^= z >> 31`.
///
/// # Examples
///
/// ```
/// use nullspace::rng::SplitMix64;
/// let mut a = SplitMix64::new(42);
/// let mut b = SplitMix64::new(42);
/// assert_eq!(a.next_u64(), b.next_u64()); // same seed, same stream
/// let x = a.uniform(-1.0, 1.0);
/// assert!((-1.0..1.0).contains(&x));
/// ```
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator with the given seed.
    ///
    /// ```
    /// // the first output of SplitMix64 seeded with 0 (the reference implementation's)
    /// assert_eq!(nullspace::rng::SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    /// ```
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    ///
    /// ```
    /// let mut rng = nullspace::rng::SplitMix64::new(1);
    /// let (a, b) = (rng.next_u64(), rng.next_u64());
    /// assert_ne!(a, b);
    /// ```
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1): the top 53 bits of [`Self::next_u64`] times 2⁻⁵³.
    ///
    /// ```
    /// let mut rng = nullspace::rng::SplitMix64::new(7);
    /// assert!((0..1000).map(|_| rng.next_f64()).all(|x| (0.0..1.0).contains(&x)));
    /// ```
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi): `lo + (hi − lo) u` with u from [`Self::next_f64`].
    ///
    /// ```
    /// let mut rng = nullspace::rng::SplitMix64::new(7);
    /// let x = rng.uniform(2.0, 3.0);
    /// assert!((2.0..3.0).contains(&x));
    /// ```
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Uniform integer in [0, n) (n > 0; n = 0 gives 0).
    ///
    /// ```
    /// let mut rng = nullspace::rng::SplitMix64::new(1);
    /// assert!((0..100).all(|_| rng.below(6) < 6));
    /// ```
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_f64() * n as f64) as usize % n.max(1)
    }
}
