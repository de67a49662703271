from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error import Error
from ...types import Response


def _get_kwargs(
    id: str,
) -> dict[str, Any]:

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/jobs/{id}/stack".format(
            id=quote(str(id), safe=""),
        ),
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Error | str | None:
    if response.status_code == 200:
        response_200 = cast(str, response.content)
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
) -> Response[Error | str]:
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
) -> Response[Error | str]:
    """The whole stack as a tar stream, section by section as rendered

     A ustar archive of the job's files under `<id>/`: `job.json`, then each
    `section-NNNN.exr` (and `.png`) as soon as it is on disk, then `spectra.json` and
    `summary.json` when the job ends. The archive is closed properly when the job is
    done, failed or cancelled (with the sections that exist); a server shutdown aborts
    the stream instead.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Error | str]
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
) -> Error | str | None:
    """The whole stack as a tar stream, section by section as rendered

     A ustar archive of the job's files under `<id>/`: `job.json`, then each
    `section-NNNN.exr` (and `.png`) as soon as it is on disk, then `spectra.json` and
    `summary.json` when the job ends. The archive is closed properly when the job is
    done, failed or cancelled (with the sections that exist); a server shutdown aborts
    the stream instead.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Error | str
    """

    return sync_detailed(
        id=id,
        client=client,
    ).parsed


async def asyncio_detailed(
    id: str,
    *,
    client: AuthenticatedClient | Client,
) -> Response[Error | str]:
    """The whole stack as a tar stream, section by section as rendered

     A ustar archive of the job's files under `<id>/`: `job.json`, then each
    `section-NNNN.exr` (and `.png`) as soon as it is on disk, then `spectra.json` and
    `summary.json` when the job ends. The archive is closed properly when the job is
    done, failed or cancelled (with the sections that exist); a server shutdown aborts
    the stream instead.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Error | str]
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
) -> Error | str | None:
    """The whole stack as a tar stream, section by section as rendered

     A ustar archive of the job's files under `<id>/`: `job.json`, then each
    `section-NNNN.exr` (and `.png`) as soon as it is on disk, then `spectra.json` and
    `summary.json` when the job ends. The archive is closed properly when the job is
    done, failed or cancelled (with the sections that exist); a server shutdown aborts
    the stream instead.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Error | str
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
        )
    ).parsed
