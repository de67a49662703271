//! The in-memory job table and the bounded queue. Every state change of a job goes through
//! here, under one lock, together with the event that announces it, so a watcher that takes
//! a snapshot and subscribes under the same lock never misses or repeats an event.

use super::error::ApiError;
use super::events::Event;
use super::record::{now_ms, JobRecord, JobStatus};
use crate::render::Control;
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::Ordering;
use std::sync::{Mutex, MutexGuard};
use tokio::sync::{broadcast, Notify};

/// Events buffered per watcher before it lags (and is resynchronised from a snapshot).
const EVENT_BUFFER: usize = 256;

struct Entry {
    rec: JobRecord,
    /// Set while a worker renders the job.
    control: Option<Control>,
    /// A user asked to cancel (as opposed to a shutdown, which re-queues).
    user_cancel: bool,
    /// Sections done when the current run started.
    base_sections: usize,
    /// Created when someone watches an unfinished job, dropped once it ends (so a store of
    /// months of finished jobs holds no event buffers).
    tx: Option<broadcast::Sender<Event>>,
    /// Bytes the job's folder takes on disk.
    bytes: u64,
}

impl Entry {
    fn new(rec: JobRecord, bytes: u64) -> Self {
        Self {
            rec,
            control: None,
            user_cancel: false,
            base_sections: 0,
            tx: None,
            bytes,
        }
    }

    fn send(&self, ev: Event) {
        if let Some(tx) = &self.tx {
            // no receivers is fine: nobody is watching
            let _ = tx.send(ev);
        }
    }

    /// Sends the terminal event (if the job has ended) and closes the channel.
    fn send_terminal(&mut self) {
        if let Some(ev) = Event::terminal(&self.rec) {
            self.send(ev);
            self.tx = None;
        }
    }

    fn subscribe(&mut self) -> broadcast::Receiver<Event> {
        if self.rec.status.is_terminal() {
            // nothing more will happen: a receiver of a closed channel
            return broadcast::channel(1).1;
        }
        self.tx
            .get_or_insert_with(|| broadcast::channel(EVENT_BUFFER).0)
            .subscribe()
    }

    /// Marks the job running (a worker takes it up) and announces it.
    fn start(&mut self) -> Claimed {
        let control = Control::default();
        self.control = Some(control.clone());
        self.user_cancel = false;
        self.base_sections = self.rec.sections_done.len();
        self.rec.status = JobStatus::Running;
        self.rec.started_unix_ms = Some(now_ms());
        self.rec.attempts += 1;
        self.rec.resumed_sections = self.base_sections;
        let ev = Event::progress(&self.rec, self.percent());
        self.send(ev);
        Claimed {
            record: self.rec.clone(),
            control,
        }
    }

    fn percent(&self) -> f64 {
        let r = &self.rec;
        if r.status == JobStatus::Done {
            return 100.0;
        }
        let total = r.samples_per_section as f64 * r.sections_total as f64;
        if total <= 0.0 {
            return 0.0;
        }
        let done = r.sections_done.len();
        let mut samples = done as f64 * r.samples_per_section as f64;
        if let Some(ctl) = &self.control {
            // samples of the section in progress: this run's samples minus its finished sections
            let run = ctl.progress.samples_done.load(Ordering::Relaxed) as f64;
            let finished_this_run =
                done.saturating_sub(self.base_sections) as f64 * r.samples_per_section as f64;
            samples += (run - finished_this_run).clamp(0.0, r.samples_per_section as f64);
        }
        (100.0 * samples / total).min(100.0)
    }
}

#[derive(Default)]
struct Inner {
    map: HashMap<String, Entry>,
    queue: VecDeque<String>,
    /// Slots held by submissions being written to disk.
    reserved: usize,
    closed: bool,
}

/// A job handed to a worker.
pub struct Claimed {
    pub record: JobRecord,
    pub control: Control,
}

/// What a cancel request found.
pub enum CancelOutcome {
    /// The job was waiting: it is cancelled now (persist the record).
    WasQueued(JobRecord),
    /// The job is rendering: it will stop; wait on the receiver for its terminal event.
    Stopping(broadcast::Receiver<Event>),
    AlreadyCancelled(JobRecord),
    Finished(JobStatus),
}

