//! Files that are not complete, uncorrupted checkpoints of this format version are refused with
//! a message naming the file, and never make the reader panic.

mod common;
use common::*;
use dem2d_checkpoint::*;
use std::fs;
use std::path::Path;

/// Rewrites the CRC-32 at the end of a (modified) file so that it matches again.
fn fix_crc(bytes: &mut [u8]) {
    let n = bytes.len() - 4;
    let crc = crc32(&bytes[..n]);
    bytes[n..].copy_from_slice(&crc.to_le_bytes());
}

/// Offset of the body (after magic, version, version string and body length).
fn body_offset(bytes: &[u8]) -> usize {
    let n = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    16 + n + 8
}

#[test]
fn valid_file_reads_back() {
    let bytes = small_checkpoint();
    assert_eq!(&bytes[..8], b"DEM2DCKP");
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 4);
    let s = decode_state(&bytes, &fake_path()).unwrap();
    assert_eq!(s.step, 3000);
    assert!(encode_state(&s) == bytes);
}

#[test]
fn truncated_files_are_refused() {
    let bytes = small_checkpoint();
    let dir = temp_dir();
    let path = dir.path().join("checkpoint_000000003000.bin");
    let mut lengths: Vec<usize> = (0..bytes.len()).step_by(97).collect();
    lengths.extend(bytes.len() - 16..bytes.len());
    lengths.extend(0..40);
    println!(
        "file of {} bytes, {} truncations",
        bytes.len(),
        lengths.len()
    );
    for (k, &len) in lengths.iter().enumerate() {
        let cut = &bytes[..len];
        let err = decode_state(cut, &path).unwrap_err();
        let msg = err.to_string();
        assert!(
            matches!(err, CheckpointError::Truncated { .. }),
            "length {len}: {msg}"
        );
        assert!(msg.contains("truncated checkpoint"), "{msg}");
        assert!(msg.contains(&path.display().to_string()), "{msg}");
        // Every tenth one through the file system too.
        if k % 10 == 0 {
            fs::write(&path, cut).unwrap();
            let err = read_checkpoint(&path).unwrap_err();
            assert!(matches!(err, CheckpointError::Truncated { .. }), "{err}");
            assert!(load_world(&path, 1).is_err());
        }
    }
    let e = decode_state(&bytes[..bytes.len() - 1], &path).unwrap_err();
    assert!(e.to_string().contains("the end is missing"), "{e}");
}

#[test]
fn single_bit_flips_are_refused() {
    let bytes = small_checkpoint();
    let mut checked = 0;
    let mut kinds = [0usize; 5];
    for offset in (0..bytes.len())
        .step_by(7)
        .chain(bytes.len() - 8..bytes.len())
    {
        let bit = offset % 8;
        let mut b = bytes.clone();
        b[offset] ^= 1 << bit;
        let err = decode_state(&b, &fake_path()).unwrap_err();
        let k = match err {
            CheckpointError::NotACheckpoint { .. } => 0,
            CheckpointError::Truncated { .. } => 1,
            CheckpointError::Checksum { .. } => 2,
            CheckpointError::Malformed { .. } => 3,
            CheckpointError::Version { .. } => 4,
            ref e => panic!("offset {offset}: unexpected {e}"),
        };
        kinds[k] += 1;
        if offset >= body_offset(&bytes) {
            assert!(
                err.to_string().contains("CRC-32 mismatch"),
                "offset {offset}: {err}"
            );
        }
        checked += 1;
    }
    println!("{checked} flips: not-a-checkpoint / truncated / checksum / malformed / version = {kinds:?}");
    assert!(kinds[2] > checked / 2);
    // Flips in the magic say so.
    let mut b = bytes.clone();
    b[3] ^= 0x10;
    let msg = decode_state(&b, &fake_path()).unwrap_err().to_string();
    assert_eq!(
        msg,
        "/nowhere/checkpoint_000000003000.bin: not a dem2d checkpoint (it does not start with the bytes DEM2DCKP)"
    );
}

#[test]
fn other_format_version_is_refused() {
    let mut bytes = small_checkpoint();
    bytes[8..12].copy_from_slice(&7u32.to_le_bytes());
    // Without a matching checksum: a corrupted version field, not a file from another version.
    let err = decode_state(&bytes, &fake_path()).unwrap_err();
    assert!(matches!(err, CheckpointError::Malformed { .. }), "{err}");
    assert!(err.to_string().contains("corrupted"), "{err}");
    // A consistent file of another version.
    fix_crc(&mut bytes);
    let err = decode_state(&bytes, &fake_path()).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            CheckpointError::Version {
                found: 7,
                expected: 4,
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.starts_with(&format!(
            "/nowhere/checkpoint_000000003000.bin: checkpoint format version 7 (written by dem2d {DEM2D_VERSION}), this dem2d ("
        )),
        "{msg}"
    );
    assert!(msg.ends_with("reads versions 1 to 4"), "{msg}");
    // A future version whose header is only magic + version + CRC.
    let mut tiny = b"DEM2DCKP".to_vec();
    tiny.extend_from_slice(&5u32.to_le_bytes());
    tiny.extend_from_slice(&[0; 4]);
    fix_crc(&mut tiny);
    let msg = decode_state(&tiny, &fake_path()).unwrap_err().to_string();
    assert!(
        msg.contains("checkpoint format version 5, this dem2d"),
        "{msg}"
    );
}

