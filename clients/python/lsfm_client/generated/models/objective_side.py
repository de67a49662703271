from enum import StrEnum


class ObjectiveSide(StrEnum):
    VALUE_0 = "+z"
    VALUE_1 = "-z"

    def __str__(self) -> str:
        return str(self.value)
