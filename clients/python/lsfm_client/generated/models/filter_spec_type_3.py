from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

T = TypeVar("T", bound="FilterSpecType3")


@_attrs_define
class FilterSpecType3:
    """Transmits λ ≤ edge.

    Attributes:
        shortpass_nm (float):
    """

    shortpass_nm: float

    def to_dict(self) -> dict[str, Any]:
        shortpass_nm = self.shortpass_nm

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "shortpass_nm": shortpass_nm,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        shortpass_nm = d.pop("shortpass_nm")

        filter_spec_type_3 = cls(
            shortpass_nm=shortpass_nm,
        )

        return filter_spec_type_3
