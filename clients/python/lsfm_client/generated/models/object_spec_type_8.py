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

T = TypeVar("T", bound="ObjectSpecType8")


@_attrs_define
class ObjectSpecType8:
    """An imported volume: a multi-page TIFF (8/16/32-bit) or raw samples with a JSON header. A voxel's concentration is
    `concentration_uM` × `scale` × value where value ≥ `threshold`, else the voxel is left empty.

        Attributes:
            type_ (Literal['volume']):
            file (str):
            voxel_size_um (list[float]):
            dye (str): A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched
                ignoring case.
            concentration_u_m (float): Concentration at relative intensity 1, µM.
            header (None | str | Unset): For raw files: the JSON header; default: `file` + ".json".
            position_um (list[float] | None | Unset): Corner of the volume's first voxel; default: the volume centred on 0.
            scale (float | Unset): Relative intensity per unit of sample value (e.g. 1/255 for 8-bit data). Default: 1.0.
            threshold (float | Unset):  Default: 0.0.
            label (int | None | Unset):
            labels_file (None | str | Unset): A volume of the same shape whose integer values are the labels (0 = `label`).
    """

    type_: Literal["volume"]
    file: str
    voxel_size_um: list[float]
    dye: str
    concentration_u_m: float
    header: None | str | Unset = UNSET
    position_um: list[float] | None | Unset = UNSET
    scale: float | Unset = 1.0
    threshold: float | Unset = 0.0
    label: int | None | Unset = UNSET
    labels_file: None | str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        type_ = self.type_

        file = self.file

        voxel_size_um = self.voxel_size_um

        dye = self.dye

        concentration_u_m = self.concentration_u_m

        header: None | str | Unset
        if isinstance(self.header, Unset):
            header = UNSET
        else:
            header = self.header

        position_um: list[float] | None | Unset
        if isinstance(self.position_um, Unset):
            position_um = UNSET
        elif isinstance(self.position_um, list):
            position_um = self.position_um

        else:
            position_um = self.position_um

        scale = self.scale

        threshold = self.threshold

        label: int | None | Unset
        if isinstance(self.label, Unset):
            label = UNSET
        else:
            label = self.label

        labels_file: None | str | Unset
        if isinstance(self.labels_file, Unset):
            labels_file = UNSET
        else:
            labels_file = self.labels_file

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "type": type_,
                "file": file,
                "voxel_size_um": voxel_size_um,
                "dye": dye,
                "concentration_uM": concentration_u_m,
            }
        )
        if header is not UNSET:
            field_dict["header"] = header
        if position_um is not UNSET:
            field_dict["position_um"] = position_um
        if scale is not UNSET:
            field_dict["scale"] = scale
        if threshold is not UNSET:
            field_dict["threshold"] = threshold
        if label is not UNSET:
            field_dict["label"] = label
        if labels_file is not UNSET:
            field_dict["labels_file"] = labels_file

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        type_ = cast(Literal["volume"], d.pop("type"))
        if type_ != "volume":
            raise ValueError(f"type must match const 'volume', got '{type_}'")

        file = d.pop("file")

        voxel_size_um = cast(list[float], d.pop("voxel_size_um"))

        dye = d.pop("dye")

        concentration_u_m = d.pop("concentration_uM")

        def _parse_header(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        header = _parse_header(d.pop("header", UNSET))

        def _parse_position_um(data: object) -> list[float] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                position_um_type_0 = cast(list[float], data)

                return position_um_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[float] | None | Unset, data)

        position_um = _parse_position_um(d.pop("position_um", UNSET))

        scale = d.pop("scale", UNSET)

        threshold = d.pop("threshold", UNSET)

        def _parse_label(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        label = _parse_label(d.pop("label", UNSET))

        def _parse_labels_file(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        labels_file = _parse_labels_file(d.pop("labels_file", UNSET))

        object_spec_type_8 = cls(
            type_=type_,
            file=file,
            voxel_size_um=voxel_size_um,
            dye=dye,
            concentration_u_m=concentration_u_m,
            header=header,
            position_um=position_um,
            scale=scale,
            threshold=threshold,
            label=label,
            labels_file=labels_file,
        )

        return object_spec_type_8
