from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

T = TypeVar("T", bound="JobTimings")


@_attrs_define
class JobTimings:
    """
    Attributes:
        queued_seconds (float | None | Unset):
        elapsed_seconds (float | None | Unset): Wall time of the latest run.
        render_seconds (float | Unset): Render time of the finished sections.
    """

    queued_seconds: float | None | Unset = UNSET
    elapsed_seconds: float | None | Unset = UNSET
    render_seconds: float | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        queued_seconds: float | None | Unset
        if isinstance(self.queued_seconds, Unset):
            queued_seconds = UNSET
        else:
            queued_seconds = self.queued_seconds

        elapsed_seconds: float | None | Unset
        if isinstance(self.elapsed_seconds, Unset):
            elapsed_seconds = UNSET
        else:
            elapsed_seconds = self.elapsed_seconds

        render_seconds = self.render_seconds

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({})
        if queued_seconds is not UNSET:
            field_dict["queued_seconds"] = queued_seconds
        if elapsed_seconds is not UNSET:
            field_dict["elapsed_seconds"] = elapsed_seconds
        if render_seconds is not UNSET:
            field_dict["render_seconds"] = render_seconds

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)

        def _parse_queued_seconds(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        queued_seconds = _parse_queued_seconds(d.pop("queued_seconds", UNSET))

        def _parse_elapsed_seconds(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        elapsed_seconds = _parse_elapsed_seconds(d.pop("elapsed_seconds", UNSET))

        render_seconds = d.pop("render_seconds", UNSET)

        job_timings = cls(
            queued_seconds=queued_seconds,
            elapsed_seconds=elapsed_seconds,
            render_seconds=render_seconds,
        )

        job_timings.additional_properties = d
        return job_timings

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
