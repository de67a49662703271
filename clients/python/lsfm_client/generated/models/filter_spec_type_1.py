from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

T = TypeVar("T", bound="FilterSpecType1")


@_attrs_define
class FilterSpecType1:
    """`[centre, width]`, ideal edges.

    Attributes:
        bandpass_nm (list[float]):
    """

    bandpass_nm: list[float]

    def to_dict(self) -> dict[str, Any]:
        bandpass_nm = []
        for bandpass_nm_item_data in self.bandpass_nm:
            bandpass_nm_item: float
            bandpass_nm_item = bandpass_nm_item_data
            bandpass_nm.append(bandpass_nm_item)

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "bandpass_nm": bandpass_nm,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        bandpass_nm = []
        _bandpass_nm = d.pop("bandpass_nm")
        for bandpass_nm_item_data in _bandpass_nm:

            def _parse_bandpass_nm_item(data: object) -> float:
                return cast(float, data)

            bandpass_nm_item = _parse_bandpass_nm_item(bandpass_nm_item_data)

            bandpass_nm.append(bandpass_nm_item)

        filter_spec_type_1 = cls(
            bandpass_nm=bandpass_nm,
        )

        return filter_spec_type_1
