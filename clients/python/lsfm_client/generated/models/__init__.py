"""Contains all the data models used in inputs/outputs"""

from .acquisition_spec import AcquisitionSpec
from .acquisition_spec_dyes import AcquisitionSpecDyes
from .camera_spec import CameraSpec
from .channel_spec import ChannelSpec
from .compartment_type_0 import CompartmentType0
from .coverslip_spec import CoverslipSpec
from .curve_spec_type_0 import CurveSpecType0
from .curve_spec_type_1 import CurveSpecType1
from .curve_spec_type_2 import CurveSpecType2
from .deleted import Deleted
from .design_spec import DesignSpec
from .dye_photophysics_spec import DyePhotophysicsSpec
from .dye_spec import DyeSpec
from .error import Error
from .filter_spec_type_0 import FilterSpecType0
from .filter_spec_type_1 import FilterSpecType1
from .filter_spec_type_2 import FilterSpecType2
from .filter_spec_type_3 import FilterSpecType3
from .filter_spec_type_4 import FilterSpecType4
from .filter_spec_type_5 import FilterSpecType5
from .get_events_response_200 import GetEventsResponse200
from .get_events_response_200_event import GetEventsResponse200Event
from .get_section_format import GetSectionFormat
from .get_spectra_response_200 import GetSpectraResponse200
from .get_zarr_key_response_200 import GetZarrKeyResponse200
from .healthz_response_200 import HealthzResponse200
from .issue import Issue
from .job import Job
from .job_accepted import JobAccepted
from .job_failure_type_0 import JobFailureType0
from .job_failure_type_0_kind import JobFailureType0Kind
from .job_links import JobLinks
from .job_outputs import JobOutputs
from .job_progress import JobProgress
from .job_spec import JobSpec
from .job_status import JobStatus
from .job_timings import JobTimings
from .list_dyes_response_200 import ListDyesResponse200
from .list_dyes_response_200_dyes_item import ListDyesResponse200DyesItem
from .list_jobs_response_200 import ListJobsResponse200
from .medium_spec import MediumSpec
from .negative_radii import NegativeRadii
from .noise_spec import NoiseSpec
from .object_medium_spec import ObjectMediumSpec
from .object_spec_type_0 import ObjectSpecType0
from .object_spec_type_1 import ObjectSpecType1
from .object_spec_type_2 import ObjectSpecType2
from .object_spec_type_3 import ObjectSpecType3
from .object_spec_type_4 import ObjectSpecType4
from .object_spec_type_5 import ObjectSpecType5
from .object_spec_type_6 import ObjectSpecType6
from .object_spec_type_7 import ObjectSpecType7
from .object_spec_type_8 import ObjectSpecType8
from .objective_side import ObjectiveSide
from .objective_spec import ObjectiveSpec
from .orientation import Orientation
from .outputs_spec import OutputsSpec
from .pixel_maps_spec import PixelMapsSpec
from .psf_spec import PsfSpec
from .reduced_scattering import ReducedScattering
from .sampler_spec import SamplerSpec
from .sampling_spec import SamplingSpec
from .sheet_from_type_0 import SheetFromType0
from .sheet_profile_spec_type_0 import SheetProfileSpecType0
from .sheet_spec import SheetSpec
from .specimen_spec import SpecimenSpec
from .spectrum_source_type_1 import SpectrumSourceType1
from .stack_order_name import StackOrderName
from .stack_spec import StackSpec
from .zero_radii import ZeroRadii

__all__ = (
    "AcquisitionSpec",
    "AcquisitionSpecDyes",
    "CameraSpec",
    "ChannelSpec",
    "CompartmentType0",
    "CoverslipSpec",
    "CurveSpecType0",
    "CurveSpecType1",
    "CurveSpecType2",
    "Deleted",
    "DesignSpec",
    "DyePhotophysicsSpec",
    "DyeSpec",
    "Error",
    "FilterSpecType0",
    "FilterSpecType1",
    "FilterSpecType2",
    "FilterSpecType3",
    "FilterSpecType4",
    "FilterSpecType5",
    "GetEventsResponse200",
    "GetEventsResponse200Event",
    "GetSectionFormat",
    "GetSpectraResponse200",
    "GetZarrKeyResponse200",
    "HealthzResponse200",
    "Issue",
    "Job",
    "JobAccepted",
    "JobFailureType0",
    "JobFailureType0Kind",
    "JobLinks",
    "JobOutputs",
    "JobProgress",
    "JobSpec",
    "JobStatus",
    "JobTimings",
    "ListDyesResponse200",
    "ListDyesResponse200DyesItem",
    "ListJobsResponse200",
    "MediumSpec",
    "NegativeRadii",
    "NoiseSpec",
    "ObjectMediumSpec",
    "ObjectSpecType0",
    "ObjectSpecType1",
    "ObjectSpecType2",
    "ObjectSpecType3",
    "ObjectSpecType4",
    "ObjectSpecType5",
    "ObjectSpecType6",
    "ObjectSpecType7",
    "ObjectSpecType8",
    "ObjectiveSide",
    "ObjectiveSpec",
    "Orientation",
    "OutputsSpec",
    "PixelMapsSpec",
    "PsfSpec",
    "ReducedScattering",
    "SamplerSpec",
    "SamplingSpec",
    "SheetFromType0",
    "SheetProfileSpecType0",
    "SheetSpec",
    "SpecimenSpec",
    "SpectrumSourceType1",
    "StackOrderName",
    "StackSpec",
    "ZeroRadii",
)
