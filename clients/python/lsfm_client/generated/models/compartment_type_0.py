from enum import StrEnum


class CompartmentType0(StrEnum):
    APICAL = "apical"
    AXON = "axon"
    BASAL = "basal"
    SOMA = "soma"

    def __str__(self) -> str:
        return str(self.value)
