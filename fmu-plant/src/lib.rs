//! fmu-plant
