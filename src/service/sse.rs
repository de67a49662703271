//! `GET /v1/jobs/{id}/events` as Server-Sent Events: a snapshot of what already happened
//! (progress, each finished section, the end if any), then the job's live events, ending
//! after the terminal one. A watcher that lags behind is resynchronised from the record,
//! never sent a section twice.

use super::events::{Event, EventKind};
use super::record::JobRecord;
use super::Shared;
use axum::response::sse::{KeepAlive, Sse};
use futures_util::Stream;
use std::collections::{BTreeSet, VecDeque};
use std::convert::Infallible;
use std::sync::Arc;
use tokio::sync::broadcast;

/// What an event stream has already said, so a resync after lagging repeats nothing.
struct Relay {
    shared: Arc<Shared>,
    id: String,
    rx: broadcast::Receiver<Event>,
    pending: VecDeque<Event>,
    sent_sections: BTreeSet<usize>,
    finished: bool,
}

impl Relay {
    /// Events describing a record: progress, each finished section, the end if any.
    fn catch_up(&mut self, rec: &JobRecord, percent: f64) {
        self.pending.push_back(Event::progress(rec, percent));
        for &k in &rec.sections_done {
            self.pending.push_back(Event::section(rec, k));
        }
        if let Some(t) = Event::terminal(rec) {
            self.pending.push_back(t);
        }
    }

    async fn next(&mut self) -> Option<Event> {
        loop {
            if self.finished {
                return None;
            }
            if let Some(ev) = self.pending.pop_front() {
                if ev.kind == EventKind::Section {
                    let k = ev.data["index"].as_u64().unwrap_or(u64::MAX) as usize;
                    if !self.sent_sections.insert(k) {
                        continue;
                    }
                }
                self.finished = ev.kind.is_terminal();
                return Some(ev);
            }
            tokio::select! {
                _ = self.shared.shutdown.cancelled() => return None,
                r = self.rx.recv() => match r {
                    Ok(ev) => self.pending.push_back(ev),
                    Err(broadcast::error::RecvError::Lagged(_)) => {
                        let (rec, p) = self.shared.jobs.get(&self.id)?;
                        self.catch_up(&rec, p);
                    }
                    Err(broadcast::error::RecvError::Closed) => {
                        // closed after the terminal event; end with the record's own
                        let (rec, p) = self.shared.jobs.get(&self.id)?;
                        if !rec.status.is_terminal() {
                            return None;
                        }
                        self.catch_up(&rec, p);
                    }
                }
            }
        }
    }
}

/// The SSE stream of a job, from its record and a receiver taken with it (atomically).
pub fn stream(
    shared: Arc<Shared>,
    rec: &JobRecord,
    percent: f64,
    rx: broadcast::Receiver<Event>,
) -> Sse<impl Stream<Item = Result<axum::response::sse::Event, Infallible>>> {
    let mut relay = Relay {
        id: rec.id.clone(),
        shared,
        rx,
        pending: VecDeque::new(),
        sent_sections: BTreeSet::new(),
        finished: false,
    };
    relay.catch_up(rec, percent);
    let stream = futures_util::stream::unfold(relay, |mut r| async move {
        let ev = r.next().await?;
        let sse = axum::response::sse::Event::default()
            .event(ev.kind.name())
            .data(ev.data.to_string());
        Some((Ok(sse), r))
    });
    Sse::new(stream).keep_alive(KeepAlive::default())
}
