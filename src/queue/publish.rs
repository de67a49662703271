//! Moving a section's files from the worker's own staging directory into the job's output
//! directory in the shared store: each file, or each folder the output directory does not
//! have yet (a section's OME-Zarr chunks), by one rename (atomic: a reader sees the old
//! file or the new one, never half of one; a folder whole or not at all), under the same
//! relative path, the section's record last (a section counts as finished once its record
//! is there, as in a local run). The staging directory is left with the folders alone that
//! the output already had, empty, for the worker's next section: removing a tree of
//! folders costs more than the section's renames (tens of milliseconds on ext4 under
//! load, `lsfm bench-cluster`'s breakdown), and making them again as much.

use crate::output::{report, OutputError};
use std::path::{Path, PathBuf};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// What to rename out of `staging` (paths relative to it): every file, and every folder
/// `out` lacks (whole); folders `out` has are entered. Sorted within each folder.
fn moves(staging: &Path, out: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let mut found = Vec::new();
    let mut todo = vec![PathBuf::new()];
    while let Some(rel) = todo.pop() {
        let here = staging.join(&rel);
        let mut entries = Vec::new();
        for e in std::fs::read_dir(&here).map_err(io(&here))? {
            let e = e.map_err(io(&here))?;
            let dir = e.file_type().map_err(io(&e.path()))?.is_dir();
            entries.push((rel.join(e.file_name()), dir));
        }
        entries.sort();
        for (name, dir) in entries {
            if dir && out.join(&name).is_dir() {
                todo.push(name);
            } else {
                found.push(name);
            }
        }
    }
    Ok(found)
}

/// Whether `dir` holds no file (or does not exist): what a staging directory is once its
/// section was published.
pub fn holds_no_files(dir: &Path) -> bool {
    match super::store::relative_files(dir) {
        Ok(files) => files.is_empty(),
        Err((_, e)) => e.kind() == std::io::ErrorKind::NotFound,
    }
}

/// Moves what `staging` holds (what `job::render_section_to_dir` wrote for section `k`)
/// to the same place under `out`, making folders as needed, section `k`'s record last.
/// Both must be on one file system (the store's). `staging` keeps the (empty) folders
/// `out` already had.
pub fn publish(staging: &Path, out: &Path, k: usize) -> Result<(), OutputError> {
    let record = PathBuf::from(report::section_record_name(k));
    let mut names = moves(staging, out)?;
    // the record last: stable sort on "is it the record"
    names.sort_by_key(|f| *f == record);
    for rel in &names {
        let (from, to) = (staging.join(rel), out.join(rel));
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        move_into(&from, &to)?;
    }
    Ok(())
}

/// Renames `from` to `to`; a folder that another worker's section put at `to` since
/// [`moves`] looked (two workers' first sections of a job publish its OME-Zarr folders
/// at once) is entered instead, and what `from` holds is moved into it the same way.
fn move_into(from: &Path, to: &Path) -> Result<(), OutputError> {
    match std::fs::rename(from, to) {
        Ok(()) => Ok(()),
        Err(e) if from.is_dir() && to.is_dir() => {
            let mut entries = Vec::new();
            for entry in std::fs::read_dir(from).map_err(io(from))? {
                entries.push(entry.map_err(io(from))?.file_name());
            }
            if entries.is_empty() {
                // nothing of `from` left to move: the rename failed for another reason
                return Err(io(to)(e));
            }
            entries.sort();
            for name in entries {
                move_into(&from.join(&name), &to.join(&name))?;
            }
            Ok(())
        }
        Err(e) => Err(io(to)(e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `b` at `p`, making its folders.
    fn write(p: PathBuf, b: &[u8]) {
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d).unwrap_or_else(|e| panic!("{e}"));
        }
        std::fs::write(p, b).unwrap_or_else(|e| panic!("{e}"));
    }

    #[test]
    fn a_section_lands_under_the_same_names_and_replaces_what_was_there() {
        let root = std::env::temp_dir().join(format!("lsfm-publish-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let (staging, out) = (root.join("staging"), root.join("out"));
        write(staging.join("section-0003.exr"), b"exr");
        write(staging.join(report::section_record_name(3)), b"record");
        write(staging.join("stack.ome.zarr/0/c/0/3/0/0"), b"chunk");
        write(
            staging.join("stack.ome.zarr/labels/label/0/c/0/3/0/0"),
            b"label",
        );
        write(out.join("job.json"), b"old");
        // the output has the labels' folders (another section's) but not the image's
        write(
            out.join("stack.ome.zarr/labels/label/0/c/0/2/0/0"),
            b"label 2",
        );
        write(staging.join("job.json"), b"new");
        let planned = moves(&staging, &out).unwrap_or_else(|e| panic!("{e}"));
        let want: Vec<PathBuf> = [
            ".section-0003.json",
            "job.json",
            "section-0003.exr",
            "stack.ome.zarr/0",
            "stack.ome.zarr/labels/label/0/c/0/3",
        ]
        .iter()
        .map(PathBuf::from)
        .collect();
        let mut sorted = planned.clone();
        sorted.sort();
        assert_eq!(sorted, want, "{planned:?}");
        publish(&staging, &out, 3).unwrap_or_else(|e| panic!("{e}"));
        let read = |p: &str| std::fs::read(out.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        assert_eq!(read("section-0003.exr"), b"exr");
        assert_eq!(read(&report::section_record_name(3)), b"record");
        assert_eq!(read("stack.ome.zarr/0/c/0/3/0/0"), b"chunk");
        assert_eq!(read("stack.ome.zarr/labels/label/0/c/0/3/0/0"), b"label");
        assert_eq!(read("stack.ome.zarr/labels/label/0/c/0/2/0/0"), b"label 2");
        assert_eq!(read("job.json"), b"new");
        // nothing left to stage but the folders the output had
        assert!(holds_no_files(&staging));
        assert!(staging.join("stack.ome.zarr/labels/label/0/c/0").is_dir());
        assert!(!staging.join("stack.ome.zarr/0").exists());
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn a_folder_another_worker_published_meanwhile_is_merged_into() {
        // two workers' first sections both find the job's OME-Zarr folder missing and move
        // theirs whole; the second rename meets the first's folder, not empty, and must
        // move its files into it instead of failing the section
        let root = std::env::temp_dir().join(format!("lsfm-merge-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let (staging, out) = (root.join("staging"), root.join("out"));
        write(staging.join("stack.ome.zarr/zarr.json"), b"meta");
        write(staging.join("stack.ome.zarr/0/c/0/3/0/0"), b"chunk 3");
        write(out.join("stack.ome.zarr/zarr.json"), b"meta");
        write(out.join("stack.ome.zarr/0/c/0/2/0/0"), b"chunk 2");
        move_into(&staging.join("stack.ome.zarr"), &out.join("stack.ome.zarr"))
            .unwrap_or_else(|e| panic!("{e}"));
        let read = |p: &str| std::fs::read(out.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        assert_eq!(read("stack.ome.zarr/0/c/0/2/0/0"), b"chunk 2");
        assert_eq!(read("stack.ome.zarr/0/c/0/3/0/0"), b"chunk 3");
        assert_eq!(read("stack.ome.zarr/zarr.json"), b"meta");
        assert!(holds_no_files(&staging));
        let _ = std::fs::remove_dir_all(&root);
    }
}
