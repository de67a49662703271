from enum import StrEnum


class PsfSpec(StrEnum):
    GEOMETRIC = "geometric"
    SCALAR = "scalar"
    VECTORIAL = "vectorial"

    def __str__(self) -> str:
        return str(self.value)
