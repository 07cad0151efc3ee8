//! The database container (src/db/container.rs): round trip, determinism, and rejection of every
//! corruption (bit flips, truncation, forged lengths, trailing bytes, foreign versions) with the
//! error that names it; atomic writes leave the previous file intact on failure.

use std::path::Path;

use proptest::prelude::*;
use rov_oc::db::container::{
    self, checksum_hex, decode, encode, read_bytes, read_file, verify, write_file, DbError,
    TrailingRegion, CHECKSUM_LEN, FORMAT_VERSION, HEADER_LEN, MAGIC, MIN_FILE_LEN,
};
use sha2::{Digest, Sha256};

#[derive(Debug, Clone, PartialEq, bincode::Encode, bincode::Decode)]
struct Inner {
    id: u32,
    label: String,
    flags: Vec<bool>,
}

#[derive(Debug, Clone, PartialEq, bincode::Encode, bincode::Decode)]
struct Record {
    name: String,
    samples: Vec<f64>,
    inner: Inner,
    children: Vec<Inner>,
    status: Option<i64>,
}

fn sample() -> Record {
    Record {
        name: "case d=40 psi=45".into(),
        samples: vec![0.0, -1.5, std::f64::consts::PI, 1e-300, f64::MAX],
        inner: Inner {
            id: 7,
            label: "inner".into(),
            flags: vec![true, false],
        },
        children: vec![
            Inner {
                id: 1,
                label: String::new(),
                flags: vec![],
            },
            Inner {
                id: u32::MAX,
                label: "ü".into(),
                flags: vec![true],
            },
        ],
        status: Some(-3),
    }
}

/// A small value, so that the bit-flip and truncation tests are exhaustive and fast.
fn small() -> Record {
    Record {
        name: "ab".into(),
        samples: vec![1.25, -2.0],
        inner: Inner {
            id: 3,
            label: "x".into(),
            flags: vec![true],
        },
        children: vec![],
        status: None,
    }
}

/// Frame arbitrary payload bytes as a container with a valid checksum, independently of the
/// crate (so the tests also pin the documented layout).
fn frame(version: u32, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(b"ROVOCDB\0");
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = Sha256::digest(&out);
    out.extend_from_slice(&sum);
    out
}

fn with_length_field(bytes: &[u8], len: u64) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[12..20].copy_from_slice(&len.to_le_bytes());
    b
}

#[test]
fn round_trip_of_a_nested_record() {
    let v = sample();
    let bytes = encode(&v).unwrap();
    let back: Record = decode(&bytes, "mem").unwrap();
    assert_eq!(back, v);
    let back: Record = read_bytes(&bytes, "embedded").unwrap();
    assert_eq!(back, v);
}

#[test]
fn layout_is_the_documented_one() {
    let v = sample();
    let bytes = encode(&v).unwrap();
    let payload = bincode::encode_to_vec(&v, bincode::config::standard()).unwrap();
    assert_eq!(MAGIC, *b"ROVOCDB\0");
    assert_eq!(FORMAT_VERSION, 4);
    assert_eq!((HEADER_LEN, CHECKSUM_LEN, MIN_FILE_LEN), (20, 32, 52));
    assert_eq!(bytes, frame(4, &payload));
    let s = verify(&bytes, "mem").unwrap();
    assert_eq!(s.version, 4);
    assert_eq!(s.payload_len, payload.len() as u64);
    let want: String = bytes[bytes.len() - 32..]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(s.checksum, want);
    assert_eq!(checksum_hex(&bytes).unwrap(), want);
    assert_eq!(want.len(), 64);
}

#[test]
fn same_value_gives_same_bytes() {
    let a = encode(&sample()).unwrap();
    let b = encode(&sample().clone()).unwrap();
    assert_eq!(a, b);
    let dir = tempfile::tempdir().unwrap();
    let (p, q) = (dir.path().join("a.rovdb"), dir.path().join("b.rovdb"));
    write_file(&p, &sample()).unwrap();
    write_file(&q, &sample()).unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), a);
    assert_eq!(std::fs::read(&q).unwrap(), a);
    // And a different value gives different bytes and a different checksum.
    let mut other = sample();
    other.samples[1] = -1.5000000000000002;
    let c = encode(&other).unwrap();
    assert_ne!(checksum_hex(&a).unwrap(), checksum_hex(&c).unwrap());
}

