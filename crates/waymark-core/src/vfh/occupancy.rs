//! Which cells of the certainty grid hold something: one bit a cell, row by row of the grid's
//! storage, kept by the grid as it writes (part of [`HistogramGrid`](super::grid::HistogramGrid)).
//!
//! Inputs: (storage row, storage column) of a cell whose state changed. Output: the set columns
//! of a storage row in a column range, in ascending order, found a 64-bit word at a time
//! (`trailing_zeros`), so a window scan costs a few instructions per row and one per set cell
//! instead of one per cell. No units, no frames: indices only.
//!
//! A bit set means the cell's state holds (the grid keeps two of these: certainty > 0, and
//! certainty at least the blocking threshold). The grid's scans read cells through these bits
//! only, so a bit left set on an empty cell would cost a visit, and one left clear would hide a
//! cell: every write goes through the grid's one store function.

use super::grid::MAX_GRID_CELLS;

/// 64-bit words a storage row needs.
const WORDS: usize = MAX_GRID_CELLS.div_ceil(64);

/// One bit a cell of a `MAX_GRID_CELLS`-square storage.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct RowBits {
    rows: [[u64; WORDS]; MAX_GRID_CELLS],
    /// Bit r set when row r has any bit set: a scan skips empty rows a word at a time too.
    nonempty_rows: [u64; WORDS],
}

impl RowBits {
    /// All clear.
    pub(super) fn new() -> Self {
        Self { rows: [[0; WORDS]; MAX_GRID_CELLS], nonempty_rows: [0; WORDS] }
    }

    /// Sets or clears the bit of (row, column).
    pub(super) fn put(&mut self, row: usize, column: usize, on: bool) {
        put_bit(&mut self.rows[row], column, on);
        self.mark_row(row);
    }

    /// Keeps `nonempty_rows` true for `row`.
    fn mark_row(&mut self, row: usize) {
        let any = self.rows[row].iter().any(|&w| w != 0);
        put_bit(&mut self.nonempty_rows, row, any);
    }

    /// Whether `row` has any bit set.
    pub(super) fn row_any(&self, row: usize) -> bool {
        self.nonempty_rows[row / 64] & (1 << (row % 64)) != 0
    }

    /// Whether the bit of (row, column) is set.
    pub(super) fn get(&self, row: usize, column: usize) -> bool {
        self.rows[row][column / 64] & (1 << (column % 64)) != 0
    }

    /// Clears a whole row.
    pub(super) fn clear_row(&mut self, row: usize) {
        self.rows[row] = [0; WORDS];
        put_bit(&mut self.nonempty_rows, row, false);
    }

    /// Clears one column in every row.
    pub(super) fn clear_column(&mut self, column: usize) {
        for row in 0..MAX_GRID_CELLS {
            if self.rows[row][column / 64] & (1 << (column % 64)) != 0 {
                self.put(row, column, false);
            }
        }
    }

    /// Calls `f(row)` for every row in `start..end` with any bit set, ascending.
    pub(super) fn for_each_row(&self, start: usize, end: usize, f: impl FnMut(usize)) {
        for_each_set(&self.nonempty_rows, start, end, f);
    }

    /// Clears everything.
    pub(super) fn clear(&mut self) {
        *self = Self::new();
    }

    /// Calls `f(column)` for every set column of `row` in `start..end`, ascending.
    pub(super) fn for_each(&self, row: usize, start: usize, end: usize, f: impl FnMut(usize)) {
        self.for_each_in(row, &Columns::new(start, end), f);
    }

    /// Calls `f(column)` for every set column of `row` among `columns`, ascending.
    pub(super) fn for_each_in(&self, row: usize, columns: &Columns, f: impl FnMut(usize)) {
        columns.for_each_set(&self.rows[row], f);
    }
}

/// A range of columns as word masks, computed once for a scan of many rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Columns {
    mask: [u64; WORDS],
    /// The words that can hold any: `first..end`.
    first: usize,
    end: usize,
}

