//! fmi2-slave
