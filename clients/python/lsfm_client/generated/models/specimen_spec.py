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
    from ..models.medium_spec import MediumSpec
    from ..models.object_spec_type_0 import ObjectSpecType0
    from ..models.object_spec_type_1 import ObjectSpecType1
    from ..models.object_spec_type_2 import ObjectSpecType2
    from ..models.object_spec_type_3 import ObjectSpecType3
    from ..models.object_spec_type_4 import ObjectSpecType4
    from ..models.object_spec_type_5 import ObjectSpecType5
    from ..models.object_spec_type_6 import ObjectSpecType6
    from ..models.object_spec_type_7 import ObjectSpecType7
    from ..models.object_spec_type_8 import ObjectSpecType8


T = TypeVar("T", bound="SpecimenSpec")


@_attrs_define
class SpecimenSpec:
    """The annotated fluorescent volume and what fills it.

    Attributes:
        voxel_size_um (float):
        size_um (list[float]):
        objects (list[ObjectSpecType0 | ObjectSpecType1 | ObjectSpecType2 | ObjectSpecType3 | ObjectSpecType4 |
            ObjectSpecType5 | ObjectSpecType6 | ObjectSpecType7 | ObjectSpecType8]):
        origin_um (list[float] | None | Unset): Corner of the block with the smallest coordinates; default: the block
            centred on 0.
        medium (MediumSpec | Unset): The background medium (docs/physics.md §4, docs/jobspec.md §5).
        boundaries (Literal['fresnel'] | Literal['index_matched'] | Unset): The block's faces against the immersion
            medium around it.
    """

    voxel_size_um: float
    size_um: list[float]
    objects: list[
        ObjectSpecType0
        | ObjectSpecType1
        | ObjectSpecType2
        | ObjectSpecType3
        | ObjectSpecType4
        | ObjectSpecType5
        | ObjectSpecType6
        | ObjectSpecType7
        | ObjectSpecType8
    ]
    origin_um: list[float] | None | Unset = UNSET
    medium: MediumSpec | Unset = UNSET
    boundaries: Literal["fresnel", "index_matched"] | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.object_spec_type_0 import ObjectSpecType0
        from ..models.object_spec_type_1 import ObjectSpecType1
        from ..models.object_spec_type_2 import ObjectSpecType2
        from ..models.object_spec_type_3 import ObjectSpecType3
        from ..models.object_spec_type_4 import ObjectSpecType4
        from ..models.object_spec_type_5 import ObjectSpecType5
        from ..models.object_spec_type_6 import ObjectSpecType6
        from ..models.object_spec_type_7 import ObjectSpecType7

        voxel_size_um = self.voxel_size_um

        size_um = self.size_um

        objects = []
        for objects_item_data in self.objects:
            objects_item: dict[str, Any]
            if (
                isinstance(objects_item_data, ObjectSpecType0)
                or isinstance(objects_item_data, ObjectSpecType1)
                or isinstance(objects_item_data, ObjectSpecType2)
                or isinstance(objects_item_data, ObjectSpecType3)
                or isinstance(objects_item_data, ObjectSpecType4)
                or isinstance(objects_item_data, ObjectSpecType5)
                or isinstance(objects_item_data, ObjectSpecType6)
                or isinstance(objects_item_data, ObjectSpecType7)
            ):
                objects_item = objects_item_data.to_dict()
            else:
                objects_item = objects_item_data.to_dict()

            objects.append(objects_item)

        origin_um: list[float] | None | Unset
        if isinstance(self.origin_um, Unset):
            origin_um = UNSET
        elif isinstance(self.origin_um, list):
            origin_um = self.origin_um

        else:
            origin_um = self.origin_um

        medium: dict[str, Any] | Unset = UNSET
        if not isinstance(self.medium, Unset):
            medium = self.medium.to_dict()

        boundaries: Literal["fresnel", "index_matched"] | Unset
        if isinstance(self.boundaries, Unset):
            boundaries = UNSET
        else:
            boundaries = self.boundaries

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "voxel_size_um": voxel_size_um,
                "size_um": size_um,
                "objects": objects,
            }
        )
        if origin_um is not UNSET:
            field_dict["origin_um"] = origin_um
        if medium is not UNSET:
            field_dict["medium"] = medium
        if boundaries is not UNSET:
            field_dict["boundaries"] = boundaries

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.medium_spec import MediumSpec
        from ..models.object_spec_type_0 import ObjectSpecType0
        from ..models.object_spec_type_1 import ObjectSpecType1
        from ..models.object_spec_type_2 import ObjectSpecType2
        from ..models.object_spec_type_3 import ObjectSpecType3
        from ..models.object_spec_type_4 import ObjectSpecType4
        from ..models.object_spec_type_5 import ObjectSpecType5
        from ..models.object_spec_type_6 import ObjectSpecType6
        from ..models.object_spec_type_7 import ObjectSpecType7
        from ..models.object_spec_type_8 import ObjectSpecType8

        d = dict(src_dict)
        voxel_size_um = d.pop("voxel_size_um")

        size_um = cast(list[float], d.pop("size_um"))

        objects = []
        _objects = d.pop("objects")
        for objects_item_data in _objects:

            def _parse_objects_item(
                data: object,
            ) -> (
                ObjectSpecType0
                | ObjectSpecType1
                | ObjectSpecType2
                | ObjectSpecType3
                | ObjectSpecType4
                | ObjectSpecType5
                | ObjectSpecType6
                | ObjectSpecType7
                | ObjectSpecType8
            ):
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    componentsschemas_object_spec_type_0 = ObjectSpecType0.from_dict(
                        data
                    )

                    return componentsschemas_object_spec_type_0
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    componentsschemas_object_spec_type_1 = ObjectSpecType1.from_dict(
                        data
                    )

                    return componentsschemas_object_spec_type_1
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    componentsschemas_object_spec_type_2 = ObjectSpecType2.from_dict(
                        data
                    )

                    return componentsschemas_object_spec_type_2
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    componentsschemas_object_spec_type_3 = ObjectSpecType3.from_dict(
                        data
                    )

                    return componentsschemas_object_spec_type_3
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    componentsschemas_object_spec_type_4 = ObjectSpecType4.from_dict(
                        data
                    )

                    return componentsschemas_object_spec_type_4
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    componentsschemas_object_spec_type_5 = ObjectSpecType5.from_dict(
                        data
                    )

                    return componentsschemas_object_spec_type_5
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    componentsschemas_object_spec_type_6 = ObjectSpecType6.from_dict(
                        data
                    )

                    return componentsschemas_object_spec_type_6
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    componentsschemas_object_spec_type_7 = ObjectSpecType7.from_dict(
                        data
                    )

                    return componentsschemas_object_spec_type_7
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                if not isinstance(data, dict):
                    raise TypeError()
                componentsschemas_object_spec_type_8 = ObjectSpecType8.from_dict(data)

                return componentsschemas_object_spec_type_8

            objects_item = _parse_objects_item(objects_item_data)

            objects.append(objects_item)

        def _parse_origin_um(data: object) -> list[float] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                origin_um_type_0 = cast(list[float], data)

                return origin_um_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[float] | None | Unset, data)

        origin_um = _parse_origin_um(d.pop("origin_um", UNSET))

        _medium = d.pop("medium", UNSET)
        medium: MediumSpec | Unset
        if isinstance(_medium, Unset):
            medium = UNSET
        else:
            medium = MediumSpec.from_dict(_medium)

        def _parse_boundaries(
            data: object,
        ) -> Literal["fresnel", "index_matched"] | Unset:
            if isinstance(data, Unset):
                return data
            componentsschemas_boundaries_spec_type_0 = cast(
                Literal["index_matched"], data
            )
            if componentsschemas_boundaries_spec_type_0 != "index_matched":
                raise ValueError(
                    f"/components/schemas/BoundariesSpec_type_0 must match const 'index_matched', got '{componentsschemas_boundaries_spec_type_0}'"
                )
            return componentsschemas_boundaries_spec_type_0
            componentsschemas_boundaries_spec_type_1 = cast(Literal["fresnel"], data)
            if componentsschemas_boundaries_spec_type_1 != "fresnel":
                raise ValueError(
                    f"/components/schemas/BoundariesSpec_type_1 must match const 'fresnel', got '{componentsschemas_boundaries_spec_type_1}'"
                )
            return componentsschemas_boundaries_spec_type_1

        boundaries = _parse_boundaries(d.pop("boundaries", UNSET))

        specimen_spec = cls(
            voxel_size_um=voxel_size_um,
            size_um=size_um,
            objects=objects,
            origin_um=origin_um,
            medium=medium,
            boundaries=boundaries,
        )

        return specimen_spec
