from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="ReducedScattering")


@_attrs_define
class ReducedScattering:
    """μ_s′(λ) = a (λ / λ_ref)^−b, the power law tissue optics fits to the reduced scattering coefficient; μ_s = μ_s′ / (1
    − g) with the medium's g (docs/physics.md §4, eq. (9a)).

        Attributes:
            a_per_um (float): μ_s′ at `ref_nm`, µm⁻¹.
            b (float): The power, ≥ 0 (about 1–2 for tissues).
            ref_nm (float | Unset): The reference wavelength, nm (default 500). Default: 500.0.
    """

    a_per_um: float
    b: float
    ref_nm: float | Unset = 500.0

    def to_dict(self) -> dict[str, Any]:
        a_per_um = self.a_per_um

        b = self.b

        ref_nm = self.ref_nm

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "a_per_um": a_per_um,
                "b": b,
            }
        )
        if ref_nm is not UNSET:
            field_dict["ref_nm"] = ref_nm

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        a_per_um = d.pop("a_per_um")

        b = d.pop("b")

        ref_nm = d.pop("ref_nm", UNSET)

        reduced_scattering = cls(
            a_per_um=a_per_um,
            b=b,
            ref_nm=ref_nm,
        )

        return reduced_scattering
