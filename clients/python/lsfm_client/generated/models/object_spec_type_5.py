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
from ..models.orientation import Orientation
from ..models.zero_radii import ZeroRadii
from ..types import UNSET, Unset

T = TypeVar("T", bound="ObjectSpecType5")


@_attrs_define
class ObjectSpecType5:
    """A block of many neurons from SWC files, each with its own label (`label`, `label`+1, … in placement order), cropped
    at the block's faces.

        Attributes:
            type_ (Literal['tissue']):
            dyes (list[str]): Each labelled neuron draws one of these from the seed. Built-in dyes or the job's `dyes`, as
                for `dye`.
            concentration_u_m (float):
            files (list[str] | Unset): SWC files (relative to the data directory); or give `directory`.
            directory (None | str | Unset): A directory whose `*.swc` files (sorted by name) are used.
            placement_csv (None | str | Unset): CSV rows `file,x,y,z,rotation_deg` (rotation about y); replaces random
                placement.
            count (int | None | Unset): Neurons placed at random (files used in turn); default: one per file.
            region_um (list[list[float]] | None | Unset): Where somata are placed, `[[min], [max]]`; default: the block.
            orientation (Orientation | Unset): How placed neurons are turned: `random` (uniform over all rotations) or
                `upright` (about the y axis only, keeping the file's +y, the pia side in NeuroMorpho.Org files).
            labelled_fraction (float | Unset): Fraction of the neurons that carry a dye (sparse labelling). Default: 1.0.
            scale (float | Unset):  Default: 1.0.
            seed (int | None | Unset):
            label (int | None | Unset):
            compartments (list[CompartmentType0 | Literal['other']] | Unset):
            negative_radii (NegativeRadii | Unset): What a negative SWC radius means: an error (the default), or its
                absolute value (some archived NeuroMorpho.Org reconstructions carry a stray sign). Zero radii: [`ZeroRadii`].
            zero_radii (ZeroRadii | Unset): What a zero SWC radius on a neurite point or a one-point soma means: an error
                (the default; `"refuse"` is accepted for it), or half the specimen's voxel edge, in µm after `scale`
                (`"min_voxel"`), with a warning naming the file and the number of points. A soma given by several points (an
                outline, or a stack) needs no radii: MorphIO writes 0 there.
    """

    type_: Literal["tissue"]
    dyes: list[str]
    concentration_u_m: float
    files: list[str] | Unset = UNSET
    directory: None | str | Unset = UNSET
    placement_csv: None | str | Unset = UNSET
    count: int | None | Unset = UNSET
    region_um: list[list[float]] | None | Unset = UNSET
    orientation: Orientation | Unset = UNSET
    labelled_fraction: float | Unset = 1.0
    scale: float | Unset = 1.0
    seed: int | None | Unset = UNSET
    label: int | None | Unset = UNSET
    compartments: list[CompartmentType0 | Literal["other"]] | Unset = UNSET
    negative_radii: NegativeRadii | Unset = UNSET
    zero_radii: ZeroRadii | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        type_ = self.type_

        dyes = self.dyes

        concentration_u_m = self.concentration_u_m

        files: list[str] | Unset = UNSET
        if not isinstance(self.files, Unset):
            files = self.files

        directory: None | str | Unset
        if isinstance(self.directory, Unset):
            directory = UNSET
        else:
            directory = self.directory

        placement_csv: None | str | Unset
        if isinstance(self.placement_csv, Unset):
            placement_csv = UNSET
        else:
            placement_csv = self.placement_csv

        count: int | None | Unset
        if isinstance(self.count, Unset):
            count = UNSET
        else:
            count = self.count

        region_um: list[list[float]] | None | Unset
        if isinstance(self.region_um, Unset):
            region_um = UNSET
        elif isinstance(self.region_um, list):
            region_um = []
            for region_um_type_0_item_data in self.region_um:
                region_um_type_0_item = region_um_type_0_item_data

                region_um.append(region_um_type_0_item)

        else:
            region_um = self.region_um

        orientation: str | Unset = UNSET
        if not isinstance(self.orientation, Unset):
            orientation = self.orientation.value

        labelled_fraction = self.labelled_fraction

        scale = self.scale

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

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
                "dyes": dyes,
                "concentration_uM": concentration_u_m,
            }
        )
        if files is not UNSET:
            field_dict["files"] = files
        if directory is not UNSET:
            field_dict["directory"] = directory
        if placement_csv is not UNSET:
            field_dict["placement_csv"] = placement_csv
        if count is not UNSET:
            field_dict["count"] = count
        if region_um is not UNSET:
            field_dict["region_um"] = region_um
        if orientation is not UNSET:
            field_dict["orientation"] = orientation
        if labelled_fraction is not UNSET:
            field_dict["labelled_fraction"] = labelled_fraction
        if scale is not UNSET:
            field_dict["scale"] = scale
        if seed is not UNSET:
            field_dict["seed"] = seed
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
        type_ = cast(Literal["tissue"], d.pop("type"))
        if type_ != "tissue":
            raise ValueError(f"type must match const 'tissue', got '{type_}'")

        dyes = cast(list[str], d.pop("dyes"))

        concentration_u_m = d.pop("concentration_uM")

        files = cast(list[str], d.pop("files", UNSET))

        def _parse_directory(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        directory = _parse_directory(d.pop("directory", UNSET))

        def _parse_placement_csv(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        placement_csv = _parse_placement_csv(d.pop("placement_csv", UNSET))

        def _parse_count(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        count = _parse_count(d.pop("count", UNSET))

        def _parse_region_um(data: object) -> list[list[float]] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                region_um_type_0 = []
                _region_um_type_0 = data
                for region_um_type_0_item_data in _region_um_type_0:
                    region_um_type_0_item = cast(
                        list[float], region_um_type_0_item_data
                    )

                    region_um_type_0.append(region_um_type_0_item)

                return region_um_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[list[float]] | None | Unset, data)

        region_um = _parse_region_um(d.pop("region_um", UNSET))

        _orientation = d.pop("orientation", UNSET)
        orientation: Orientation | Unset
        if isinstance(_orientation, Unset):
            orientation = UNSET
        else:
            orientation = Orientation(_orientation)

        labelled_fraction = d.pop("labelled_fraction", UNSET)

        scale = d.pop("scale", UNSET)

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))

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

        object_spec_type_5 = cls(
            type_=type_,
            dyes=dyes,
            concentration_u_m=concentration_u_m,
            files=files,
            directory=directory,
            placement_csv=placement_csv,
            count=count,
            region_um=region_um,
            orientation=orientation,
            labelled_fraction=labelled_fraction,
            scale=scale,
            seed=seed,
            label=label,
            compartments=compartments,
            negative_radii=negative_radii,
            zero_radii=zero_radii,
        )

        return object_spec_type_5
