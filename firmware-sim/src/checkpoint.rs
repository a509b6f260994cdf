//! The vehicle computer's non-volatile storage, emulated by files in `--state-dir`.
//!
//! Two files: `tables.auvt` (the accepted tables, written once per upload) and
//! `progress.bin` (a 76-byte record: mission id, mode, automaton state, counters, last nav
//! time, the energy used and the GPS-fix accounting at that time; written whenever one
//! of the first ones changes). Each is written to a temporary file,
//! synced and renamed over the old one, so a crash at any moment leaves either the old
//! or the new file, never a torn one. The progress record carries a CRC and the
//! mission id of the tables it belongs to; a record that fails either check is ignored.
//!
//! Paths are built once at start: saving allocates nothing (std turns short paths into
//! C strings on the stack).

use std::fs::{self, File};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

use auvplan_core::link::{Mode, StatusError};
use auvplan_core::tables::crc32;
use auvplan_core::vehicle::Fix;

const MAGIC: [u8; 4] = *b"AUVP";
/// 2 added the energy and the fix accounting, 3 widened the automaton states to a
/// composite's 64-bit tuples; an older record is ignored (the mission resumes as
/// after a restart without one).
const VERSION: u32 = 3;
pub const PROGRESS_LEN: usize = 76;

/// What the vehicle needs to resume a mission after a restart. The plan itself is not
/// kept: the vehicle re-plans from its navigation and this automaton state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// CRC32 of the tables file this record belongs to.
    pub mission_id: u32,
    pub mode: Mode,
    pub last_error: StatusError,
    /// The automaton state: the DFA's, or a composite's packed tuple.
    pub dfa_state: u64,
    /// The state before the last label read (a re-plan roots the automaton there).
    pub dfa_before: u64,
    /// The DFA has read the first navigated label.
    pub dfa_started: bool,
    pub replans: u32,
    pub uploads_accepted: u32,
    pub uploads_rejected: u32,
    pub restarts: u32,
    pub last_nav_t_s: f32,
    /// Energy used by `last_nav_t_s`, J.
    pub energy_used_j: f32,
    /// The GPS-fix accounting at `last_nav_t_s`.
    pub fix: Fix,
}

impl Progress {
    pub fn encode(&self) -> [u8; PROGRESS_LEN] {
        let mut b = [0u8; PROGRESS_LEN];
        let words: [u32; 18] = [
            u32::from_le_bytes(MAGIC),
            VERSION,
            self.mission_id,
            self.mode.code(),
            self.last_error.code(),
            self.dfa_state as u32,
            u32::from(self.dfa_started),
            self.replans,
            self.uploads_accepted,
            self.uploads_rejected,
            self.restarts,
            self.last_nav_t_s.to_bits(),
            self.dfa_before as u32,
            self.energy_used_j.to_bits(),
            self.fix.underwater_s.to_bits(),
            self.fix.surface_s.to_bits(),
            (self.dfa_state >> 32) as u32,
            (self.dfa_before >> 32) as u32,
        ];
        for (chunk, w) in b.chunks_exact_mut(4).zip(words) {
            chunk.copy_from_slice(&w.to_le_bytes());
        }
        let crc = crc32(&b[..PROGRESS_LEN - 4]);
        b[PROGRESS_LEN - 4..].copy_from_slice(&crc.to_le_bytes());
        b
    }

    pub fn decode(b: &[u8]) -> Option<Progress> {
        if b.len() != PROGRESS_LEN {
            return None;
        }
        let (body, crc) = b.split_at(PROGRESS_LEN - 4);
        if crc32(body).to_le_bytes() != crc {
            return None;
        }
        let w = |i: usize| {
            body.get(i * 4..i * 4 + 4)
                .and_then(|s| s.try_into().ok())
                .map(u32::from_le_bytes)
        };
        if w(0)? != u32::from_le_bytes(MAGIC) || w(1)? != VERSION {
            return None;
        }
        let last_nav_t_s = f32::from_bits(w(11)?);
        // A broken number is no record: resuming from it could hide a late fix.
        let finite = |i: usize| {
            w(i).map(f32::from_bits)
                .filter(|v| v.is_finite() && *v >= 0.0)
        };
        Some(Progress {
            mission_id: w(2)?,
            mode: Mode::from_code(w(3)?)?,
            last_error: StatusError::from_code(w(4)?)?,
            dfa_state: u64::from(w(5)?) | u64::from(w(16)?) << 32,
            dfa_started: match w(6)? {
                0 => false,
                1 => true,
                _ => return None,
            },
            replans: w(7)?,
            uploads_accepted: w(8)?,
            uploads_rejected: w(9)?,
            restarts: w(10)?,
            last_nav_t_s: if last_nav_t_s.is_finite() {
                last_nav_t_s
            } else {
                0.0
            },
            dfa_before: u64::from(w(12)?) | u64::from(w(17)?) << 32,
            energy_used_j: finite(13)?,
            fix: Fix {
                underwater_s: finite(14)?,
                surface_s: finite(15)?,
            },
        })
    }
}

/// The state directory.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    dir: PathBuf,
    tables: PathBuf,
    tables_tmp: PathBuf,
    progress: PathBuf,
    progress_tmp: PathBuf,
}

