//! The on-disk cache of what is costly to compute from a robot and the same every time:
//! simplified collision hulls and allowed-collision pairs. One file per entry, named by
//! a 64-bit hash of everything the entry is computed from, so a second process (an eval
//! worker, a Ray task, the next run) reads it instead of computing it again.
//!
//! Entries read or written are kept in the process as well, so building a robot's
//! simulator again (an eval worker's next cell) costs neither the computation nor a
//! file read.
//!
//! The folder is `$REACHLAB_CACHE_DIR`, else `$XDG_CACHE_HOME/reachlab`, else
//! `~/.cache/reachlab`; `REACHLAB_CACHE_DIR=` (empty) turns the disk cache off. The cache
//! never decides a result: every entry is checked by its reader against what it was
//! computed from, and an entry that is missing, unreadable or fails the check is
//! computed again and rewritten. Writes go to a temporary file renamed into place, so a
//! reader never sees half an entry; a cache folder that cannot be written is skipped.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, PoisonError};

/// An entry in memory: kind, key, bytes.
type Entry = (String, u64, Arc<[u8]>);

/// Entries this process has read or written.
static MEMORY: Mutex<Vec<Entry>> = Mutex::new(Vec::new());

fn remember(kind: &str, key: u64, bytes: Arc<[u8]>) {
    let mut memory = MEMORY.lock().unwrap_or_else(PoisonError::into_inner);
    memory.retain(|(k, x, _)| !(k == kind && *x == key));
    memory.push((kind.to_string(), key, bytes));
}

/// The cache folder, `None` when the disk cache is off or no folder can be named.
fn folder() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("REACHLAB_CACHE_DIR") {
        return (!dir.is_empty()).then(|| PathBuf::from(dir));
    }
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|d| !d.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").filter(|d| !d.is_empty()).map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("reachlab"))
}

fn path(kind: &str, key: u64) -> Option<PathBuf> {
    Some(folder()?.join(kind).join(format!("{key:016x}.bin")))
}

/// The bytes stored under `kind`/`key`, if any.
pub(crate) fn read(kind: &str, key: u64) -> Option<Arc<[u8]>> {
    let memory = MEMORY.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((_, _, bytes)) = memory.iter().find(|(k, x, _)| k == kind && *x == key) {
        return Some(bytes.clone());
    }
    drop(memory);
    let bytes: Arc<[u8]> = std::fs::read(path(kind, key)?).ok()?.into();
    remember(kind, key, bytes.clone());
    Some(bytes)
}

/// Stores `bytes` under `kind`/`key`, replacing what was there; a failure is ignored
/// (the entry is computed again next time).
pub(crate) fn write(kind: &str, key: u64, bytes: &[u8]) {
    remember(kind, key, bytes.into());
    let Some(path) = path(kind, key) else { return };
    let Some(dir) = path.parent() else { return };
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    let temporary = dir.join(format!(".{key:016x}.{}.tmp", std::process::id()));
    if std::fs::write(&temporary, bytes).is_ok() && std::fs::rename(&temporary, &path).is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
}

/// FNV-1a, 64 bits: a hash that is the same in every process, build and release (std's
/// `DefaultHasher` promises neither), for naming cache entries.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Adds bytes.
    pub fn bytes(mut self, bytes: &[u8]) -> Self {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
        self
    }

    /// Adds a number's little-endian bytes.
    pub fn u64(self, x: u64) -> Self {
        self.bytes(&x.to_le_bytes())
    }

    /// Adds numbers' bits.
    pub fn f32s(self, xs: &[f32]) -> Self {
        xs.iter().fold(self, |h, x| h.u64(u64::from(x.to_bits())))
    }

    /// Adds numbers' bits.
    pub fn f64s(self, xs: &[f64]) -> Self {
        xs.iter().fold(self, |h, x| h.u64(x.to_bits()))
    }

    /// Adds a string and its length (so "ab" + "c" differs from "a" + "bc").
    pub fn str(self, s: &str) -> Self {
        self.u64(s.len() as u64).bytes(s.as_bytes())
    }

    /// The hash.
    pub fn finish(self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_its_published_test_vectors() {
        assert_eq!(Fnv::default().finish(), 0xcbf2_9ce4_8422_2325);
        assert_eq!(Fnv::default().bytes(b"a").finish(), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(Fnv::default().bytes(b"foobar").finish(), 0x8594_4171_f739_67e8);
        assert_ne!(Fnv::default().str("ab").str("c").finish(), Fnv::default().str("a").str("bc").finish());
    }
}
