from enum import StrEnum


class NegativeRadii(StrEnum):
    ABSOLUTE = "absolute"
    ERROR = "error"

    def __str__(self) -> str:
        return str(self.value)