#[test]
fn every_single_bit_flip_is_rejected_with_the_right_error() {
    let good = encode(&small()).unwrap();
    let n = good.len();
    assert!(n < 120, "test value should stay small, is {n} bytes");
    let payload_len = (n - MIN_FILE_LEN) as u64;
    for i in 0..n {
        for bit in 0..8 {
            let mut b = good.clone();
            b[i] ^= 1 << bit;
            let err = decode::<Record>(&b, "t.rovdb").expect_err("a bit flip must be rejected");
            // verify() must agree with decode() on every framing/checksum error.
            assert_eq!(
                verify(&b, "t.rovdb").unwrap_err().to_string(),
                err.to_string()
            );
            let ok = match (i, &err) {
                (0..=7, DbError::BadMagic { .. }) => true,
                (
                    8..=11,
                    DbError::UnsupportedVersion {
                        found, supported, ..
                    },
                ) => {
                    *found == FORMAT_VERSION ^ (1 << (8 * (i - 8) + bit))
                        && *supported == FORMAT_VERSION
                }
                (12..=19, _) => {
                    let forged = payload_len ^ (1u64 << (8 * (i - 12) + bit));
                    match &err {
                        DbError::Truncated {
                            expected, actual, ..
                        } => {
                            forged > payload_len
                                && *actual == n as u64
                                && *expected == forged.saturating_add(MIN_FILE_LEN as u64)
                        }
                        DbError::TrailingBytes {
                            extra,
                            region: TrailingRegion::File,
                            ..
                        } => forged < payload_len && *extra == payload_len - forged,
                        _ => false,
                    }
                }
                (20.., DbError::BadChecksum { .. }) => true,
                _ => false,
            };
            assert!(ok, "byte {i} bit {bit}: unexpected error {err:?}");
        }
    }
}

#[test]
fn every_truncation_is_rejected_as_truncated() {
    let good = encode(&small()).unwrap();
    for len in 0..good.len() {
        let err = decode::<Record>(&good[..len], "t.rovdb").unwrap_err();
        match err {
            DbError::Truncated {
                expected, actual, ..
            } => {
                assert_eq!(actual, len as u64);
                // Before the length field is complete only the minimum size is known.
                let want = if len < HEADER_LEN {
                    MIN_FILE_LEN
                } else {
                    good.len()
                };
                assert_eq!(expected, want as u64, "cut at {len}");
            }
            e => panic!("cut at {len}: expected Truncated, got {e:?}"),
        }
        assert!(verify(&good[..len], "t.rovdb").is_err());
        assert!(checksum_hex(&good[..len]).is_err());
    }
}

#[test]
fn foreign_files_are_not_a_database() {
    for bytes in [
        &b"x"[..],
        b"ROVOCDA",
        b"PK\x03\x04 not a database at all, but long enough to have a header and more",
        b"rovocdb\0\x01\0\0\0",
    ] {
        let err = decode::<Record>(bytes, "foo.zip").unwrap_err();
        assert!(matches!(err, DbError::BadMagic { .. }), "{err:?}");
        assert_eq!(
            err.to_string(),
            "foo.zip: not a rov-oc database (wrong magic number)"
        );
    }
    // An empty file is a (fully) truncated database.
    assert!(matches!(
        decode::<Record>(b"", "empty.rovdb").unwrap_err(),
        DbError::Truncated { actual: 0, .. }
    ));
}

#[test]
fn forged_huge_length_is_truncated_not_an_allocation() {
    let good = encode(&small()).unwrap();
    for forged in [1u64 << 40, u64::MAX, u64::MAX - 51, (1 << 63) + 7] {
        let b = with_length_field(&good, forged);
        let err = decode::<Record>(&b, "t.rovdb").unwrap_err();
        match err {
            DbError::Truncated {
                expected, actual, ..
            } => {
                assert_eq!(actual, good.len() as u64);
                assert_eq!(expected, forged.saturating_add(52));
            }
            e => panic!("length {forged}: expected Truncated, got {e:?}"),
        }
    }
}

