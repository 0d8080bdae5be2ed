//! FNV-1a with a 64-bit state: the instance tag of a model and the checksum of a serialized
//! FMU state. Not cryptographic: both only have to be stable across builds and toolchains (std's
//! hashers promise neither) and catch accidents, not attacks.
//!
//! The 128-bit variant that makes the GUID lives in model-description (`guid.rs`): another width
//! with other constants, in a crate that does not depend on this one.

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// The FNV-1a-64 hash of `bytes`.
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_fnv1a_64_vectors() {
        // Published FNV-1a 64-bit test vectors.
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
