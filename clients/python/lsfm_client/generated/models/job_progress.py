from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

T = TypeVar("T", bound="JobProgress")


@_attrs_define
class JobProgress:
    """
    Attributes:
        sections_done (int | Unset):
        sections_total (int | Unset):
        resumed_sections (int | Unset): Sections kept from earlier runs when the latest run started.
        percent (float | Unset): Percent of the job's samples rendered.
    """

    sections_done: int | Unset = UNSET
    sections_total: int | Unset = UNSET
    resumed_sections: int | Unset = UNSET
    percent: float | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        sections_done = self.sections_done

        sections_total = self.sections_total

        resumed_sections = self.resumed_sections

        percent = self.percent

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({})
        if sections_done is not UNSET:
            field_dict["sections_done"] = sections_done
        if sections_total is not UNSET:
            field_dict["sections_total"] = sections_total
        if resumed_sections is not UNSET:
            field_dict["resumed_sections"] = resumed_sections
        if percent is not UNSET:
            field_dict["percent"] = percent

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        sections_done = d.pop("sections_done", UNSET)

        sections_total = d.pop("sections_total", UNSET)

        resumed_sections = d.pop("resumed_sections", UNSET)

        percent = d.pop("percent", UNSET)

        job_progress = cls(
            sections_done=sections_done,
            sections_total=sections_total,
            resumed_sections=resumed_sections,
            percent=percent,
        )

        job_progress.additional_properties = d
        return job_progress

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
