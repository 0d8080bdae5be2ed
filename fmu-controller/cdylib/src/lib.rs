//! The AdaptiveController FMU's shared library: every FMI 2.0 co-simulation and model-exchange function, exported for
//! [`fmu_controller::AdaptiveController`]. A crate of its own so that the model crate stays an ordinary library that
//! others (the packager, the continuous loop, tests) can link without the C symbols.

fmi2_slave::export_fmi2!(fmu_controller::AdaptiveController, model_exchange);