#[test]
fn forged_length_inside_a_checksummed_payload_is_a_decode_error() {
    // bincode standard varint: 253 = a u64 follows. A Vec<f64> claiming 2^40 elements, and a
    // String claiming 2^40 bytes, behind a valid checksum: the decode limit must refuse them
    // before allocating.
    let mut forged = vec![253u8];
    forged.extend_from_slice(&(1u64 << 40).to_le_bytes());
    forged.extend_from_slice(&[0; 16]);
    let b = frame(FORMAT_VERSION, &forged);
    verify(&b, "t.rovdb").unwrap();
    for err in [
        decode::<Vec<f64>>(&b, "t.rovdb").unwrap_err(),
        decode::<String>(&b, "t.rovdb").unwrap_err(),
        decode::<Vec<Record>>(&b, "t.rovdb").unwrap_err(),
    ] {
        match &err {
            DbError::Decode { file, message } => {
                assert_eq!(file, "t.rovdb");
                assert!(message.contains("limit"), "{message}");
            }
            e => panic!("expected Decode, got {e:?}"),
        }
    }
}

#[test]
fn trailing_bytes_after_the_checksum_are_rejected() {
    let good = encode(&small()).unwrap();
    for extra in [1usize, 2, 32, 1000] {
        let mut b = good.clone();
        b.extend(std::iter::repeat_n(0u8, extra));
        let err = decode::<Record>(&b, "t.rovdb").unwrap_err();
        match &err {
            DbError::TrailingBytes {
                extra: e,
                region: TrailingRegion::File,
                ..
            } => assert_eq!(*e, extra as u64),
            e => panic!("expected TrailingBytes, got {e:?}"),
        }
        assert!(err.to_string().contains("trailing"), "{err}");
    }
}

#[test]
fn trailing_bytes_inside_the_payload_are_rejected() {
    // A valid container whose payload holds more than the type being read (another schema).
    let b = encode(&(small(), 12345u32)).unwrap();
    verify(&b, "t.rovdb").unwrap();
    let err = decode::<Record>(&b, "t.rovdb").unwrap_err();
    match err {
        DbError::TrailingBytes {
            extra,
            region: TrailingRegion::Payload,
            ..
        } => assert_eq!(extra, 3), // 12345 as a varint: 251 + u16
        e => panic!("expected TrailingBytes in the payload, got {e:?}"),
    }
    // And a payload too short for the type is a Decode error, not a panic.
    let b = encode(&7u8).unwrap();
    assert!(matches!(
        decode::<Record>(&b, "t.rovdb").unwrap_err(),
        DbError::Decode { .. }
    ));
}

