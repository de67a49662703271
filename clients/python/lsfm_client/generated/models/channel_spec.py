from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.filter_spec_type_0 import FilterSpecType0
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.filter_spec_type_1 import FilterSpecType1
    from ..models.filter_spec_type_2 import FilterSpecType2
    from ..models.filter_spec_type_3 import FilterSpecType3
    from ..models.filter_spec_type_4 import FilterSpecType4
    from ..models.filter_spec_type_5 import FilterSpecType5


T = TypeVar("T", bound="ChannelSpec")


@_attrs_define
class ChannelSpec:
    """One detection channel: an excitation line, its power and an emission filter.

    Attributes:
        name (str): Unique among the channels: printable ASCII without slashes or surrounding spaces, and not `label`,
            `counts.…` or a name ending in `.from_minus_x`, `.from_plus_x`, `.ballistic`, `.scattered_excitation` or
            `.scattered_emission` (the EXR's other layers).
        excitation_nm (float):
        power_w (float | None | Unset): Laser power, W, with `exposure_s`; give either this or `photons`.
        photons (float | None | Unset): Total photons of the sheet over the exposure (instead of `power_w`).
        filter_ (FilterSpecType0 | FilterSpecType1 | FilterSpecType2 | FilterSpecType3 | FilterSpecType4 |
            FilterSpecType5 | Unset): Emission filter transmission.
    """

    name: str
    excitation_nm: float
    power_w: float | None | Unset = UNSET
    photons: float | None | Unset = UNSET
    filter_: (
        FilterSpecType0
        | FilterSpecType1
        | FilterSpecType2
        | FilterSpecType3
        | FilterSpecType4
        | FilterSpecType5
        | Unset
    ) = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.filter_spec_type_1 import FilterSpecType1
        from ..models.filter_spec_type_2 import FilterSpecType2
        from ..models.filter_spec_type_3 import FilterSpecType3
        from ..models.filter_spec_type_4 import FilterSpecType4

        name = self.name

        excitation_nm = self.excitation_nm

        power_w: float | None | Unset
        if isinstance(self.power_w, Unset):
            power_w = UNSET
        else:
            power_w = self.power_w

        photons: float | None | Unset
        if isinstance(self.photons, Unset):
            photons = UNSET
        else:
            photons = self.photons

        filter_: dict[str, Any] | str | Unset
        if isinstance(self.filter_, Unset):
            filter_ = UNSET
        elif isinstance(self.filter_, FilterSpecType0):
            filter_ = self.filter_.value
        elif (
            isinstance(self.filter_, FilterSpecType1)
            or isinstance(self.filter_, FilterSpecType2)
            or isinstance(self.filter_, FilterSpecType3)
            or isinstance(self.filter_, FilterSpecType4)
        ):
            filter_ = self.filter_.to_dict()
        else:
            filter_ = self.filter_.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "name": name,
                "excitation_nm": excitation_nm,
            }
        )
        if power_w is not UNSET:
            field_dict["power_w"] = power_w
        if photons is not UNSET:
            field_dict["photons"] = photons
        if filter_ is not UNSET:
            field_dict["filter"] = filter_

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.filter_spec_type_1 import FilterSpecType1
        from ..models.filter_spec_type_2 import FilterSpecType2
        from ..models.filter_spec_type_3 import FilterSpecType3
        from ..models.filter_spec_type_4 import FilterSpecType4
        from ..models.filter_spec_type_5 import FilterSpecType5

        d = dict(src_dict)
        name = d.pop("name")

        excitation_nm = d.pop("excitation_nm")

        def _parse_power_w(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        power_w = _parse_power_w(d.pop("power_w", UNSET))

        def _parse_photons(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        photons = _parse_photons(d.pop("photons", UNSET))

        def _parse_filter_(
            data: object,
        ) -> (
            FilterSpecType0
            | FilterSpecType1
            | FilterSpecType2
            | FilterSpecType3
            | FilterSpecType4
            | FilterSpecType5
            | Unset
        ):
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                componentsschemas_filter_spec_type_0 = FilterSpecType0(data)

                return componentsschemas_filter_spec_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                componentsschemas_filter_spec_type_1 = FilterSpecType1.from_dict(data)

                return componentsschemas_filter_spec_type_1
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                componentsschemas_filter_spec_type_2 = FilterSpecType2.from_dict(data)

                return componentsschemas_filter_spec_type_2
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                componentsschemas_filter_spec_type_3 = FilterSpecType3.from_dict(data)

                return componentsschemas_filter_spec_type_3
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                componentsschemas_filter_spec_type_4 = FilterSpecType4.from_dict(data)

                return componentsschemas_filter_spec_type_4
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            if not isinstance(data, dict):
                raise TypeError()
            componentsschemas_filter_spec_type_5 = FilterSpecType5.from_dict(data)

            return componentsschemas_filter_spec_type_5

        filter_ = _parse_filter_(d.pop("filter", UNSET))

        channel_spec = cls(
            name=name,
            excitation_nm=excitation_nm,
            power_w=power_w,
            photons=photons,
            filter_=filter_,
        )

        return channel_spec
