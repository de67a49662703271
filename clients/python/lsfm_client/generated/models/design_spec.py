from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.coverslip_spec import CoverslipSpec


T = TypeVar("T", bound="DesignSpec")


@_attrs_define
class DesignSpec:
    """`objective.design`: the immersion, coverslip and working distance the objective is corrected for (Gibson & Lanni
    1991).

        Attributes:
            immersion_index (float | None | Unset): The immersion index the objective was designed for; default:
                `objective.immersion_index`.
            coverslip (CoverslipSpec | None | Unset): The coverslip the objective was designed for; none: a dipping
                objective.
            working_distance_um (float | Unset): The design working distance (immersion layer), µm: matters only where the
                immersion in use differs from the design's. Default: 150.0.
    """

    immersion_index: float | None | Unset = UNSET
    coverslip: CoverslipSpec | None | Unset = UNSET
    working_distance_um: float | Unset = 150.0

    def to_dict(self) -> dict[str, Any]:
        from ..models.coverslip_spec import CoverslipSpec

        immersion_index: float | None | Unset
        if isinstance(self.immersion_index, Unset):
            immersion_index = UNSET
        else:
            immersion_index = self.immersion_index

        coverslip: dict[str, Any] | None | Unset
        if isinstance(self.coverslip, Unset):
            coverslip = UNSET
        elif isinstance(self.coverslip, CoverslipSpec):
            coverslip = self.coverslip.to_dict()
        else:
            coverslip = self.coverslip

        working_distance_um = self.working_distance_um

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if immersion_index is not UNSET:
            field_dict["immersion_index"] = immersion_index
        if coverslip is not UNSET:
            field_dict["coverslip"] = coverslip
        if working_distance_um is not UNSET:
            field_dict["working_distance_um"] = working_distance_um

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.coverslip_spec import CoverslipSpec

        d = dict(src_dict)

        def _parse_immersion_index(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        immersion_index = _parse_immersion_index(d.pop("immersion_index", UNSET))

        def _parse_coverslip(data: object) -> CoverslipSpec | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                coverslip_type_0 = CoverslipSpec.from_dict(data)

                return coverslip_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(CoverslipSpec | None | Unset, data)

        coverslip = _parse_coverslip(d.pop("coverslip", UNSET))

        working_distance_um = d.pop("working_distance_um", UNSET)

        design_spec = cls(
            immersion_index=immersion_index,
            coverslip=coverslip,
            working_distance_um=working_distance_um,
        )

        return design_spec
