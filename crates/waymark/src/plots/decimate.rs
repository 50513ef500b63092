//! Decimation, so that a long run costs the plots and the report what a short one does.
//!
//! - Time series: M4 aggregation (Jugel et al., "M4: A Visualization-Oriented Time Series Data
//!   Aggregation", VLDB 2014): per pixel column the first, the lowest, the highest and the last
//!   sample, in time order. A line through them draws the same pixels as one through every
//!   sample.
//! - Paths on the floor: a point is kept when it is at least a fraction of a pixel from the
//!   last kept one.
//! - A run as it streams ([`RowKeeper`]): per time column, the rows at which any plotted
//!   quantity is lowest or highest, plus the column's first and last row.

use crate::record::TrajectoryRow;

/// M4 over `points` (sorted by x) in `columns` columns of [x0, x1]; points outside are kept.
pub fn m4(points: &[(f64, f64)], (x0, x1): (f64, f64), columns: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * columns.max(1) {
        return points.to_vec();
    }
    let width = (x1 - x0) / columns.max(1) as f64;
    let column = |x: f64| if width > 0.0 { ((x - x0) / width).floor() } else { 0.0 };
    let mut out = Vec::with_capacity(4 * columns);
    let mut start = 0;
    while start < points.len() {
        let c = column(points[start].0);
        let mut end = start + 1;
        while end < points.len() && column(points[end].0) == c {
            end += 1;
        }
        push_m4(&points[start..end], &mut out);
        start = end;
    }
    out
}

/// The first, lowest, highest and last of `group`, in their order, each once.
fn push_m4(group: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
    let finite = |p: &&(f64, f64)| p.1.is_finite();
    let lowest = group.iter().enumerate().filter(|(_, p)| finite(p)).min_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
    let highest =
        group.iter().enumerate().filter(|(_, p)| finite(p)).max_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
    let mut picks = vec![0, group.len() - 1];
    picks.extend(lowest.map(|(i, _)| i));
    picks.extend(highest.map(|(i, _)| i));
    picks.sort_unstable();
    picks.dedup();
    out.extend(picks.into_iter().map(|i| group[i]));
}

/// The points of a path at least `min_step` apart (the first and last always kept).
pub fn path(points: impl Iterator<Item = (f64, f64)>, min_step: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut last = None;
    for p in points.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        match out.last() {
            Some(&q) if (p.0 - q.0).hypot(p.1 - q.1) < min_step => last = Some(p),
            _ => {
                out.push(p);
                last = None;
            }
        }
    }
    out.extend(last);
    out
}

/// A quantity of a row that a plot draws over time.
pub type Channel = fn(&TrajectoryRow) -> f64;

/// Keeps, of a stream of rows, what the time plots need: per time column, the first and last
/// row and the rows where each channel is lowest and highest. Columns start one millisecond
/// wide and double whenever more than `columns` of them hold rows (the rows kept are then
/// selected again over the wider columns: exact, since each narrow column's extremes are among
/// them), so a run of any length ends with between `columns` and twice that many, whatever its
/// length compared with its `max_time_s`.
pub struct RowKeeper {
    channels: &'static [Channel],
    columns: u64,
    column_us: u64,
    current: Option<u64>,
    first: Option<TrajectoryRow>,
    last: Option<TrajectoryRow>,
    extremes: Vec<(f64, TrajectoryRow, f64, TrajectoryRow)>,
    kept: Vec<TrajectoryRow>,
    closed: u64,
}

impl RowKeeper {
    /// A keeper ending with about `columns` columns.
    pub fn new(channels: &'static [Channel], columns: u64) -> Self {
        Self {
            channels,
            columns: columns.max(1),
            column_us: 1_000,
            current: None,
            first: None,
            last: None,
            extremes: Vec::with_capacity(channels.len()),
            kept: Vec::new(),
            closed: 0,
        }
    }

    pub fn push(&mut self, row: &TrajectoryRow) {
        if self.current != Some(row.t_us / self.column_us) {
            self.close();
            if self.closed > 2 * self.columns {
                self.widen();
            }
        }
        // After a widening the open column may be this row's, or an earlier one.
        let column = row.t_us / self.column_us;
        if self.current != Some(column) {
            self.close();
            self.current = Some(column);
            self.first = Some(*row);
            self.extremes = self.channels.iter().map(|f| (f(row), *row, f(row), *row)).collect();
        }
        for (f, (lo, lo_row, hi, hi_row)) in self.channels.iter().zip(self.extremes.iter_mut()) {
            let v = f(row);
            if v < *lo || !lo.is_finite() && v.is_finite() {
                (*lo, *lo_row) = (v, *row);
            }
            if v > *hi || !hi.is_finite() && v.is_finite() {
                (*hi, *hi_row) = (v, *row);
            }
        }
        self.last = Some(*row);
    }

