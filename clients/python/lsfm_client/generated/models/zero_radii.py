from enum import StrEnum


class ZeroRadii(StrEnum):
    ERROR = "error"
    MIN_VOXEL = "min_voxel"

    def __str__(self) -> str:
        return str(self.value)
