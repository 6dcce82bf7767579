//! The simulated field: one row per displayed time step, one value per cell
//! along the aperture. Rows may differ in length when the aperture grows.

/// Values per (row, cell), row-major; row r holds `cells(r)` values.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    row_start: Vec<usize>,
    values: Vec<f64>,
    second: Option<Vec<f64>>,
    rgb: Option<Vec<[u8; 3]>>,
}

impl Field {
    pub(crate) fn new(with_second: bool, with_rgb: bool) -> Self {
        Field {
            row_start: vec![0],
            values: Vec::new(),
            second: with_second.then(Vec::new),
            rgb: with_rgb.then(Vec::new),
        }
    }

    /// A field of equal rows from plain values (row-major), e.g. for tests.
    pub fn from_rows(cells: usize, values: Vec<f64>) -> Self {
        assert!(cells > 0 && values.len().is_multiple_of(cells));
        let rows = values.len() / cells;
        Field {
            row_start: (0..=rows).map(|r| r * cells).collect(),
            values,
            second: None,
            rgb: None,
        }
    }

    pub(crate) fn values_mut(&mut self) -> &mut Vec<f64> {
        &mut self.values
    }
    pub(crate) fn second_mut(&mut self) -> Option<&mut Vec<f64>> {
        self.second.as_mut()
    }
    pub(crate) fn rgb_mut(&mut self) -> Option<&mut Vec<[u8; 3]>> {
        self.rgb.as_mut()
    }
    /// Closes the row whose values were just appended.
    pub(crate) fn end_row(&mut self) {
        self.row_start.push(self.values.len());
        debug_assert!(
            self.second
                .as_ref()
                .is_none_or(|s| s.len() == self.values.len())
        );
    }

    pub fn rows(&self) -> usize {
        self.row_start.len() - 1
    }

    /// Number of cells of row `r`.
    pub fn cells(&self, r: usize) -> usize {
        self.row_start[r + 1] - self.row_start[r]
    }

    /// The widest row.
    pub fn max_cells(&self) -> usize {
        (0..self.rows()).map(|r| self.cells(r)).max().unwrap_or(0)
    }

    /// True when every row has the same number of cells.
    pub fn is_rectangular(&self) -> bool {
        (0..self.rows()).all(|r| self.cells(r) == self.cells(0))
    }

    /// The pigment (activator) values of row `r`.
    pub fn row(&self, r: usize) -> &[f64] {
        &self.values[self.row_start[r]..self.row_start[r + 1]]
    }

    /// The second pigment's species, if recorded.
    pub fn second_row(&self, r: usize) -> Option<&[f64]> {
        self.second
            .as_ref()
            .map(|s| &s[self.row_start[r]..self.row_start[r + 1]])
    }

    /// Original colours (image model).
    pub fn rgb_row(&self, r: usize) -> Option<&[[u8; 3]]> {
        self.rgb
            .as_ref()
            .map(|s| &s[self.row_start[r]..self.row_start[r + 1]])
    }

    pub fn values(&self) -> &[f64] {
        &self.values
    }

    pub fn second_values(&self) -> Option<&[f64]> {
        self.second.as_deref()
    }

    pub fn has_rgb(&self) -> bool {
        self.rgb.is_some()
    }

    /// (min, max) of the pigment values (NaN-free fields).
    pub fn min_max(&self) -> (f64, f64) {
        min_max(&self.values)
    }
}

pub(crate) fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}
