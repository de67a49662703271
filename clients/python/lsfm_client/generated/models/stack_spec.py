from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.stack_order_name import StackOrderName
from ..types import UNSET, Unset

T = TypeVar("T", bound="StackSpec")


@_attrs_define
class StackSpec:
    """The z of the sheet (and focal plane) of each section: either `z_um`, or `start_um` and `count` (with `step_um` when
    `count` > 1).

        Attributes:
            start_um (float | None | Unset):
            step_um (float | None | Unset):
            count (int | None | Unset):
            z_um (list[float] | None | Unset):
            order (list[int] | None | StackOrderName | Unset): The order the sections are acquired in (default ascending
                index).
    """

    start_um: float | None | Unset = UNSET
    step_um: float | None | Unset = UNSET
    count: int | None | Unset = UNSET
    z_um: list[float] | None | Unset = UNSET
    order: list[int] | None | StackOrderName | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        start_um: float | None | Unset
        if isinstance(self.start_um, Unset):
            start_um = UNSET
        else:
            start_um = self.start_um

        step_um: float | None | Unset
        if isinstance(self.step_um, Unset):
            step_um = UNSET
        else:
            step_um = self.step_um

        count: int | None | Unset
        if isinstance(self.count, Unset):
            count = UNSET
        else:
            count = self.count

        z_um: list[float] | None | Unset
        if isinstance(self.z_um, Unset):
            z_um = UNSET
        elif isinstance(self.z_um, list):
            z_um = self.z_um

        else:
            z_um = self.z_um

        order: list[int] | None | str | Unset
        if isinstance(self.order, Unset):
            order = UNSET
        elif isinstance(self.order, StackOrderName):
            order = self.order.value
        elif isinstance(self.order, list):
            order = self.order

        else:
            order = self.order

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if start_um is not UNSET:
            field_dict["start_um"] = start_um
        if step_um is not UNSET:
            field_dict["step_um"] = step_um
        if count is not UNSET:
            field_dict["count"] = count
        if z_um is not UNSET:
            field_dict["z_um"] = z_um
        if order is not UNSET:
            field_dict["order"] = order

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)

        def _parse_start_um(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        start_um = _parse_start_um(d.pop("start_um", UNSET))

        def _parse_step_um(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        step_um = _parse_step_um(d.pop("step_um", UNSET))

        def _parse_count(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        count = _parse_count(d.pop("count", UNSET))

        def _parse_z_um(data: object) -> list[float] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                z_um_type_0 = cast(list[float], data)

                return z_um_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[float] | None | Unset, data)

        z_um = _parse_z_um(d.pop("z_um", UNSET))

        def _parse_order(data: object) -> list[int] | None | StackOrderName | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                componentsschemas_stack_order_spec_type_0 = StackOrderName(data)

                return componentsschemas_stack_order_spec_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            try:
                if not isinstance(data, list):
                    raise TypeError()
                componentsschemas_stack_order_spec_type_1 = cast(list[int], data)

                return componentsschemas_stack_order_spec_type_1
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[int] | None | StackOrderName | Unset, data)

        order = _parse_order(d.pop("order", UNSET))

        stack_spec = cls(
            start_um=start_um,
            step_um=step_um,
            count=count,
            z_um=z_um,
            order=order,
        )

        return stack_spec
