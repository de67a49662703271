from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

T = TypeVar("T", bound="JobLinks")


@_attrs_define
class JobLinks:
    """
    Attributes:
        self_ (str | Unset):
        events (str | Unset):
        stack (str | Unset):
        spectra (str | Unset):
        retry (str | Unset): Present for a failed or cancelled job.
        sections (list[str] | Unset): URLs of the finished sections.
    """

    self_: str | Unset = UNSET
    events: str | Unset = UNSET
    stack: str | Unset = UNSET
    spectra: str | Unset = UNSET
    retry: str | Unset = UNSET
    sections: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        self_ = self.self_

        events = self.events

        stack = self.stack

        spectra = self.spectra

        retry = self.retry

        sections: list[str] | Unset = UNSET
        if not isinstance(self.sections, Unset):
            sections = self.sections

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({})
        if self_ is not UNSET:
            field_dict["self"] = self_
        if events is not UNSET:
            field_dict["events"] = events
        if stack is not UNSET:
            field_dict["stack"] = stack
        if spectra is not UNSET:
            field_dict["spectra"] = spectra
        if retry is not UNSET:
            field_dict["retry"] = retry
        if sections is not UNSET:
            field_dict["sections"] = sections

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        self_ = d.pop("self", UNSET)

        events = d.pop("events", UNSET)

        stack = d.pop("stack", UNSET)

        spectra = d.pop("spectra", UNSET)

        retry = d.pop("retry", UNSET)

        sections = cast(list[str], d.pop("sections", UNSET))

        job_links = cls(
            self_=self_,
            events=events,
            stack=stack,
            spectra=spectra,
            retry=retry,
            sections=sections,
        )

        job_links.additional_properties = d
        return job_links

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
