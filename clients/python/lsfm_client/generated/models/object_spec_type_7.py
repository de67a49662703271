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

from ..types import UNSET, Unset

T = TypeVar("T", bound="ObjectSpecType7")


@_attrs_define
class ObjectSpecType7:
    """A closed surface mesh (OBJ, PLY or STL, in µm × `scale`), solid-voxelized.

    Attributes:
        type_ (Literal['mesh']):
        file (str):
        dye (str): A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched
            ignoring case.
        concentration_u_m (float):
        position_um (list[float] | Unset):
        rotation_deg (list[float] | Unset):
        scale (float | Unset):  Default: 1.0.
        label (int | None | Unset):
    """

    type_: Literal["mesh"]
    file: str
    dye: str
    concentration_u_m: float
    position_um: list[float] | Unset = UNSET
    rotation_deg: list[float] | Unset = UNSET
    scale: float | Unset = 1.0
    label: int | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        type_ = self.type_

        file = self.file

        dye = self.dye

        concentration_u_m = self.concentration_u_m

        position_um: list[float] | Unset = UNSET
        if not isinstance(self.position_um, Unset):
            position_um = self.position_um

        rotation_deg: list[float] | Unset = UNSET
        if not isinstance(self.rotation_deg, Unset):
            rotation_deg = self.rotation_deg

        scale = self.scale

        label: int | None | Unset
        if isinstance(self.label, Unset):
            label = UNSET
        else:
            label = self.label

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "type": type_,
                "file": file,
                "dye": dye,
                "concentration_uM": concentration_u_m,
            }
        )
        if position_um is not UNSET:
            field_dict["position_um"] = position_um
        if rotation_deg is not UNSET:
            field_dict["rotation_deg"] = rotation_deg
        if scale is not UNSET:
            field_dict["scale"] = scale
        if label is not UNSET:
            field_dict["label"] = label

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        type_ = cast(Literal["mesh"], d.pop("type"))
        if type_ != "mesh":
            raise ValueError(f"type must match const 'mesh', got '{type_}'")

        file = d.pop("file")

        dye = d.pop("dye")

        concentration_u_m = d.pop("concentration_uM")

        position_um = cast(list[float], d.pop("position_um", UNSET))

        rotation_deg = cast(list[float], d.pop("rotation_deg", UNSET))

        scale = d.pop("scale", UNSET)

        def _parse_label(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        label = _parse_label(d.pop("label", UNSET))

        object_spec_type_7 = cls(
            type_=type_,
            file=file,
            dye=dye,
            concentration_u_m=concentration_u_m,
            position_um=position_um,
            rotation_deg=rotation_deg,
            scale=scale,
            label=label,
        )

        return object_spec_type_7
