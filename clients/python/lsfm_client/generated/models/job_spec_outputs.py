from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

T = TypeVar("T", bound="JobSpecOutputs")


@_attrs_define
class JobSpecOutputs:
    """
    Attributes:
        exr (bool | Unset):  Default: True.
        png (bool | Unset):  Default: True.
        spectra (bool | Unset):  Default: True.
    """

    exr: bool | Unset = True
    png: bool | Unset = True
    spectra: bool | Unset = True
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        exr = self.exr

        png = self.png

        spectra = self.spectra

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({})
        if exr is not UNSET:
            field_dict["exr"] = exr
        if png is not UNSET:
            field_dict["png"] = png
        if spectra is not UNSET:
            field_dict["spectra"] = spectra

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        exr = d.pop("exr", UNSET)

        png = d.pop("png", UNSET)

        spectra = d.pop("spectra", UNSET)

        job_spec_outputs = cls(
            exr=exr,
            png=png,
            spectra=spectra,
        )

        job_spec_outputs.additional_properties = d
        return job_spec_outputs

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
