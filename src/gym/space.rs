//! Gymnasium-style `Box` spaces.

use crate::error::{Error, Result};
use rand::{Rng, RngExt};

/// A box in ℝᵈ (Gymnasium `Box`, dtype float32): every entry i lies in [low\[i\], high\[i\]];
/// bounds may be ±∞ (unbounded entries).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpace {
    /// Lower bounds.
    pub low: Vec<f32>,
    /// Upper bounds.
    pub high: Vec<f32>,
}

impl BoxSpace {
    /// A box from its bounds; fails unless both have the same length, no bound is NaN,
    /// low ≤ high everywhere and no entry is pinned at ±∞.
    pub fn new(low: Vec<f32>, high: Vec<f32>) -> Result<Self> {
        let bad = low.len() != high.len()
            || low.iter().zip(&high).any(|(l, h)| l.is_nan() || h.is_nan() || l > h || (l == h && l.is_infinite()));
        if bad {
            return Err(Error::InvalidValue {
                what: "box space".into(),
                why: format!("bounds must have equal lengths and low ≤ high, got low {low:?} high {high:?}"),
            });
        }
        Ok(Self { low, high })
    }

    /// [−1, 1]ᵈ.
    pub fn unit(dim: usize) -> Self {
        Self { low: vec![-1.0; dim], high: vec![1.0; dim] }
    }

    /// The shape, `[d]`.
    pub fn shape(&self) -> [usize; 1] {
        [self.low.len()]
    }

    /// The number of entries d.
    pub fn dim(&self) -> usize {
        self.low.len()
    }

    /// The element type, as Gymnasium names it.
    pub fn dtype(&self) -> &'static str {
        "float32"
    }

    /// Whether `x` has d finite-or-bounded entries inside the box.
    pub fn contains(&self, x: &[f32]) -> bool {
        x.len() == self.dim() && x.iter().zip(self.low.iter().zip(&self.high)).all(|(v, (l, h))| *l <= *v && *v <= *h)
    }

    /// A uniform sample (an entry with one infinite bound is the finite bound plus or
    /// minus a half-normal draw; one with both infinite is N(0, 1)).
    pub fn sample(&self, rng: &mut impl Rng) -> Vec<f32> {
        self.low
            .iter()
            .zip(&self.high)
            .map(|(&l, &h)| match (l.is_finite(), h.is_finite()) {
                // In f64: h − l may overflow f32.
                (true, true) if l < h => rng.random_range(f64::from(l)..=f64::from(h)) as f32,
                (true, true) => l,
                (true, false) => l + normal(rng).abs(),
                (false, true) => h - normal(rng).abs(),
                (false, false) => normal(rng),
            })
            .collect()
    }
}

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut impl Rng) -> f32 {
    let u1: f32 = rng.random_range(f32::EPSILON..1.0);
    let u2: f32 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}
