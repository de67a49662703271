"""Contains all the data models used in inputs/outputs"""

from .deleted import Deleted
from .error import Error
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
from .job_spec_acquisition import JobSpecAcquisition
from .job_spec_acquisition_dyes import JobSpecAcquisitionDyes
from .job_spec_camera import JobSpecCamera
from .job_spec_channels_item import JobSpecChannelsItem
from .job_spec_dyes_item import JobSpecDyesItem
from .job_spec_objective import JobSpecObjective
from .job_spec_outputs import JobSpecOutputs
from .job_spec_sampling import JobSpecSampling
from .job_spec_sheet import JobSpecSheet
from .job_spec_specimen import JobSpecSpecimen
from .job_spec_stack import JobSpecStack
from .job_status import JobStatus
from .job_timings import JobTimings
from .list_dyes_response_200 import ListDyesResponse200
from .list_dyes_response_200_dyes_item import ListDyesResponse200DyesItem
from .list_jobs_response_200 import ListJobsResponse200

__all__ = (
    "Deleted",
    "Error",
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
    "JobSpecAcquisition",
    "JobSpecAcquisitionDyes",
    "JobSpecCamera",
    "JobSpecChannelsItem",
    "JobSpecDyesItem",
    "JobSpecObjective",
    "JobSpecOutputs",
    "JobSpecSampling",
    "JobSpecSheet",
    "JobSpecSpecimen",
    "JobSpecStack",
    "JobStatus",
    "JobTimings",
    "ListDyesResponse200",
    "ListDyesResponse200DyesItem",
    "ListJobsResponse200",
)
