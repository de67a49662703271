//! The submission log: a write-ahead log that makes a submission durable before its 202
//! with one shared `fdatasync` instead of the four fsyncs a job folder of its own needs
//! (request, status, the folder and `jobs/`).
//!
//! A submission appends one record (the job's id, its request and its first status) and
//! waits for a group commit of the log ([`GroupSync`]); its folder is written beside it
//! without fsyncs. The folder is made durable later, off the client's path: when the job is
//! first saved (the worker starts it, or it is cancelled), or at a checkpoint. While any
//! record's folder may not be durable, the log keeps it; at the next start
//! [`super::store::Store::open`] rebuilds from the log whatever of those folders a crash
//! lost, then empties the log. A deletion of a job the log still holds appends a tombstone
//! first, so a replay never brings a deleted job back.
//!
//! Record framing: a little-endian u32 payload length, the payload's CRC-32, the payload
//! (JSON). Replay stops at the first record that is short or fails its checksum (a write a
//! crash cut off, never acknowledged) and cuts the file there.

use super::group_commit::GroupSync;
use super::record::JobRecord;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::fs::File;
use std::io::{self, Read};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// File name of the log in the data directory.
pub const LOG_NAME: &str = "submissions.log";

/// Records after which a checkpoint empties the log even while jobs are still queued.
pub const CHECKPOINT_RECORDS: u64 = 4096;

/// Largest record replay accepts (a request is at most the service's body limit, far less).
const MAX_RECORD_BYTES: u32 = 1 << 30;

/// One record of the log.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "op", rename_all = "snake_case")]
pub enum Entry {
    /// A job was accepted: its request as submitted and its first status record.
    Create {
        id: String,
        request: String,
        status: Box<JobRecord>,
    },
    /// A job the log held was deleted.
    Delete { id: String },
}

#[derive(Debug, Default)]
struct LogState {
    /// Bytes of whole records in the file.
    len: u64,
    records: u64,
    /// Ids with a `Create` record in the file.
    logged: HashSet<String>,
    /// Of those, the ids whose folder may not be durable yet.
    pending: HashSet<String>,
}

#[derive(Debug)]
pub struct SubmissionLog {
    path: PathBuf,
    file: File,
    state: Mutex<LogState>,
    sync: GroupSync,
}

