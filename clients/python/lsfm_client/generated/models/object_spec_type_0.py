from __future__ import annotations

from collections.abc import Mapping
from typing import (
    TYPE_CHECKING,
    Any,
    Literal,
    Self,
    TypeVar,
    cast,
)

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.object_medium_spec import ObjectMediumSpec


T = TypeVar("T", bound="ObjectSpecType0")


@_attrs_define
class ObjectSpecType0:
    """
    Attributes:
        type_ (Literal['box']):
        center_um (list[float]):
        size_um (list[float]):
        dye (str): A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched
            ignoring case.
        concentration_u_m (float):
        label (int | None | Unset):
        medium (None | ObjectMediumSpec | Unset): Optical properties of the object's voxels, in place of
            `specimen.medium`'s (docs/physics.md §23); unset fields are the background's.
    """

    type_: Literal["box"]
    center_um: list[float]
    size_um: list[float]
    dye: str
    concentration_u_m: float
    label: int | None | Unset = UNSET
    medium: None | ObjectMediumSpec | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.object_medium_spec import ObjectMediumSpec

        type_ = self.type_

        center_um = self.center_um

        size_um = self.size_um

        dye = self.dye

        concentration_u_m = self.concentration_u_m

        label: int | None | Unset
        if isinstance(self.label, Unset):
            label = UNSET
        else:
            label = self.label

        medium: dict[str, Any] | None | Unset
        if isinstance(self.medium, Unset):
            medium = UNSET
        elif isinstance(self.medium, ObjectMediumSpec):
            medium = self.medium.to_dict()
        else:
            medium = self.medium

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "type": type_,
                "center_um": center_um,
                "size_um": size_um,
                "dye": dye,
                "concentration_uM": concentration_u_m,
            }
        )
        if label is not UNSET:
            field_dict["label"] = label
        if medium is not UNSET:
            field_dict["medium"] = medium

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.object_medium_spec import ObjectMediumSpec

        d = dict(src_dict)
        type_ = cast(Literal["box"], d.pop("type"))
        if type_ != "box":
            raise ValueError(f"type must match const 'box', got '{type_}'")

        center_um = cast(list[float], d.pop("center_um"))

        size_um = cast(list[float], d.pop("size_um"))

        dye = d.pop("dye")

        concentration_u_m = d.pop("concentration_uM")

        def _parse_label(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        label = _parse_label(d.pop("label", UNSET))

        def _parse_medium(data: object) -> None | ObjectMediumSpec | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                medium_type_0 = ObjectMediumSpec.from_dict(data)

                return medium_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | ObjectMediumSpec | Unset, data)

        medium = _parse_medium(d.pop("medium", UNSET))

        object_spec_type_0 = cls(
            type_=type_,
            center_um=center_um,
            size_um=size_um,
            dye=dye,
            concentration_u_m=concentration_u_m,
            label=label,
            medium=medium,
        )

        return object_spec_type_0
