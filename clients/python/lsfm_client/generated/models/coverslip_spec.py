from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="CoverslipSpec")


@_attrs_define
class CoverslipSpec:
    """A coverslip: its refractive index and thickness (both required).

    Attributes:
        index (float | None | Unset):
        thickness_um (float | None | Unset): µm.
    """

    index: float | None | Unset = UNSET
    thickness_um: float | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        index: float | None | Unset
        if isinstance(self.index, Unset):
            index = UNSET
        else:
            index = self.index

        thickness_um: float | None | Unset
        if isinstance(self.thickness_um, Unset):
            thickness_um = UNSET
        else:
            thickness_um = self.thickness_um

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if index is not UNSET:
            field_dict["index"] = index
        if thickness_um is not UNSET:
            field_dict["thickness_um"] = thickness_um

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)

        def _parse_index(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        index = _parse_index(d.pop("index", UNSET))

        def _parse_thickness_um(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        thickness_um = _parse_thickness_um(d.pop("thickness_um", UNSET))

        coverslip_spec = cls(
            index=index,
            thickness_um=thickness_um,
        )

        return coverslip_spec
