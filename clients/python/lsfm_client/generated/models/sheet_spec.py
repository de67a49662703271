from __future__ import annotations

from collections.abc import Mapping
from typing import (
    Any,
    Literal,
    Self,
    TypeVar,
    cast,
)

from attrs import define as _attrs_define

from ..models.sheet_from_type_0 import SheetFromType0
from ..models.sheet_profile_spec_type_0 import SheetProfileSpecType0
from ..types import UNSET, Unset

T = TypeVar("T", bound="SheetSpec")


@_attrs_define
class SheetSpec:
    """The light sheet (docs/physics.md §5, docs/jobspec.md §8).

    Attributes:
        profile (Literal['bessel'] | SheetProfileSpecType0 | Unset):
        thickness_um (float | None | Unset): Uniform: slab thickness T; Gaussian: FWHM at the waist; required for both,
            refused for `"bessel"`, whose thickness follows from its pupil.
        na_outer (float | None | Unset): Bessel only (required there): n sin θ of the annular pupil's outer edge, the
            outer 1/e² point of the Bessel–Gauss ring (docs/physics.md §20); below the medium's refractive index.
        na_inner (float | None | Unset): Bessel only (required there): n sin θ of the ring's inner 1/e² point; below
            `na_outer`, by at least 10⁻³ times the medium's refractive index.
        height_um (float | None | Unset): Height H along y; default: the specimen's size along y.
        center_y_um (float | None | Unset): Centre of the sheet along y; default: the specimen's centre.
        waist_x_um (float | None | Unset): Gaussian and Bessel: where the waist (the focus) lies along x; default: the
            specimen's centre.
        from_ (Literal['both'] | SheetFromType0 | Unset): The side the sheet enters from; it then travels along the
            opposite direction.
        fusion (Literal['contrast'] | Literal['mean'] | Literal['simultaneous'] | Literal['sum'] | None | Unset): With
            `"from": "both"`: both sides at once (`simultaneous`, the default) or as two exposures fused per pixel (`sum`,
            `mean`, `contrast`; docs/physics.md §17).
        fusion_sigma_px (float | None | Unset): `"fusion": "contrast"` only: the scale σ₁ of the local-contrast weight,
            pixels (default 2; eq. (82)).
        pivot_deg (float | None | Unset): Pivot scanning: the half-angle, degrees, over which the sheet's direction is
            swept in the xy plane during the exposure (docs/physics.md §18); none: no sweep.
    """

    profile: Literal["bessel"] | SheetProfileSpecType0 | Unset = UNSET
    thickness_um: float | None | Unset = UNSET
    na_outer: float | None | Unset = UNSET
    na_inner: float | None | Unset = UNSET
    height_um: float | None | Unset = UNSET
    center_y_um: float | None | Unset = UNSET
    waist_x_um: float | None | Unset = UNSET
    from_: Literal["both"] | SheetFromType0 | Unset = UNSET
    fusion: Literal["contrast", "mean", "simultaneous", "sum"] | None | Unset = UNSET
    fusion_sigma_px: float | None | Unset = UNSET
    pivot_deg: float | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        profile: Literal["bessel"] | str | Unset
        if isinstance(self.profile, Unset):
            profile = UNSET
        elif isinstance(self.profile, SheetProfileSpecType0):
            profile = self.profile.value
        else:
            profile = self.profile

        thickness_um: float | None | Unset
        if isinstance(self.thickness_um, Unset):
            thickness_um = UNSET
        else:
            thickness_um = self.thickness_um

        na_outer: float | None | Unset
        if isinstance(self.na_outer, Unset):
            na_outer = UNSET
        else:
            na_outer = self.na_outer

        na_inner: float | None | Unset
        if isinstance(self.na_inner, Unset):
            na_inner = UNSET
        else:
            na_inner = self.na_inner

        height_um: float | None | Unset
        if isinstance(self.height_um, Unset):
            height_um = UNSET
        else:
            height_um = self.height_um

        center_y_um: float | None | Unset
        if isinstance(self.center_y_um, Unset):
            center_y_um = UNSET
        else:
            center_y_um = self.center_y_um

        waist_x_um: float | None | Unset
        if isinstance(self.waist_x_um, Unset):
            waist_x_um = UNSET
        else:
            waist_x_um = self.waist_x_um

        from_: Literal["both"] | str | Unset
        if isinstance(self.from_, Unset):
            from_ = UNSET
        elif isinstance(self.from_, SheetFromType0):
            from_ = self.from_.value
        else:
            from_ = self.from_

        fusion: Literal["contrast", "mean", "simultaneous", "sum"] | None | Unset
        if isinstance(self.fusion, Unset):
            fusion = UNSET
        else:
            fusion = self.fusion

        fusion_sigma_px: float | None | Unset
        if isinstance(self.fusion_sigma_px, Unset):
            fusion_sigma_px = UNSET
        else:
            fusion_sigma_px = self.fusion_sigma_px

        pivot_deg: float | None | Unset
        if isinstance(self.pivot_deg, Unset):
            pivot_deg = UNSET
        else:
            pivot_deg = self.pivot_deg

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if profile is not UNSET:
            field_dict["profile"] = profile
        if thickness_um is not UNSET:
            field_dict["thickness_um"] = thickness_um
        if na_outer is not UNSET:
            field_dict["na_outer"] = na_outer
        if na_inner is not UNSET:
            field_dict["na_inner"] = na_inner
        if height_um is not UNSET:
            field_dict["height_um"] = height_um
        if center_y_um is not UNSET:
            field_dict["center_y_um"] = center_y_um
        if waist_x_um is not UNSET:
            field_dict["waist_x_um"] = waist_x_um
        if from_ is not UNSET:
            field_dict["from"] = from_
        if fusion is not UNSET:
            field_dict["fusion"] = fusion
        if fusion_sigma_px is not UNSET:
            field_dict["fusion_sigma_px"] = fusion_sigma_px
        if pivot_deg is not UNSET:
            field_dict["pivot_deg"] = pivot_deg

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)

        def _parse_profile(
            data: object,
        ) -> Literal["bessel"] | SheetProfileSpecType0 | Unset:
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                componentsschemas_sheet_profile_spec_type_0 = SheetProfileSpecType0(
                    data
                )

                return componentsschemas_sheet_profile_spec_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            componentsschemas_sheet_profile_spec_type_1 = cast(Literal["bessel"], data)
            if componentsschemas_sheet_profile_spec_type_1 != "bessel":
                raise ValueError(
                    f"/components/schemas/SheetProfileSpec_type_1 must match const 'bessel', got '{componentsschemas_sheet_profile_spec_type_1}'"
                )
            return componentsschemas_sheet_profile_spec_type_1

        profile = _parse_profile(d.pop("profile", UNSET))

        def _parse_thickness_um(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        thickness_um = _parse_thickness_um(d.pop("thickness_um", UNSET))

        def _parse_na_outer(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        na_outer = _parse_na_outer(d.pop("na_outer", UNSET))

        def _parse_na_inner(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        na_inner = _parse_na_inner(d.pop("na_inner", UNSET))

        def _parse_height_um(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        height_um = _parse_height_um(d.pop("height_um", UNSET))

        def _parse_center_y_um(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        center_y_um = _parse_center_y_um(d.pop("center_y_um", UNSET))

        def _parse_waist_x_um(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        waist_x_um = _parse_waist_x_um(d.pop("waist_x_um", UNSET))

        def _parse_from_(data: object) -> Literal["both"] | SheetFromType0 | Unset:
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                componentsschemas_sheet_from_type_0 = SheetFromType0(data)

                return componentsschemas_sheet_from_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            componentsschemas_sheet_from_type_1 = cast(Literal["both"], data)
            if componentsschemas_sheet_from_type_1 != "both":
                raise ValueError(
                    f"/components/schemas/SheetFrom_type_1 must match const 'both', got '{componentsschemas_sheet_from_type_1}'"
                )
            return componentsschemas_sheet_from_type_1

        from_ = _parse_from_(d.pop("from", UNSET))

        def _parse_fusion(
            data: object,
        ) -> Literal["contrast", "mean", "simultaneous", "sum"] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            componentsschemas_fusion_spec_type_0 = cast(Literal["simultaneous"], data)
            if componentsschemas_fusion_spec_type_0 != "simultaneous":
                raise ValueError(
                    f"/components/schemas/FusionSpec_type_0 must match const 'simultaneous', got '{componentsschemas_fusion_spec_type_0}'"
                )
            return componentsschemas_fusion_spec_type_0
            componentsschemas_fusion_spec_type_1 = cast(Literal["sum"], data)
            if componentsschemas_fusion_spec_type_1 != "sum":
                raise ValueError(
                    f"/components/schemas/FusionSpec_type_1 must match const 'sum', got '{componentsschemas_fusion_spec_type_1}'"
                )
            return componentsschemas_fusion_spec_type_1
            componentsschemas_fusion_spec_type_2 = cast(Literal["mean"], data)
            if componentsschemas_fusion_spec_type_2 != "mean":
                raise ValueError(
                    f"/components/schemas/FusionSpec_type_2 must match const 'mean', got '{componentsschemas_fusion_spec_type_2}'"
                )
            return componentsschemas_fusion_spec_type_2
            componentsschemas_fusion_spec_type_3 = cast(Literal["contrast"], data)
            if componentsschemas_fusion_spec_type_3 != "contrast":
                raise ValueError(
                    f"/components/schemas/FusionSpec_type_3 must match const 'contrast', got '{componentsschemas_fusion_spec_type_3}'"
                )
            return componentsschemas_fusion_spec_type_3
            return cast(
                Literal["contrast", "mean", "simultaneous", "sum"] | None | Unset, data
            )

        fusion = _parse_fusion(d.pop("fusion", UNSET))

        def _parse_fusion_sigma_px(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        fusion_sigma_px = _parse_fusion_sigma_px(d.pop("fusion_sigma_px", UNSET))

        def _parse_pivot_deg(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        pivot_deg = _parse_pivot_deg(d.pop("pivot_deg", UNSET))

        sheet_spec = cls(
            profile=profile,
            thickness_um=thickness_um,
            na_outer=na_outer,
            na_inner=na_inner,
            height_um=height_um,
            center_y_um=center_y_um,
            waist_x_um=waist_x_um,
            from_=from_,
            fusion=fusion,
            fusion_sigma_px=fusion_sigma_px,
            pivot_deg=pivot_deg,
        )

        return sheet_spec
