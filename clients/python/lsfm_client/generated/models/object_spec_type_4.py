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

from ..models.compartment_type_0 import CompartmentType0
from ..models.negative_radii import NegativeRadii
from ..models.zero_radii import ZeroRadii
from ..types import UNSET, Unset

T = TypeVar("T", bound="ObjectSpecType4")


@_attrs_define
class ObjectSpecType4:
    """A neuron from an SWC file, its soma placed at `position_um`.

    Attributes:
        type_ (Literal['swc']):
        file (str): Path relative to the job's data directory.
        dye (str): A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched
            ignoring case.
        concentration_u_m (float):
        position_um (list[float] | Unset):
        rotation_deg (list[float] | Unset): Rotations about x, then y, then z (fixed axes), degrees.
        scale (float | Unset):  Default: 1.0.
        label (int | None | Unset):
        compartments (list[CompartmentType0 | Literal['other']] | Unset):
        negative_radii (NegativeRadii | Unset): What a negative SWC radius means: an error (the default), or its
            absolute value (some archived NeuroMorpho.Org reconstructions carry a stray sign). Zero radii: [`ZeroRadii`].
        zero_radii (ZeroRadii | Unset): What a zero SWC radius on a neurite point or a one-point soma means: an error
            (the default; `"refuse"` is accepted for it), or half the specimen's voxel edge, in µm after `scale`
            (`"min_voxel"`), with a warning naming the file and the number of points. A soma given by several points (an
            outline, or a stack) needs no radii: MorphIO writes 0 there.
    """

    type_: Literal["swc"]
    file: str
    dye: str
    concentration_u_m: float
    position_um: list[float] | Unset = UNSET
    rotation_deg: list[float] | Unset = UNSET
    scale: float | Unset = 1.0
    label: int | None | Unset = UNSET
    compartments: list[CompartmentType0 | Literal["other"]] | Unset = UNSET
    negative_radii: NegativeRadii | Unset = UNSET
    zero_radii: ZeroRadii | Unset = UNSET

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

        compartments: list[Literal["other"] | str] | Unset = UNSET
        if not isinstance(self.compartments, Unset):
            compartments = []
            for compartments_item_data in self.compartments:
                compartments_item: Literal["other"] | str
                if isinstance(compartments_item_data, CompartmentType0):
                    compartments_item = compartments_item_data.value
                else:
                    compartments_item = compartments_item_data
                compartments.append(compartments_item)

        negative_radii: str | Unset = UNSET
        if not isinstance(self.negative_radii, Unset):
            negative_radii = self.negative_radii.value

        zero_radii: str | Unset = UNSET
        if not isinstance(self.zero_radii, Unset):
            zero_radii = self.zero_radii.value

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
        if compartments is not UNSET:
            field_dict["compartments"] = compartments
        if negative_radii is not UNSET:
            field_dict["negative_radii"] = negative_radii
        if zero_radii is not UNSET:
            field_dict["zero_radii"] = zero_radii

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        type_ = cast(Literal["swc"], d.pop("type"))
        if type_ != "swc":
            raise ValueError(f"type must match const 'swc', got '{type_}'")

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

        _compartments = d.pop("compartments", UNSET)
        compartments: list[CompartmentType0 | Literal["other"]] | Unset = UNSET
        if _compartments is not UNSET:
            compartments = []
            for compartments_item_data in _compartments:

                def _parse_compartments_item(
                    data: object,
                ) -> CompartmentType0 | Literal["other"]:
                    try:
                        if not isinstance(data, str):
                            raise TypeError()
                        componentsschemas_compartment_type_0 = CompartmentType0(data)

                        return componentsschemas_compartment_type_0
                    except (TypeError, ValueError, AttributeError, KeyError):
                        pass
                    componentsschemas_compartment_type_1 = cast(Literal["other"], data)
                    if componentsschemas_compartment_type_1 != "other":
                        raise ValueError(
                            f"/components/schemas/Compartment_type_1 must match const 'other', got '{componentsschemas_compartment_type_1}'"
                        )
                    return componentsschemas_compartment_type_1

                compartments_item = _parse_compartments_item(compartments_item_data)

                compartments.append(compartments_item)

        _negative_radii = d.pop("negative_radii", UNSET)
        negative_radii: NegativeRadii | Unset
        if isinstance(_negative_radii, Unset):
            negative_radii = UNSET
        else:
            negative_radii = NegativeRadii(_negative_radii)

        _zero_radii = d.pop("zero_radii", UNSET)
        zero_radii: ZeroRadii | Unset
        if isinstance(_zero_radii, Unset):
            zero_radii = UNSET
        else:
            zero_radii = ZeroRadii(_zero_radii)

        object_spec_type_4 = cls(
            type_=type_,
            file=file,
            dye=dye,
            concentration_u_m=concentration_u_m,
            position_um=position_um,
            rotation_deg=rotation_deg,
            scale=scale,
            label=label,
            compartments=compartments,
            negative_radii=negative_radii,
            zero_radii=zero_radii,
        )

        return object_spec_type_4
