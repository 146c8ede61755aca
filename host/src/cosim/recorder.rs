//! The recorded variables of a run: one row per communication point, stored in a buffer
//! allocated before the first step, written as CSV at the end.

use crate::simulate::Table;

/// Rows of `time` and the chosen variables, flat: `data[row * (1 + n) ..]`.
pub struct Recorder {
    columns: Vec<String>,
    /// Where each column's value is in the master's output buffer.
    sources: Vec<usize>,
    data: Vec<f64>,
}

impl Recorder {
    /// Room for `rows` rows (one allocation, here).
    pub fn new(columns: Vec<String>, sources: Vec<usize>, rows: usize) -> Self {
        assert_eq!(columns.len(), sources.len(), "one source per column");
        let width = 1 + sources.len();
        Self {
            columns,
            sources,
            data: Vec::with_capacity(rows * width),
        }
    }

    /// Appends the row of time `t`. Allocation-free while within the rows given to [`Self::new`].
    pub fn record(&mut self, t: f64, outputs: &[f64]) {
        self.data.push(t);
        self.data.extend(self.sources.iter().map(|&i| outputs[i]));
    }

    pub fn rows(&self) -> usize {
        self.data.len() / (1 + self.sources.len())
    }

    /// The rows as a table with `time` first.
    pub fn into_table(self) -> Table {
        let width = 1 + self.sources.len();
        let mut columns = vec!["time".to_string()];
        columns.extend(self.columns);
        Table {
            columns,
            rows: self.data.chunks(width).map(<[f64]>::to_vec).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Recorder;

    #[test]
    fn rows_hold_the_time_and_the_chosen_outputs_without_growing() {
        let mut r = Recorder::new(vec!["a.y".into(), "b.z".into()], vec![2, 0], 3);
        let capacity = r.data.capacity();
        r.record(0.0, &[1.0, 2.0, 3.0]);
        r.record(0.5, &[4.0, 5.0, 6.0]);
        r.record(1.0, &[7.0, 8.0, 9.0]);
        assert_eq!(r.data.capacity(), capacity);
        assert_eq!(r.rows(), 3);
        let table = r.into_table();
        assert_eq!(table.columns, ["time", "a.y", "b.z"]);
        assert_eq!(
            table.rows,
            [[0.0, 3.0, 1.0], [0.5, 6.0, 4.0], [1.0, 9.0, 7.0]]
        );
    }
}
