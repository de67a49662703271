from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.reduced_scattering import ReducedScattering


T = TypeVar("T", bound="MediumSpec")


@_attrs_define
class MediumSpec:
    """The background medium (docs/physics.md §4, docs/jobspec.md §5).

    Attributes:
        refractive_index (float | Unset):  Default: 1.33.
        absorption_per_um (float | list[list[float]] | Unset): The schema of `absorption_per_um`: a [`SpectralValue`]
            without the power law, which is for scattering only.
        scattering_per_um (float | list[list[float]] | ReducedScattering | Unset): A constant or a tabulated function of
            wavelength; for `scattering_per_um` also the tissue power law of the reduced scattering coefficient.
        anisotropy (float | Unset): Henyey–Greenstein g of the scattering, within (−1, 1). Default: 0.9.
        multiple_scattering (bool | Unset): Whether scattered light goes on (multiple scattering of the sheet and of the
            fluorescence, docs/physics.md §19; default true) or is only removed from the ballistic paths (Beer–Lambert, the
            model of Abdellah et al. 2015). Default: True.
    """

    refractive_index: float | Unset = 1.33
    absorption_per_um: float | list[list[float]] | Unset = UNSET
    scattering_per_um: float | list[list[float]] | ReducedScattering | Unset = UNSET
    anisotropy: float | Unset = 0.9
    multiple_scattering: bool | Unset = True

    def to_dict(self) -> dict[str, Any]:
        from ..models.reduced_scattering import ReducedScattering

        refractive_index = self.refractive_index

        absorption_per_um: float | list[list[float]] | Unset
        if isinstance(self.absorption_per_um, Unset):
            absorption_per_um = UNSET
        elif isinstance(self.absorption_per_um, list):
            absorption_per_um = []
            for (
                componentsschemas_absorption_value_type_1_item_data
            ) in self.absorption_per_um:
                componentsschemas_absorption_value_type_1_item = []
                for (
                    componentsschemas_absorption_value_type_1_item_item_data
                ) in componentsschemas_absorption_value_type_1_item_data:
                    componentsschemas_absorption_value_type_1_item_item: float
                    componentsschemas_absorption_value_type_1_item_item = (
                        componentsschemas_absorption_value_type_1_item_item_data
                    )
                    componentsschemas_absorption_value_type_1_item.append(
                        componentsschemas_absorption_value_type_1_item_item
                    )

                absorption_per_um.append(componentsschemas_absorption_value_type_1_item)

        else:
            absorption_per_um = self.absorption_per_um

        scattering_per_um: dict[str, Any] | float | list[list[float]] | Unset
        if isinstance(self.scattering_per_um, Unset):
            scattering_per_um = UNSET
        elif isinstance(self.scattering_per_um, list):
            scattering_per_um = []
            for (
                componentsschemas_spectral_value_type_1_item_data
            ) in self.scattering_per_um:
                componentsschemas_spectral_value_type_1_item = []
                for (
                    componentsschemas_spectral_value_type_1_item_item_data
                ) in componentsschemas_spectral_value_type_1_item_data:
                    componentsschemas_spectral_value_type_1_item_item: float
                    componentsschemas_spectral_value_type_1_item_item = (
                        componentsschemas_spectral_value_type_1_item_item_data
                    )
                    componentsschemas_spectral_value_type_1_item.append(
                        componentsschemas_spectral_value_type_1_item_item
                    )

                scattering_per_um.append(componentsschemas_spectral_value_type_1_item)

        elif isinstance(self.scattering_per_um, ReducedScattering):
            scattering_per_um = self.scattering_per_um.to_dict()
        else:
            scattering_per_um = self.scattering_per_um

        anisotropy = self.anisotropy

        multiple_scattering = self.multiple_scattering

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if refractive_index is not UNSET:
            field_dict["refractive_index"] = refractive_index
        if absorption_per_um is not UNSET:
            field_dict["absorption_per_um"] = absorption_per_um
        if scattering_per_um is not UNSET:
            field_dict["scattering_per_um"] = scattering_per_um
        if anisotropy is not UNSET:
            field_dict["anisotropy"] = anisotropy
        if multiple_scattering is not UNSET:
            field_dict["multiple_scattering"] = multiple_scattering

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.reduced_scattering import ReducedScattering

        d = dict(src_dict)
        refractive_index = d.pop("refractive_index", UNSET)

        def _parse_absorption_per_um(data: object) -> float | list[list[float]] | Unset:
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                componentsschemas_absorption_value_type_1 = []
                _componentsschemas_absorption_value_type_1 = data
                for (
                    componentsschemas_absorption_value_type_1_item_data
                ) in _componentsschemas_absorption_value_type_1:
                    componentsschemas_absorption_value_type_1_item = []
                    _componentsschemas_absorption_value_type_1_item = (
                        componentsschemas_absorption_value_type_1_item_data
                    )
                    for (
                        componentsschemas_absorption_value_type_1_item_item_data
                    ) in _componentsschemas_absorption_value_type_1_item:

                        def _parse_componentsschemas_absorption_value_type_1_item_item(
                            data: object,
                        ) -> float:
                            return cast(float, data)

                        componentsschemas_absorption_value_type_1_item_item = (
                            _parse_componentsschemas_absorption_value_type_1_item_item(
                                componentsschemas_absorption_value_type_1_item_item_data
                            )
                        )

                        componentsschemas_absorption_value_type_1_item.append(
                            componentsschemas_absorption_value_type_1_item_item
                        )

                    componentsschemas_absorption_value_type_1.append(
                        componentsschemas_absorption_value_type_1_item
                    )

                return componentsschemas_absorption_value_type_1
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(float | list[list[float]] | Unset, data)

        absorption_per_um = _parse_absorption_per_um(d.pop("absorption_per_um", UNSET))

        def _parse_scattering_per_um(
            data: object,
        ) -> float | list[list[float]] | ReducedScattering | Unset:
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                componentsschemas_spectral_value_type_1 = []
                _componentsschemas_spectral_value_type_1 = data
                for (
                    componentsschemas_spectral_value_type_1_item_data
                ) in _componentsschemas_spectral_value_type_1:
                    componentsschemas_spectral_value_type_1_item = []
                    _componentsschemas_spectral_value_type_1_item = (
                        componentsschemas_spectral_value_type_1_item_data
                    )
                    for (
                        componentsschemas_spectral_value_type_1_item_item_data
                    ) in _componentsschemas_spectral_value_type_1_item:

                        def _parse_componentsschemas_spectral_value_type_1_item_item(
                            data: object,
                        ) -> float:
                            return cast(float, data)

                        componentsschemas_spectral_value_type_1_item_item = (
                            _parse_componentsschemas_spectral_value_type_1_item_item(
                                componentsschemas_spectral_value_type_1_item_item_data
                            )
                        )

                        componentsschemas_spectral_value_type_1_item.append(
                            componentsschemas_spectral_value_type_1_item_item
                        )

                    componentsschemas_spectral_value_type_1.append(
                        componentsschemas_spectral_value_type_1_item
                    )

                return componentsschemas_spectral_value_type_1
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                componentsschemas_spectral_value_type_2 = ReducedScattering.from_dict(
                    data
                )

                return componentsschemas_spectral_value_type_2
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(float | list[list[float]] | ReducedScattering | Unset, data)

        scattering_per_um = _parse_scattering_per_um(d.pop("scattering_per_um", UNSET))

        anisotropy = d.pop("anisotropy", UNSET)

        multiple_scattering = d.pop("multiple_scattering", UNSET)

        medium_spec = cls(
            refractive_index=refractive_index,
            absorption_per_um=absorption_per_um,
            scattering_per_um=scattering_per_um,
            anisotropy=anisotropy,
            multiple_scattering=multiple_scattering,
        )

        return medium_spec
