from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.reduced_scattering import ReducedScattering


T = TypeVar("T", bound="ObjectMediumSpec")


@_attrs_define
class ObjectMediumSpec:
    """An object's own medium (docs/physics.md §23): the fields given replace the background's (`specimen.medium`) in the
    voxels the object takes; those left out are the background's (`JobSpec::fill_defaults` writes them in).

        Attributes:
            absorption_per_um (float | list[list[float]] | None | Unset): μ_a, µm⁻¹: a number, or `[[nm, value], ...]`
                linearly interpolated.
            scattering_per_um (float | list[list[float]] | None | ReducedScattering | Unset): μ_s, µm⁻¹: a number, a table
                or the power law, as the background's.
            anisotropy (float | None | Unset): Henyey–Greenstein g, within (−1, 1).
            refractive_index (float | None | Unset): Within [1, 3]. Where it differs from
                `specimen.medium.refractive_index`, light refracts at the object's voxel faces (docs/physics.md §24); refused
                then with a diffraction PSF, a pivot, a Bessel sheet, or an object reaching a `"fresnel"` face.
    """

    absorption_per_um: float | list[list[float]] | None | Unset = UNSET
    scattering_per_um: float | list[list[float]] | None | ReducedScattering | Unset = (
        UNSET
    )
    anisotropy: float | None | Unset = UNSET
    refractive_index: float | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.reduced_scattering import ReducedScattering

        absorption_per_um: float | list[list[float]] | None | Unset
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

        scattering_per_um: dict[str, Any] | float | list[list[float]] | None | Unset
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

        anisotropy: float | None | Unset
        if isinstance(self.anisotropy, Unset):
            anisotropy = UNSET
        else:
            anisotropy = self.anisotropy

        refractive_index: float | None | Unset
        if isinstance(self.refractive_index, Unset):
            refractive_index = UNSET
        else:
            refractive_index = self.refractive_index

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if absorption_per_um is not UNSET:
            field_dict["absorption_per_um"] = absorption_per_um
        if scattering_per_um is not UNSET:
            field_dict["scattering_per_um"] = scattering_per_um
        if anisotropy is not UNSET:
            field_dict["anisotropy"] = anisotropy
        if refractive_index is not UNSET:
            field_dict["refractive_index"] = refractive_index

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.reduced_scattering import ReducedScattering

        d = dict(src_dict)

        def _parse_absorption_per_um(
            data: object,
        ) -> float | list[list[float]] | None | Unset:
            if data is None:
                return data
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
            return cast(float | list[list[float]] | None | Unset, data)

        absorption_per_um = _parse_absorption_per_um(d.pop("absorption_per_um", UNSET))

        def _parse_scattering_per_um(
            data: object,
        ) -> float | list[list[float]] | None | ReducedScattering | Unset:
            if data is None:
                return data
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
            return cast(
                float | list[list[float]] | None | ReducedScattering | Unset, data
            )

        scattering_per_um = _parse_scattering_per_um(d.pop("scattering_per_um", UNSET))

        def _parse_anisotropy(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        anisotropy = _parse_anisotropy(d.pop("anisotropy", UNSET))

        def _parse_refractive_index(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        refractive_index = _parse_refractive_index(d.pop("refractive_index", UNSET))

        object_medium_spec = cls(
            absorption_per_um=absorption_per_um,
            scattering_per_um=scattering_per_um,
            anisotropy=anisotropy,
            refractive_index=refractive_index,
        )

        return object_medium_spec