impl Columns {
    /// The columns `start..end` (clipped to the storage).
    pub(super) fn new(start: usize, end: usize) -> Self {
        let end = end.min(WORDS * 64);
        let mut mask = [0; WORDS];
        if start >= end {
            return Self { mask, first: 0, end: 0 };
        }
        for (word_index, word) in mask.iter_mut().enumerate() {
            let (low, high) = (word_index * 64, word_index * 64 + 64);
            if end <= low || start >= high {
                continue;
            }
            let from = start.saturating_sub(low);
            let to = end.min(high) - low;
            *word = (u64::MAX << from) & (u64::MAX >> (64 - to));
        }
        Self { mask, first: start / 64, end: (end - 1) / 64 + 1 }
    }

    /// Calls `f(index)` for every bit of `words` set among these columns, ascending.
    // The index loop over at most `WORDS` words compiles to fewer instructions than the zipped
    // iterators (callgrind on `paper-obstacles`: 1.8 M fewer a run), and this runs for every row
    // of every window scan.
    #[allow(clippy::needless_range_loop)]
    fn for_each_set(&self, words: &[u64; WORDS], mut f: impl FnMut(usize)) {
        for word_index in self.first..self.end {
            let mut word = words[word_index] & self.mask[word_index];
            while word != 0 {
                f(word_index * 64 + word.trailing_zeros() as usize);
                word &= word - 1;
            }
        }
    }
}

fn put_bit(words: &mut [u64; WORDS], index: usize, on: bool) {
    if on {
        words[index / 64] |= 1 << (index % 64);
    } else {
        words[index / 64] &= !(1 << (index % 64));
    }
}

/// Calls `f(index)` for every set bit of `words` in `start..end`, ascending.
fn for_each_set(words: &[u64; WORDS], start: usize, end: usize, f: impl FnMut(usize)) {
    Columns::new(start, end).for_each_set(words, f);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn columns(bits: &RowBits, row: usize, start: usize, end: usize) -> heapless::Vec<usize, 16> {
        let mut out = heapless::Vec::new();
        bits.for_each(row, start, end, |c| out.push(c).unwrap());
        out
    }

    #[test]
    fn set_columns_come_back_in_order_within_the_range_across_words() {
        let mut bits = RowBits::new();
        for c in [0, 5, 63, 64, 65, 127, 128] {
            bits.put(3, c, true);
        }
        bits.put(4, 10, true);
        bits.put(100, 1, true);
        let mut rows: heapless::Vec<usize, 4> = heapless::Vec::new();
        bits.for_each_row(0, 129, |r| rows.push(r).unwrap());
        assert_eq!(rows.as_slice(), &[3, 4, 100]);
        bits.put(100, 1, false);
        rows.clear();
        bits.for_each_row(4, 129, |r| rows.push(r).unwrap());
        assert_eq!(rows.as_slice(), &[4], "row 3 is before the range, row 100 empty again");
        assert_eq!(columns(&bits, 3, 0, 129).as_slice(), &[0, 5, 63, 64, 65, 127, 128]);
        // A range ends exclusive and starts inclusive, wherever it cuts a word.
        assert_eq!(columns(&bits, 3, 5, 65).as_slice(), &[5, 63, 64]);
        assert_eq!(columns(&bits, 3, 6, 63).as_slice(), &[] as &[usize]);
        assert_eq!(columns(&bits, 3, 64, 64).as_slice(), &[] as &[usize]);
        assert_eq!(columns(&bits, 3, 100, 500).as_slice(), &[127, 128]);
        bits.put(3, 64, false);
        bits.clear_column(10);
        assert_eq!(columns(&bits, 3, 60, 70).as_slice(), &[63, 65]);
        assert_eq!(columns(&bits, 4, 0, 129).as_slice(), &[] as &[usize]);
        bits.clear_row(3);
        assert_eq!(columns(&bits, 3, 0, 129).as_slice(), &[] as &[usize]);
        rows.clear();
        bits.for_each_row(0, 129, |r| rows.push(r).unwrap());
        assert_eq!(rows.as_slice(), &[] as &[usize], "row 4 emptied by its column, row 3 cleared");
    }
}
