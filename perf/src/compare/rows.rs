//! The rows of the harness's two tables, as the measuring modules fill them and the report
//! prints them.

/// One row of the plant table.
pub struct PlantRow {
    pub name: String,
    pub ns_per_step: f64,
    /// The fastest round: the least disturbed by other load on the machine.
    pub ns_min: f64,
    /// ns per doStep of each timed chunk, in order: rows that took turns in the same chunks
    /// pair up chunk by chunk (empty for a row timed on its own).
    pub chunks: Vec<f64>,
    pub max_err: f64,
    pub substeps: Option<f64>,
}

/// One row of the scenario table.
pub struct ScenarioRow {
    pub name: String,
    /// How many 30 s (or --short 3 s) runs the wall time covers.
    pub cases: usize,
    pub seconds: f64,
    pub max_dx: f64,
}
