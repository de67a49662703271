from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

T = TypeVar("T", bound="CurveSpecType1")


@_attrs_define
class CurveSpecType1:
    """`[[nm, value], ...]`, wavelengths increasing, values within 0–1.

    Attributes:
        tabulated (list[list[float]]):
    """

    tabulated: list[list[float]]

    def to_dict(self) -> dict[str, Any]:
        tabulated = []
        for tabulated_item_data in self.tabulated:
            tabulated_item = []
            for tabulated_item_item_data in tabulated_item_data:
                tabulated_item_item: float
                tabulated_item_item = tabulated_item_item_data
                tabulated_item.append(tabulated_item_item)

            tabulated.append(tabulated_item)

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "tabulated": tabulated,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        tabulated = []
        _tabulated = d.pop("tabulated")
        for tabulated_item_data in _tabulated:
            tabulated_item = []
            _tabulated_item = tabulated_item_data
            for tabulated_item_item_data in _tabulated_item:

                def _parse_tabulated_item_item(data: object) -> float:
                    return cast(float, data)

                tabulated_item_item = _parse_tabulated_item_item(
                    tabulated_item_item_data
                )

                tabulated_item.append(tabulated_item_item)

            tabulated.append(tabulated_item)

        curve_spec_type_1 = cls(
            tabulated=tabulated,
        )

        return curve_spec_type_1