#[test]
fn other_files_are_not_checkpoints() {
    let dir = temp_dir();
    for (name, content) in [
        ("scenario.toml", &b"[run]\nduration = 1.0\n"[..]),
        ("image.png", &b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR"[..]),
        ("short.bin", &b"DEM"[..]),
        ("empty.bin", &b""[..]),
        ("x.bin", &b"x"[..]),
    ] {
        let path = dir.path().join(name);
        fs::write(&path, content).unwrap();
        let msg = read_checkpoint(&path).unwrap_err().to_string();
        assert!(msg.starts_with(&path.display().to_string()), "{msg}");
        match name {
            "short.bin" | "empty.bin" => assert!(msg.contains("truncated"), "{msg}"),
            _ => assert!(msg.contains("not a dem2d checkpoint"), "{msg}"),
        }
    }
    let missing = dir.path().join("nope.bin");
    let msg = read_checkpoint(&missing).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("cannot read checkpoint {}", missing.display())),
        "{msg}"
    );
}

/// Lengths that claim more than the file holds, behind a valid checksum (a crafted file, or a
/// bug): refused before anything is allocated.
#[test]
fn absurd_lengths_are_refused() {
    let bytes = small_checkpoint();
    let body = body_offset(&bytes);
    // The body length.
    let mut b = bytes.clone();
    b[body - 8..body].copy_from_slice(&u64::MAX.to_le_bytes());
    fix_crc(&mut b);
    let msg = decode_state(&b, &fake_path()).unwrap_err().to_string();
    assert!(msg.contains("truncated"), "{msg}");
    // The version string length.
    let mut b = bytes.clone();
    b[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    fix_crc(&mut b);
    let msg = decode_state(&b, &fake_path()).unwrap_err().to_string();
    assert!(
        msg.contains("malformed") && msg.contains("longer than"),
        "{msg}"
    );
    // The first sequence of the body (materials) follows the params; find it by its value.
    let n_mat = 2u64.to_le_bytes();
    let at = (body..bytes.len() - 8)
        .find(|&k| bytes[k..k + 8] == n_mat && bytes[k + 8..k + 16] == 5u64.to_le_bytes())
        .expect("materials count followed by the length of \"glass\"");
    for huge in [u64::MAX, 1 << 40, bytes.len() as u64] {
        let mut b = bytes.clone();
        b[at..at + 8].copy_from_slice(&huge.to_le_bytes());
        fix_crc(&mut b);
        let msg = decode_state(&b, &fake_path()).unwrap_err().to_string();
        assert!(
            msg.contains("malformed checkpoint: materials at byte") && msg.contains("remain"),
            "{msg}"
        );
    }
    // Trailing garbage after a valid file.
    let mut b = bytes.clone();
    b.extend_from_slice(b"junk");
    let msg = decode_state(&b, &fake_path()).unwrap_err().to_string();
    assert!(msg.contains("unexpected bytes at the end"), "{msg}");
}

/// A decodable file whose contents the engine refuses gives the engine's reason and the file.
#[test]
fn inconsistent_state_is_refused_by_load_world() {
    let mut w = world(40, 1);
    for _ in 0..10 {
        w.step().unwrap();
    }
    let mut s = w.to_state();
    s.particles.theta.pop();
    let dir = temp_dir();
    let path = dir.path().join("checkpoint_000000000010.bin");
    fs::write(&path, encode_state(&s)).unwrap();
    read_checkpoint(&path).unwrap();
    let msg = load_world(&path, 1).err().unwrap().to_string();
    assert!(
        msg.starts_with(&path.display().to_string())
            && msg.contains("does not give a valid world: inconsistent state"),
        "{msg}"
    );
    // A pair whose second disc lies beyond the rows (the sweep would index out of bounds) is
    // refused by the reader.
    let mut s = w.to_state();
    s.pairs.j.push(u32::MAX);
    s.pairs.state.push(Default::default());
    *s.pairs.first.last_mut().unwrap() += 1;
    let msg = decode_state(&encode_state(&s), Path::new("c.bin"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("beyond the"), "{msg}");
    // A source that cannot draw radii (World::from_state does not check it) is refused too.
    let mut s = w.to_state();
    s.sources[0].size = dem2d_engine::SizeDistribution::Choice(vec![]);
    let msg = decode_state(&encode_state(&s), Path::new("c.bin"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("source 'inlet'"), "{msg}");
}
