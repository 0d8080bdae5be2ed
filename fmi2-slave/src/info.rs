//! What a model's description becomes once per process: the description with its XML, GUID,
//! instance tag and model-exchange state vector ([`FmuInfo`]), and the cell that holds it for the
//! life of the loaded binary ([`InfoCell`]). It builds on the description alone, so that the
//! model contract (`model.rs`) and everything that serves it can use it without a circle.

use crate::access::Access;
use crate::layout::StateLayout;
use model_description::ModelDescription;
use std::sync::atomic::{AtomicPtr, Ordering};

/// A model description built once per process, with its XML and GUID.
pub struct FmuInfo {
    pub description: ModelDescription,
    pub guid: String,
    pub xml: String,
    /// The tag that marks this model's instances at the C ABI, computed once here: every C call
    /// checks it, and hashing the identifier each time was a measurable part of a doStep.
    pub(crate) instance_tag: u64,
    /// The model-exchange state vector (empty without model exchange).
    pub layout: StateLayout,
    /// What a get or set may do with each value reference.
    pub(crate) access: Vec<Access>,
}

impl FmuInfo {
    /// Renders the description. Panics on an inconsistent description: that is a bug in the
    /// FMU's declaration, caught by its unit tests before any binary ships.
    pub fn new(description: ModelDescription) -> Self {
        let xml = description
            .to_xml()
            .unwrap_or_else(|e| panic!("bad model description: {e}"));
        let guid = description.guid().expect("rendered above");
        FmuInfo {
            instance_tag: model_tag(description.model_identifier),
            layout: StateLayout::new(&description),
            access: Access::table(&description),
            description,
            guid,
            xml,
        }
    }
}

/// Where a model keeps its [`FmuInfo`]: built at the first use after the FMU binary is loaded
/// and freed when it is unloaded ([`crate::export_fmi2!`] frees the cell of [`Model::info_cell`] as
/// a destructor of the binary), so a master that loads and unloads the binary again and again
/// (the `fmi` crate does so around every instance) does not leak a description each time.
pub struct InfoCell {
    ptr: AtomicPtr<FmuInfo>,
}

impl InfoCell {
    pub const fn new() -> Self {
        InfoCell {
            ptr: AtomicPtr::new(std::ptr::null_mut()),
        }
    }

    /// The description, built by `build` if there is none yet (if two threads race, one build
    /// wins and the other is dropped).
    #[inline]
    pub fn get_or_init(&'static self, build: impl FnOnce() -> FmuInfo) -> &'static FmuInfo {
        let p = self.ptr.load(Ordering::Acquire);
        if p.is_null() {
            return self.init(build);
        }
        // SAFETY: as in `init`: a stored pointer is a leaked Box, freed only by `release`.
        unsafe { &*p }
    }

    /// The first use: builds the description and stores it (every C call asks for it, so the
    /// fast path above is kept small enough to inline).
    #[cold]
    #[inline(never)]
    fn init(&'static self, build: impl FnOnce() -> FmuInfo) -> &'static FmuInfo {
        let mut p = self.ptr.load(Ordering::Acquire);
        if p.is_null() {
            let new = Box::into_raw(Box::new(build()));
            p = match self.ptr.compare_exchange(
                std::ptr::null_mut(),
                new,
                Ordering::AcqRel,
                Ordering::Acquire,
            ) {
                Ok(_) => new,
                Err(winner) => {
                    // SAFETY: `new` came from Box::into_raw above and was never shared.
                    drop(unsafe { Box::from_raw(new) });
                    winner
                }
            };
        }
        // SAFETY: a pointer stored here is a leaked Box, freed only by `release`, whose caller
        // guarantees that no reference handed out before is used after it.
        unsafe { &*p }
    }

    /// Frees the description; a later [`InfoCell::get_or_init`] builds it again.
    ///
    /// # Safety
    /// No reference returned by [`InfoCell::get_or_init`] may be used afterwards.
    pub unsafe fn release(&self) {
        let p = self.ptr.swap(std::ptr::null_mut(), Ordering::AcqRel);
        if !p.is_null() {
            // SAFETY: `p` was a leaked Box of `get_or_init`, now unlisted: freed once; the
            // caller guarantees it is no longer referenced.
            drop(unsafe { Box::from_raw(p) });
        }
    }
}

impl Default for InfoCell {
    fn default() -> Self {
        Self::new()
    }
}

/// The tag of a freed instance at the C ABI of either standard: never a model's tag.
pub(crate) const FREED: u64 = 0xdead_f2ee_dead_f2ee;

/// A model identifier's bytes folded into 64 bits (never equal to FREED).
pub(crate) fn model_tag(id: &str) -> u64 {
    let h = crate::fnv::fnv1a64(id.as_bytes());
    if h == FREED { h ^ 1 } else { h }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_tag_is_fnv1a_64_and_never_the_freed_mark() {
        assert_eq!(model_tag("a"), crate::fnv::fnv1a64(b"a"));
        assert_ne!(model_tag("lugre_mover"), FREED);
    }
}
