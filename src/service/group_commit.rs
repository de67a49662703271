//! Group commit: concurrent callers that each need an fsync share one that started after
//! they asked. fsyncs of one file or folder serialise, and on the disks this runs on each
//! costs about a millisecond, most of it kernel CPU; sharing them keeps a burst of
//! submissions from queueing behind one another's flushes.

use std::io;
use std::sync::{Condvar, Mutex};

#[derive(Debug, Default)]
pub struct GroupSync {
    // A std Mutex + Condvar: called from blocking threads only; held for a few integer
    // updates, never across the fsync itself.
    state: Mutex<SyncState>,
    cv: Condvar,
}

#[derive(Debug, Default)]
struct SyncState {
    requested: u64,
    done: u64,
    syncing: bool,
}

impl GroupSync {
    /// Returns once a call of `flush` that began after this call did has succeeded: either
    /// this caller's own or one a concurrent caller ran. A failed flush is returned to the
    /// caller that ran it; the others it would have covered run their own.
    pub fn sync(&self, flush: impl FnOnce() -> io::Result<()>) -> io::Result<()> {
        let lock = || self.state.lock().unwrap_or_else(|p| p.into_inner());
        let mut g = lock();
        g.requested += 1;
        let ticket = g.requested;
        loop {
            if g.done >= ticket {
                return Ok(());
            }
            if !g.syncing {
                g.syncing = true;
                let target = g.requested;
                drop(g);
                let r = flush();
                let mut g2 = lock();
                g2.syncing = false;
                if r.is_ok() {
                    g2.done = g2.done.max(target);
                }
                drop(g2);
                self.cv.notify_all();
                return r;
            }
            g = self.cv.wait(g).unwrap_or_else(|p| p.into_inner());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;

    #[test]
    fn concurrent_callers_share_flushes_and_each_is_covered() {
        let g = Arc::new(GroupSync::default());
        let flushes = Arc::new(AtomicUsize::new(0));
        let threads: Vec<_> = (0..16)
            .map(|_| {
                let (g, flushes) = (g.clone(), flushes.clone());
                std::thread::spawn(move || {
                    for _ in 0..50 {
                        g.sync(|| {
                            flushes.fetch_add(1, Ordering::Relaxed);
                            std::thread::sleep(std::time::Duration::from_micros(200));
                            Ok(())
                        })
                        .unwrap();
                    }
                })
            })
            .collect();
        for t in threads {
            t.join().unwrap();
        }
        let n = flushes.load(Ordering::Relaxed);
        // every call returned after a flush; with 16 callers waiting on a 200 µs flush,
        // most calls share one (at most one flush per call, so never more than 800)
        assert!(n <= 800, "{n}");
        assert!(n < 800, "no flush was shared: {n}");
    }

    #[test]
    fn a_failed_flush_is_reported_and_not_counted() {
        let g = GroupSync::default();
        assert!(g.sync(|| Err(io::Error::other("disk gone"))).is_err());
        // the next caller is not covered by the failed flush: it runs its own
        let mut ran = false;
        g.sync(|| {
            ran = true;
            Ok(())
        })
        .unwrap();
        assert!(ran);
    }
}
