//! `GET /v1/jobs/{id}/stack`: the job's output files as a tar (ustar) stream, each section
//! sent as soon as it is on disk, so a client reads the start of a long stack while the rest
//! renders. The archive ends (two zero blocks) when the job is done, failed or cancelled,
//! with the sections that exist; a shutdown aborts the stream instead, so a client never
//! mistakes a cut stream for a whole one.

use super::Shared;
use crate::output::{section_exr_name, section_png_name};
use axum::body::{Body, Bytes};
use std::collections::BTreeSet;
use std::path::Path;
use std::sync::Arc;
use tokio::sync::{broadcast, mpsc};
use tokio_stream::wrappers::ReceiverStream;

type Chunk = Result<Bytes, std::io::Error>;

/// A ustar header for a regular file. `name` must be under 100 bytes (ours are).
pub fn tar_header(name: &str, size: u64, mtime: u64) -> [u8; 512] {
    let mut h = [0u8; 512];
    let field = |h: &mut [u8; 512], at: usize, len: usize, v: &[u8]| {
        let n = v.len().min(len);
        h[at..at + n].copy_from_slice(&v[..n]);
    };
    let octal = |v: u64, len: usize| format!("{v:0w$o}\0", w = len - 1).into_bytes();
    field(&mut h, 0, 100, name.as_bytes());
    field(&mut h, 100, 8, &octal(0o644, 8));
    field(&mut h, 108, 8, &octal(0, 8));
    field(&mut h, 116, 8, &octal(0, 8));
    field(&mut h, 124, 12, &octal(size, 12));
    field(&mut h, 136, 12, &octal(mtime, 12));
    h[148..156].copy_from_slice(b"        ");
    h[156] = b'0';
    field(&mut h, 257, 6, b"ustar\0");
    field(&mut h, 263, 2, b"00");
    field(&mut h, 265, 32, b"lsfm");
    field(&mut h, 297, 32, b"lsfm");
    let sum: u32 = h.iter().map(|&b| u32::from(b)).sum();
    field(&mut h, 148, 8, format!("{sum:06o}\0 ").as_bytes());
    h
}

/// Zero bytes that pad a member of `size` bytes to a 512-byte block.
pub fn tar_padding(size: u64) -> usize {
    ((512 - size % 512) % 512) as usize
}

/// The streamed body of a job's stack.
pub fn body(shared: Arc<Shared>, id: String) -> Body {
    let (tx, rx) = mpsc::channel::<Chunk>(4);
    tokio::spawn(async move {
        if let Err(Stop) = produce(&shared, &id, &tx).await {
            tracing::debug!(%id, "stack stream stopped early");
        }
    });
    Body::from_stream(ReceiverStream::new(rx))
}

/// The client went away or the server is shutting down.
struct Stop;

async fn send(tx: &mpsc::Sender<Chunk>, c: Chunk) -> Result<(), Stop> {
    tx.send(c).await.map_err(|_| Stop)
}

/// Appends one file if it exists; Ok(false) when it does not (yet).
async fn send_file(
    tx: &mpsc::Sender<Chunk>,
    dir: &Path,
    prefix: &str,
    file: &str,
) -> Result<bool, Stop> {
    let path = dir.join(file);
    let Ok(bytes) = tokio::fs::read(&path).await else {
        return Ok(false);
    };
    let mtime = tokio::fs::metadata(&path)
        .await
        .ok()
        .and_then(|m| m.modified().ok())
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_secs());
    let size = bytes.len() as u64;
    let header = tar_header(&format!("{prefix}/{file}"), size, mtime);
    send(tx, Ok(Bytes::copy_from_slice(&header))).await?;
    send(tx, Ok(Bytes::from(bytes))).await?;
    let pad = tar_padding(size);
    if pad > 0 {
        send(tx, Ok(Bytes::from(vec![0u8; pad]))).await?;
    }
    Ok(true)
}

async fn produce(shared: &Shared, id: &str, tx: &mpsc::Sender<Chunk>) -> Result<(), Stop> {
    let Some((mut rec, _, mut rx)) = shared.jobs.subscribe(id) else {
        return Ok(());
    };
    let out = shared.store.out_dir(id);
    let prefix = id.to_string();
    let mut sent_job = false;
    let mut sent: BTreeSet<usize> = BTreeSet::new();
    loop {
        if !sent_job {
            sent_job = send_file(tx, &out, &prefix, "job.json").await?;
        }
        let new: Vec<usize> = rec.sections_done.difference(&sent).copied().collect();
        for k in new {
            if rec.outputs.exr {
                send_file(tx, &out, &prefix, &section_exr_name(k)).await?;
            }
            if rec.outputs.png {
                send_file(tx, &out, &prefix, &section_png_name(k)).await?;
            }
            sent.insert(k);
        }
        if rec.status.is_terminal() {
            send_file(tx, &out, &prefix, "spectra.json").await?;
            send_file(tx, &out, &prefix, "summary.json").await?;
            return send(tx, Ok(Bytes::from(vec![0u8; 1024]))).await;
        }
        tokio::select! {
            _ = shared.shutdown.cancelled() => {
                let _ = tx.send(Err(std::io::Error::other("server shutting down"))).await;
                return Err(Stop);
            }
            r = rx.recv() => {
                if let Err(broadcast::error::RecvError::Closed) = r {
                    // the channel closes after the terminal event: the record says so
                    match shared.jobs.get(id) {
                        Some((r, _)) if r.status.is_terminal() => {}
                        _ => return Err(Stop),
                    }
                }
            }
        }
        match shared.jobs.get(id) {
            Some((r, _)) => rec = r,
            None => return Err(Stop),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tar_header_checksum_and_fields() {
        let h = tar_header("abc/section-0000.exr", 1234, 5);
        assert_eq!(&h[0..20], b"abc/section-0000.exr");
        assert_eq!(&h[124..136], b"00000002322\0");
        assert_eq!(&h[257..263], b"ustar\0");
        let mut copy = h;
        copy[148..156].copy_from_slice(b"        ");
        let sum: u32 = copy.iter().map(|&b| u32::from(b)).sum();
        let stored = std::str::from_utf8(&h[148..154]).unwrap();
        assert_eq!(u32::from_str_radix(stored, 8).unwrap(), sum);
        assert_eq!(tar_padding(1234), 512 * 3 - 1234);
        assert_eq!(tar_padding(1024), 0);
    }
}
