//! VFH+ stage 5: openings, candidate directions and the cost (paper Eqs. 32-35 with ERRATA).
//!
//! Inputs: the masked histogram (n sectors), the target sector k_t, the current heading's
//! sector k_θ = θ/α, the previously chosen sector (if any), `wide_opening_sectors` s_max and the
//! weights μ1 (target), μ2 (current), μ3 (previous). Output: the chosen direction, or
//! [`Steering::NoFreeDirection`] when every sector is blocked, never a silent default.
//!
//! Openings are runs of free sectors, found modulo n so that one across the ±180° seam is one
//! opening. With right border k_r and left border k_l (counter-clockwise from k_r): wider than
//! s_max sectors is wide, with candidates k_r + a, k_l − a and k_t if it lies between those
//! two; otherwise narrow, with its midpoint k_r + (width − 1)/2, taken modulo n
//! (an opening across the seam has its midpoint on the right side of it). Every free sector
//! open: the target alone. The cost g(c) = μ1 Δ(c, k_t) + μ2 Δ(c, k_θ) + μ3 Δ(c, k_prev), with
//! Δ(a, b) = min(|a − b|, n − |a − b|) (wrapping); the lowest wins, the first on a tie.
//!
//! The aim into a wide opening, a (`docs/avoidance.md`): VFH+ takes a = s_max/2 (8 sectors of
//! 5°, 40° inside the obstacle's enlarged edge), the default here; `wide_opening_aim_sectors`
//! sets it apart from s_max (at most s_max/2). A smaller aim passes closer, within the safety
//! distance the enlargement already holds, and so detours less; measured, it also brings the
//! robot near enough that phantom echoes lead it into contact, so it is not the default.

/// The outcome of a VFH+ cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Steering {
    /// Steer toward this sector's direction.
    Direction {
        /// The sector's index (direction k·α from world +x).
        sector: usize,
    },
    /// Every sector is blocked.
    NoFreeDirection,
}

/// Δ(a, b): the angular difference in sectors, wrapping around n.
pub fn sector_distance(a: usize, b: usize, n: usize) -> usize {
    let d = a.abs_diff(b) % n;
    d.min(n - d)
}

/// The weights of the cost function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostWeights {
    /// μ1: weight of the target's direction.
    pub target: f64,
    /// μ2: weight of the robot's heading.
    pub current: f64,
    /// μ3: weight of the last direction chosen.
    pub previous: f64,
}

/// Calls `f(k_r, width)` for every opening of free sectors.
pub fn openings(blocked: &[bool], mut f: impl FnMut(usize, usize)) {
    let n = blocked.len();
    let Some(start) = blocked.iter().position(|b| *b) else {
        return;
    };
    // Walk once round from a blocked sector, so that no opening is split at the seam.
    let mut k = 1;
    while k <= n {
        let index = (start + k) % n;
        if blocked[index] {
            k += 1;
            continue;
        }
        let mut width = 0;
        while k <= n && !blocked[(start + k) % n] {
            width += 1;
            k += 1;
        }
        f(index, width);
    }
}

/// Candidate directions of one opening (right border `k_r`, `width` sectors, of `n`; wide from
/// `s_max`; a wide one's border candidates `aim` sectors inside it, at most s_max/2), via `f`.
pub fn candidates(
    k_r: usize,
    width: usize,
    (n, s_max, aim): (usize, usize, usize),
    target: usize,
    mut f: impl FnMut(usize),
) {
    if width > s_max {
        let m = aim.min(s_max / 2);
        let c_right = (k_r + m) % n;
        let c_left = (k_r + width - 1 - m) % n;
        f(c_right);
        f(c_left);
        // The target, if it lies counter-clockwise between c_right and c_left.
        let span = (c_left + n - c_right) % n;
        if (target + n - c_right) % n <= span {
            f(target);
        }
    } else {
        f((k_r + (width - 1) / 2) % n);
    }
}

/// The steering direction of Eqs. 32-35.
pub fn select(
    blocked: &[bool],
    (s_max, aim): (usize, usize),
    target: usize,
    current: usize,
    previous: Option<usize>,
    w: &CostWeights,
) -> Steering {
    let n = blocked.len();
    if n == 0 || blocked.iter().all(|b| *b) {
        return Steering::NoFreeDirection;
    }
    if blocked.iter().all(|b| !*b) {
        return Steering::Direction { sector: target % n };
    }
    let previous = previous.unwrap_or(current);
    let mut best: Option<(f64, usize)> = None;
    openings(blocked, |k_r, width| {
        candidates(k_r, width, (n, s_max, aim), target, |c| {
            let cost = w.target * sector_distance(c, target, n) as f64
                + w.current * sector_distance(c, current, n) as f64
                + w.previous * sector_distance(c, previous, n) as f64;
            if best.is_none_or(|(b, _)| cost < b) {
                best = Some((cost, c));
            }
        })
    });
    best.map_or(Steering::NoFreeDirection, |(_, sector)| Steering::Direction { sector })
}
