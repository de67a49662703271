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
    from ..models.acquisition_spec import AcquisitionSpec
    from ..models.camera_spec import CameraSpec
    from ..models.channel_spec import ChannelSpec
    from ..models.dye_spec import DyeSpec
    from ..models.objective_spec import ObjectiveSpec
    from ..models.outputs_spec import OutputsSpec
    from ..models.sampling_spec import SamplingSpec
    from ..models.sheet_spec import SheetSpec
    from ..models.specimen_spec import SpecimenSpec
    from ..models.stack_spec import StackSpec


T = TypeVar("T", bound="JobSpec")


@_attrs_define
class JobSpec:
    """The whole acquisition (docs/jobspec.md). Beyond what this schema states, a job is refused (422, naming the field)
    when it breaks a rule between fields, given with each field here, or is over the server's limits: the specimen's
    voxels, pixels × samples per pixel × sections × channels, and the memory its build and render would take.

        Attributes:
            version (Literal[1]):
            specimen (SpecimenSpec): The annotated fluorescent volume and what fills it.
            sheet (SheetSpec): The light sheet (docs/physics.md §5, docs/jobspec.md §8).
            objective (ObjectiveSpec): The detection objective and camera geometry (docs/physics.md §7, docs/jobspec.md §9).
            channels (list[ChannelSpec]):
            stack (StackSpec): The z of the sheet (and focal plane) of each section: either `z_um`, or `start_um` and
                `count` (with `step_um` when `count` > 1).
            sampling (SamplingSpec):
            name (str | Unset):  Default: 'job'.
            seed (int | Unset):  Default: 0.
            dyes (list[DyeSpec] | Unset):
            camera (CameraSpec | Unset): Camera properties beyond the geometry: quantum efficiency, the sensor model and its
                noise parameters.
            exposure_s (float | None | Unset): Exposure per section, s: required with a channel's `power_w`, with dark
                current, and with an sCMOS camera's hot pixels or dark-current map.
            acquisition (AcquisitionSpec | Unset): Ground-state saturation and photobleaching, and the per-dye constants
                they need.
            outputs (OutputsSpec | Unset):
    """

    version: Literal[1]
    specimen: SpecimenSpec
    sheet: SheetSpec
    objective: ObjectiveSpec
    channels: list[ChannelSpec]
    stack: StackSpec
    sampling: SamplingSpec
    name: str | Unset = "job"
    seed: int | Unset = 0
    dyes: list[DyeSpec] | Unset = UNSET
    camera: CameraSpec | Unset = UNSET
    exposure_s: float | None | Unset = UNSET
    acquisition: AcquisitionSpec | Unset = UNSET
    outputs: OutputsSpec | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        version = self.version

        specimen = self.specimen.to_dict()

        sheet = self.sheet.to_dict()

        objective = self.objective.to_dict()

        channels = []
        for channels_item_data in self.channels:
            channels_item = channels_item_data.to_dict()
            channels.append(channels_item)

        stack = self.stack.to_dict()

        sampling = self.sampling.to_dict()

        name = self.name

        seed = self.seed

        dyes: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.dyes, Unset):
            dyes = []
            for dyes_item_data in self.dyes:
                dyes_item = dyes_item_data.to_dict()
                dyes.append(dyes_item)

        camera: dict[str, Any] | Unset = UNSET
        if not isinstance(self.camera, Unset):
            camera = self.camera.to_dict()

        exposure_s: float | None | Unset
        if isinstance(self.exposure_s, Unset):
            exposure_s = UNSET
        else:
            exposure_s = self.exposure_s

        acquisition: dict[str, Any] | Unset = UNSET
        if not isinstance(self.acquisition, Unset):
            acquisition = self.acquisition.to_dict()

        outputs: dict[str, Any] | Unset = UNSET
        if not isinstance(self.outputs, Unset):
            outputs = self.outputs.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "version": version,
                "specimen": specimen,
                "sheet": sheet,
                "objective": objective,
                "channels": channels,
                "stack": stack,
                "sampling": sampling,
            }
        )
        if name is not UNSET:
            field_dict["name"] = name
        if seed is not UNSET:
            field_dict["seed"] = seed
        if dyes is not UNSET:
            field_dict["dyes"] = dyes
        if camera is not UNSET:
            field_dict["camera"] = camera
        if exposure_s is not UNSET:
            field_dict["exposure_s"] = exposure_s
        if acquisition is not UNSET:
            field_dict["acquisition"] = acquisition
        if outputs is not UNSET:
            field_dict["outputs"] = outputs

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.acquisition_spec import AcquisitionSpec
        from ..models.camera_spec import CameraSpec
        from ..models.channel_spec import ChannelSpec
        from ..models.dye_spec import DyeSpec
        from ..models.objective_spec import ObjectiveSpec
        from ..models.outputs_spec import OutputsSpec
        from ..models.sampling_spec import SamplingSpec
        from ..models.sheet_spec import SheetSpec
        from ..models.specimen_spec import SpecimenSpec
        from ..models.stack_spec import StackSpec

        d = dict(src_dict)
        version = cast(Literal[1], d.pop("version"))
        if version != 1:
            raise ValueError(f"version must match const 1, got '{version}'")

        specimen = SpecimenSpec.from_dict(d.pop("specimen"))

        sheet = SheetSpec.from_dict(d.pop("sheet"))

        objective = ObjectiveSpec.from_dict(d.pop("objective"))

        channels = []
        _channels = d.pop("channels")
        for channels_item_data in _channels:
            channels_item = ChannelSpec.from_dict(channels_item_data)

            channels.append(channels_item)

        stack = StackSpec.from_dict(d.pop("stack"))

        sampling = SamplingSpec.from_dict(d.pop("sampling"))

        name = d.pop("name", UNSET)

        seed = d.pop("seed", UNSET)

        _dyes = d.pop("dyes", UNSET)
        dyes: list[DyeSpec] | Unset = UNSET
        if _dyes is not UNSET:
            dyes = []
            for dyes_item_data in _dyes:
                dyes_item = DyeSpec.from_dict(dyes_item_data)

                dyes.append(dyes_item)

        _camera = d.pop("camera", UNSET)
        camera: CameraSpec | Unset
        if isinstance(_camera, Unset):
            camera = UNSET
        else:
            camera = CameraSpec.from_dict(_camera)

        def _parse_exposure_s(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        exposure_s = _parse_exposure_s(d.pop("exposure_s", UNSET))

        _acquisition = d.pop("acquisition", UNSET)
        acquisition: AcquisitionSpec | Unset
        if isinstance(_acquisition, Unset):
            acquisition = UNSET
        else:
            acquisition = AcquisitionSpec.from_dict(_acquisition)

        _outputs = d.pop("outputs", UNSET)
        outputs: OutputsSpec | Unset
        if isinstance(_outputs, Unset):
            outputs = UNSET
        else:
            outputs = OutputsSpec.from_dict(_outputs)

        job_spec = cls(
            version=version,
            specimen=specimen,
            sheet=sheet,
            objective=objective,
            channels=channels,
            stack=stack,
            sampling=sampling,
            name=name,
            seed=seed,
            dyes=dyes,
            camera=camera,
            exposure_s=exposure_s,
            acquisition=acquisition,
            outputs=outputs,
        )

        return job_spec
