from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.job_status import JobStatus
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.job_failure_type_0 import JobFailureType0
    from ..models.job_links import JobLinks
    from ..models.job_outputs import JobOutputs
    from ..models.job_progress import JobProgress
    from ..models.job_timings import JobTimings


T = TypeVar("T", bound="Job")


@_attrs_define
class Job:
    """
    Attributes:
        id (str):
        name (str):
        status (JobStatus):
        created_at (datetime.datetime):
        progress (JobProgress):
        timings (JobTimings):
        outputs (JobOutputs):
        links (JobLinks):
        started_at (datetime.datetime | None | Unset): Start of the latest run.
        finished_at (datetime.datetime | None | Unset):
        error (None | str | Unset): Why a failed job failed (failure.message).
        failure (JobFailureType0 | None | Unset): What made a failed job fail. It stays failed until POST
            /v1/jobs/{id}/retry.
        warnings (list[str] | Unset): What the job's check (at submission) and build (when it starts rendering) found
            worth telling, each naming its JSON path (an object cropped by the block, or wholly outside it; zero SWC radii
            read as half a voxel).
        attempts (int | Unset): Runs started (2 after a restart resumed it).
    """

    id: str
    name: str
    status: JobStatus
    created_at: datetime.datetime
    progress: JobProgress
    timings: JobTimings
    outputs: JobOutputs
    links: JobLinks
    started_at: datetime.datetime | None | Unset = UNSET
    finished_at: datetime.datetime | None | Unset = UNSET
    error: None | str | Unset = UNSET
    failure: JobFailureType0 | None | Unset = UNSET
    warnings: list[str] | Unset = UNSET
    attempts: int | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.job_failure_type_0 import JobFailureType0

        id = self.id

        name = self.name

        status = self.status.value

        created_at = self.created_at.isoformat()

        progress = self.progress.to_dict()

        timings = self.timings.to_dict()

        outputs = self.outputs.to_dict()

        links = self.links.to_dict()

        started_at: None | str | Unset
        if isinstance(self.started_at, Unset):
            started_at = UNSET
        elif isinstance(self.started_at, datetime.datetime):
            started_at = self.started_at.isoformat()
        else:
            started_at = self.started_at

        finished_at: None | str | Unset
        if isinstance(self.finished_at, Unset):
            finished_at = UNSET
        elif isinstance(self.finished_at, datetime.datetime):
            finished_at = self.finished_at.isoformat()
        else:
            finished_at = self.finished_at

        error: None | str | Unset
        if isinstance(self.error, Unset):
            error = UNSET
        else:
            error = self.error

        failure: dict[str, Any] | None | Unset
        if isinstance(self.failure, Unset):
            failure = UNSET
        elif isinstance(self.failure, JobFailureType0):
            failure = self.failure.to_dict()
        else:
            failure = self.failure

        warnings: list[str] | Unset = UNSET
        if not isinstance(self.warnings, Unset):
            warnings = self.warnings

        attempts = self.attempts

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "id": id,
                "name": name,
                "status": status,
                "created_at": created_at,
                "progress": progress,
                "timings": timings,
                "outputs": outputs,
                "links": links,
            }
        )
        if started_at is not UNSET:
            field_dict["started_at"] = started_at
        if finished_at is not UNSET:
            field_dict["finished_at"] = finished_at
        if error is not UNSET:
            field_dict["error"] = error
        if failure is not UNSET:
            field_dict["failure"] = failure
        if warnings is not UNSET:
            field_dict["warnings"] = warnings
        if attempts is not UNSET:
            field_dict["attempts"] = attempts

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.job_failure_type_0 import JobFailureType0
        from ..models.job_links import JobLinks
        from ..models.job_outputs import JobOutputs
        from ..models.job_progress import JobProgress
        from ..models.job_timings import JobTimings

        d = dict(src_dict)
        id = d.pop("id")

        name = d.pop("name")

        status = JobStatus(d.pop("status"))

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))

        progress = JobProgress.from_dict(d.pop("progress"))

        timings = JobTimings.from_dict(d.pop("timings"))

        outputs = JobOutputs.from_dict(d.pop("outputs"))

        links = JobLinks.from_dict(d.pop("links"))

        def _parse_started_at(data: object) -> datetime.datetime | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                started_at_type_0 = datetime.datetime.fromisoformat(data)

                return started_at_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(datetime.datetime | None | Unset, data)

        started_at = _parse_started_at(d.pop("started_at", UNSET))

        def _parse_finished_at(data: object) -> datetime.datetime | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                finished_at_type_0 = datetime.datetime.fromisoformat(data)

                return finished_at_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(datetime.datetime | None | Unset, data)

        finished_at = _parse_finished_at(d.pop("finished_at", UNSET))

        def _parse_error(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        error = _parse_error(d.pop("error", UNSET))

        def _parse_failure(data: object) -> JobFailureType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                failure_type_0 = JobFailureType0.from_dict(data)

                return failure_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(JobFailureType0 | None | Unset, data)

        failure = _parse_failure(d.pop("failure", UNSET))

        warnings = cast(list[str], d.pop("warnings", UNSET))

        attempts = d.pop("attempts", UNSET)

        job = cls(
            id=id,
            name=name,
            status=status,
            created_at=created_at,
            progress=progress,
            timings=timings,
            outputs=outputs,
            links=links,
            started_at=started_at,
            finished_at=finished_at,
            error=error,
            failure=failure,
            warnings=warnings,
            attempts=attempts,
        )

        job.additional_properties = d
        return job

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
