from enum import StrEnum


class GetSectionFormat(StrEnum):
    EXR = "exr"
    PNG = "png"

    def __str__(self) -> str:
        return str(self.value)
