from enum import StrEnum


class SheetFromType0(StrEnum):
    VALUE_0 = "-x"
    VALUE_1 = "+x"

    def __str__(self) -> str:
        return str(self.value)
