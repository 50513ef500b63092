//! The along-track extent of a magnet's crossings, learnt from the accepted ones.
//!
//! Input: the estimated travel from a crossing's first pattern to its last, m, and the bar's
//! step v·T, m. Output: whether the crossing is as long as a magnet makes it.
//!
//! A magnet's field is a disc of radius r, so its crossing lasts the longest fired chord,
//! between 2·√(r² − (pitch/2)²) and 2r, less up to two steps of the bar's sampling. A crossing
//! much longer than that is not one magnet: a steel plate or a stray field merged with it, whose
//! offset mixes the two and would move the filter by the plate's position (the fault suite's
//! `spurious-pattern-lab`, 60 mm against 22). The check needs no field radius: it learns the
//! mean extent of the accepted crossings (the first [`EXTENT_MIN_CROSSINGS`] are taken as they
//! come) and rejects a crossing longer than (1 + [`EXTENT_TOLERANCE`]) times it plus two steps.
//! The navigator teaches it only crossings that did not fire the bar's outermost sensors: there
//! the longest chord may be that sensor's, off its magnet, shorter than a magnet's extent.

/// A crossing may exceed the learnt extent by this ratio (the extent varies by about 10 % with
/// the offset for the paper's bar)…
pub const EXTENT_TOLERANCE: f64 = 0.5;

/// Accepted crossings before the extent is known.
pub const EXTENT_MIN_CROSSINGS: u32 = 2;

/// The extent is the mean of at most this many accepted crossings (then a running mean with
/// this weight's inverse).
const EXTENT_MEMORY: u32 = 20;

/// The learnt extent (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CrossingExtent {
    sum_m: f64,
    count: u32,
}

impl CrossingExtent {
    /// The learnt mean extent, m, once [`EXTENT_MIN_CROSSINGS`] crossings were accepted.
    pub fn mean_m(&self) -> Option<f64> {
        (self.count >= EXTENT_MIN_CROSSINGS).then(|| self.sum_m / f64::from(self.count))
    }

    /// Whether a crossing of `travel_m` is as long as a magnet makes it, with the bar stepping
    /// `step_m` (always, until the extent is known; never for a non-finite travel).
    pub fn plausible(&self, travel_m: f64, step_m: f64) -> bool {
        if !travel_m.is_finite() {
            return false;
        }
        match self.mean_m() {
            Some(mean_m) => travel_m <= (1.0 + EXTENT_TOLERANCE) * mean_m + 2.0 * step_m.max(0.0),
            None => true,
        }
    }

    /// Learns an accepted crossing's travel (a non-finite one is ignored).
    pub fn learn(&mut self, travel_m: f64) {
        if !travel_m.is_finite() || travel_m < 0.0 {
            return;
        }
        if self.count < EXTENT_MEMORY {
            self.sum_m += travel_m;
            self.count += 1;
        } else {
            self.sum_m += travel_m - self.sum_m / f64::from(self.count);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crossing_far_longer_than_the_learnt_extent_is_implausible() {
        let mut extent = CrossingExtent::default();
        // Unknown: anything finite goes.
        assert!(extent.plausible(0.5, 0.002));
        assert!(!extent.plausible(f64::NAN, 0.002));
        extent.learn(0.020);
        assert_eq!(extent.mean_m(), None);
        extent.learn(0.024);
        // Mean 22 mm: the limit is 1.5·22 + 2·2 = 37 mm by hand.
        assert!((extent.mean_m().unwrap() - 0.022).abs() < 1e-12);
        assert!(extent.plausible(0.0369, 0.002));
        assert!(!extent.plausible(0.0371, 0.002));
        // A 60 mm steel plate merged with a magnet (the fault suite's) is out.
        assert!(!extent.plausible(0.060, 0.002));
        // A coarser step widens the limit by two of them: 1.5·22 + 2·10 = 53 mm.
        assert!(extent.plausible(0.0529, 0.010));
    }

    #[test]
    fn the_extent_is_a_running_mean_once_its_memory_is_full() {
        let mut extent = CrossingExtent::default();
        for _ in 0..EXTENT_MEMORY {
            extent.learn(0.020);
        }
        extent.learn(0.040);
        // sum 0.4 + 0.04 − 0.4/20 = 0.42 over 20: 21 mm by hand.
        assert!((extent.mean_m().unwrap() - 0.021).abs() < 1e-12);
        extent.learn(f64::INFINITY);
        assert!((extent.mean_m().unwrap() - 0.021).abs() < 1e-12);
    }
}
