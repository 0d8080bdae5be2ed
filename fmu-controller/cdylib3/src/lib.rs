//! The AdaptiveController FMU's FMI 3.0 shared library: every FMI 3.0 function, co-simulation and model exchange, exported for
//! [`fmu_controller::AdaptiveController`] (the same model as the FMI 2.0 binary in `../cdylib`, which stays as it was).

fmi3_slave::export_fmi3!(fmu_controller::AdaptiveController, model_exchange);
