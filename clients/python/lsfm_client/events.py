"""Following a job's Server-Sent Events (`GET /v1/jobs/{id}/events`) with reconnection.

What the server sends (src/service/sse.rs): on every connection a snapshot first (a
`progress` event, one `section` event per finished section, the terminal event if the job
has ended), then the live events, and the stream ends after the terminal event (`done`,
`failed` or `cancelled`). Its events carry no `id:`, so `Last-Event-ID` has nothing to
resume from; instead each reconnection gets the snapshot again, and the follower passes on
a `section` event only for an index it has not passed on yet. So across any number of
dropped connections every section is reported exactly once and the terminal event once,
at the end. `progress` events report the job's state at that moment, so a reconnection's
snapshot repeats one. (Should the server start sending ids, the follower sends the last
one back as `Last-Event-ID`, and honours `retry:`.)
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import httpx

from .errors import ApiError

TERMINAL = frozenset({"done", "failed", "cancelled"})


@dataclass(frozen=True)
class Event:
    """One event: its name (`progress`, `section`, `done`, …), its JSON data and its id
    (None: this server sends none)."""

    name: str
    data: dict
    id: str | None = None

    @property
    def terminal(self) -> bool:
        return self.name in TERMINAL


@dataclass
class _Raw:
    name: str
    data: str
    id: str | None
    retry_ms: int | None


def parse(lines: Iterable[str]) -> Iterator[_Raw]:
    """The event stream format of the HTML standard (§9.2): `field: value` lines, an event
    dispatched by a blank line, `:` comments (the server's keep-alives) ignored. An event
    the stream ends in the middle of is never dispatched."""
    name, data, last_id, retry = "", [], None, None
    for line in lines:
        if line == "":
            if data:
                yield _Raw(name or "message", "\n".join(data), last_id, retry)
            name, data, retry = "", [], None
            continue
        if line.startswith(":"):
            continue
        field, _, value = line.partition(":")
        value = value.removeprefix(" ")
        if field == "event":
            name = value
        elif field == "data":
            data.append(value)
        elif field == "id" and "\0" not in value:
            last_id = value
        elif field == "retry" and value.isdigit():
            retry = int(value)


class EventStream:
    """Iterates over a job's events until its terminal one, reconnecting when the
    connection drops or the server closes it early (a restart): at most `max_retries`
    failed attempts in a row, `retry_s` apart (doubling, at most 10 s). HTTP errors that
    retrying cannot mend (401, 403, 404) raise `ApiError` at once; 5xx answers are retried.

    `reconnects` counts the connections opened after the first, `repeats` the section
    events a reconnection's snapshot sent again and the follower left out.
    """

    def __init__(
        self,
        http: httpx.Client,
        job_id: str,
        *,
        reconnect: bool = True,
        max_retries: int = 10,
        retry_s: float = 0.5,
        read_timeout_s: float = 60.0,
    ):
        self._http = http
        self._path = f"/v1/jobs/{job_id}/events"
        self._reconnect = reconnect
        self._max_retries = max_retries
        self._retry_s = retry_s
        # longer than the server's keep-alive comments (every 15 s)
        self._timeout = httpx.Timeout(10.0, read=read_timeout_s)
        self.reconnects = 0
        self.repeats = 0
        self.last_event_id: str | None = None
        self._sections: set[int] = set()

    def __iter__(self) -> Iterator[Event]:
        failures, delay = 0, self._retry_s
        while True:
            headers = {"Accept": "text/event-stream", "Cache-Control": "no-cache"}
            if self.last_event_id is not None:
                headers["Last-Event-ID"] = self.last_event_id
            why: str
            try:
                with self._http.stream(
                    "GET", self._path, headers=headers, timeout=self._timeout
                ) as r:
                    if r.status_code != 200:
                        r.read()
                        err = ApiError.from_response(r)
                        if r.status_code < 500:
                            raise err
                        why = str(err)
                    else:
                        for raw in parse(r.iter_lines()):
                            if raw.retry_ms is not None:
                                delay = self._retry_s = raw.retry_ms / 1000
                            ev = Event(raw.name, json.loads(raw.data), raw.id)
                            if raw.id is not None:
                                self.last_event_id = raw.id
                            failures, delay = 0, self._retry_s
                            if ev.name == "section":
                                k = int(ev.data["index"])
                                if k in self._sections:
                                    self.repeats += 1
                                    continue
                                self._sections.add(k)
                            yield ev
                            if ev.terminal:
                                return
                        why = "the server closed the stream before the job ended"
            except httpx.TransportError as e:
                why = f"{type(e).__name__}: {e}"
            failures += 1
            if not self._reconnect or failures > self._max_retries:
                raise ConnectionError(f"{self._path}: {why} (after {failures} attempts)")
            time.sleep(delay)
            delay = min(2 * delay, 10.0)
            self.reconnects += 1
