from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.acquisition_spec_dyes import AcquisitionSpecDyes


T = TypeVar("T", bound="AcquisitionSpec")


@_attrs_define
class AcquisitionSpec:
    """Ground-state saturation and photobleaching, and the per-dye constants they need.

    Attributes:
        bleaching (bool | Unset): Whether each exposure bleaches the dye it excites, so that later exposures see fewer
            molecules (default false). Default: False.
        saturation (bool | Unset): Whether the emission saturates as the ground state empties (default true; needs
            `exposure_s` and the dye's lifetime). Default: True.
        dyes (AcquisitionSpecDyes | Unset): Per dye name (built-in or custom): lifetime and bleaching yield, over the
            table's.
    """

    bleaching: bool | Unset = False
    saturation: bool | Unset = True
    dyes: AcquisitionSpecDyes | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        bleaching = self.bleaching

        saturation = self.saturation

        dyes: dict[str, Any] | Unset = UNSET
        if not isinstance(self.dyes, Unset):
            dyes = self.dyes.to_dict()

        field_dict: dict[str, Any] = {}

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
        from ..models.acquisition_spec_dyes import AcquisitionSpecDyes

        d = dict(src_dict)
        bleaching = d.pop("bleaching", UNSET)

        saturation = d.pop("saturation", UNSET)

        _dyes = d.pop("dyes", UNSET)
        dyes: AcquisitionSpecDyes | Unset
        if isinstance(_dyes, Unset):
            dyes = UNSET
        else:
            dyes = AcquisitionSpecDyes.from_dict(_dyes)

        acquisition_spec = cls(
            bleaching=bleaching,
            saturation=saturation,
            dyes=dyes,
        )

        return acquisition_spec
