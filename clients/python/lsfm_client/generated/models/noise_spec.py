from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.pixel_maps_spec import PixelMapsSpec


T = TypeVar("T", bound="NoiseSpec")


@_attrs_define
class NoiseSpec:
    """sCMOS/CCD noise: shot noise always; read, dark, gain, offset and bit depth as given.

    Attributes:
        read_noise_e (float | Unset):  Default: 1.6.
        dark_current_e_per_s (float | Unset):  Default: 0.0.
        gain_adu_per_e (float | Unset):  Default: 1.0.
        offset_adu (float | Unset):  Default: 100.0.
        bit_depth (int | Unset):  Default: 16.
        seed (int | None | Unset): Seed of the noise; default: the job's seed.
        full_well_e (float | None | Unset): Electrons a pixel holds before it saturates; default: no limit.
        em_gain (float | None | Unset): EMCCD only: the mean gain of the electron-multiplying register (default 300).
        clock_induced_charge_e (float | None | Unset): EMCCD only: clock-induced charge, electrons per pixel and frame
            (default 0.005).
        maps (None | PixelMapsSpec | Unset): sCMOS only: the per-pixel maps (default: drawn with the default spreads).
    """

    read_noise_e: float | Unset = 1.6
    dark_current_e_per_s: float | Unset = 0.0
    gain_adu_per_e: float | Unset = 1.0
    offset_adu: float | Unset = 100.0
    bit_depth: int | Unset = 16
    seed: int | None | Unset = UNSET
    full_well_e: float | None | Unset = UNSET
    em_gain: float | None | Unset = UNSET
    clock_induced_charge_e: float | None | Unset = UNSET
    maps: None | PixelMapsSpec | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.pixel_maps_spec import PixelMapsSpec

        read_noise_e = self.read_noise_e

        dark_current_e_per_s = self.dark_current_e_per_s

        gain_adu_per_e = self.gain_adu_per_e

        offset_adu = self.offset_adu

        bit_depth = self.bit_depth

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

        full_well_e: float | None | Unset
        if isinstance(self.full_well_e, Unset):
            full_well_e = UNSET
        else:
            full_well_e = self.full_well_e

        em_gain: float | None | Unset
        if isinstance(self.em_gain, Unset):
            em_gain = UNSET
        else:
            em_gain = self.em_gain

        clock_induced_charge_e: float | None | Unset
        if isinstance(self.clock_induced_charge_e, Unset):
            clock_induced_charge_e = UNSET
        else:
            clock_induced_charge_e = self.clock_induced_charge_e

        maps: dict[str, Any] | None | Unset
        if isinstance(self.maps, Unset):
            maps = UNSET
        elif isinstance(self.maps, PixelMapsSpec):
            maps = self.maps.to_dict()
        else:
            maps = self.maps

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if read_noise_e is not UNSET:
            field_dict["read_noise_e"] = read_noise_e
        if dark_current_e_per_s is not UNSET:
            field_dict["dark_current_e_per_s"] = dark_current_e_per_s
        if gain_adu_per_e is not UNSET:
            field_dict["gain_adu_per_e"] = gain_adu_per_e
        if offset_adu is not UNSET:
            field_dict["offset_adu"] = offset_adu
        if bit_depth is not UNSET:
            field_dict["bit_depth"] = bit_depth
        if seed is not UNSET:
            field_dict["seed"] = seed
        if full_well_e is not UNSET:
            field_dict["full_well_e"] = full_well_e
        if em_gain is not UNSET:
            field_dict["em_gain"] = em_gain
        if clock_induced_charge_e is not UNSET:
            field_dict["clock_induced_charge_e"] = clock_induced_charge_e
        if maps is not UNSET:
            field_dict["maps"] = maps

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.pixel_maps_spec import PixelMapsSpec

        d = dict(src_dict)
        read_noise_e = d.pop("read_noise_e", UNSET)

        dark_current_e_per_s = d.pop("dark_current_e_per_s", UNSET)

        gain_adu_per_e = d.pop("gain_adu_per_e", UNSET)

        offset_adu = d.pop("offset_adu", UNSET)

        bit_depth = d.pop("bit_depth", UNSET)

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))

        def _parse_full_well_e(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        full_well_e = _parse_full_well_e(d.pop("full_well_e", UNSET))

        def _parse_em_gain(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        em_gain = _parse_em_gain(d.pop("em_gain", UNSET))

        def _parse_clock_induced_charge_e(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        clock_induced_charge_e = _parse_clock_induced_charge_e(
            d.pop("clock_induced_charge_e", UNSET)
        )

        def _parse_maps(data: object) -> None | PixelMapsSpec | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                maps_type_0 = PixelMapsSpec.from_dict(data)

                return maps_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | PixelMapsSpec | Unset, data)

        maps = _parse_maps(d.pop("maps", UNSET))

        noise_spec = cls(
            read_noise_e=read_noise_e,
            dark_current_e_per_s=dark_current_e_per_s,
            gain_adu_per_e=gain_adu_per_e,
            offset_adu=offset_adu,
            bit_depth=bit_depth,
            seed=seed,
            full_well_e=full_well_e,
            em_gain=em_gain,
            clock_induced_charge_e=clock_induced_charge_e,
            maps=maps,
        )

        return noise_spec
