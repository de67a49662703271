from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.get_events_response_200_event import GetEventsResponse200Event

T = TypeVar("T", bound="GetEventsResponse200")


@_attrs_define
class GetEventsResponse200:
    """One event (OpenAPI 3.1 describes an event stream by its events); `data` is the event's JSON object.

    Attributes:
        event (GetEventsResponse200Event):
        data (str):
    """

    event: GetEventsResponse200Event
    data: str
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        event = self.event.value

        data = self.data

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "event": event,
                "data": data,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        event = GetEventsResponse200Event(d.pop("event"))

        data = d.pop("data")

        get_events_response_200 = cls(
            event=event,
            data=data,
        )

        get_events_response_200.additional_properties = d
        return get_events_response_200

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
