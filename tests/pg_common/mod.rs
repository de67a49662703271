//! A throwaway PostgreSQL cluster for the shared queue's tests: `initdb` in a fresh temp
//! directory, `pg_ctl start` on a free port of 127.0.0.1 (its socket in that directory),
//! stopped (`-m immediate`) and removed when dropped, a failed test included. The server
//! binaries are those in `LSFM_PG_BIN` (.ci/run sets it). PostgreSQL refuses to run as
//! root: as root, the cluster runs as `LSFM_PG_USER` (default `postgres`, else `nobody`).
#![allow(dead_code)]

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

pub struct Postgres {
    dir: PathBuf,
    bin: PathBuf,
    user: Option<String>,
    /// The server's options (`pg_ctl -o`).
    opts: String,
    pub url: String,
}

fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions and only reads the process's credentials.
    unsafe { libc::geteuid() == 0 }
}

fn user_exists(name: &str) -> bool {
    Command::new("id")
        .arg("-u")
        .arg(name)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The ids of `user` (`id -u`, `id -g`).
fn ids_of(user: &str) -> (u32, u32) {
    let id = |flag: &str| {
        let o = Command::new("id").arg(flag).arg(user).output().unwrap();
        assert!(o.status.success(), "id {flag} {user}");
        String::from_utf8_lossy(&o.stdout)
            .trim()
            .parse::<u32>()
            .unwrap()
    };
    (id("-u"), id("-g"))
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

impl Postgres {
    /// Starts a fresh cluster; panics, with initdb's or the server's log, if it cannot.
    pub fn start() -> Self {
        static N: AtomicU64 = AtomicU64::new(0);
        let bin = PathBuf::from(option_env!("LSFM_PG_BIN").unwrap_or_default());
        assert!(
            bin.join("initdb").exists() && bin.join("pg_ctl").exists(),
            "LSFM_PG_BIN={} holds no initdb and pg_ctl",
            bin.display()
        );
        // short: the server's socket lives here, and a socket path has at most 107 bytes
        let dir = std::env::temp_dir().join(format!(
            "lsfm-pg-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let user = is_root().then(|| {
            std::env::var("LSFM_PG_USER")
                .ok()
                .filter(|u| !u.is_empty())
                .unwrap_or_else(|| {
                    if user_exists("postgres") {
                        "postgres"
                    } else {
                        "nobody"
                    }
                    .to_string()
                })
        });
        if let Some(u) = &user {
            let (uid, gid) = ids_of(u);
            std::os::unix::fs::chown(&dir, Some(uid), Some(gid)).unwrap();
        }
        let mut pg = Self {
            dir,
            bin,
            user,
            opts: String::new(),
            url: String::new(),
        };
        let data = pg.dir.join("data");
        let o = pg
            .cmd("initdb")
            .arg("-D")
            .arg(&data)
            .args(["-A", "trust", "-U", "lsfm", "-E", "UTF8", "--no-sync"])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "initdb: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        let port = free_port();
        let opts = format!(
            "-p {port} -k {} -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=100",
            pg.dir.display()
        );
        let o = pg
            .cmd("pg_ctl")
            .arg("-D")
            .arg(&data)
            .arg("-l")
            .arg(pg.dir.join("server.log"))
            .args(["-w", "-t", "60", "-o", &opts, "start"])
            .output()
            .unwrap();
        let log = std::fs::read_to_string(pg.dir.join("server.log")).unwrap_or_default();
        assert!(
            o.status.success(),
            "pg_ctl start: {}{}\n{log}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        pg.url = format!("postgres://lsfm@127.0.0.1:{port}/postgres");
        pg.opts = opts;
        pg
    }

    /// A command of the server's binaries, as the cluster's user.
    fn cmd(&self, program: &str) -> Command {
        let path = self.bin.join(program);
        let mut c = match &self.user {
            Some(u) => {
                let mut c = Command::new("runuser");
                c.args(["-u", u, "--"]).arg(path);
                c
            }
            None => Command::new(path),
        };
        c.current_dir(&self.dir);
        c
    }

    /// Stops the server (`pg_ctl stop -m fast`: every session is closed).
    pub fn stop(&self) {
        self.pg_ctl(&["-m", "fast", "-w", "-t", "60", "stop"]);
    }

    /// Starts the stopped server again, on the same port and socket.
    pub fn start_again(&self) {
        let log = self.dir.join("server.log");
        let log = log.to_string_lossy();
        self.pg_ctl(&["-l", &log, "-w", "-t", "60", "-o", &self.opts, "start"]);
    }

    fn pg_ctl(&self, args: &[&str]) {
        let o = self
            .cmd("pg_ctl")
            .arg("-D")
            .arg(self.dir.join("data"))
            .args(args)
            .output()
            .unwrap();
        let log = std::fs::read_to_string(self.dir.join("server.log")).unwrap_or_default();
        assert!(
            o.status.success(),
            "pg_ctl {args:?}: {}{}\n{log}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for Postgres {
    fn drop(&mut self) {
        // also after a start that failed half-way: stopping a stopped cluster does nothing
        if self.dir.join("data").exists() {
            let _ = self
                .cmd("pg_ctl")
                .arg("-D")
                .arg(self.dir.join("data"))
                .args(["-m", "immediate", "-w", "stop"])
                .output();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// A child process killed (SIGKILL) and reaped when dropped, with its stdout lines
/// collected as they come.
pub struct Proc {
    pub child: Child,
    lines: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

impl Proc {
    pub fn spawn(mut cmd: Command) -> Self {
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap();
        let lines = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let (out, sink) = (child.stdout.take().unwrap(), lines.clone());
        std::thread::spawn(move || {
            use std::io::BufRead;
            for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
                sink.lock().unwrap().push(line);
            }
        });
        Self { child, lines }
    }

    pub fn lines(&self) -> Vec<String> {
        self.lines.lock().unwrap().clone()
    }

    /// Waits until a line satisfies `pred`, or panics after `limit` (or when the process
    /// exits first).
    pub async fn wait_line(&mut self, limit: Duration, pred: impl Fn(&str) -> bool) -> String {
        let t0 = Instant::now();
        loop {
            if let Some(l) = self.lines().into_iter().find(|l| pred(l)) {
                return l;
            }
            if let Ok(Some(st)) = self.child.try_wait() {
                panic!("the process exited ({st}) first: {:?}", self.lines());
            }
            assert!(
                t0.elapsed() < limit,
                "no such line in {limit:?}: {:?}",
                self.lines()
            );
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }

    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        self.kill();
    }
}

/// Every file under `dir`, by its path relative to it.
pub fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A JSON document without its timings (the only values that differ between two runs).
pub fn untimed(v: Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .filter(|(k, _)| k != "seconds" && k != "samples_per_second")
                .map(|(k, v)| (k, untimed(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(untimed).collect()),
        other => other,
    }
}

/// `got` holds the files of `reference` named in it with the same bytes (summary.json and
/// the section records equal but for their timings).
pub fn assert_same_files(reference: &BTreeMap<String, Vec<u8>>, got: &BTreeMap<String, Vec<u8>>) {
    for (name, bytes) in got {
        let want = reference
            .get(name)
            .unwrap_or_else(|| panic!("{name} is not in lsfm render's output"));
        if name == "summary.json" || name.starts_with(".section-") {
            let parse = |b: &[u8]| untimed(serde_json::from_slice::<Value>(b).unwrap());
            assert_eq!(parse(want), parse(bytes), "{name}");
        } else {
            assert!(want == bytes, "{name} differs from lsfm render's");
        }
    }
}
