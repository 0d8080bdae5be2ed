//! The master's fmi3LogMessageCallback behind fmi2-slave's [`Log`], which the models log through.

use crate::sys;
use fmi2_slave::Log;
use std::ffi::CString;

unsafe extern "C" {
    /// The FMI 2.0-style logger that forwards to a [`Bridge`] (src/log_bridge.c).
    fn lugre_fmi3_log_bridge(
        bridge: fmi2_slave::sys::fmi2ComponentEnvironment,
        instance_name: fmi2_slave::sys::fmi2String,
        status: fmi2_slave::sys::fmi2Status,
        category: fmi2_slave::sys::fmi2String,
        format: fmi2_slave::sys::fmi2String,
        ...
    );
}

/// The master's callback and environment, where the C bridge finds them (layout shared with
/// `lugre_fmi3_bridge` in log_bridge.c). Boxed by its owner, so its address stays put while a
/// [`Log`] points to it.
#[repr(C)]
#[doc(hidden)]
pub struct Bridge {
    callback: sys::fmi3LogMessageCallback,
    environment: sys::fmi3InstanceEnvironment,
}

impl Bridge {
    pub(crate) fn new(
        callback: sys::fmi3LogMessageCallback,
        environment: sys::fmi3InstanceEnvironment,
    ) -> Box<Bridge> {
        Box::new(Bridge {
            callback,
            environment,
        })
    }

    /// A logger whose messages reach this bridge's callback. The bridge must outlive it.
    pub(crate) fn log(&self, instance_name: CString, logging_on: bool) -> Log {
        let callback = self.callback.map(|_| {
            lugre_fmi3_log_bridge
                as unsafe extern "C" fn(
                    fmi2_slave::sys::fmi2ComponentEnvironment,
                    fmi2_slave::sys::fmi2String,
                    fmi2_slave::sys::fmi2Status,
                    fmi2_slave::sys::fmi2String,
                    fmi2_slave::sys::fmi2String,
                    ...
                )
        });
        let environment = (self as *const Bridge).cast_mut().cast();
        Log::new(callback, environment, instance_name, logging_on)
    }
}
