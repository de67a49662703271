from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.job_spec_acquisition_dyes import JobSpecAcquisitionDyes


T = TypeVar("T", bound="JobSpecAcquisition")


@_attrs_define
class JobSpecAcquisition:
    """Ground-state saturation and photobleaching (docs/jobspec.md §12.1).

    Attributes:
        bleaching (bool | Unset):  Default: False.
        saturation (bool | Unset):  Default: True.
        dyes (JobSpecAcquisitionDyes | Unset):
    """

    bleaching: bool | Unset = False
    saturation: bool | Unset = True
    dyes: JobSpecAcquisitionDyes | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        bleaching = self.bleaching

        saturation = self.saturation

        dyes: dict[str, Any] | Unset = UNSET
        if not isinstance(self.dyes, Unset):
            dyes = self.dyes.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({})
        if bleaching is not UNSET:
            field_dict["bleaching"] = bleaching
        if saturation is not UNSET:
            field_dict["saturation"] = saturation
        if dyes is not UNSET:
            field_dict["dyes"] = dyes

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.job_spec_acquisition_dyes import JobSpecAcquisitionDyes

        d = dict(src_dict)
        bleaching = d.pop("bleaching", UNSET)

        saturation = d.pop("saturation", UNSET)

        _dyes = d.pop("dyes", UNSET)
        dyes: JobSpecAcquisitionDyes | Unset
        if isinstance(_dyes, Unset):
            dyes = UNSET
        else:
            dyes = JobSpecAcquisitionDyes.from_dict(_dyes)

        job_spec_acquisition = cls(
            bleaching=bleaching,
            saturation=saturation,
            dyes=dyes,
        )

        job_spec_acquisition.additional_properties = d
        return job_spec_acquisition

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
