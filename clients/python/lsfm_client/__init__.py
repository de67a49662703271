"""A Python client of `lsfm serve` (api/openapi.yaml).

Two parts: `lsfm_client.generated`, made from the OpenAPI document by openapi-python-client
(clients/python/generate.py; never edited by hand): a `Client` or `AuthenticatedClient`
and one module per operation under `lsfm_client.generated.api.default` (`get_job`,
`list_jobs`, `cancel_or_delete_job`, …) with its models. And this small layer for what a
generator does not give: submitting a job document as it is (a dict or JSON text, e.g. a
scene file: the job spec's own shape is docs/jobspec.md's, and the server checks it),
following the event stream with reconnection (`follow_events`), and the images as numpy
arrays (`read_stack`, `read_section_zarr`, `read_section_exr`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import httpx

from .arrays import Stack, open_store, read_section_exr, read_section_zarr, read_stack
from .errors import ApiError
from .events import TERMINAL, Event, EventStream
from .generated import AuthenticatedClient, Client
from .generated.models import JobAccepted

__all__ = [
    "TERMINAL",
    "ApiError",
    "AuthenticatedClient",
    "Client",
    "Event",
    "EventStream",
    "JobAccepted",
    "Stack",
    "connect",
    "follow_events",
    "load_job",
    "open_store",
    "read_section_exr",
    "read_section_zarr",
    "read_stack",
    "submit",
    "wait",
]


def connect(
    base_url: str, token: str | None = None, timeout_s: float = 60.0
) -> Client | AuthenticatedClient:
    """A generated client for the server at `base_url`; with `token`, one that sends
    `Authorization: Bearer <token>` (the server's `--token`). Undocumented statuses raise."""
    timeout = httpx.Timeout(timeout_s)
    if token is None:
        return Client(base_url=base_url, timeout=timeout, raise_on_unexpected_status=True)
    return AuthenticatedClient(
        base_url=base_url, token=token, timeout=timeout, raise_on_unexpected_status=True
    )


def load_job(path: str | Path) -> dict[str, Any]:
    """A job document from a JSON file (e.g. one of the repository's scenes/*.json)."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


def submit(client: Client | AuthenticatedClient, job: Mapping[str, Any] | str) -> JobAccepted:
    """Submits a job document (a dict, or its JSON text) as it is: `POST /v1/jobs`. Returns
    the 202's `{id, status, status_url, events_url}`; any other answer raises `ApiError`
    with the server's issues, each naming its JSON path (`retry_after` on a 429)."""
    body = job if isinstance(job, str) else json.dumps(job)
    r = client.get_httpx_client().post(
        "/v1/jobs", content=body.encode(), headers={"Content-Type": "application/json"}
    )
    if r.status_code != 202:
        raise ApiError.from_response(r)
    return JobAccepted.from_dict(r.json())


def follow_events(client: Client | AuthenticatedClient, job_id: str, **kwargs: Any) -> EventStream:
    """The job's events until its terminal one, across dropped connections: each section
    once, the terminal event last (see `EventStream` for the options)."""
    return EventStream(client.get_httpx_client(), job_id, **kwargs)


def wait(client: Client | AuthenticatedClient, job_id: str, **kwargs: Any) -> Event:
    """Follows the job's events to the end; returns the terminal event (`done`, `failed`
    with its `error`, or `cancelled`)."""
    for ev in follow_events(client, job_id, **kwargs):
        if ev.terminal:
            return ev
    raise AssertionError("unreachable: the stream ends with its terminal event")
