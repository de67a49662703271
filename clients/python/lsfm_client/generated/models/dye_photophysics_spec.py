from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="DyePhotophysicsSpec")


@_attrs_define
class DyePhotophysicsSpec:
    """One dye's photophysical constants, given in the job.

    Attributes:
        lifetime_ns (float | None | Unset): Excited-state lifetime, ns.
        bleaching_quantum_yield (float | None | Unset): Molecules destroyed per excitation.
    """

    lifetime_ns: float | None | Unset = UNSET
    bleaching_quantum_yield: float | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        lifetime_ns: float | None | Unset
        if isinstance(self.lifetime_ns, Unset):
            lifetime_ns = UNSET
        else:
            lifetime_ns = self.lifetime_ns

        bleaching_quantum_yield: float | None | Unset
        if isinstance(self.bleaching_quantum_yield, Unset):
            bleaching_quantum_yield = UNSET
        else:
            bleaching_quantum_yield = self.bleaching_quantum_yield

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if lifetime_ns is not UNSET:
            field_dict["lifetime_ns"] = lifetime_ns
        if bleaching_quantum_yield is not UNSET:
            field_dict["bleaching_quantum_yield"] = bleaching_quantum_yield

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)

        def _parse_lifetime_ns(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        lifetime_ns = _parse_lifetime_ns(d.pop("lifetime_ns", UNSET))

        def _parse_bleaching_quantum_yield(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        bleaching_quantum_yield = _parse_bleaching_quantum_yield(
            d.pop("bleaching_quantum_yield", UNSET)
        )

        dye_photophysics_spec = cls(
            lifetime_ns=lifetime_ns,
            bleaching_quantum_yield=bleaching_quantum_yield,
        )

        return dye_photophysics_spec
