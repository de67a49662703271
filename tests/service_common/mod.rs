//! Helpers for the service tests: tiny jobs, an in-process server on 127.0.0.1:0, an SSE
//! reader, a tar reader and bounded waiting.
#![allow(dead_code)]

use futures_util::StreamExt;
use lsfm::service::{self, Config, Server};
use serde_json::Value;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A small job: `pixels`² pixels, `spp` samples per pixel, `sections` sections.
pub fn job(name: &str, pixels: u32, spp: u32, sections: u32) -> String {
    serde_json::json!({
        "version": 1, "name": name, "seed": 5,
        "specimen": { "voxel_size_um": 1.0, "size_um": [40, 40, 20],
            "objects": [
                { "type": "sphere", "center_um": [0, 0, 0], "radius_um": 6, "dye": "EGFP", "concentration_uM": 2.0 },
                { "type": "beads", "count": 30, "radius_um": 0.3, "dye": "EGFP", "concentration_uM": 50.0, "seed": 1 }
            ] },
        "sheet": { "profile": "gaussian", "thickness_um": 4.0 },
        "objective": { "na": 0.5, "immersion_index": 1.33, "magnification": 20,
                       "pixel_pitch_um": 6.5, "pixels": [pixels, pixels] },
        "channels": [ { "name": "GFP", "excitation_nm": 488, "power_w": 0.01,
                        "filter": { "bandpass_nm": [525, 50] } } ],
        "exposure_s": 0.01,
        "stack": { "start_um": -5.0, "step_um": 2.0, "count": sections },
        "sampling": { "samples_per_pixel": spp }
    })
    .to_string()
}

/// A job that renders in well under a second.
pub fn tiny_job(name: &str) -> String {
    job(name, 32, 4, 4)
}

/// A job whose sections take a noticeable time each (a few tenths of a second here).
pub fn slow_job(name: &str, sections: u32) -> String {
    job(name, 64, 192, sections)
}

