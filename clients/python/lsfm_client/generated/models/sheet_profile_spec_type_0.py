from enum import StrEnum


class SheetProfileSpecType0(StrEnum):
    GAUSSIAN = "gaussian"
    UNIFORM = "uniform"

    def __str__(self) -> str:
        return str(self.value)
