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

from ..models.curve_spec_type_0 import CurveSpecType0
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.curve_spec_type_1 import CurveSpecType1
    from ..models.curve_spec_type_2 import CurveSpecType2
    from ..models.noise_spec import NoiseSpec


T = TypeVar("T", bound="CameraSpec")


@_attrs_define
class CameraSpec:
    """Camera properties beyond the geometry: quantum efficiency, the sensor model and its noise parameters.

    Attributes:
        qe (CurveSpecType0 | CurveSpecType1 | CurveSpecType2 | Unset): A curve over wavelength in 0..1: ideal (1
            everywhere), inline points, or a CSV file.
        model (Literal['ccd'] | Literal['emccd'] | Literal['ideal'] | Literal['scmos'] | None | Unset): The sensor
            (docs/jobspec.md §10): `ideal` (expected photoelectrons only), `ccd`, `scmos` or `emccd`. Default: `ccd` when
            `noise` is given, else `ideal`.
        noise (NoiseSpec | None | Unset): The sensor's noise parameters; with any model but `ideal`, sections also get a
            `counts.<channel>` layer of simulated camera counts.
    """

    qe: CurveSpecType0 | CurveSpecType1 | CurveSpecType2 | Unset = UNSET
    model: Literal["ccd", "emccd", "ideal", "scmos"] | None | Unset = UNSET
    noise: NoiseSpec | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.curve_spec_type_1 import CurveSpecType1
        from ..models.noise_spec import NoiseSpec

        qe: dict[str, Any] | str | Unset
        if isinstance(self.qe, Unset):
            qe = UNSET
        elif isinstance(self.qe, CurveSpecType0):
            qe = self.qe.value
        elif isinstance(self.qe, CurveSpecType1):
            qe = self.qe.to_dict()
        else:
            qe = self.qe.to_dict()

        model: Literal["ccd", "emccd", "ideal", "scmos"] | None | Unset
        if isinstance(self.model, Unset):
            model = UNSET
        else:
            model = self.model

        noise: dict[str, Any] | None | Unset
        if isinstance(self.noise, Unset):
            noise = UNSET
        elif isinstance(self.noise, NoiseSpec):
            noise = self.noise.to_dict()
        else:
            noise = self.noise

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if qe is not UNSET:
            field_dict["qe"] = qe
        if model is not UNSET:
            field_dict["model"] = model
        if noise is not UNSET:
            field_dict["noise"] = noise

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.curve_spec_type_1 import CurveSpecType1
        from ..models.curve_spec_type_2 import CurveSpecType2
        from ..models.noise_spec import NoiseSpec

        d = dict(src_dict)

        def _parse_qe(
            data: object,
        ) -> CurveSpecType0 | CurveSpecType1 | CurveSpecType2 | Unset:
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                componentsschemas_curve_spec_type_0 = CurveSpecType0(data)

                return componentsschemas_curve_spec_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                componentsschemas_curve_spec_type_1 = CurveSpecType1.from_dict(data)

                return componentsschemas_curve_spec_type_1
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            if not isinstance(data, dict):
                raise TypeError()
            componentsschemas_curve_spec_type_2 = CurveSpecType2.from_dict(data)

            return componentsschemas_curve_spec_type_2

        qe = _parse_qe(d.pop("qe", UNSET))

        def _parse_model(
            data: object,
        ) -> Literal["ccd", "emccd", "ideal", "scmos"] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            componentsschemas_camera_model_spec_type_0 = cast(Literal["ideal"], data)
            if componentsschemas_camera_model_spec_type_0 != "ideal":
                raise ValueError(
                    f"/components/schemas/CameraModelSpec_type_0 must match const 'ideal', got '{componentsschemas_camera_model_spec_type_0}'"
                )
            return componentsschemas_camera_model_spec_type_0
            componentsschemas_camera_model_spec_type_1 = cast(Literal["ccd"], data)
            if componentsschemas_camera_model_spec_type_1 != "ccd":
                raise ValueError(
                    f"/components/schemas/CameraModelSpec_type_1 must match const 'ccd', got '{componentsschemas_camera_model_spec_type_1}'"
                )
            return componentsschemas_camera_model_spec_type_1
            componentsschemas_camera_model_spec_type_2 = cast(Literal["scmos"], data)
            if componentsschemas_camera_model_spec_type_2 != "scmos":
                raise ValueError(
                    f"/components/schemas/CameraModelSpec_type_2 must match const 'scmos', got '{componentsschemas_camera_model_spec_type_2}'"
                )
            return componentsschemas_camera_model_spec_type_2
            componentsschemas_camera_model_spec_type_3 = cast(Literal["emccd"], data)
            if componentsschemas_camera_model_spec_type_3 != "emccd":
                raise ValueError(
                    f"/components/schemas/CameraModelSpec_type_3 must match const 'emccd', got '{componentsschemas_camera_model_spec_type_3}'"
                )
            return componentsschemas_camera_model_spec_type_3
            return cast(Literal["ccd", "emccd", "ideal", "scmos"] | None | Unset, data)

        model = _parse_model(d.pop("model", UNSET))

        def _parse_noise(data: object) -> NoiseSpec | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                noise_type_0 = NoiseSpec.from_dict(data)

                return noise_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(NoiseSpec | None | Unset, data)

        noise = _parse_noise(d.pop("noise", UNSET))

        camera_spec = cls(
            qe=qe,
            model=model,
            noise=noise,
        )

        return camera_spec
