from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="PixelMapsSpec")


@_attrs_define
class PixelMapsSpec:
    """An sCMOS camera's fixed pattern, drawn once per camera from `seed` (not the job's seed: the same camera gives the
    same maps in every job).

        Attributes:
            seed (int | Unset):  Default: 0.
            offset_spread_adu (float | Unset): Standard deviation of the pixels' offsets around `offset_adu`. Default: 1.5.
            gain_spread (float | Unset): Relative standard deviation of the pixels' gains around `gain_adu_per_e`. Default:
                0.015.
            read_noise_spread_e (float | Unset): Standard deviation of the pixels' read noise around `read_noise_e` (log-
                normal). Default: 0.5.
            hot_pixel_fraction (float | Unset): Fraction of hot pixels, and the extra dark current each has. Default: 0.0.
            hot_pixel_dark_e_per_s (float | Unset):  Default: 0.0.
            offset_file (None | str | Unset): A measured camera's maps, each a sensor-sized image (TIFF, or raw with a JSON
                header as for volumes): offsets in ADU, gains in ADU/e⁻, read noise in e⁻ rms, dark current in e⁻/s. A map given
                replaces the drawn one.
            gain_file (None | str | Unset):
            read_noise_file (None | str | Unset):
            dark_current_file (None | str | Unset):
    """

    seed: int | Unset = 0
    offset_spread_adu: float | Unset = 1.5
    gain_spread: float | Unset = 0.015
    read_noise_spread_e: float | Unset = 0.5
    hot_pixel_fraction: float | Unset = 0.0
    hot_pixel_dark_e_per_s: float | Unset = 0.0
    offset_file: None | str | Unset = UNSET
    gain_file: None | str | Unset = UNSET
    read_noise_file: None | str | Unset = UNSET
    dark_current_file: None | str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        seed = self.seed

        offset_spread_adu = self.offset_spread_adu

        gain_spread = self.gain_spread

        read_noise_spread_e = self.read_noise_spread_e

        hot_pixel_fraction = self.hot_pixel_fraction

        hot_pixel_dark_e_per_s = self.hot_pixel_dark_e_per_s

        offset_file: None | str | Unset
        if isinstance(self.offset_file, Unset):
            offset_file = UNSET
        else:
            offset_file = self.offset_file

        gain_file: None | str | Unset
        if isinstance(self.gain_file, Unset):
            gain_file = UNSET
        else:
            gain_file = self.gain_file

        read_noise_file: None | str | Unset
        if isinstance(self.read_noise_file, Unset):
            read_noise_file = UNSET
        else:
            read_noise_file = self.read_noise_file

        dark_current_file: None | str | Unset
        if isinstance(self.dark_current_file, Unset):
            dark_current_file = UNSET
        else:
            dark_current_file = self.dark_current_file

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if seed is not UNSET:
            field_dict["seed"] = seed
        if offset_spread_adu is not UNSET:
            field_dict["offset_spread_adu"] = offset_spread_adu
        if gain_spread is not UNSET:
            field_dict["gain_spread"] = gain_spread
        if read_noise_spread_e is not UNSET:
            field_dict["read_noise_spread_e"] = read_noise_spread_e
        if hot_pixel_fraction is not UNSET:
            field_dict["hot_pixel_fraction"] = hot_pixel_fraction
        if hot_pixel_dark_e_per_s is not UNSET:
            field_dict["hot_pixel_dark_e_per_s"] = hot_pixel_dark_e_per_s
        if offset_file is not UNSET:
            field_dict["offset_file"] = offset_file
        if gain_file is not UNSET:
            field_dict["gain_file"] = gain_file
        if read_noise_file is not UNSET:
            field_dict["read_noise_file"] = read_noise_file
        if dark_current_file is not UNSET:
            field_dict["dark_current_file"] = dark_current_file

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        seed = d.pop("seed", UNSET)

        offset_spread_adu = d.pop("offset_spread_adu", UNSET)

        gain_spread = d.pop("gain_spread", UNSET)

        read_noise_spread_e = d.pop("read_noise_spread_e", UNSET)

        hot_pixel_fraction = d.pop("hot_pixel_fraction", UNSET)

        hot_pixel_dark_e_per_s = d.pop("hot_pixel_dark_e_per_s", UNSET)

        def _parse_offset_file(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        offset_file = _parse_offset_file(d.pop("offset_file", UNSET))

        def _parse_gain_file(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        gain_file = _parse_gain_file(d.pop("gain_file", UNSET))

        def _parse_read_noise_file(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        read_noise_file = _parse_read_noise_file(d.pop("read_noise_file", UNSET))

        def _parse_dark_current_file(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        dark_current_file = _parse_dark_current_file(d.pop("dark_current_file", UNSET))

        pixel_maps_spec = cls(
            seed=seed,
            offset_spread_adu=offset_spread_adu,
            gain_spread=gain_spread,
            read_noise_spread_e=read_noise_spread_e,
            hot_pixel_fraction=hot_pixel_fraction,
            hot_pixel_dark_e_per_s=hot_pixel_dark_e_per_s,
            offset_file=offset_file,
            gain_file=gain_file,
            read_noise_file=read_noise_file,
            dark_current_file=dark_current_file,
        )

        return pixel_maps_spec
