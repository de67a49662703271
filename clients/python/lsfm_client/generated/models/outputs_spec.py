from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="OutputsSpec")


@_attrs_define
class OutputsSpec:
    """
    Attributes:
        exr (bool | Unset):  Default: True.
        png (bool | Unset):  Default: True.
        spectra (bool | Unset):  Default: True.
        ome_tiff (bool | Unset): The whole z-stack as one `stack.ome.tif` (channels × z, float32). Default: True.
        ome_zarr (bool | Unset): The z-stack as OME-Zarr 0.5, `stack.ome.zarr`, written as sections finish (with a
            pyramid and the label image; docs/formats.md §4.2). Default: True.
    """

    exr: bool | Unset = True
    png: bool | Unset = True
    spectra: bool | Unset = True
    ome_tiff: bool | Unset = True
    ome_zarr: bool | Unset = True

    def to_dict(self) -> dict[str, Any]:
        exr = self.exr

        png = self.png

        spectra = self.spectra

        ome_tiff = self.ome_tiff

        ome_zarr = self.ome_zarr

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if exr is not UNSET:
            field_dict["exr"] = exr
        if png is not UNSET:
            field_dict["png"] = png
        if spectra is not UNSET:
            field_dict["spectra"] = spectra
        if ome_tiff is not UNSET:
            field_dict["ome_tiff"] = ome_tiff
        if ome_zarr is not UNSET:
            field_dict["ome_zarr"] = ome_zarr

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        exr = d.pop("exr", UNSET)

        png = d.pop("png", UNSET)

        spectra = d.pop("spectra", UNSET)

        ome_tiff = d.pop("ome_tiff", UNSET)

        ome_zarr = d.pop("ome_zarr", UNSET)

        outputs_spec = cls(
            exr=exr,
            png=png,
            spectra=spectra,
            ome_tiff=ome_tiff,
            ome_zarr=ome_zarr,
        )

        return outputs_spec
