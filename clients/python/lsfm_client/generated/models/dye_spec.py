from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.spectrum_source_type_1 import SpectrumSourceType1


T = TypeVar("T", bound="DyeSpec")


@_attrs_define
class DyeSpec:
    """A custom dye defined in the job.

    Attributes:
        name (str):
        extinction_coefficient (float): ε at the excitation peak, M⁻¹ cm⁻¹.
        quantum_yield (float):
        excitation (list[list[float]] | SpectrumSourceType1): Spectrum points inline, or a two-column CSV file
            (`wavelength_nm,value`).
        emission (list[list[float]] | SpectrumSourceType1): Spectrum points inline, or a two-column CSV file
            (`wavelength_nm,value`).
    """

    name: str
    extinction_coefficient: float
    quantum_yield: float
    excitation: list[list[float]] | SpectrumSourceType1
    emission: list[list[float]] | SpectrumSourceType1

    def to_dict(self) -> dict[str, Any]:
        name = self.name

        extinction_coefficient = self.extinction_coefficient

        quantum_yield = self.quantum_yield

        excitation: dict[str, Any] | list[list[float]]
        if isinstance(self.excitation, list):
            excitation = []
            for componentsschemas_spectrum_source_type_0_item_data in self.excitation:
                componentsschemas_spectrum_source_type_0_item = []
                for (
                    componentsschemas_spectrum_source_type_0_item_item_data
                ) in componentsschemas_spectrum_source_type_0_item_data:
                    componentsschemas_spectrum_source_type_0_item_item: float
                    componentsschemas_spectrum_source_type_0_item_item = (
                        componentsschemas_spectrum_source_type_0_item_item_data
                    )
                    componentsschemas_spectrum_source_type_0_item.append(
                        componentsschemas_spectrum_source_type_0_item_item
                    )

                excitation.append(componentsschemas_spectrum_source_type_0_item)

        else:
            excitation = self.excitation.to_dict()

        emission: dict[str, Any] | list[list[float]]
        if isinstance(self.emission, list):
            emission = []
            for componentsschemas_spectrum_source_type_0_item_data in self.emission:
                componentsschemas_spectrum_source_type_0_item = []
                for (
                    componentsschemas_spectrum_source_type_0_item_item_data
                ) in componentsschemas_spectrum_source_type_0_item_data:
                    componentsschemas_spectrum_source_type_0_item_item: float
                    componentsschemas_spectrum_source_type_0_item_item = (
                        componentsschemas_spectrum_source_type_0_item_item_data
                    )
                    componentsschemas_spectrum_source_type_0_item.append(
                        componentsschemas_spectrum_source_type_0_item_item
                    )

                emission.append(componentsschemas_spectrum_source_type_0_item)

        else:
            emission = self.emission.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "name": name,
                "extinction_coefficient": extinction_coefficient,
                "quantum_yield": quantum_yield,
                "excitation": excitation,
                "emission": emission,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.spectrum_source_type_1 import SpectrumSourceType1

        d = dict(src_dict)
        name = d.pop("name")

        extinction_coefficient = d.pop("extinction_coefficient")

        quantum_yield = d.pop("quantum_yield")

        def _parse_excitation(data: object) -> list[list[float]] | SpectrumSourceType1:
            try:
                if not isinstance(data, list):
                    raise TypeError()
                componentsschemas_spectrum_source_type_0 = []
                _componentsschemas_spectrum_source_type_0 = data
                for (
                    componentsschemas_spectrum_source_type_0_item_data
                ) in _componentsschemas_spectrum_source_type_0:
                    componentsschemas_spectrum_source_type_0_item = []
                    _componentsschemas_spectrum_source_type_0_item = (
                        componentsschemas_spectrum_source_type_0_item_data
                    )
                    for (
                        componentsschemas_spectrum_source_type_0_item_item_data
                    ) in _componentsschemas_spectrum_source_type_0_item:

                        def _parse_componentsschemas_spectrum_source_type_0_item_item(
                            data: object,
                        ) -> float:
                            return cast(float, data)

                        componentsschemas_spectrum_source_type_0_item_item = (
                            _parse_componentsschemas_spectrum_source_type_0_item_item(
                                componentsschemas_spectrum_source_type_0_item_item_data
                            )
                        )

                        componentsschemas_spectrum_source_type_0_item.append(
                            componentsschemas_spectrum_source_type_0_item_item
                        )

                    componentsschemas_spectrum_source_type_0.append(
                        componentsschemas_spectrum_source_type_0_item
                    )

                return componentsschemas_spectrum_source_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            if not isinstance(data, dict):
                raise TypeError()
            componentsschemas_spectrum_source_type_1 = SpectrumSourceType1.from_dict(
                data
            )

            return componentsschemas_spectrum_source_type_1

        excitation = _parse_excitation(d.pop("excitation"))

        def _parse_emission(data: object) -> list[list[float]] | SpectrumSourceType1:
            try:
                if not isinstance(data, list):
                    raise TypeError()
                componentsschemas_spectrum_source_type_0 = []
                _componentsschemas_spectrum_source_type_0 = data
                for (
                    componentsschemas_spectrum_source_type_0_item_data
                ) in _componentsschemas_spectrum_source_type_0:
                    componentsschemas_spectrum_source_type_0_item = []
                    _componentsschemas_spectrum_source_type_0_item = (
                        componentsschemas_spectrum_source_type_0_item_data
                    )
                    for (
                        componentsschemas_spectrum_source_type_0_item_item_data
                    ) in _componentsschemas_spectrum_source_type_0_item:

                        def _parse_componentsschemas_spectrum_source_type_0_item_item(
                            data: object,
                        ) -> float:
                            return cast(float, data)

                        componentsschemas_spectrum_source_type_0_item_item = (
                            _parse_componentsschemas_spectrum_source_type_0_item_item(
                                componentsschemas_spectrum_source_type_0_item_item_data
                            )
                        )

                        componentsschemas_spectrum_source_type_0_item.append(
                            componentsschemas_spectrum_source_type_0_item_item
                        )

                    componentsschemas_spectrum_source_type_0.append(
                        componentsschemas_spectrum_source_type_0_item
                    )

                return componentsschemas_spectrum_source_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            if not isinstance(data, dict):
                raise TypeError()
            componentsschemas_spectrum_source_type_1 = SpectrumSourceType1.from_dict(
                data
            )

            return componentsschemas_spectrum_source_type_1

        emission = _parse_emission(d.pop("emission"))

        dye_spec = cls(
            name=name,
            extinction_coefficient=extinction_coefficient,
            quantum_yield=quantum_yield,
            excitation=excitation,
            emission=emission,
        )

        return dye_spec
