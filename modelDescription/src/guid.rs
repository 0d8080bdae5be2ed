//! Content-derived GUID: FNV-1a with a 128-bit state, formatted like a UUID.
//!
//! Not cryptographic: it only has to change whenever the description changes and be stable
//! across builds and toolchains (std's hashers promise neither).

const FNV128_OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
const FNV128_PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;

/// `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}` from the bytes' FNV-1a-128 hash.
pub fn content_guid(bytes: &[u8]) -> String {
    let mut h = FNV128_OFFSET;
    for &b in bytes {
        h ^= u128::from(b);
        h = h.wrapping_mul(FNV128_PRIME);
    }
    let hex = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_fnv1a_128_vectors() {
        // Published FNV-1a 128-bit test vectors: "" and "a".
        assert_eq!(content_guid(b""), "{6c62272e-07bb-0142-62b8-21756295c58d}");
        assert_eq!(content_guid(b"a"), "{d228cb69-6f1a-8caf-7891-2b704e4a8964}");
    }

    #[test]
    fn one_byte_changes_the_guid() {
        assert_ne!(content_guid(b"sigma0=1e5"), content_guid(b"sigma0=1e6"));
    }
}
