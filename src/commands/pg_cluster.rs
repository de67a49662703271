//! A throwaway PostgreSQL cluster for `lsfm bench-cluster --pg-bin DIR`, so that a user
//! without a database can run the queue's benchmark: `initdb` in a fresh temp directory,
//! `pg_ctl start` on a free port of 127.0.0.1 (its socket in that directory), stopped
//! (`-m immediate`) and removed when dropped. PostgreSQL refuses to run as root: as root,
//! the cluster runs as `LSFM_PG_USER` (default `postgres`, else `nobody`), as the tests'
//! clusters do (tests/pg_common).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use thiserror::Error;

/// Why the cluster could not be started.
#[derive(Debug, Error)]
pub enum ClusterError {
    /// `--pg-bin` does not hold the server's binaries (a bad flag: exit 2).
    #[error("--pg-bin: {dir} holds no initdb and pg_ctl")]
    NoBinaries { dir: String },
    #[error("{what}: {source}")]
    Io {
        what: String,
        #[source]
        source: std::io::Error,
    },
    /// initdb or pg_ctl failed: its output and the server's log.
    #[error("{command} failed: {output}")]
    Command { command: String, output: String },
}

/// A running throwaway cluster; stopped and deleted when dropped.
pub struct PgCluster {
    dir: PathBuf,
    bin: PathBuf,
    user: Option<String>,
    /// `postgres://lsfm@127.0.0.1:PORT/postgres` (trust authentication, loopback only).
    pub url: String,
}

fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions and only reads the process's credentials.
    unsafe { libc::geteuid() == 0 }
}

fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> ClusterError {
    let what = what.into();
    move |source| ClusterError::Io { what, source }
}

/// The ids of `user` (`id -u`, `id -g`), or `None` when there is no such user.
fn ids_of(user: &str) -> Option<(u32, u32)> {
    let id = |flag: &str| -> Option<u32> {
        let o = Command::new("id")
            .arg(flag)
            .arg(user)
            .stderr(Stdio::null())
            .output()
            .ok()?;
        if !o.status.success() {
            return None;
        }
        String::from_utf8_lossy(&o.stdout).trim().parse().ok()
    };
    Some((id("-u")?, id("-g")?))
}

impl PgCluster {
    /// Starts a fresh cluster with the binaries in `bin`.
    pub fn start(bin: &Path) -> Result<Self, ClusterError> {
        if !(bin.join("initdb").is_file() && bin.join("pg_ctl").is_file()) {
            return Err(ClusterError::NoBinaries {
                dir: bin.display().to_string(),
            });
        }
        // short: the server's socket lives here, and a socket path has at most 107 bytes
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir = std::env::temp_dir().join(format!("lsfm-bc-{}-{nanos:x}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(io(format!("creating {}", dir.display())))?;
        let user = if is_root() {
            let u = std::env::var("LSFM_PG_USER")
                .ok()
                .filter(|u| !u.is_empty())
                .unwrap_or_else(|| {
                    if ids_of("postgres").is_some() {
                        "postgres"
                    } else {
                        "nobody"
                    }
                    .to_string()
                });
            Some(u)
        } else {
            None
        };
        // from here on the directory is removed when `pg` drops, a failure included
        let mut pg = Self {
            dir,
            bin: bin.to_path_buf(),
            user,
            url: String::new(),
        };
        if let Some(u) = &pg.user {
            let (uid, gid) = ids_of(u).ok_or_else(|| ClusterError::Command {
                command: format!("id {u}"),
                output: format!("no user {u:?} to run PostgreSQL as (set LSFM_PG_USER)"),
            })?;
            std::os::unix::fs::chown(&pg.dir, Some(uid), Some(gid))
                .map_err(io(format!("chown {}", pg.dir.display())))?;
        }
        let data = pg.dir.join("data");
        pg.run(
            "initdb",
            pg.cmd("initdb").arg("-D").arg(&data).args([
                "-A",
                "trust",
                "-U",
                "lsfm",
                "-E",
                "UTF8",
                "--no-sync",
            ]),
        )?;
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .map_err(io("finding a free port"))?
            .port();
        let opts = format!(
            "-p {port} -k {} -c listen_addresses=127.0.0.1 -c max_connections=100",
            pg.dir.display()
        );
        pg.run(
            "pg_ctl start",
            pg.cmd("pg_ctl")
                .arg("-D")
                .arg(&data)
                .arg("-l")
                .arg(pg.dir.join("server.log"))
                .args(["-w", "-t", "60", "-o", &opts, "start"]),
        )?;
        pg.url = format!("postgres://lsfm@127.0.0.1:{port}/postgres");
        Ok(pg)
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

    fn run(&self, name: &str, c: &mut Command) -> Result<(), ClusterError> {
        let o = c.output().map_err(io(format!("running {name}")))?;
        if o.status.success() {
            return Ok(());
        }
        let log = std::fs::read_to_string(self.dir.join("server.log")).unwrap_or_default();
        Err(ClusterError::Command {
            command: name.to_string(),
            output: format!(
                "{}{}{log}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            ),
        })
    }
}

impl Drop for PgCluster {
    fn drop(&mut self) {
        // also after a start that failed half-way: stopping a stopped cluster does nothing
        if self.dir.join("data").exists() {
            let _ = self
                .cmd("pg_ctl")
                .arg("-D")
                .arg(self.dir.join("data"))
                .args(["-m", "immediate", "-w", "stop"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}
