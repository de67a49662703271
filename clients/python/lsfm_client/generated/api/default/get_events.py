from http import HTTPStatus
from typing import Any
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error import Error
from ...models.get_events_response_200 import GetEventsResponse200
from ...types import Response


def _get_kwargs(
    id: str,
) -> dict[str, Any]:

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/jobs/{id}/events".format(
            id=quote(str(id), safe=""),
        ),
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Error | GetEventsResponse200 | None:
    if response.status_code == 200:
        response_200 = GetEventsResponse200.from_dict(response.text)

        return response_200

    if response.status_code == 401:
        response_401 = Error.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Error.from_dict(response.json())

        return response_403

    if response.status_code == 404:
        response_404 = Error.from_dict(response.json())

        return response_404

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[Error | GetEventsResponse200]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    id: str,
    *,
    client: AuthenticatedClient | Client,
) -> Response[Error | GetEventsResponse200]:
    """Server-Sent Events of a job

     Starts with a snapshot (a `progress` event, a `section` event per finished section,
    and the terminal event if the job has ended), then relays live events. Event names:
    `progress` (`{id, status, sections_done, sections_total, percent}`, about 4 per
    second while running), `section` (`{id, index, url, png_url?, sections_done,
    sections_total}`), and one terminal event, `done`, `failed` (with `error`) or
    `cancelled` (`{id, status, sections_done, sections_total, error, url}`), after which
    the stream ends.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Error | GetEventsResponse200]
    """

    kwargs = _get_kwargs(
        id=id,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: str,
    *,
    client: AuthenticatedClient | Client,
) -> Error | GetEventsResponse200 | None:
    """Server-Sent Events of a job

     Starts with a snapshot (a `progress` event, a `section` event per finished section,
    and the terminal event if the job has ended), then relays live events. Event names:
    `progress` (`{id, status, sections_done, sections_total, percent}`, about 4 per
    second while running), `section` (`{id, index, url, png_url?, sections_done,
    sections_total}`), and one terminal event, `done`, `failed` (with `error`) or
    `cancelled` (`{id, status, sections_done, sections_total, error, url}`), after which
    the stream ends.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Error | GetEventsResponse200
    """

    return sync_detailed(
        id=id,
        client=client,
    ).parsed


async def asyncio_detailed(
    id: str,
    *,
    client: AuthenticatedClient | Client,
) -> Response[Error | GetEventsResponse200]:
    """Server-Sent Events of a job

     Starts with a snapshot (a `progress` event, a `section` event per finished section,
    and the terminal event if the job has ended), then relays live events. Event names:
    `progress` (`{id, status, sections_done, sections_total, percent}`, about 4 per
    second while running), `section` (`{id, index, url, png_url?, sections_done,
    sections_total}`), and one terminal event, `done`, `failed` (with `error`) or
    `cancelled` (`{id, status, sections_done, sections_total, error, url}`), after which
    the stream ends.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Error | GetEventsResponse200]
    """

    kwargs = _get_kwargs(
        id=id,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: str,
    *,
    client: AuthenticatedClient | Client,
) -> Error | GetEventsResponse200 | None:
    """Server-Sent Events of a job

     Starts with a snapshot (a `progress` event, a `section` event per finished section,
    and the terminal event if the job has ended), then relays live events. Event names:
    `progress` (`{id, status, sections_done, sections_total, percent}`, about 4 per
    second while running), `section` (`{id, index, url, png_url?, sections_done,
    sections_total}`), and one terminal event, `done`, `failed` (with `error`) or
    `cancelled` (`{id, status, sections_done, sections_total, error, url}`), after which
    the stream ends.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Error | GetEventsResponse200
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
        )
    ).parsed
