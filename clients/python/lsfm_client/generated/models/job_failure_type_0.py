from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.job_failure_type_0_kind import JobFailureType0Kind
from ..types import UNSET, Unset

T = TypeVar("T", bound="JobFailureType0")


@_attrs_define
class JobFailureType0:
    """What made a failed job fail. It stays failed until POST /v1/jobs/{id}/retry.

    Attributes:
        kind (JobFailureType0Kind | Unset): disk_full: the store's disk or quota was full; io: another error of the
            store's files; render: the renderer stopped; input: a file the job names
            could not be read any more; internal: a defect of the server (a panic).
        message (str | Unset):
    """

    kind: JobFailureType0Kind | Unset = UNSET
    message: str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        kind: str | Unset = UNSET
        if not isinstance(self.kind, Unset):
            kind = self.kind.value

        message = self.message

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({})
        if kind is not UNSET:
            field_dict["kind"] = kind
        if message is not UNSET:
            field_dict["message"] = message

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        _kind = d.pop("kind", UNSET)
        kind: JobFailureType0Kind | Unset
        if isinstance(_kind, Unset):
            kind = UNSET
        else:
            kind = JobFailureType0Kind(_kind)

        message = d.pop("message", UNSET)

        job_failure_type_0 = cls(
            kind=kind,
            message=message,
        )

        job_failure_type_0.additional_properties = d
        return job_failure_type_0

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
