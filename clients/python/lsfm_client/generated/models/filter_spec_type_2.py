from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

T = TypeVar("T", bound="FilterSpecType2")


@_attrs_define
class FilterSpecType2:
    """Transmits λ ≥ edge.

    Attributes:
        longpass_nm (float):
    """

    longpass_nm: float

    def to_dict(self) -> dict[str, Any]:
        longpass_nm = self.longpass_nm

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "longpass_nm": longpass_nm,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        longpass_nm = d.pop("longpass_nm")

        filter_spec_type_2 = cls(
            longpass_nm=longpass_nm,
        )

        return filter_spec_type_2
