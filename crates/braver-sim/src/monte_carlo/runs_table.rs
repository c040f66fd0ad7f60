//! A campaign's runs as a table: one row per run (its index, seed, outcome and reason, whether
//! it succeeded, its metrics, every parameter it drew), the one list of columns behind `braver monte-carlo
//! --out` in CSV and Parquet.

use crate::monte_carlo::{RunResult, parameters};

/// One column's values.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Unsigned integers (index, seed).
    UInt(Vec<u64>),
    /// Numbers.
    Float(Vec<f64>),
    /// Text (outcome, reason).
    Text(Vec<String>),
    /// Booleans (success).
    Bool(Vec<bool>),
}

impl Column {
    fn cell(&self, row: usize) -> String {
        match self {
            Column::UInt(v) => v[row].to_string(),
            Column::Float(v) => v[row].to_string(),
            // Quoted, with any double quote turned into a single one.
            Column::Text(v) => format!("\"{}\"", v[row].replace('"', "'")),
            Column::Bool(v) => v[row].to_string(),
        }
    }
}

/// How a metric column reads its number from a run's metrics.
pub type Metric = fn(&crate::metrics::Metrics) -> f64;

/// The metric columns, by name, in the table's order (shared with the Python module's
/// `monte_carlo` result).
pub const METRICS: [(&str, Metric); 9] = [
    ("flown_s", |m| m.flown_s),
    ("hold_rms_altitude_error_m", |m| m.hold_rms_altitude_error_m),
    ("hold_rms_bank_deg", |m| m.hold_rms_bank_deg),
    ("hold_rms_airspeed_error_mps", |m| {
        m.hold_rms_airspeed_error_mps
    }),
    ("max_bank_deg", |m| m.max_bank_deg),
    ("max_alpha_deg", |m| m.max_alpha_deg),
    ("min_stall_margin_mps", |m| m.min_stall_margin_mps),
    ("saturated_s", |m| m.saturated_s),
    ("max_surface_deflection_deg", |m| {
        m.max_surface_deflection_deg
    }),
];

/// The runs as named columns, in the table's order.
pub fn table(runs: &[RunResult]) -> Vec<(String, Column)> {
    let metrics = METRICS;
    let mut out = vec![
        (
            "index".to_string(),
            Column::UInt(runs.iter().map(|r| r.params.index as u64).collect()),
        ),
        (
            "seed".to_string(),
            Column::UInt(runs.iter().map(|r| r.params.seed).collect()),
        ),
        (
            "outcome".to_string(),
            Column::Text(
                runs.iter()
                    .map(|r| r.metrics.outcome.name().to_string())
                    .collect(),
            ),
        ),
        (
            "reason".to_string(),
            Column::Text(
                runs.iter()
                    .map(|r| r.metrics.reason().unwrap_or_default())
                    .collect(),
            ),
        ),
        (
            "success".to_string(),
            Column::Bool(
                runs.iter()
                    .map(|r| r.metrics.outcome == crate::metrics::Outcome::Success)
                    .collect(),
            ),
        ),
    ];
    for (name, get) in metrics {
        out.push((
            name.to_string(),
            Column::Float(runs.iter().map(|r| get(&r.metrics)).collect()),
        ));
    }
    let params: Vec<Vec<(String, f64)>> = runs.iter().map(|r| parameters(&r.params)).collect();
    if let Some(first) = params.first() {
        for (j, (name, _)) in first.iter().enumerate() {
            out.push((
                name.clone(),
                Column::Float(params.iter().map(|p| p[j].1).collect()),
            ));
        }
    }
    out
}

/// The runs as CSV, one row per run with a header (every column of [`table`]).
pub fn to_csv(runs: &[RunResult]) -> String {
    let columns = table(runs);
    let mut out = columns
        .iter()
        .map(|(name, _)| name.as_str())
        .collect::<Vec<_>>()
        .join(",");
    out.push('\n');
    for row in 0..runs.len() {
        let cells: Vec<String> = columns.iter().map(|(_, c)| c.cell(row)).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}
