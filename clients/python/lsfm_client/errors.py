"""The server's errors: every one is JSON, `{"error": ..., "issues": [{"path", "message"}]}`
(api/openapi.yaml, components.schemas.Error)."""

from __future__ import annotations

import json

import httpx


class ApiError(Exception):
    """An answer other than the one asked for: its status, the server's `error` and
    `issues` (each `{"path": "sheet.thickness_um", "message": ...}`), and `retry_after`
    (seconds, from a 429's `Retry-After`)."""

    def __init__(self, status: int, error: str, issues: list[dict], retry_after: float | None):
        self.status = status
        self.error = error
        self.issues = issues
        self.retry_after = retry_after
        detail = "; ".join(f"{i.get('path')}: {i.get('message')}" for i in issues)
        super().__init__(f"{status}: {error}" + (f" ({detail})" if detail else ""))

    @classmethod
    def from_response(cls, r: httpx.Response) -> ApiError:
        return cls.from_parts(r.status_code, r.content, r.headers)

    @classmethod
    def from_parts(cls, status: int, content: bytes, headers: httpx.Headers) -> ApiError:
        try:
            body = json.loads(content)
            error, issues = str(body.get("error", "")), list(body.get("issues", []))
        except (ValueError, AttributeError):
            error, issues = content[:200].decode(errors="replace"), []
        retry = headers.get("retry-after")
        try:
            retry_after = float(retry) if retry is not None else None
        except ValueError:
            retry_after = None
        return cls(int(status), error, issues, retry_after)
