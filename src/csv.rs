//! CSV writers: one row per sweep point, in the column order of [`QUANTITIES`].

use crate::error::RunError;
use crate::knee::KneeCase;
use crate::run::{Exporter, QUANTITIES};
use crate::sweep::PointResult;

/// The sweep table: `run`, the varied keys, then every summary quantity per knee
/// (`bjk_peak_abs_f_r_exo`, ...); empty fields where a quantity is undefined.
#[derive(Debug, Clone, Default)]
pub struct SweepCsv {
    pub text: String,
}

impl SweepCsv {
    /// A table with the header row (for the first shard) or without it.
    pub fn new(keys: &[&str], header: bool) -> Self {
        let mut text = String::new();
        if header {
            let mut cols: Vec<String> = vec!["run".into()];
            cols.extend(keys.iter().map(|k| (*k).to_owned()));
            for c in KneeCase::ALL {
                cols.extend(QUANTITIES.iter().map(|q| format!("{}_{}", c.key(), q.name)));
            }
            text.push_str(&cols.join(","));
            text.push('\n');
        }
        Self { text }
    }
}

impl Exporter<PointResult> for SweepCsv {
    fn export(&mut self, r: &PointResult) -> Result<(), RunError> {
        let mut cols = vec![r.point.index.to_string()];
        cols.extend(r.point.assignments.iter().map(|(_, v)| format!("{v}")));
        for (_, s) in r.summary.cases.iter() {
            cols.extend(
                QUANTITIES
                    .iter()
                    .map(|q| (q.get)(s).map_or(String::new(), |x| format!("{x}"))),
            );
        }
        self.text.push_str(&cols.join(","));
        self.text.push('\n');
        Ok(())
    }
}
