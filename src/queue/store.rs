//! Where the shared queue's results live (`--store`): a directory (a path or `file:///…`,
//! the API's `--data` mounted on every node, where a section is published by rename as
//! [`super::publish`] does), or any S3-compatible object store (`s3://bucket/prefix`,
//! through the `object_store` crate, its credentials, region and endpoint from the standard
//! `AWS_*` environment). Either way a job's files are at `<out_key>/<name>` (under the
//! prefix), the same names a local run writes into its output folder.
//!
//! An object store holds no folders and has no rename: a section is uploaded file by file,
//! its record last (a reader that sees the record sees the section), and the assembly works
//! on a local copy of the job's files and uploads what it wrote ([`Objects::sync_from`]).
//! The API mirrors a job's objects into its own `--data` ([`Objects::mirror`]) before
//! it announces them.

use futures_util::TryStreamExt;
use object_store::path::{Path as Key, PathPart};
use object_store::{ObjectStore, ObjectStoreExt, PutPayload};
use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;
use thiserror::Error;

/// Why the store could not do what was asked.
#[derive(Debug, Error)]
pub enum StoreError {
    /// The `--store` value is not one this build can use (a bad CLI argument: exit 2).
    #[error("--store: {0}")]
    Url(String),
    #[error("the object store {url}: {source}")]
    Object {
        url: String,
        #[source]
        source: object_store::Error,
    },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// An object's name that is no plain relative path (it would leave the job's folder).
    #[error("the object store {url}: {key:?} is not a file name inside the job's folder")]
    Name { url: String, key: String },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A `--store` value, parsed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StoreUrl {
    /// A directory on a file system every node mounts.
    Dir(PathBuf),
    /// An S3 bucket, and the prefix (no leading or trailing `/`; may be empty) the job
    /// folders go under.
    S3 { bucket: String, prefix: String },
}

impl StoreUrl {
    /// A path (`/shared/lsfm`, `data`), `file:///absolute/path` or `s3://bucket[/prefix]`;
    /// any other scheme is refused, naming the flag, the schemes allowed and the value.
    pub fn parse(s: &str) -> Result<Self, StoreError> {
        let bad = |why: &str| StoreError::Url(format!("{why}, got {s:?}"));
        let Some((scheme, rest)) = s.split_once("://") else {
            if s.is_empty() {
                return Err(bad(
                    "expected a directory, file:///DIR or s3://BUCKET/PREFIX",
                ));
            }
            return Ok(StoreUrl::Dir(PathBuf::from(s)));
        };
        match scheme {
            "file" if rest.starts_with('/') => Ok(StoreUrl::Dir(PathBuf::from(rest))),
            "file" => Err(bad("a file:// URL needs an absolute path (file:///DIR)")),
            "s3" => {
                let (bucket, prefix) = rest.split_once('/').unwrap_or((rest, ""));
                let prefix = prefix.trim_matches('/');
                let plain = |p: &str| !p.is_empty() && p != "." && p != "..";
                if !plain(bucket) || !prefix.split('/').all(|p| prefix.is_empty() || plain(p)) {
                    return Err(bad(
                        "expected s3://BUCKET or s3://BUCKET/PREFIX (plain names between the slashes)",
                    ));
                }
                Ok(StoreUrl::S3 {
                    bucket: bucket.to_string(),
                    prefix: prefix.to_string(),
                })
            }
            _ => Err(bad(&format!(
                "unknown scheme {scheme:?}: expected a directory, file:///DIR or s3://BUCKET/PREFIX"
            ))),
        }
    }

    /// The directory, for a directory store.
    pub fn dir(&self) -> Option<&Path> {
        match self {
            StoreUrl::Dir(d) => Some(d),
            StoreUrl::S3 { .. } => None,
        }
    }
}

impl std::fmt::Display for StoreUrl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StoreUrl::Dir(d) => write!(f, "{}", d.display()),
            StoreUrl::S3 { bucket, prefix } if prefix.is_empty() => write!(f, "s3://{bucket}"),
            StoreUrl::S3 { bucket, prefix } => write!(f, "s3://{bucket}/{prefix}"),
        }
    }
}

