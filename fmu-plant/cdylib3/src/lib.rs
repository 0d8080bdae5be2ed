//! The LuGreMover FMU's FMI 3.0 shared library: every FMI 3.0 function, co-simulation and model
//! exchange, exported for [`fmu_plant::LuGreMover`] (the same model as the FMI 2.0 binary in
//! `../cdylib`, which stays as it was).

fmi3_slave::export_fmi3!(fmu_plant::LuGreMover, model_exchange);
