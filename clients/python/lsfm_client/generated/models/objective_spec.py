from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.objective_side import ObjectiveSide
from ..models.psf_spec import PsfSpec
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.coverslip_spec import CoverslipSpec
    from ..models.design_spec import DesignSpec


T = TypeVar("T", bound="ObjectiveSpec")


@_attrs_define
class ObjectiveSpec:
    """The detection objective and camera geometry (docs/physics.md §7, docs/jobspec.md §9).

    Attributes:
        na (float): Numerical aperture: below `immersion_index`.
        magnification (float):
        pixel_pitch_um (float):
        pixels (list[int]): Sensor width × height in pixels.
        immersion_index (float | Unset):  Default: 1.33.
        side (ObjectiveSide | Unset):
        focus_offset_um (float | Unset):  Default: 0.0.
        center_um (list[float] | Unset): Optical axis position (x, y) in the specimen frame: the centre of the image.
        psf (PsfSpec | Unset): `objective.psf`.
        design (DesignSpec | None | Unset): The conditions the objective was designed for (docs/physics.md §21): with it
            the diffraction PSF carries the Gibson–Lanni aberration of the refractive-index mismatch and changes with the
            emitter's depth below the coverslip; without it the system is index-matched.
        coverslip (CoverslipSpec | None | Unset): The coverslip in use, on the block's face toward the objective
            (docs/physics.md §21); default: the one the objective was designed for (`design.coverslip`).
    """

    na: float
    magnification: float
    pixel_pitch_um: float
    pixels: list[int]
    immersion_index: float | Unset = 1.33
    side: ObjectiveSide | Unset = UNSET
    focus_offset_um: float | Unset = 0.0
    center_um: list[float] | Unset = UNSET
    psf: PsfSpec | Unset = UNSET
    design: DesignSpec | None | Unset = UNSET
    coverslip: CoverslipSpec | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.coverslip_spec import CoverslipSpec
        from ..models.design_spec import DesignSpec

        na = self.na

        magnification = self.magnification

        pixel_pitch_um = self.pixel_pitch_um

        pixels = self.pixels

        immersion_index = self.immersion_index

        side: str | Unset = UNSET
        if not isinstance(self.side, Unset):
            side = self.side.value

        focus_offset_um = self.focus_offset_um

        center_um: list[float] | Unset = UNSET
        if not isinstance(self.center_um, Unset):
            center_um = self.center_um

        psf: str | Unset = UNSET
        if not isinstance(self.psf, Unset):
            psf = self.psf.value

        design: dict[str, Any] | None | Unset
        if isinstance(self.design, Unset):
            design = UNSET
        elif isinstance(self.design, DesignSpec):
            design = self.design.to_dict()
        else:
            design = self.design

        coverslip: dict[str, Any] | None | Unset
        if isinstance(self.coverslip, Unset):
            coverslip = UNSET
        elif isinstance(self.coverslip, CoverslipSpec):
            coverslip = self.coverslip.to_dict()
        else:
            coverslip = self.coverslip

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "na": na,
                "magnification": magnification,
                "pixel_pitch_um": pixel_pitch_um,
                "pixels": pixels,
            }
        )
        if immersion_index is not UNSET:
            field_dict["immersion_index"] = immersion_index
        if side is not UNSET:
            field_dict["side"] = side
        if focus_offset_um is not UNSET:
            field_dict["focus_offset_um"] = focus_offset_um
        if center_um is not UNSET:
            field_dict["center_um"] = center_um
        if psf is not UNSET:
            field_dict["psf"] = psf
        if design is not UNSET:
            field_dict["design"] = design
        if coverslip is not UNSET:
            field_dict["coverslip"] = coverslip

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.coverslip_spec import CoverslipSpec
        from ..models.design_spec import DesignSpec

        d = dict(src_dict)
        na = d.pop("na")

        magnification = d.pop("magnification")

        pixel_pitch_um = d.pop("pixel_pitch_um")

        pixels = cast(list[int], d.pop("pixels"))

        immersion_index = d.pop("immersion_index", UNSET)

        _side = d.pop("side", UNSET)
        side: ObjectiveSide | Unset
        if isinstance(_side, Unset):
            side = UNSET
        else:
            side = ObjectiveSide(_side)

        focus_offset_um = d.pop("focus_offset_um", UNSET)

        center_um = cast(list[float], d.pop("center_um", UNSET))

        _psf = d.pop("psf", UNSET)
        psf: PsfSpec | Unset
        if isinstance(_psf, Unset):
            psf = UNSET
        else:
            psf = PsfSpec(_psf)

        def _parse_design(data: object) -> DesignSpec | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                design_type_0 = DesignSpec.from_dict(data)

                return design_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(DesignSpec | None | Unset, data)

        design = _parse_design(d.pop("design", UNSET))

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

        objective_spec = cls(
            na=na,
            magnification=magnification,
            pixel_pitch_um=pixel_pitch_um,
            pixels=pixels,
            immersion_index=immersion_index,
            side=side,
            focus_offset_um=focus_offset_um,
            center_um=center_um,
            psf=psf,
            design=design,
            coverslip=coverslip,
        )

        return objective_spec