fn frame(entry: &Entry) -> io::Result<Vec<u8>> {
    let payload = serde_json::to_vec(entry).map_err(io::Error::other)?;
    let len = u32::try_from(payload.len())
        .ok()
        .filter(|&n| n <= MAX_RECORD_BYTES)
        .ok_or_else(|| io::Error::other("submission log record too large"))?;
    let mut out = Vec::with_capacity(8 + payload.len());
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// The whole records at the start of `bytes`, and how many bytes they take.
fn parse(bytes: &[u8]) -> (Vec<Entry>, u64) {
    let mut entries = Vec::new();
    let mut at = 0usize;
    while let Some(head) = bytes.get(at..at + 8) {
        let len = u32::from_le_bytes([head[0], head[1], head[2], head[3]]);
        let crc = u32::from_le_bytes([head[4], head[5], head[6], head[7]]);
        if len > MAX_RECORD_BYTES {
            break;
        }
        let Some(payload) = bytes.get(at + 8..at + 8 + len as usize) else {
            break;
        };
        if crc32fast::hash(payload) != crc {
            break;
        }
        let Ok(entry) = serde_json::from_slice::<Entry>(payload) else {
            break;
        };
        entries.push(entry);
        at += 8 + len as usize;
    }
    (entries, at as u64)
}

impl SubmissionLog {
    /// Opens (creating if needed) the log at `path` and returns it with the records it
    /// holds; a torn last record is cut off.
    pub fn open(path: &Path) -> io::Result<(Self, Vec<Entry>)> {
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes)?;
        let (entries, len) = parse(&bytes);
        if len < bytes.len() as u64 {
            tracing::warn!(
                path = %path.display(),
                dropped_bytes = bytes.len() as u64 - len,
                "the submission log ends in a torn record (a write a crash cut short): cut off"
            );
            file.set_len(len)?;
            file.sync_all()?;
        }
        let log = Self {
            path: path.to_path_buf(),
            file,
            state: Mutex::new(LogState {
                len,
                records: entries.len() as u64,
                ..LogState::default()
            }),
            sync: GroupSync::default(),
        };
        Ok((log, entries))
    }

    fn state(&self) -> MutexGuard<'_, LogState> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn append_locked(&self, st: &mut LogState, entry: &Entry) -> io::Result<()> {
        let bytes = frame(entry)?;
        if let Err(e) = self.file.write_all_at(&bytes, st.len) {
            // a partial record would hide every later one from replay: cut it off
            let _ = self.file.set_len(st.len);
            return Err(e);
        }
        st.len += bytes.len() as u64;
        st.records += 1;
        Ok(())
    }

    fn commit(&self) -> io::Result<()> {
        self.sync.sync(|| self.file.sync_data())
    }

    /// Logs a new job and returns once the record is durable.
    pub fn create(&self, rec: &JobRecord, request: &str) -> io::Result<()> {
        let entry = Entry::Create {
            id: rec.id.clone(),
            request: request.to_string(),
            status: Box::new(rec.clone()),
        };
        {
            let mut st = self.state();
            self.append_locked(&mut st, &entry)?;
            st.logged.insert(rec.id.clone());
            st.pending.insert(rec.id.clone());
        }
        if let Err(e) = self.commit() {
            // not acknowledged: a later replay must not bring it back (best effort: the
            // tombstone's own commit may fail the same way)
            let _ = self.forget(&rec.id);
            return Err(e);
        }
        Ok(())
    }

    /// Whether the folder of job `id` may not be durable yet.
    pub fn is_pending(&self, id: &str) -> bool {
        self.state().pending.contains(id)
    }

    /// Records that job `id`'s folder is durable; the log is emptied once no folder it
    /// covers is pending.
    pub fn durable(&self, id: &str) -> io::Result<()> {
        let mut st = self.state();
        st.pending.remove(id);
        if st.pending.is_empty() && st.records > 0 {
            self.truncate_locked(&mut st)?;
        }
        Ok(())
    }

    /// Before job `id` is deleted: a tombstone when the log holds its creation.
    pub fn forget(&self, id: &str) -> io::Result<()> {
        {
            let mut st = self.state();
            if !st.logged.contains(id) {
                return Ok(());
            }
            self.append_locked(&mut st, &Entry::Delete { id: id.to_string() })?;
            st.logged.remove(id);
            st.pending.remove(id);
        }
        self.commit()
    }

    /// Whether enough records have gathered for a checkpoint.
    pub fn wants_checkpoint(&self) -> bool {
        self.state().records >= CHECKPOINT_RECORDS
    }

    /// Empties the log after `make_durable` has made the folders of the pending ids it is
    /// given durable; appends wait meanwhile (so none lands between the two).
    pub fn checkpoint(
        &self,
        make_durable: impl FnOnce(&HashSet<String>) -> io::Result<()>,
    ) -> io::Result<()> {
        let mut st = self.state();
        if st.records == 0 {
            return Ok(());
        }
        make_durable(&st.pending)?;
        self.truncate_locked(&mut st)
    }

    fn truncate_locked(&self, st: &mut LogState) -> io::Result<()> {
        // durable before anything forgets the records: a crash that brought back the old
        // length would replay creations of jobs deleted since without their tombstones
        self.file.set_len(0)?;
        self.file.sync_all()?;
        *st = LogState::default();
        tracing::debug!(path = %self.path.display(), "submission log emptied");
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::service::record::{JobStatus, Outputs};

    fn rec(id: &str) -> JobRecord {
        JobRecord {
            id: id.into(),
            name: "t".into(),
            status: JobStatus::Queued,
            created_unix_ms: 1,
            started_unix_ms: None,
            finished_unix_ms: None,
            error: None,
            failure: None,
            sections_total: 1,
            samples_per_section: 1,
            outputs: Outputs {
                exr: true,
                png: false,
                spectra: true,
                ome_zarr: false,
            },
            attempts: 0,
            resumed_sections: 0,
            sections_done: Default::default(),
            render_seconds: 0.0,
            warnings: Vec::new(),
            adopted: false,
        }
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("lsfm-log-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d.join(LOG_NAME)
    }

    #[test]
    fn records_replay_in_order_and_a_torn_tail_is_cut() {
        let p = tmp("torn");
        {
            let (log, e) = SubmissionLog::open(&p).unwrap();
            assert!(e.is_empty());
            log.create(&rec("a"), "{\"x\":1}").unwrap();
            log.create(&rec("b"), "{\"x\":2}").unwrap();
            log.forget("a").unwrap();
        }
        let whole = std::fs::metadata(&p).unwrap().len();
        // a crash in the middle of a fourth record
        let mut f = std::fs::OpenOptions::new().append(true).open(&p).unwrap();
        std::io::Write::write_all(&mut f, &[40, 0, 0, 0, 1, 2, 3, 4, b'{']).unwrap();
        drop(f);
        let (_log, e) = SubmissionLog::open(&p).unwrap();
        assert_eq!(e.len(), 3);
        assert!(
            matches!(&e[0], Entry::Create { id, request, .. } if id == "a" && request == "{\"x\":1}")
        );
        assert!(matches!(&e[1], Entry::Create { id, status, .. } if id == "b" && status.id == "b"));
        assert_eq!(e[2], Entry::Delete { id: "a".into() });
        assert_eq!(
            std::fs::metadata(&p).unwrap().len(),
            whole,
            "the torn record is cut off"
        );
    }

    #[test]
    fn a_corrupted_record_ends_the_replay() {
        let p = tmp("crc");
        {
            let (log, _) = SubmissionLog::open(&p).unwrap();
            log.create(&rec("a"), "{}").unwrap();
            log.create(&rec("b"), "{}").unwrap();
        }
        let mut bytes = std::fs::read(&p).unwrap();
        let last = bytes.len() - 3;
        bytes[last] ^= 0x55;
        std::fs::write(&p, &bytes).unwrap();
        let (_log, e) = SubmissionLog::open(&p).unwrap();
        assert_eq!(
            e.len(),
            1,
            "the record failing its checksum and all after it are dropped"
        );
    }

    #[test]
    fn the_log_empties_once_no_folder_is_pending() {
        let p = tmp("empty");
        let (log, _) = SubmissionLog::open(&p).unwrap();
        log.create(&rec("a"), "{}").unwrap();
        log.create(&rec("b"), "{}").unwrap();
        assert!(log.is_pending("a") && log.is_pending("b"));
        log.durable("a").unwrap();
        assert!(
            std::fs::metadata(&p).unwrap().len() > 0,
            "b still needs its record"
        );
        log.durable("b").unwrap();
        assert_eq!(std::fs::metadata(&p).unwrap().len(), 0);
        // a job no longer in the log is deleted without a tombstone
        log.forget("a").unwrap();
        assert_eq!(std::fs::metadata(&p).unwrap().len(), 0);
    }
}
