//! VFH+ stage 3: the binary polar histogram with hysteresis (paper Eq. 26; ERRATA: the two
//! thresholds stop sectors flickering between free and blocked; distance weighting comes from
//! a and b of the primary histogram).
//!
//! H^b_k = 1 (blocked) if H^p_k > τ_high, 0 (free) if H^p_k < τ_low, else as before.

use super::polar::{PolarHistogram, MAX_SECTORS};

#[derive(Clone, Copy, Debug, PartialEq)]
/// Eq. 26: each sector blocked or free, with hysteresis between the thresholds.
pub struct BinaryHistogram {
    /// Blocked per sector (the first `sectors` entries).
    pub blocked: [bool; MAX_SECTORS],
    /// How many sectors.
    pub sectors: usize,
}

impl BinaryHistogram {
    /// All `sectors` free.
    pub fn free(sectors: usize) -> Self {
        Self { blocked: [false; MAX_SECTORS], sectors }
    }

    /// Applies Eq. 26 to `primary`, keeping the previous value between the thresholds.
    pub fn update(&mut self, primary: &PolarHistogram, low: f64, high: f64) {
        for (k, &value) in primary.as_slice().iter().enumerate() {
            if value > high {
                self.blocked[k] = true;
            } else if value < low {
                self.blocked[k] = false;
            }
        }
    }

    /// The sectors in use.
    pub fn as_slice(&self) -> &[bool] {
        &self.blocked[..self.sectors]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hysteresis_keeps_the_previous_state_between_thresholds() {
        let mut primary = PolarHistogram::zero(4);
        primary.values[..4].copy_from_slice(&[50.0, 150.0, 250.0, 150.0]);
        let mut b = BinaryHistogram::free(4);
        b.blocked[3] = true;
        b.update(&primary, 100.0, 200.0);
        assert_eq!(b.as_slice(), &[false, false, true, true]);
        // Sector 2 falls to 150: between the thresholds, it stays blocked; 0 falls below low.
        primary.values[2] = 150.0;
        b.update(&primary, 100.0, 200.0);
        assert_eq!(b.as_slice(), &[false, false, true, true]);
        primary.values[2] = 99.0;
        b.update(&primary, 100.0, 200.0);
        assert!(!b.blocked[2]);
    }
}
