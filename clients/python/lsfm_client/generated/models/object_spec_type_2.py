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


T = TypeVar("T", bound="ObjectSpecType2")


@_attrs_define
class ObjectSpecType2:
    """Sub-resolution beads at uniform random positions in the block (or in `region_um`).

    Attributes:
        type_ (Literal['beads']):
        count (int):
        radius_um (float):
        dye (str): A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched
            ignoring case.
        concentration_u_m (float):
        seed (int | None | Unset):
        region_um (list[list[float]] | None | Unset): `[[xmin, ymin, zmin], [xmax, ymax, zmax]]`; default: the whole
            block.
        positions_um (list[list[float]] | None | Unset): Explicit positions instead of random ones (then `count` must
            match their number).
        label (int | None | Unset):
        medium (None | ObjectMediumSpec | Unset): Refused: a bead is sub-voxel, and a voxel carries one medium
            (docs/physics.md §23).
    """

    type_: Literal["beads"]
    count: int
    radius_um: float
    dye: str
    concentration_u_m: float
    seed: int | None | Unset = UNSET
    region_um: list[list[float]] | None | Unset = UNSET
    positions_um: list[list[float]] | None | Unset = UNSET
    label: int | None | Unset = UNSET
    medium: None | ObjectMediumSpec | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.object_medium_spec import ObjectMediumSpec

        type_ = self.type_

        count = self.count

        radius_um = self.radius_um

        dye = self.dye

        concentration_u_m = self.concentration_u_m

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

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

        positions_um: list[list[float]] | None | Unset
        if isinstance(self.positions_um, Unset):
            positions_um = UNSET
        elif isinstance(self.positions_um, list):
            positions_um = []
            for positions_um_type_0_item_data in self.positions_um:
                positions_um_type_0_item = positions_um_type_0_item_data

                positions_um.append(positions_um_type_0_item)

        else:
            positions_um = self.positions_um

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
                "count": count,
                "radius_um": radius_um,
                "dye": dye,
                "concentration_uM": concentration_u_m,
            }
        )
        if seed is not UNSET:
            field_dict["seed"] = seed
        if region_um is not UNSET:
            field_dict["region_um"] = region_um
        if positions_um is not UNSET:
            field_dict["positions_um"] = positions_um
        if label is not UNSET:
            field_dict["label"] = label
        if medium is not UNSET:
            field_dict["medium"] = medium

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.object_medium_spec import ObjectMediumSpec

        d = dict(src_dict)
        type_ = cast(Literal["beads"], d.pop("type"))
        if type_ != "beads":
            raise ValueError(f"type must match const 'beads', got '{type_}'")

        count = d.pop("count")

        radius_um = d.pop("radius_um")

        dye = d.pop("dye")

        concentration_u_m = d.pop("concentration_uM")

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))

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

        def _parse_positions_um(data: object) -> list[list[float]] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                positions_um_type_0 = []
                _positions_um_type_0 = data
                for positions_um_type_0_item_data in _positions_um_type_0:
                    positions_um_type_0_item = cast(
                        list[float], positions_um_type_0_item_data
                    )

                    positions_um_type_0.append(positions_um_type_0_item)

                return positions_um_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[list[float]] | None | Unset, data)

        positions_um = _parse_positions_um(d.pop("positions_um", UNSET))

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

        object_spec_type_2 = cls(
            type_=type_,
            count=count,
            radius_um=radius_um,
            dye=dye,
            concentration_u_m=concentration_u_m,
            seed=seed,
            region_um=region_um,
            positions_um=positions_um,
            label=label,
            medium=medium,
        )

        return object_spec_type_2