/// An object's identity as a listing reports it: a changed object has another.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Version {
    size: u64,
    e_tag: Option<String>,
    modified_ms: i64,
}

/// A store of job folders behind the `object_store` interface: an S3 bucket, or a directory
/// read through it (an API whose `--data` is not the workers' store directory).
#[derive(Clone, Debug)]
pub struct Objects {
    inner: Arc<dyn ObjectStore>,
    prefix: Key,
    url: String,
    /// The directory of a directory store.
    dir: Option<PathBuf>,
}

/// What [`Objects::mirror`] has copied of one job: each object's version, by name.
#[derive(Clone, Debug, Default)]
pub struct Mirrored {
    seen: BTreeMap<String, Version>,
}

/// Every regular file under `dir`, as paths relative to it, in no set order; an error with
/// the path it came from (the one walk of a folder the queue's stores and staging share).
pub(super) fn relative_files(dir: &Path) -> Result<Vec<PathBuf>, (PathBuf, std::io::Error)> {
    let mut out = Vec::new();
    let mut todo = vec![PathBuf::new()];
    while let Some(rel) = todo.pop() {
        let here = dir.join(&rel);
        let at = |p: &Path| {
            let p = p.to_path_buf();
            move |e| (p, e)
        };
        for entry in std::fs::read_dir(&here).map_err(at(&here))? {
            let entry = entry.map_err(at(&here))?;
            let kind = entry.file_type().map_err(at(&entry.path()))?;
            let name = rel.join(entry.file_name());
            if kind.is_dir() {
                todo.push(name);
            } else if kind.is_file() {
                out.push(name);
            }
        }
    }
    Ok(out)
}

