from enum import StrEnum


class CurveSpecType0(StrEnum):
    IDEAL = "ideal"

    def __str__(self) -> str:
        return str(self.value)
