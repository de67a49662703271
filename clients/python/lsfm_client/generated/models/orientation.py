from enum import StrEnum


class Orientation(StrEnum):
    RANDOM = "random"
    UPRIGHT = "upright"

    def __str__(self) -> str:
        return str(self.value)
