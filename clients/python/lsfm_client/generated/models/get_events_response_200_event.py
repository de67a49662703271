from enum import StrEnum


class GetEventsResponse200Event(StrEnum):
    CANCELLED = "cancelled"
    DONE = "done"
    FAILED = "failed"
    PROGRESS = "progress"
    SECTION = "section"

    def __str__(self) -> str:
        return str(self.value)
