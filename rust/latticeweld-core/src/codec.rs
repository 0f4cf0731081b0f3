//! Exact binary encoding of internal state (serde + postcard: every float as its bits, so a
//! round trip is bit-identical), and sealed blobs: a format version and a fingerprint of
//! what the state belongs to up front, an FNV-1a checksum at the end, so a foreign or
//! corrupted blob is refused before anything is decoded.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The checksum's bytes at the end of a sealed blob.
const CHECKSUM_BYTES: usize = 8;

/// FNV-1a, 64 bits: any single changed byte changes it (each step is a bijection).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    fnv1a_from(0xcbf2_9ce4_8422_2325, bytes)
}

/// FNV-1a continued from `hash` (to fingerprint several pieces in turn).
pub fn fnv1a_from(mut hash: u64, bytes: &[u8]) -> u64 {
    for b in bytes {
        hash ^= u64::from(*b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// `value`'s bytes.
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    postcard::to_stdvec(value).expect("in-memory state always encodes")
}

/// A value from all of `bytes`; `what` names it in the error.
pub fn decode<T: DeserializeOwned>(what: &str, bytes: &[u8]) -> Result<T> {
    postcard::from_bytes(bytes).map_err(|e| undecodable(what, bytes.len(), e))
}

fn undecodable(what: &str, len: usize, e: postcard::Error) -> Error {
    Error::shape(
        what,
        "bytes this version wrote",
        format!("{len} bytes ({e})"),
    )
}

/// What a sealed blob says it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    pub format: u32,
    pub fingerprint: u64,
}

/// `header`, then `body`, then the checksum of both.
pub fn seal<T: Serialize>(header: Header, body: &T) -> Vec<u8> {
    let mut out = encode(&header);
    out.extend_from_slice(&encode(body));
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// The body of a blob `seal` wrote with `expected`: refused when the checksum disagrees
/// (corrupted), or the format or fingerprint differ (`foreign` says what it belongs to).
pub fn open<T: DeserializeOwned>(
    what: &str,
    expected: Header,
    foreign: &str,
    bytes: &[u8],
) -> Result<T> {
    let refuse = |why: String| {
        Error::shape(
            what,
            format!("a {what} of {foreign}"),
            format!("{} bytes ({why})", bytes.len()),
        )
    };
    let Some(split) = bytes.len().checked_sub(CHECKSUM_BYTES) else {
        return Err(refuse("too short".into()));
    };
    let (sealed, sum) = bytes.split_at(split);
    let sum = u64::from_le_bytes(sum.try_into().expect("CHECKSUM_BYTES long"));
    if fnv1a(sealed) != sum {
        return Err(refuse("the checksum disagrees: corrupted".into()));
    }
    let (header, body): (Header, _) =
        postcard::take_from_bytes(sealed).map_err(|e| undecodable(what, bytes.len(), e))?;
    if header.format != expected.format {
        let why = format!(
            "format {}, this version reads {}",
            header.format, expected.format
        );
        return Err(refuse(why));
    }
    if header.fingerprint != expected.fingerprint {
        return Err(refuse("it belongs to another one".into()));
    }
    decode(what, body)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: Header = Header {
        format: 1,
        fingerprint: 42,
    };

    #[test]
    fn a_sealed_blob_round_trips_bit_for_bit() {
        let body = (
            vec![f64::MIN_POSITIVE, -0.0, 1e300],
            Some(7u64),
            [0.1f32; 3],
        );
        let back: (Vec<f64>, Option<u64>, [f32; 3]) =
            open("blob", HEADER, "this", &seal(HEADER, &body)).unwrap();
        assert_eq!(back.0[1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(back, body);
    }

    #[test]
    fn every_single_byte_corruption_and_a_foreign_header_are_refused() {
        let blob = seal(HEADER, &(1.5f64, 2u32));
        for i in 0..blob.len() {
            let mut bad = blob.clone();
            bad[i] ^= 0x10;
            let err = open::<(f64, u32)>("blob", HEADER, "this", &bad).unwrap_err();
            assert!(err.to_string().contains("corrupted"), "byte {i}: {err}");
        }
        let other = Header {
            fingerprint: 43,
            ..HEADER
        };
        let err = open::<(f64, u32)>("blob", other, "this", &blob).unwrap_err();
        assert!(err.to_string().contains("another one"), "{err}");
        let newer = Header {
            format: 2,
            ..HEADER
        };
        let err = open::<(f64, u32)>("blob", newer, "this", &blob).unwrap_err();
        assert!(
            err.to_string().contains("format 1, this version reads 2"),
            "{err}"
        );
        assert!(open::<(f64, u32)>("blob", HEADER, "this", &blob[..5]).is_err());
    }
}
