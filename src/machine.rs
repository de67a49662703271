//! What this machine gives a job: the memory it may still take. The service's default
//! `--max-memory` and `lsfm render`'s own limit come from here.

/// Bytes a new allocation may still take: the least of the memory the kernel reports
/// available (`MemAvailable`), the cgroup's room (`memory.max − memory.current`, cgroup v2)
/// and the address-space and data limits (`RLIMIT_AS`, `RLIMIT_DATA`) less what the process
/// already maps. `None` where none of them can be read.
pub fn available_memory() -> Option<u64> {
    [
        mem_available(),
        cgroup_room(),
        rlimit_room(libc::RLIMIT_AS),
        rlimit_room(libc::RLIMIT_DATA),
    ]
    .into_iter()
    .flatten()
    .min()
}

/// `MemAvailable` of /proc/meminfo, bytes.
fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// The cgroup v2 limit less its current use (`memory.max` is "max" when unlimited).
fn cgroup_room() -> Option<u64> {
    let read = |f: &str| std::fs::read_to_string(format!("/sys/fs/cgroup/{f}")).ok();
    let max: u64 = read("memory.max")?.trim().parse().ok()?;
    let current: u64 = read("memory.current")?.trim().parse().ok()?;
    Some(max.saturating_sub(current))
}

/// A resource limit on memory less the process's virtual size (`VmSize`); `None` when the
/// limit is infinite.
fn rlimit_room(resource: libc::__rlimit_resource_t) -> Option<u64> {
    let mut r = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes one rlimit into the struct it is given.
    if unsafe { libc::getrlimit(resource, &mut r) } != 0 || r.rlim_cur == libc::RLIM_INFINITY {
        return None;
    }
    let limit = r.rlim_cur;
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmSize:"))?;
    let used_kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(limit.saturating_sub(used_kib.saturating_mul(1024)))
}

/// Bytes free to an unprivileged writer on the filesystem holding `path` (or, where `path`
/// does not exist yet, its nearest existing ancestor); `None` where statvfs fails.
pub fn free_disk_bytes(path: &std::path::Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let mut p = path.to_path_buf();
    while !p.exists() {
        if !p.pop() || p.as_os_str().is_empty() {
            p = std::path::PathBuf::from(".");
            break;
        }
    }
    let c = std::ffi::CString::new(p.as_os_str().as_bytes()).ok()?;
    // SAFETY: an all-zero statvfs is a valid value for statvfs to overwrite.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `c` is a NUL-terminated path and `st` a statvfs the call writes into.
    if unsafe { libc::statvfs(c.as_ptr(), &mut st) } != 0 {
        return None;
    }
    Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
}

/// A byte count as people write it: `8G`, `512M`, `1.5GiB`, `4096` (powers of 1024; a plain
/// number is bytes).
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let value: f64 = num
        .parse()
        .map_err(|_| format!("{s:?} is not a size (examples: 8G, 512M, 4096)"))?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1u64,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        u => return Err(format!("{s:?}: unknown unit {u:?} (use K, M, G or T)")),
    };
    let bytes = value * scale as f64;
    if !bytes.is_finite() || bytes < 1.0 || bytes > u64::MAX as f64 {
        return Err(format!("{s:?} is out of range (1 byte to 16 EiB)"));
    }
    Ok(bytes as u64)
}

/// Bytes for people: `1.50 GiB`, `12.0 MiB`, `512 B`.
pub fn format_bytes(b: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if b < 1024 {
        return format!("{b} B");
    }
    let mut v = b as f64 / 1024.0;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    format!("{v:.2} {}", UNITS[u])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_powers_of_1024_and_bad_ones_say_why() {
        assert_eq!(parse_bytes("4096"), Ok(4096));
        assert_eq!(parse_bytes("8G"), Ok(8 << 30));
        assert_eq!(parse_bytes("1.5GiB"), Ok(3 << 29));
        assert_eq!(parse_bytes("512 M"), Ok(512 << 20));
        assert!(parse_bytes("lots").unwrap_err().contains("not a size"));
        assert!(parse_bytes("3 furlongs")
            .unwrap_err()
            .contains("unknown unit"));
        assert!(parse_bytes("0").unwrap_err().contains("out of range"));
        for bad in ["G", "-5G", "1e9", "99999999999T", ""] {
            assert!(parse_bytes(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn bytes_print_in_the_largest_unit_below_them() {
        assert_eq!(format_bytes(512), "512 B");
        assert_eq!(format_bytes(3 << 29), "1.50 GiB");
    }

    #[test]
    fn free_disk_is_found_through_a_path_not_yet_made() {
        let here = free_disk_bytes(std::path::Path::new("."));
        assert!(here.is_some_and(|b| b > 0), "{here:?}");
        let deeper = free_disk_bytes(std::path::Path::new("no/such/dir/yet"));
        assert!(deeper.is_some(), "{deeper:?}");
    }

    #[test]
    fn this_machine_reports_some_memory() {
        // /proc/meminfo exists on every Linux machine this project runs on
        let m = available_memory();
        assert!(m.is_some_and(|b| b > 0), "{m:?}");
    }
}