/// Every regular file under `dir`, as `/`-separated relative names, sorted.
pub fn files_under(dir: &Path) -> Result<Vec<String>, StoreError> {
    let files = relative_files(dir).map_err(|(path, source)| StoreError::Io { path, source })?;
    let mut out: Vec<String> = files
        .iter()
        .map(|name| {
            let parts: Vec<String> = name
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            parts.join("/")
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Moves the name `last` (if present) to the end, keeping the others' order.
fn last_of(mut names: Vec<String>, last: &str) -> Vec<String> {
    names.sort_by_key(|n| n == last);
    names
}

impl Objects {
    /// Opens the store a URL names: an S3 bucket with `AmazonS3Builder::from_env` (so
    /// `AWS_ACCESS_KEY_ID`, `AWS_SECRET_ACCESS_KEY`, `AWS_REGION`, `AWS_ENDPOINT_URL` and
    /// `AWS_ALLOW_HTTP` apply), or a directory (made if missing).
    pub fn open(url: &StoreUrl) -> Result<Self, StoreError> {
        let shown = url.to_string();
        let object = |source| StoreError::Object {
            url: shown.clone(),
            source,
        };
        let (inner, prefix): (Arc<dyn ObjectStore>, Key) = match url {
            StoreUrl::S3 { bucket, prefix } => {
                let s3 = object_store::aws::AmazonS3Builder::from_env()
                    .with_bucket_name(bucket)
                    .build()
                    .map_err(object)?;
                (Arc::new(s3), Key::from(prefix.as_str()))
            }
            StoreUrl::Dir(dir) => {
                std::fs::create_dir_all(dir).map_err(io(dir))?;
                let local =
                    object_store::local::LocalFileSystem::new_with_prefix(dir).map_err(object)?;
                (Arc::new(local), Key::default())
            }
        };
        Ok(Self {
            inner,
            prefix,
            url: shown,
            dir: url.dir().map(Path::to_path_buf),
        })
    }

    fn object(&self) -> impl FnOnce(object_store::Error) -> StoreError + '_ {
        move |source| StoreError::Object {
            url: self.url.clone(),
            source,
        }
    }

    /// The object of `name` (`/`-separated) in the folder `key` (`jobs/ID/out`).
    fn key(&self, key: &str, name: &str) -> Key {
        self.prefix
            .parts()
            .chain(key.split('/').chain(name.split('/')).map(PathPart::from))
            .collect()
    }

    /// Uploads the files `names` of `dir` into the folder `key`, in that order (one
    /// object each, whole: a reader sees an old object or the new one).
    pub async fn upload(&self, dir: &Path, key: &str, names: &[String]) -> Result<(), StoreError> {
        for name in names {
            let path = dir.join(name);
            let bytes = tokio::fs::read(&path).await.map_err(io(&path))?;
            self.inner
                .put(&self.key(key, name), PutPayload::from(bytes))
                .await
                .map_err(self.object())?;
        }
        Ok(())
    }

    /// Publishes a rendered section: every file of `staging` into the folder `key`, the
    /// file `record` (the section's record) last.
    pub async fn publish(&self, staging: &Path, key: &str, record: &str) -> Result<(), StoreError> {
        let names = last_of(files_under(staging)?, record);
        self.upload(staging, key, &names).await
    }

    /// The objects of the folder `key`: name (relative to it) and version.
    async fn list(&self, key: &str) -> Result<BTreeMap<String, Version>, StoreError> {
        let folder: Key = self
            .prefix
            .parts()
            .chain(key.split('/').map(PathPart::from))
            .collect();
        let metas: Vec<_> = self
            .inner
            .list(Some(&folder))
            .try_collect()
            .await
            .map_err(self.object())?;
        let mut out = BTreeMap::new();
        for m in metas {
            let Some(rest) = m.location.prefix_match(&folder) else {
                continue;
            };
            let parts: Vec<String> = rest.map(|p| p.as_ref().to_string()).collect();
            let name = parts.join("/");
            let plain = !parts.is_empty()
                && Path::new(&name)
                    .components()
                    .all(|c| matches!(c, Component::Normal(_)));
            if !plain {
                return Err(StoreError::Name {
                    url: self.url.clone(),
                    key: m.location.to_string(),
                });
            }
            let version = Version {
                size: m.size,
                e_tag: m.e_tag,
                modified_ms: m.last_modified.timestamp_millis(),
            };
            out.insert(name, version);
        }
        Ok(out)
    }

    /// Removes every object of the folder `key` (a deleted job's files): in a directory
    /// store the folder itself, and its parent when that is left empty; in an object store
    /// each object it lists (one already gone is no error). Returns how many went (the
    /// files of a directory store are not counted: 0).
    pub async fn remove_all(&self, key: &str) -> Result<usize, StoreError> {
        if let Some(dir) = &self.dir {
            let folder = key.split('/').fold(dir.clone(), |p, part| p.join(part));
            match tokio::fs::remove_dir_all(&folder).await {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&folder)(e)),
                _ => {}
            }
            if let Some(parent) = folder.parent().filter(|p| *p != dir.as_path()) {
                // only when empty: another node's own files of the job may be there
                let _ = tokio::fs::remove_dir(parent).await;
            }
            return Ok(0);
        }
        let names: Vec<String> = self.list(key).await?.into_keys().collect();
        for name in &names {
            match self.inner.delete(&self.key(key, name)).await {
                Err(object_store::Error::NotFound { .. }) | Ok(()) => {}
                Err(e) => return Err(self.object()(e)),
            }
        }
        Ok(names.len())
    }

    /// Downloads one object into `path` atomically (a temporary file renamed into place).
    async fn download(&self, key: &str, name: &str, path: &Path) -> Result<(), StoreError> {
        let bytes = self
            .inner
            .get(&self.key(key, name))
            .await
            .map_err(self.object())?
            .bytes()
            .await
            .map_err(self.object())?;
        if let Some(parent) = path.parent() {
            tokio::fs::create_dir_all(parent)
                .await
                .map_err(io(parent))?;
        }
        let tmp = PathBuf::from(format!("{}{}", path.display(), crate::output::TEMP_SUFFIX));
        tokio::fs::write(&tmp, &bytes).await.map_err(io(&tmp))?;
        tokio::fs::rename(&tmp, path).await.map_err(io(path))
    }

    /// Copies the objects of the folder `key` that are new or changed since the last call
    /// (as `done` records) into `dir`, under the same names, the files whose names
    /// `is_record` picks out last (a section's record: once it is here, so is the rest),
    /// and removes the files of objects that were copied before and are gone (what the
    /// assembly removed). Returns how many objects were copied.
    pub async fn mirror(
        &self,
        key: &str,
        dir: &Path,
        done: &mut Mirrored,
        is_record: impl Fn(&str) -> bool,
    ) -> Result<usize, StoreError> {
        let listed = self.list(key).await?;
        let mut todo: Vec<(&String, &Version)> = listed
            .iter()
            .filter(|(name, v)| done.seen.get(*name) != Some(*v))
            .collect();
        todo.sort_by_key(|(name, _)| is_record(name));
        for (name, v) in &todo {
            self.download(key, name, &dir.join(name)).await?;
            done.seen.insert((*name).clone(), (*v).clone());
        }
        let gone: Vec<String> = done
            .seen
            .keys()
            .filter(|n| !listed.contains_key(*n))
            .cloned()
            .collect();
        for name in gone {
            let path = dir.join(&name);
            match tokio::fs::remove_file(&path).await {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&path)(e)),
                _ => {}
            }
            done.seen.remove(&name);
        }
        Ok(todo.len())
    }

    /// Copies the whole folder `key` into `dir` (an empty local folder); returns what each
    /// file held, to find out afterwards what changed ([`Objects::sync_from`]).
    pub async fn fetch_all(
        &self,
        key: &str,
        dir: &Path,
    ) -> Result<BTreeMap<String, Vec<u8>>, StoreError> {
        let mut held = BTreeMap::new();
        for name in self.list(key).await?.keys() {
            let path = dir.join(name);
            self.download(key, name, &path).await?;
            let bytes = tokio::fs::read(&path).await.map_err(io(&path))?;
            held.insert(name.clone(), bytes);
        }
        Ok(held)
    }

    /// After work on a local copy made by [`Objects::fetch_all`]: uploads the files of
    /// `dir` that are new or differ from `before`, and deletes the objects whose files are
    /// gone.
    pub async fn sync_from(
        &self,
        dir: &Path,
        key: &str,
        before: &BTreeMap<String, Vec<u8>>,
    ) -> Result<(), StoreError> {
        let now = files_under(dir)?;
        let mut changed = Vec::new();
        for name in &now {
            let path = dir.join(name);
            let bytes = tokio::fs::read(&path).await.map_err(io(&path))?;
            if before.get(name) != Some(&bytes) {
                changed.push(name.clone());
            }
        }
        self.upload(dir, key, &changed).await?;
        for name in before.keys().filter(|n| !now.contains(n)) {
            self.inner
                .delete(&self.key(key, name))
                .await
                .map_err(self.object())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_store_is_a_directory_a_file_url_or_an_s3_bucket() {
        let dir = |p: &str| Some(StoreUrl::Dir(PathBuf::from(p)));
        assert_eq!(StoreUrl::parse("/shared/lsfm").ok(), dir("/shared/lsfm"));
        assert_eq!(StoreUrl::parse("data").ok(), dir("data"));
        assert_eq!(StoreUrl::parse("file:///shared/x").ok(), dir("/shared/x"));
        let s3 = |b: &str, p: &str| {
            Some(StoreUrl::S3 {
                bucket: b.into(),
                prefix: p.into(),
            })
        };
        assert_eq!(StoreUrl::parse("s3://b").ok(), s3("b", ""));
        assert_eq!(StoreUrl::parse("s3://b/").ok(), s3("b", ""));
        assert_eq!(
            StoreUrl::parse("s3://b/lsfm/prod/").ok(),
            s3("b", "lsfm/prod")
        );
        assert_eq!(
            StoreUrl::parse("s3://b/lsfm/prod")
                .map(|u| u.to_string())
                .ok(),
            Some("s3://b/lsfm/prod".into())
        );
    }

    #[test]
    fn another_scheme_names_the_flag_and_the_value() {
        for bad in [
            "gs://bucket/x",
            "http://host/x",
            "file://relative",
            "s3://",
            "s3://b/../x",
            "",
        ] {
            match StoreUrl::parse(bad) {
                Err(e @ StoreError::Url(_)) => {
                    let m = e.to_string();
                    assert!(m.starts_with("--store: "), "{m}");
                    assert!(m.contains(&format!("{bad:?}")), "{m}");
                }
                other => panic!("{bad:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn a_record_goes_last() {
        let names = vec!["a".into(), ".section-0001.json".into(), "b/c".into()];
        assert_eq!(
            last_of(names, ".section-0001.json"),
            ["a", "b/c", ".section-0001.json"]
        );
    }

    #[tokio::test]
    async fn a_folder_round_trips_and_only_changes_are_mirrored() {
        let root = std::env::temp_dir().join(format!("lsfm-objects-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let ok = |r: Result<(), StoreError>| r.unwrap_or_else(|e| panic!("{e}"));
        let write = |p: PathBuf, b: &[u8]| {
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d).unwrap_or_else(|e| panic!("{e}"));
            }
            std::fs::write(p, b).unwrap_or_else(|e| panic!("{e}"));
        };
        let store =
            Objects::open(&StoreUrl::Dir(root.join("store"))).unwrap_or_else(|e| panic!("{e}"));
        let staging = root.join("staging");
        write(staging.join("section-0000.exr"), b"exr");
        write(staging.join("stack.ome.zarr/0/c/0/0/0/0"), b"chunk");
        write(staging.join(".section-0000.json"), b"record");
        ok(store
            .publish(&staging, "jobs/j/out", ".section-0000.json")
            .await);
        let mirror = root.join("mirror");
        let mut m = Mirrored::default();
        let is_record = |n: &str| n.starts_with(".section-");
        let n = store.mirror("jobs/j/out", &mirror, &mut m, is_record).await;
        assert_eq!(n.ok(), Some(3));
        let read = |p: &str| std::fs::read(mirror.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        assert_eq!(read("stack.ome.zarr/0/c/0/0/0/0"), b"chunk");
        let again = store.mirror("jobs/j/out", &mirror, &mut m, is_record).await;
        assert_eq!(again.ok(), Some(0), "nothing changed");
        // an assembly on a local copy: one file changed, one new, one removed
        let copy = root.join("copy");
        let before = store
            .fetch_all("jobs/j/out", &copy)
            .await
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(before.len(), 3);
        write(copy.join("summary.json"), b"{}");
        write(copy.join("section-0000.exr"), b"exr2");
        std::fs::remove_file(copy.join("stack.ome.zarr/0/c/0/0/0/0"))
            .unwrap_or_else(|e| panic!("{e}"));
        ok(store.sync_from(&copy, "jobs/j/out", &before).await);
        let listed = store
            .list("jobs/j/out")
            .await
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            listed.keys().collect::<Vec<_>>(),
            [".section-0000.json", "section-0000.exr", "summary.json"]
        );
        let n = store.mirror("jobs/j/out", &mirror, &mut m, is_record).await;
        assert_eq!(n.ok(), Some(2));
        assert_eq!(read("section-0000.exr"), b"exr2");
        assert!(
            !mirror.join("stack.ome.zarr/0/c/0/0/0/0").exists(),
            "removed"
        );
        // a deleted job: its folder lists nothing, its job folder (empty) is gone too
        assert_eq!(store.remove_all("jobs/j/out").await.ok(), Some(0));
        let left = store.list("jobs/j/out").await.map(|l| l.len());
        assert_eq!(left.ok(), Some(0));
        assert!(!root.join("store/jobs/j").exists());
        assert!(
            root.join("store/jobs").exists(),
            "the store's own folder stays"
        );
        assert_eq!(store.remove_all("jobs/j/out").await.ok(), Some(0), "twice");
        let _ = std::fs::remove_dir_all(&root);
    }
}