#[test]
fn unknown_version_is_rejected_and_named() {
    let payload = bincode::encode_to_vec(small(), bincode::config::standard()).unwrap();
    for v in [0u32, 1, 2, 3, 17, u32::MAX] {
        let b = frame(v, &payload);
        let err = decode::<Record>(&b, "db/future.rovdb").unwrap_err();
        assert!(
            matches!(err, DbError::UnsupportedVersion { found, supported: 4, .. } if found == v),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(msg.starts_with("db/future.rovdb: "), "{msg}");
        assert!(msg.contains(&format!("version {v}")), "{msg}");
        assert!(msg.contains("field `format_version`"), "{msg}");
        assert!(
            msg.contains("reads version 4") && msg.contains("rebuild"),
            "{msg}"
        );
        assert!(verify(&b, "x").is_err() && checksum_hex(&b).is_err());
    }
}

#[test]
fn messages_name_the_file_and_the_problem() {
    let mut b = encode(&small()).unwrap();
    let last = b.len() - 1;
    b[last] ^= 0x80;
    assert_eq!(
        decode::<Record>(&b, "database/default.rovdb")
            .unwrap_err()
            .to_string(),
        "database/default.rovdb: bad checksum: the file is corrupted (SHA-256 mismatch)"
    );
    let good = encode(&small()).unwrap();
    let msg = decode::<Record>(&good[..30], "database/default.rovdb")
        .unwrap_err()
        .to_string();
    assert_eq!(
        msg,
        format!(
            "database/default.rovdb: truncated: the file has 30 bytes, expected {}",
            good.len()
        )
    );
}

#[test]
fn write_file_then_read_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("db.rovdb");
    write_file(&p, &sample()).unwrap();
    let back: Record = read_file(&p).unwrap();
    assert_eq!(back, sample());
    // Overwrite with another value; no temporary is left behind.
    write_file(&p, &small()).unwrap();
    assert_eq!(read_file::<Record>(&p).unwrap(), small());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn read_file_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("missing.rovdb");
    let err = read_file::<Record>(&p).unwrap_err();
    assert!(matches!(err, DbError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("missing.rovdb"), "{err}");
    // A corrupted file on disk: the message names its path.
    let mut b = encode(&small()).unwrap();
    b[25] ^= 1;
    std::fs::write(&p, &b).unwrap();
    let err = read_file::<Record>(&p).unwrap_err();
    assert!(matches!(err, DbError::BadChecksum { .. }), "{err:?}");
    assert!(
        err.to_string()
            .starts_with(&format!("{}: bad checksum", p.display())),
        "{err}"
    );
}

/// A value whose encoding always fails.
struct Unencodable;

impl bincode::Encode for Unencodable {
    fn encode<E: bincode::enc::Encoder>(
        &self,
        _: &mut E,
    ) -> Result<(), bincode::error::EncodeError> {
        Err(bincode::error::EncodeError::Other("refused on purpose"))
    }
}

fn previous(dir: &Path) -> (std::path::PathBuf, Vec<u8>) {
    let p = dir.join("default.rovdb");
    write_file(&p, &sample()).unwrap();
    let before = std::fs::read(&p).unwrap();
    (p, before)
}

#[test]
fn failed_encode_leaves_the_previous_file_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let (p, before) = previous(dir.path());
    let err = write_file(&p, &Unencodable).unwrap_err();
    assert!(matches!(err, DbError::Encode { .. }), "{err:?}");
    assert!(err.to_string().contains("refused on purpose"), "{err}");
    assert_eq!(std::fs::read(&p).unwrap(), before);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn failed_write_leaves_the_previous_file_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let (p, before) = previous(dir.path());
    // Make the writer fail part-way: a directory occupies the temporary file's name, so the
    // temporary cannot be created (this works even as root, where permissions do not).
    let tmp = dir
        .path()
        .join(format!(".default.rovdb.{}.tmp", std::process::id()));
    std::fs::create_dir(&tmp).unwrap();
    let err = write_file(&p, &small()).unwrap_err();
    assert!(matches!(err, DbError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("default.rovdb"), "{err}");
    assert_eq!(std::fs::read(&p).unwrap(), before);
    assert_eq!(read_file::<Record>(&p).unwrap(), sample());
    // A write into a folder that does not exist fails too, naming the file.
    let q = dir.path().join("no-such-dir").join("x.rovdb");
    let err = write_file(&q, &small()).unwrap_err();
    assert!(err.to_string().contains("x.rovdb"), "{err}");
}

#[test]
fn empty_payload_is_the_smallest_container() {
    // The empty payload is the smallest container.
    let b = encode(&()).unwrap();
    assert_eq!(b.len(), MIN_FILE_LEN);
    decode::<()>(&b, "t").unwrap();
    assert_eq!(container::PAYLOAD_LIMIT, 512 * 1024 * 1024);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Arbitrary bytes, with or without a valid magic and version, never panic.
    #[test]
    fn arbitrary_bytes_never_panic(tail in proptest::collection::vec(any::<u8>(), 0..200),
                                   prefix in 0usize..3) {
        let mut b = match prefix {
            0 => Vec::new(),
            1 => b"ROVOCDB\0".to_vec(),
            _ => b"ROVOCDB\0\x01\0\0\0".to_vec(),
        };
        b.extend_from_slice(&tail);
        let _ = decode::<Record>(&b, "p");
        let _ = verify(&b, "p");
        let _ = checksum_hex(&b);
    }

    /// Arbitrary payloads behind a valid checksum reach the decoder: they must decode or fail
    /// cleanly, never panic or abort, whatever lengths they claim.
    #[test]
    fn arbitrary_checksummed_payloads_never_panic(
        payload in proptest::collection::vec(any::<u8>(), 0..200)) {
        let b = frame(FORMAT_VERSION, &payload);
        prop_assert!(verify(&b, "p").is_ok());
        let _ = decode::<Record>(&b, "p");
        let _ = decode::<Vec<Vec<f64>>>(&b, "p");
        let _ = decode::<Vec<String>>(&b, "p");
    }

    /// Round trip and determinism over random values.
    #[test]
    fn random_records_round_trip(name in ".{0,20}",
                                 samples in proptest::collection::vec(-1e9f64..1e9, 0..20),
                                 id in any::<u32>(), status in any::<Option<i64>>()) {
        let v = Record {
            name, samples, status,
            inner: Inner { id, label: "l".into(), flags: vec![id % 2 == 0] },
            children: vec![],
        };
        let b = encode(&v).unwrap();
        prop_assert_eq!(&b, &encode(&v.clone()).unwrap());
        prop_assert_eq!(decode::<Record>(&b, "p").unwrap(), v);
    }
}
