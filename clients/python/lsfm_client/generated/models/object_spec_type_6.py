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
from ..models.orientation import Orientation
from ..types import UNSET, Unset

T = TypeVar("T", bound="ObjectSpecType6")


@_attrs_define
class ObjectSpecType6:
    """Synthetic neurons (soma, dendritic trees, an axon) generated from the seed.

    Attributes:
        type_ (Literal['procedural_neurons']):
        count (int):
        dyes (list[str]): Built-in dyes or the job's `dyes`, as for `dye`.
        concentration_u_m (float):
        region_um (list[list[float]] | None | Unset):
        seed (int | None | Unset):
        labelled_fraction (float | Unset):  Default: 1.0.
        label (int | None | Unset):
        compartments (list[CompartmentType0 | Literal['other']] | Unset):
        soma_radius_um (float | Unset):  Default: 6.0.
        arbor_radius_um (float | Unset): Reach of the basal dendrites from the soma. Default: 120.0.
        axon_length_um (float | Unset):  Default: 250.0.
        orientation (Orientation | Unset): How placed neurons are turned: `random` (uniform over all rotations) or
            `upright` (about the y axis only, keeping the file's +y, the pia side in NeuroMorpho.Org files).
    """

    type_: Literal["procedural_neurons"]
    count: int
    dyes: list[str]
    concentration_u_m: float
    region_um: list[list[float]] | None | Unset = UNSET
    seed: int | None | Unset = UNSET
    labelled_fraction: float | Unset = 1.0
    label: int | None | Unset = UNSET
    compartments: list[CompartmentType0 | Literal["other"]] | Unset = UNSET
    soma_radius_um: float | Unset = 6.0
    arbor_radius_um: float | Unset = 120.0
    axon_length_um: float | Unset = 250.0
    orientation: Orientation | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        type_ = self.type_

        count = self.count

        dyes = self.dyes

        concentration_u_m = self.concentration_u_m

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

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

        labelled_fraction = self.labelled_fraction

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

        soma_radius_um = self.soma_radius_um

        arbor_radius_um = self.arbor_radius_um

        axon_length_um = self.axon_length_um

        orientation: str | Unset = UNSET
        if not isinstance(self.orientation, Unset):
            orientation = self.orientation.value

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "type": type_,
                "count": count,
                "dyes": dyes,
                "concentration_uM": concentration_u_m,
            }
        )
        if region_um is not UNSET:
            field_dict["region_um"] = region_um
        if seed is not UNSET:
            field_dict["seed"] = seed
        if labelled_fraction is not UNSET:
            field_dict["labelled_fraction"] = labelled_fraction
        if label is not UNSET:
            field_dict["label"] = label
        if compartments is not UNSET:
            field_dict["compartments"] = compartments
        if soma_radius_um is not UNSET:
            field_dict["soma_radius_um"] = soma_radius_um
        if arbor_radius_um is not UNSET:
            field_dict["arbor_radius_um"] = arbor_radius_um
        if axon_length_um is not UNSET:
            field_dict["axon_length_um"] = axon_length_um
        if orientation is not UNSET:
            field_dict["orientation"] = orientation

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        type_ = cast(Literal["procedural_neurons"], d.pop("type"))
        if type_ != "procedural_neurons":
            raise ValueError(
                f"type must match const 'procedural_neurons', got '{type_}'"
            )

        count = d.pop("count")

        dyes = cast(list[str], d.pop("dyes"))

        concentration_u_m = d.pop("concentration_uM")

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

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))

        labelled_fraction = d.pop("labelled_fraction", UNSET)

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

        soma_radius_um = d.pop("soma_radius_um", UNSET)

        arbor_radius_um = d.pop("arbor_radius_um", UNSET)

        axon_length_um = d.pop("axon_length_um", UNSET)

        _orientation = d.pop("orientation", UNSET)
        orientation: Orientation | Unset
        if isinstance(_orientation, Unset):
            orientation = UNSET
        else:
            orientation = Orientation(_orientation)

        object_spec_type_6 = cls(
            type_=type_,
            count=count,
            dyes=dyes,
            concentration_u_m=concentration_u_m,
            region_um=region_um,
            seed=seed,
            labelled_fraction=labelled_fraction,
            label=label,
            compartments=compartments,
            soma_radius_um=soma_radius_um,
            arbor_radius_um=arbor_radius_um,
            axon_length_um=axon_length_um,
            orientation=orientation,
        )

        return object_spec_type_6
