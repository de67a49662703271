from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.sampler_spec import SamplerSpec
from ..types import UNSET, Unset

T = TypeVar("T", bound="SamplingSpec")


@_attrs_define
class SamplingSpec:
    """
    Attributes:
        samples_per_pixel (int): The most samples a pixel takes (all of them without a target noise).
        sampler (SamplerSpec | Unset): The camera samples' random numbers: `"independent"` (a hash per dimension, the
            output of jobs before samplers existed) or `"sobol"` (Owen-scrambled Sobol points per dimension group,
            docs/physics.md §10.1).
        target_relative_noise (float | None | Unset): Adaptive sampling: each tile stops once its estimated relative
            noise is at most this (0 < x < 1), within `samples_per_pixel`.
        scattering_photons (int | Unset): Sheet photons traced per exposure, channel and side for the multiple-
            scattering pass (docs/physics.md §19), where the medium scatters. Default: 200000.
    """

    samples_per_pixel: int
    sampler: SamplerSpec | Unset = UNSET
    target_relative_noise: float | None | Unset = UNSET
    scattering_photons: int | Unset = 200000

    def to_dict(self) -> dict[str, Any]:
        samples_per_pixel = self.samples_per_pixel

        sampler: str | Unset = UNSET
        if not isinstance(self.sampler, Unset):
            sampler = self.sampler.value

        target_relative_noise: float | None | Unset
        if isinstance(self.target_relative_noise, Unset):
            target_relative_noise = UNSET
        else:
            target_relative_noise = self.target_relative_noise

        scattering_photons = self.scattering_photons

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "samples_per_pixel": samples_per_pixel,
            }
        )
        if sampler is not UNSET:
            field_dict["sampler"] = sampler
        if target_relative_noise is not UNSET:
            field_dict["target_relative_noise"] = target_relative_noise
        if scattering_photons is not UNSET:
            field_dict["scattering_photons"] = scattering_photons

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        samples_per_pixel = d.pop("samples_per_pixel")

        _sampler = d.pop("sampler", UNSET)
        sampler: SamplerSpec | Unset
        if isinstance(_sampler, Unset):
            sampler = UNSET
        else:
            sampler = SamplerSpec(_sampler)

        def _parse_target_relative_noise(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        target_relative_noise = _parse_target_relative_noise(
            d.pop("target_relative_noise", UNSET)
        )

        scattering_photons = d.pop("scattering_photons", UNSET)

        sampling_spec = cls(
            samples_per_pixel=samples_per_pixel,
            sampler=sampler,
            target_relative_noise=target_relative_noise,
            scattering_photons=scattering_photons,
        )

        return sampling_spec