/// A fresh, empty directory under the system temp dir.
pub fn temp_dir(tag: &str) -> PathBuf {
    static N: AtomicU64 = AtomicU64::new(0);
    let d = std::env::temp_dir().join(format!(
        "lsfm-test-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A server on 127.0.0.1:0 with its data in a fresh directory.
pub struct TestServer {
    pub server: Option<Server>,
    pub base: String,
    pub data: PathBuf,
}

impl TestServer {
    pub async fn start(tag: &str, tweak: impl FnOnce(&mut Config)) -> Self {
        Self::start_on(temp_dir(tag), tweak).await
    }

    pub async fn start_on(data: PathBuf, tweak: impl FnOnce(&mut Config)) -> Self {
        let mut c = Config::new("127.0.0.1:0".parse().unwrap(), &data);
        c.shutdown_grace = Duration::from_secs(5);
        tweak(&mut c);
        let server = service::start(c).await.expect("server starts");
        let base = format!("http://{}", server.addr());
        Self {
            server: Some(server),
            base,
            data,
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub async fn stop(mut self) {
        if let Some(s) = self.server.take() {
            tokio::time::timeout(Duration::from_secs(15), s.shutdown())
                .await
                .expect("shutdown in time")
                .expect("clean shutdown");
        }
    }
}

pub fn client() -> reqwest::Client {
    reqwest::Client::builder()
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap()
}

/// Submits a job; returns its id (asserting 202).
pub async fn submit(c: &reqwest::Client, base: &str, body: &str) -> String {
    let r = c
        .post(format!("{base}/v1/jobs"))
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    let status = r.status();
    let v: Value = r.json().await.unwrap();
    assert_eq!(status, 202, "{v}");
    v["id"].as_str().unwrap().to_string()
}

pub async fn get_json(c: &reqwest::Client, url: &str) -> Value {
    c.get(url).send().await.unwrap().json().await.unwrap()
}

pub async fn get_text(c: &reqwest::Client, url: &str) -> String {
    c.get(url).send().await.unwrap().text().await.unwrap()
}

/// Polls a job until `pred` holds on its record, or panics after `limit`.
pub async fn wait_job(
    c: &reqwest::Client,
    base: &str,
    id: &str,
    limit: Duration,
    pred: impl Fn(&Value) -> bool,
) -> Value {
    let t0 = Instant::now();
    loop {
        let v = get_json(c, &format!("{base}/v1/jobs/{id}")).await;
        if pred(&v) {
            return v;
        }
        assert!(
            t0.elapsed() < limit,
            "job {id} not as expected in {limit:?}: {v}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Reads Server-Sent Events from a response.
pub struct Sse {
    stream:
        std::pin::Pin<Box<dyn futures_util::Stream<Item = reqwest::Result<bytes::Bytes>> + Send>>,
    buf: String,
}

impl Sse {
    pub fn new(resp: reqwest::Response) -> Self {
        Self {
            stream: Box::pin(resp.bytes_stream()),
            buf: String::new(),
        }
    }

    /// The next (event, data) pair, or None at the end of the stream; panics after `limit`.
    pub async fn next(&mut self, limit: Duration) -> Option<(String, Value)> {
        let deadline = tokio::time::Instant::now() + limit;
        loop {
            if let Some(end) = self.buf.find("\n\n") {
                let block: String = self.buf.drain(..end + 2).collect();
                let mut event = String::from("message");
                let mut data = String::new();
                for line in block.lines() {
                    if let Some(v) = line.strip_prefix("event:") {
                        event = v.trim().to_string();
                    } else if let Some(v) = line.strip_prefix("data:") {
                        data.push_str(v.trim_start());
                    }
                }
                if data.is_empty() {
                    continue; // keep-alive comment
                }
                return Some((event, serde_json::from_str(&data).unwrap()));
            }
            let chunk = tokio::time::timeout_at(deadline, self.stream.next())
                .await
                .expect("an event in time")?;
            self.buf
                .push_str(std::str::from_utf8(&chunk.unwrap()).unwrap());
        }
    }
}

/// Parses one tar member header from the front of `buf`: (name, size), or None for the end
/// marker / too little data.
pub fn tar_member(buf: &[u8]) -> Option<(String, usize)> {
    if buf.len() < 512 || buf[..512].iter().all(|&b| b == 0) {
        return None;
    }
    let h = &buf[..512];
    let name_end = h[..100].iter().position(|&b| b == 0).unwrap_or(100);
    let name = String::from_utf8(h[..name_end].to_vec()).unwrap();
    let size_txt = std::str::from_utf8(&h[124..135])
        .unwrap()
        .trim_matches(char::from(0))
        .trim();
    let size = usize::from_str_radix(size_txt, 8).unwrap();
    // checksum: sum of the header with the checksum field as spaces
    let mut copy = h.to_vec();
    copy[148..156].copy_from_slice(b"        ");
    let sum: u32 = copy.iter().map(|&b| u32::from(b)).sum();
    let stored = std::str::from_utf8(&h[148..154]).unwrap();
    assert_eq!(
        u32::from_str_radix(stored, 8).unwrap(),
        sum,
        "tar checksum of {name}"
    );
    Some((name, size))
}

/// Splits a whole tar archive into (name, bytes) members; asserts the end marker.
pub fn untar(mut buf: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    while let Some((name, size)) = tar_member(buf) {
        let padded = size.div_ceil(512) * 512;
        out.push((name, buf[512..512 + size].to_vec()));
        buf = &buf[512 + padded..];
    }
    assert!(
        buf.len() >= 1024 && buf[..1024].iter().all(|&b| b == 0),
        "tar end marker"
    );
    out
}

/// The pixel values of a channel of an EXR, read by name.
pub fn exr_channel(bytes: &[u8], name: &str) -> exr::image::FlatSamples {
    use exr::prelude::*;
    let img = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes.to_vec()))
        .expect("a valid EXR");
    img.layer_data
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == name)
        .unwrap_or_else(|| panic!("EXR has no channel {name}"))
        .sample_data
        .clone()
}

/// Renders a job the way `lsfm render` does (the CLI binary) and returns the output folder.
pub fn cli_render(job_text: &str, tag: &str) -> PathBuf {
    let dir = temp_dir(tag);
    let job = dir.join("job-in.json");
    std::fs::write(&job, job_text).unwrap();
    let out = dir.join("out");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .arg("render")
        .arg(&job)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    out
}

/// Serialises the tests that render for seconds, so their timings do not fight for 2 cores.
pub static HEAVY: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());