fn write_atomic(dir: &Path, tmp: &Path, dst: &Path, bytes: &[u8]) -> io::Result<()> {
    {
        let mut f = File::create(tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(tmp, dst)?;
    // Make the rename itself durable.
    File::open(dir)?.sync_all()
}

impl Checkpoint {
    pub fn open(dir: &Path) -> io::Result<Self> {
        fs::create_dir_all(dir)?;
        Ok(Checkpoint {
            dir: dir.to_path_buf(),
            tables: dir.join("tables.auvt"),
            tables_tmp: dir.join("tables.auvt.tmp"),
            progress: dir.join("progress.bin"),
            progress_tmp: dir.join("progress.bin.tmp"),
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn save_tables(&self, bytes: &[u8]) -> io::Result<()> {
        write_atomic(&self.dir, &self.tables_tmp, &self.tables, bytes)
    }

    pub fn save_progress(&self, p: &Progress) -> io::Result<()> {
        write_atomic(&self.dir, &self.progress_tmp, &self.progress, &p.encode())
    }

    /// Reads the saved tables into `buf`; `Ok(None)` when there are none, an error when
    /// they do not fit.
    pub fn load_tables(&self, buf: &mut [u8]) -> io::Result<Option<usize>> {
        let mut f = match File::open(&self.tables) {
            Ok(f) => f,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e),
        };
        let len = f.metadata()?.len();
        if len > buf.len() as u64 {
            return Err(io::Error::other(format!(
                "{}: {len} bytes exceed the tables buffer of {} bytes",
                self.tables.display(),
                buf.len()
            )));
        }
        let n = len as usize;
        f.read_exact(buf.get_mut(..n).unwrap_or(&mut []))?;
        Ok(Some(n))
    }

    pub fn load_progress(&self) -> Option<Progress> {
        let mut b = [0u8; PROGRESS_LEN + 1];
        let mut f = File::open(&self.progress).ok()?;
        let mut n = 0;
        while n < b.len() {
            match f.read(&mut b[n..]) {
                Ok(0) => break,
                Ok(k) => n += k,
                Err(_) => return None,
            }
        }
        Progress::decode(b.get(..n)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Progress {
        Progress {
            mission_id: 0xabcd_0123,
            mode: Mode::Executing,
            last_error: StatusError::StaleNav,
            dfa_state: 3,
            dfa_before: 2,
            dfa_started: true,
            replans: 2,
            uploads_accepted: 1,
            uploads_rejected: 4,
            restarts: 1,
            last_nav_t_s: 123.5,
            energy_used_j: 4.5e4,
            fix: Fix {
                underwater_s: 310.0,
                surface_s: 0.0,
            },
        }
    }

    #[test]
    fn progress_round_trips_and_rejects_any_corruption() {
        let p = sample();
        let b = p.encode();
        assert_eq!(Progress::decode(&b), Some(p));
        for i in 0..PROGRESS_LEN {
            let mut c = b;
            c[i] ^= 0x10;
            assert_eq!(Progress::decode(&c), None, "byte {i}");
        }
        assert_eq!(Progress::decode(&b[..10]), None);
        // A record whose fix is not a number is refused, even with a good CRC.
        let bad = Progress {
            fix: Fix {
                underwater_s: f32::NAN,
                surface_s: 0.0,
            },
            ..p
        };
        assert_eq!(Progress::decode(&bad.encode()), None);
        // A version-1 record (64 bytes) is not read as this one.
        let mut v1 = [0u8; 64];
        v1[..4].copy_from_slice(&MAGIC);
        v1[4..8].copy_from_slice(&1u32.to_le_bytes());
        let crc = crc32(&v1[..60]);
        v1[60..].copy_from_slice(&crc.to_le_bytes());
        assert_eq!(Progress::decode(&v1), None);
        // Nor a version-2 one (72 bytes, 16-bit DFA states).
        let mut v2 = [0u8; 72];
        v2[..4].copy_from_slice(&MAGIC);
        v2[4..8].copy_from_slice(&2u32.to_le_bytes());
        let crc = crc32(&v2[..68]);
        v2[68..].copy_from_slice(&crc.to_le_bytes());
        assert_eq!(Progress::decode(&v2), None);
    }

    #[test]
    fn a_composite_tuple_wider_than_32_bits_round_trips() {
        let p = Progress {
            dfa_state: 0x0000_0003_8000_0001,
            dfa_before: 0x0000_0002_0000_0001,
            ..sample()
        };
        assert_eq!(Progress::decode(&p.encode()), Some(p));
    }

    #[test]
    fn files_survive_a_reopen_and_leave_no_temporaries() {
        let dir = std::env::temp_dir().join(format!("auvplan-ckpt-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let c = Checkpoint::open(&dir).unwrap();
        let mut buf = [0u8; 16];
        assert_eq!(c.load_tables(&mut buf).unwrap(), None);
        assert_eq!(c.load_progress(), None);
        c.save_tables(b"tables!").unwrap();
        c.save_progress(&sample()).unwrap();
        let c2 = Checkpoint::open(&dir).unwrap();
        assert_eq!(c2.load_tables(&mut buf).unwrap(), Some(7));
        assert_eq!(&buf[..7], b"tables!");
        assert_eq!(c2.load_progress(), Some(sample()));
        let mut small = [0u8; 3];
        assert!(c2.load_tables(&mut small).is_err());
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
        fs::remove_dir_all(&dir).unwrap();
    }
}
