//! The continuous-state vector of a description, for model exchange: which variables are the
//! states and their derivatives, in `<Derivatives>` order, and the states' nominal values.

use model_description::ModelDescription;

/// The state vector as the description declares it: the states and derivatives in
/// `<Derivatives>` order and the states' nominal values, computed once per description.
pub struct StateLayout {
    pub states: Vec<u32>,
    pub derivatives: Vec<u32>,
    pub nominals: Vec<f64>,
}

impl StateLayout {
    pub fn new(md: &ModelDescription) -> Self {
        let mut layout = StateLayout {
            states: Vec::new(),
            derivatives: Vec::new(),
            nominals: Vec::new(),
        };
        for (der, _, state) in md.derivatives() {
            layout.derivatives.push(der);
            layout.states.push(state);
            let nominal = md.variables[state as usize].nominal;
            layout.nominals.push(nominal.unwrap_or(1.0));
        }
        layout
    }
}
