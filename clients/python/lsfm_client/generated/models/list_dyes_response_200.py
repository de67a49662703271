from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.list_dyes_response_200_dyes_item import ListDyesResponse200DyesItem


T = TypeVar("T", bound="ListDyesResponse200")


@_attrs_define
class ListDyesResponse200:
    """
    Attributes:
        dyes (list[ListDyesResponse200DyesItem] | Unset):
    """

    dyes: list[ListDyesResponse200DyesItem] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        dyes: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.dyes, Unset):
            dyes = []
            for dyes_item_data in self.dyes:
                dyes_item = dyes_item_data.to_dict()
                dyes.append(dyes_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({})
        if dyes is not UNSET:
            field_dict["dyes"] = dyes

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.list_dyes_response_200_dyes_item import (
            ListDyesResponse200DyesItem,
        )

        d = dict(src_dict)
        _dyes = d.pop("dyes", UNSET)
        dyes: list[ListDyesResponse200DyesItem] | Unset = UNSET
        if _dyes is not UNSET:
            dyes = []
            for dyes_item_data in _dyes:
                dyes_item = ListDyesResponse200DyesItem.from_dict(dyes_item_data)

                dyes.append(dyes_item)

        list_dyes_response_200 = cls(
            dyes=dyes,
        )

        list_dyes_response_200.additional_properties = d
        return list_dyes_response_200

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