    fn close(&mut self) {
        if self.first.is_none() {
            return;
        }
        let mut rows: Vec<TrajectoryRow> = self.first.take().into_iter().collect();
        rows.extend(self.extremes.drain(..).flat_map(|(_, lo, _, hi)| [lo, hi]));
        rows.extend(self.last.take());
        rows.sort_by_key(|r| r.t_us);
        rows.dedup_by_key(|r| r.t_us);
        self.kept.extend(rows);
        self.closed += 1;
    }

    /// Doubles the columns' width, selecting the kept rows again over the wider columns.
    fn widen(&mut self) {
        self.close();
        let rows = std::mem::take(&mut self.kept);
        self.column_us *= 2;
        self.closed = 0;
        self.current = None;
        for row in &rows {
            self.push(row);
        }
        // The last column stays open: the next row may belong to it.
    }

    /// The rows kept, in time order.
    pub fn finish(mut self) -> Vec<TrajectoryRow> {
        self.close();
        self.kept
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn m4_keeps_each_columns_first_lowest_highest_and_last() {
        // A sine sampled 10,000 times into 10 columns: at most 40 points, and the extremes of
        // every column among them.
        let points: Vec<(f64, f64)> =
            (0..10_000).map(|i| (i as f64 * 1e-3, (i as f64 * 1e-3 * 7.0).sin())).collect();
        let kept = m4(&points, (0.0, 10.0), 10);
        assert!(kept.len() <= 40, "{}", kept.len());
        for c in 0..10 {
            let column: Vec<_> = points.iter().filter(|p| (p.0 as usize) == c).collect();
            let lo = column.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let hi = column.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let in_kept: Vec<_> = kept.iter().filter(|p| (p.0 as usize) == c).map(|p| p.1).collect();
            assert!(in_kept.contains(&lo) && in_kept.contains(&hi), "column {c}");
            assert_eq!(in_kept.first(), Some(&column[0].1));
            assert_eq!(in_kept.last(), Some(&column[column.len() - 1].1));
        }
        assert!(kept.windows(2).all(|w| w[0].0 < w[1].0), "in time order");
    }

    #[test]
    fn a_path_keeps_its_ends_and_drops_points_closer_than_the_step() {
        let points = (0..=1000).map(|i| (i as f64 * 1e-3, 0.0));
        let kept = path(points, 0.01);
        assert_eq!(kept.first(), Some(&(0.0, 0.0)));
        assert_eq!(kept.last(), Some(&(1.0, 0.0)));
        assert!(kept.len() <= 102 && kept.len() >= 100, "{}", kept.len());
    }

    #[test]
    fn the_keeper_holds_every_columns_extremes_of_every_channel() {
        static CHANNELS: [Channel; 2] = [|r| r.cross_track_m, |r| r.cmd_v_mps];
        let mut keeper = RowKeeper::new(&CHANNELS, 10);
        let mut all = Vec::new();
        for k in 0..10_000u64 {
            let t = k as f64 * 1e-4;
            let mut row = TrajectoryRow { t_us: k * 100, t_s: t, ..Default::default() };
            row.cross_track_m = (t * 31.0).sin();
            row.cmd_v_mps = (t * 17.0).cos();
            keeper.push(&row);
            all.push(row);
        }
        let kept = keeper.finish();
        // 1 ms columns doubled until at most 20 hold rows: 1 s / 2^k ms with k = 6, 64 ms wide.
        let width_us = 64_000;
        let columns = 1_000_000u64.div_ceil(width_us);
        assert!(kept.len() <= columns as usize * 6, "{}", kept.len());
        for c in 0..columns {
            let column: Vec<_> = all.iter().filter(|r| r.t_us / width_us == c).collect();
            for f in CHANNELS {
                let hi = column.iter().map(|r| f(r)).fold(f64::NEG_INFINITY, f64::max);
                let lo = column.iter().map(|r| f(r)).fold(f64::INFINITY, f64::min);
                let values: Vec<f64> = kept.iter().filter(|r| r.t_us / width_us == c).map(f).collect();
                assert!(values.contains(&hi) && values.contains(&lo), "column {c}");
            }
        }
    }
}