/// All jobs, and the queue of those waiting.
pub struct Jobs {
    // A std Mutex: every critical section is a few map/queue operations and a non-blocking
    // broadcast send; no .await and no I/O is ever done while it is held.
    inner: Mutex<Inner>,
    wake: Notify,
    max_queued: usize,
}

/// A queue slot held while a submission is made durable; released when dropped.
pub struct Reservation<'a> {
    jobs: &'a Jobs,
}

impl Drop for Reservation<'_> {
    fn drop(&mut self) {
        self.jobs.lock().reserved -= 1;
    }
}

impl Reservation<'_> {
    /// Puts the (already persisted) job, whose folder takes `bytes`, in the table and at
    /// the back of the queue.
    pub fn commit(self, rec: JobRecord, bytes: u64) {
        let mut g = self.jobs.lock();
        g.queue.push_back(rec.id.clone());
        g.map.insert(rec.id.clone(), Entry::new(rec, bytes));
        drop(g);
        self.jobs.wake.notify_one();
    }
}

impl Jobs {
    pub fn new(max_queued: usize) -> Self {
        Self {
            inner: Mutex::new(Inner::default()),
            wake: Notify::new(),
            max_queued,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // a panic while holding the lock cannot leave the table half-updated in a way that
        // matters more than stopping the server would: keep serving
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Holds a queue slot, or refuses with 429 when the queue is full.
    pub fn reserve(&self, retry_after_s: u64) -> Result<Reservation<'_>, ApiError> {
        let mut g = self.lock();
        if g.closed {
            return Err(ApiError::shutting_down());
        }
        if g.queue.len() + g.reserved >= self.max_queued {
            return Err(ApiError::QueueFull {
                limit: self.max_queued,
                retry_after_s,
            });
        }
        g.reserved += 1;
        Ok(Reservation { jobs: self })
    }

    /// Refuses early (before the spec is even checked) when the queue is full or closed; the
    /// slot itself is taken later, by [`Jobs::reserve`].
    pub fn check_room(&self, retry_after_s: u64) -> Result<(), ApiError> {
        self.reserve(retry_after_s).map(drop)
    }

    /// Adds a job found on disk at start-up; unfinished ones go back in the queue (beyond
    /// the queue limit if need be: they were accepted before).
    pub fn recover(&self, mut rec: JobRecord, bytes: u64) {
        let mut g = self.lock();
        if !rec.status.is_terminal() {
            rec.status = JobStatus::Queued;
            g.queue.push_back(rec.id.clone());
        }
        g.map.insert(rec.id.clone(), Entry::new(rec, bytes));
        drop(g);
        self.wake.notify_one();
    }

    /// Adds a job that no worker of this node takes from the queue (one adopted from the
    /// shared queue, followed by a task of its own): queued until [`Jobs::start`].
    pub fn hold(&self, mut rec: JobRecord, bytes: u64) {
        if !rec.status.is_terminal() {
            rec.status = JobStatus::Queued;
        }
        self.lock()
            .map
            .insert(rec.id.clone(), Entry::new(rec, bytes));
    }

    /// Marks a held job ([`Jobs::hold`]) running, as [`Jobs::next`] does a queued one;
    /// None unless it is queued and not in the queue.
    pub fn start(&self, id: &str) -> Option<Claimed> {
        let mut g = self.lock();
        if g.queue.iter().any(|q| q == id) {
            return None;
        }
        let e = g.map.get_mut(id)?;
        (e.rec.status == JobStatus::Queued).then(|| e.start())
    }

    /// Stops handing out jobs and refuses new ones.
    pub fn close(&self) {
        self.lock().closed = true;
        self.wake.notify_waiters();
    }

    /// Waits for the next queued job and marks it running (None once closed).
    pub async fn next(&self) -> Option<Claimed> {
        loop {
            let notified = self.wake.notified();
            tokio::pin!(notified);
            notified.as_mut().enable();
            {
                let mut g = self.lock();
                if g.closed {
                    return None;
                }
                if let Some(id) = g.queue.pop_front() {
                    if let Some(e) = g.map.get_mut(&id) {
                        return Some(e.start());
                    }
                    continue;
                }
            }
            notified.await;
        }
    }

    /// Records a finished section (its files, `bytes` of them, are on disk) and announces it.
    pub fn section_done(&self, id: &str, k: usize, seconds: f64, bytes: u64) {
        let mut g = self.lock();
        if let Some(e) = g.map.get_mut(id) {
            e.rec.sections_done.insert(k);
            e.rec.render_seconds += seconds;
            e.bytes += bytes;
            let ev = Event::section(&e.rec, k);
            e.send(ev);
        }
    }

    /// Announces the progress of a running job.
    pub fn publish_progress(&self, id: &str) {
        let g = self.lock();
        if let Some(e) = g.map.get(id) {
            if e.rec.status == JobStatus::Running {
                e.send(Event::progress(&e.rec, e.percent()));
            }
        }
    }

    /// Ends a run with the record the worker has persisted: a terminal status, or `Queued`
    /// to checkpoint a job stopped by a shutdown. Announces the terminal event.
    pub fn finish(&self, rec: JobRecord) {
        let mut g = self.lock();
        if let Some(e) = g.map.get_mut(&rec.id) {
            e.control = None;
            e.rec.status = rec.status;
            e.rec.error = rec.error;
            e.rec.failure = rec.failure;
            e.rec.finished_unix_ms = rec.finished_unix_ms;
            e.send_terminal();
        }
    }

    /// Sets the bytes a job's folder takes (measured once a run has ended).
    pub fn set_bytes(&self, id: &str, bytes: u64) {
        if let Some(e) = self.lock().map.get_mut(id) {
            e.bytes = bytes;
        }
    }

    /// Sets a job's warnings to those of its build (a superset of its check's).
    pub fn set_warnings(&self, id: &str, warnings: Vec<String>) {
        if let Some(e) = self.lock().map.get_mut(id) {
            e.rec.warnings = warnings;
        }
    }

    /// Bytes every job's folder takes together.
    pub fn store_bytes(&self) -> u64 {
        self.lock().map.values().map(|e| e.bytes).sum()
    }

    /// The record a retry of a failed or cancelled job persists (queued, its failure
    /// cleared); the table is changed only by [`Jobs::requeue`], once that is on disk.
    /// Err: the job's status, when it is not one a retry applies to.
    pub fn retry_record(&self, id: &str) -> Option<Result<JobRecord, JobStatus>> {
        let g = self.lock();
        let e = g.map.get(id)?;
        Some(match e.rec.status {
            JobStatus::Failed | JobStatus::Cancelled => {
                let mut rec = e.rec.clone();
                rec.status = JobStatus::Queued;
                rec.error = None;
                rec.failure = None;
                rec.finished_unix_ms = None;
                Ok(rec)
            }
            s => Err(s),
        })
    }

    /// Puts a retried job (its record persisted) back in the queue; false when it is no
    /// longer failed or cancelled (another retry, or a deletion, came first).
    pub fn requeue(&self, rec: JobRecord) -> bool {
        let mut g = self.lock();
        let Some(e) = g.map.get_mut(&rec.id) else {
            return false;
        };
        if !matches!(e.rec.status, JobStatus::Failed | JobStatus::Cancelled) {
            return false;
        }
        e.rec.status = JobStatus::Queued;
        e.rec.error = None;
        e.rec.failure = None;
        e.rec.finished_unix_ms = None;
        g.queue.push_back(rec.id);
        drop(g);
        self.wake.notify_one();
        true
    }

    /// Takes a finished job out of the table (its folder is deleted next). Err: the status
    /// of a job that is not finished, which is never removed.
    pub fn remove(&self, id: &str) -> Option<Result<JobRecord, JobStatus>> {
        let mut g = self.lock();
        let status = g.map.get(id)?.rec.status;
        if !status.is_terminal() {
            return Some(Err(status));
        }
        g.map.remove(id).map(|e| Ok(e.rec))
    }

    /// Finished jobs, oldest finished first: (id, finished at, bytes).
    pub fn finished_oldest_first(&self) -> Vec<(String, u64, u64)> {
        let g = self.lock();
        let mut v: Vec<(String, u64, u64)> = g
            .map
            .values()
            .filter(|e| e.rec.status.is_terminal())
            .map(|e| {
                let at = e.rec.finished_unix_ms.unwrap_or(e.rec.created_unix_ms);
                (e.rec.id.clone(), at, e.bytes)
            })
            .collect();
        drop(g);
        v.sort_by(|a, b| (a.1, &a.0).cmp(&(b.1, &b.0)));
        v
    }

    /// Announces the terminal event of a job (after its record is persisted).
    pub fn announce_terminal(&self, id: &str) {
        let mut g = self.lock();
        if let Some(e) = g.map.get_mut(id) {
            e.send_terminal();
        }
    }

    /// Whether the running job's stop was asked for by a user (not by a shutdown).
    pub fn user_cancelled(&self, id: &str) -> bool {
        self.lock().map.get(id).is_some_and(|e| e.user_cancel)
    }

    /// Cancels a job (see [`CancelOutcome`]); None when there is no such job.
    pub fn cancel(&self, id: &str) -> Option<CancelOutcome> {
        let mut g = self.lock();
        let status = g.map.get(id)?.rec.status;
        Some(match status {
            JobStatus::Queued => {
                g.queue.retain(|q| q != id);
                let e = g.map.get_mut(id)?;
                e.rec.status = JobStatus::Cancelled;
                e.rec.finished_unix_ms = Some(now_ms());
                // announced by the caller once persisted (announce_terminal)
                CancelOutcome::WasQueued(e.rec.clone())
            }
            JobStatus::Running => {
                let e = g.map.get_mut(id)?;
                e.user_cancel = true;
                if let Some(c) = &e.control {
                    c.cancel.store(true, Ordering::Relaxed);
                }
                CancelOutcome::Stopping(e.subscribe())
            }
            JobStatus::Cancelled => CancelOutcome::AlreadyCancelled(g.map.get(id)?.rec.clone()),
            s => CancelOutcome::Finished(s),
        })
    }

    /// Asks every running render to stop (shutdown: they are checkpointed back to queued).
    pub fn stop_all_running(&self) {
        let g = self.lock();
        for e in g.map.values() {
            if let Some(c) = &e.control {
                c.cancel.store(true, Ordering::Relaxed);
            }
        }
    }

    /// A job's record and its progress in percent of samples.
    pub fn get(&self, id: &str) -> Option<(JobRecord, f64)> {
        let g = self.lock();
        g.map.get(id).map(|e| (e.rec.clone(), e.percent()))
    }

    /// A job's record and a receiver of its events from now on, taken atomically.
    pub fn subscribe(&self, id: &str) -> Option<(JobRecord, f64, broadcast::Receiver<Event>)> {
        let mut g = self.lock();
        g.map
            .get_mut(id)
            .map(|e| (e.rec.clone(), e.percent(), e.subscribe()))
    }

    /// All jobs, newest first, optionally of one status.
    pub fn list(&self, status: Option<JobStatus>) -> Vec<(JobRecord, f64)> {
        let g = self.lock();
        let mut v: Vec<(JobRecord, f64)> = g
            .map
            .values()
            .filter(|e| status.is_none_or(|s| e.rec.status == s))
            .map(|e| (e.rec.clone(), e.percent()))
            .collect();
        drop(g);
        v.sort_by(|a, b| b.0.id.cmp(&a.0.id));
        v
    }

    /// Jobs waiting in the queue.
    pub fn queue_depth(&self) -> usize {
        self.lock().queue.len()
    }

    /// Number of jobs in each status, in [`JobStatus::ALL`] order.
    pub fn counts(&self) -> [usize; 5] {
        let g = self.lock();
        let mut c = [0; 5];
        for e in g.map.values() {
            if let Some(i) = JobStatus::ALL.iter().position(|s| *s == e.rec.status) {
                c[i] += 1;
            }
        }
        c
    }
}
