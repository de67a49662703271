from enum import StrEnum


class SamplerSpec(StrEnum):
    INDEPENDENT = "independent"
    SOBOL = "sobol"

    def __str__(self) -> str:
        return str(self.value)
