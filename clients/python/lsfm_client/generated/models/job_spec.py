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
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.job_spec_acquisition import JobSpecAcquisition
    from ..models.job_spec_camera import JobSpecCamera
    from ..models.job_spec_channels_item import JobSpecChannelsItem
    from ..models.job_spec_dyes_item import JobSpecDyesItem
    from ..models.job_spec_objective import JobSpecObjective
    from ..models.job_spec_outputs import JobSpecOutputs
    from ..models.job_spec_sampling import JobSpecSampling
    from ..models.job_spec_sheet import JobSpecSheet
    from ..models.job_spec_specimen import JobSpecSpecimen
    from ..models.job_spec_stack import JobSpecStack


T = TypeVar("T", bound="JobSpec")


@_attrs_define
class JobSpec:
    """The job spec, version 1 (docs/jobspec.md has every field, default and range). Unknown fields are refused.

    Attributes:
        version (Literal[1]):
        specimen (JobSpecSpecimen):
        sheet (JobSpecSheet):
        objective (JobSpecObjective):
        channels (list[JobSpecChannelsItem]):
        stack (JobSpecStack):
        sampling (JobSpecSampling):
        name (str | Unset):  Default: 'job'.
        seed (int | Unset):  Default: 0.
        dyes (list[JobSpecDyesItem] | Unset):
        camera (JobSpecCamera | Unset):
        exposure_s (float | Unset):
        acquisition (JobSpecAcquisition | Unset): Ground-state saturation and photobleaching (docs/jobspec.md §12.1).
        outputs (JobSpecOutputs | Unset):
    """

    version: Literal[1]
    specimen: JobSpecSpecimen
    sheet: JobSpecSheet
    objective: JobSpecObjective
    channels: list[JobSpecChannelsItem]
    stack: JobSpecStack
    sampling: JobSpecSampling
    name: str | Unset = "job"
    seed: int | Unset = 0
    dyes: list[JobSpecDyesItem] | Unset = UNSET
    camera: JobSpecCamera | Unset = UNSET
    exposure_s: float | Unset = UNSET
    acquisition: JobSpecAcquisition | Unset = UNSET
    outputs: JobSpecOutputs | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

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

        exposure_s = self.exposure_s

        acquisition: dict[str, Any] | Unset = UNSET
        if not isinstance(self.acquisition, Unset):
            acquisition = self.acquisition.to_dict()

        outputs: dict[str, Any] | Unset = UNSET
        if not isinstance(self.outputs, Unset):
            outputs = self.outputs.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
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
        from ..models.job_spec_acquisition import JobSpecAcquisition
        from ..models.job_spec_camera import JobSpecCamera
        from ..models.job_spec_channels_item import JobSpecChannelsItem
        from ..models.job_spec_dyes_item import JobSpecDyesItem
        from ..models.job_spec_objective import JobSpecObjective
        from ..models.job_spec_outputs import JobSpecOutputs
        from ..models.job_spec_sampling import JobSpecSampling
        from ..models.job_spec_sheet import JobSpecSheet
        from ..models.job_spec_specimen import JobSpecSpecimen
        from ..models.job_spec_stack import JobSpecStack

        d = dict(src_dict)
        version = cast(Literal[1], d.pop("version"))
        if version != 1:
            raise ValueError(f"version must match const 1, got '{version}'")

        specimen = JobSpecSpecimen.from_dict(d.pop("specimen"))

        sheet = JobSpecSheet.from_dict(d.pop("sheet"))

        objective = JobSpecObjective.from_dict(d.pop("objective"))

        channels = []
        _channels = d.pop("channels")
        for channels_item_data in _channels:
            channels_item = JobSpecChannelsItem.from_dict(channels_item_data)

            channels.append(channels_item)

        stack = JobSpecStack.from_dict(d.pop("stack"))

        sampling = JobSpecSampling.from_dict(d.pop("sampling"))

        name = d.pop("name", UNSET)

        seed = d.pop("seed", UNSET)

        _dyes = d.pop("dyes", UNSET)
        dyes: list[JobSpecDyesItem] | Unset = UNSET
        if _dyes is not UNSET:
            dyes = []
            for dyes_item_data in _dyes:
                dyes_item = JobSpecDyesItem.from_dict(dyes_item_data)

                dyes.append(dyes_item)

        _camera = d.pop("camera", UNSET)
        camera: JobSpecCamera | Unset
        if isinstance(_camera, Unset):
            camera = UNSET
        else:
            camera = JobSpecCamera.from_dict(_camera)

        exposure_s = d.pop("exposure_s", UNSET)

        _acquisition = d.pop("acquisition", UNSET)
        acquisition: JobSpecAcquisition | Unset
        if isinstance(_acquisition, Unset):
            acquisition = UNSET
        else:
            acquisition = JobSpecAcquisition.from_dict(_acquisition)

        _outputs = d.pop("outputs", UNSET)
        outputs: JobSpecOutputs | Unset
        if isinstance(_outputs, Unset):
            outputs = UNSET
        else:
            outputs = JobSpecOutputs.from_dict(_outputs)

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

        job_spec.additional_properties = d
        return job_spec

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
