//! Bounded trace storage: a fixed-width table of rows whose memory never exceeds its
//! capacity. When full, every other row is dropped and the recording stride doubles, so a
//! long run keeps its whole history at a coarser resolution (and the first row, t = 0).

/// A table of `width` columns with at most `capacity` rows.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceStore {
    width: usize,
    capacity: usize,
    data: Vec<f64>,
    stride: u64,
    offered: u64,
}

impl TraceStore {
    /// An empty store; `capacity` is clamped to at least 2 rows.
    pub fn new(width: usize, capacity: usize) -> Self {
        let capacity = capacity.max(2);
        Self {
            width,
            capacity,
            data: Vec::with_capacity(width * capacity.min(1 << 16)),
            stride: 1,
            offered: 0,
        }
    }

    /// Columns per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows stored.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.width).unwrap_or(0)
    }

    /// Whether no row is stored.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Every how many offered rows one is kept now.
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// Offers a row; it is kept if it falls on the current stride. Rows of the wrong width are
    /// ignored and reported with `false`.
    pub fn push(&mut self, row: &[f64]) -> bool {
        if row.len() != self.width {
            return false;
        }
        let keep = self.offered.is_multiple_of(self.stride);
        self.offered += 1;
        if keep {
            if self.len() == self.capacity {
                self.decimate();
            }
            self.data.extend_from_slice(row);
        }
        true
    }

    fn decimate(&mut self) {
        let w = self.width;
        let rows = self.len();
        let mut dst = 0;
        for r in (0..rows).step_by(2) {
            self.data.copy_within(r * w..(r + 1) * w, dst * w);
            dst += 1;
        }
        self.data.truncate(dst * w);
        // Kept rows were offered at multiples of the old stride; the even ones are multiples
        // of the new stride, and `push` keeps the next multiple.
        self.stride *= 2;
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        self.data.get(i * self.width..(i + 1) * self.width)
    }

    /// All values of column `c`, oldest first.
    pub fn column(&self, c: usize) -> impl Iterator<Item = f64> + '_ {
        self.data
            .chunks_exact(self.width.max(1))
            .filter_map(move |r| r.get(c).copied())
    }

    /// Drops every row.
    pub fn clear(&mut self) {
        self.data.clear();
        self.stride = 1;
        self.offered = 0;
    }
}
