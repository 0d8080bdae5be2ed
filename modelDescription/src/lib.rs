//! model-description
