from enum import StrEnum


class JobFailureType0Kind(StrEnum):
    DISK_FULL = "disk_full"
    INPUT = "input"
    INTERNAL = "internal"
    IO = "io"
    RENDER = "render"

    def __str__(self) -> str:
        return str(self.value)
