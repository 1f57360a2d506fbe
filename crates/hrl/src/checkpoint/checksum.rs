//! Checksums of a checkpoint's files: the BLAKE3 hash of every file but `meta.json`, recorded in
//! `meta.json` when the checkpoint is written, and of `meta.json`'s own content, so that a load
//! can tell a folder that is exactly what was written from one that a disk, a copy or an
//! interrupted sync has changed.
//!
//! `meta.json` cannot hold the digest of its own bytes, so [`meta_digest`] hashes the metadata
//! as parsed (serialized again, with its own digest left out): a changed value is caught, a
//! changed byte that leaves every value as it was (white space) is harmless.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use super::{Meta, err};
use crate::error::Result;

/// The file every other file's checksum is recorded in.
pub const META_FILE: &str = "meta.json";

/// The BLAKE3 hash of `bytes` as 64 lowercase hex digits (a cryptographic hash, fast enough
/// that checking a MADDPG checkpoint's replay buffers costs little beside writing them).
pub fn hash_hex(bytes: &[u8]) -> String {
    blake3::hash(bytes).to_hex().to_string()
}

/// Checksums by file name.
pub type Checksums = BTreeMap<String, String>;

/// Writes `bytes` to `dir/name` and records their checksum in `known`, so that the save need not
/// read a large file back to hash it.
pub fn write_hashed(dir: &Path, name: &str, bytes: &[u8], known: &mut Checksums) -> Result<()> {
    let p = dir.join(name);
    fs::write(&p, bytes).map_err(|e| err(&p, format!("cannot write: {e}")))?;
    known.insert(name.to_owned(), hash_hex(bytes));
    Ok(())
}

/// The checksum of every file in `dir` except `meta.json`, by file name: those in `known` as
/// given, the others read back and hashed.
pub fn digest_files(dir: &Path, known: &Checksums) -> Result<Checksums> {
    let entries = fs::read_dir(dir).map_err(|e| err(dir, format!("cannot list: {e}")))?;
    let mut sums = BTreeMap::new();
    for entry in entries {
        let entry = entry.map_err(|e| err(dir, format!("cannot list: {e}")))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == META_FILE {
            continue;
        }
        if let Some(sum) = known.get(&name) {
            sums.insert(name, sum.clone());
            continue;
        }
        let p = entry.path();
        let bytes = fs::read(&p).map_err(|e| err(&p, format!("cannot read back: {e}")))?;
        sums.insert(name, hash_hex(&bytes));
    }
    Ok(sums)
}

/// The digest of `meta`'s content with its own digest field left out.
pub fn meta_digest(meta: &Meta) -> String {
    let mut m = meta.clone();
    m.meta_checksum = None;
    hash_hex(serde_json::to_string(&m).unwrap_or_default().as_bytes())
}

/// Checks that `dir`'s metadata and every file it lists are what was written. A checkpoint
/// written before checksums existed has none; it passes, and the returned warning says so.
pub fn verify(dir: &Path, meta: &Meta) -> Result<Option<String>> {
    let Some(sums) = &meta.checksums else {
        return Ok(Some(format!(
            "warning: checkpoint {} has no checksums (written by an earlier hmappo); its files are used unverified",
            dir.display()
        )));
    };
    if meta.meta_checksum.as_deref() != Some(meta_digest(meta).as_str()) {
        return Err(mismatch(&dir.join(META_FILE)));
    }
    for (name, want) in sums {
        let p = dir.join(name);
        let bytes = fs::read(&p).map_err(|e| err(&p, format!("cannot read: {e}")))?;
        if hash_hex(&bytes) != *want {
            return Err(mismatch(&p));
        }
    }
    Ok(None)
}

fn mismatch(path: &Path) -> crate::error::HrlError {
    err(
        path,
        "its checksum does not match the one recorded in meta.json: the file is corrupt",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_of_nothing_is_blake3s_published_one() {
        assert_eq!(
            hash_hex(b""),
            "af1349b9f5f9a1a6a0404dea36dcc9499bcb25c9adc112b7cc9a93cae41f3262"
        );
    }

    // The metadata's digest is taken again from what a load parses, so every float in it must
    // read back exactly: this multiplier, written by a training run, did not with serde_json's
    // default float parser (the checkpoint was then refused as corrupt).
    #[test]
    fn a_written_metadata_reads_back_to_the_same_digest() {
        let scenario = uwsim::Scenario::default();
        let cfg = crate::config::TrainConfig::default();
        let mut meta = crate::checkpoint::meta_for(&scenario, &cfg, 64);
        meta.covert_multiplier = Some(9.438_172_969_806_747);
        meta.meta_checksum = Some(meta_digest(&meta));
        let text = serde_json::to_string(&meta).unwrap();
        let back: Meta = serde_json::from_str(&text).unwrap();
        assert_eq!(
            back.covert_multiplier.map(f64::to_bits),
            meta.covert_multiplier.map(f64::to_bits)
        );
        assert_eq!(
            back.meta_checksum.as_deref(),
            Some(meta_digest(&back).as_str())
        );
    }
}
