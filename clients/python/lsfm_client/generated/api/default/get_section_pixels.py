from http import HTTPStatus
from typing import Any, Literal, cast
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error import Error
from ...types import Response


def _get_kwargs(
    id: str,
    k: int,
    layer: int | Literal["label"],
) -> dict[str, Any]:

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/jobs/{id}/sections/{k}/pixels/{layer}".format(
            id=quote(str(id), safe=""),
            k=quote(str(k), safe=""),
            layer=quote(str(layer), safe=""),
        ),
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Error | str | None:
    if response.status_code == 200:
        response_200 = cast(str, response.content)
        return response_200

    if response.status_code == 400:
        response_400 = Error.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Error.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Error.from_dict(response.json())

        return response_403

    if response.status_code == 404:
        response_404 = Error.from_dict(response.json())

        return response_404

    if response.status_code == 409:
        response_409 = Error.from_dict(response.json())

        return response_409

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
    k: int,
    layer: int | Literal["label"],
    *,
    client: AuthenticatedClient | Client,
) -> Response[Error | str]:
    """One finished section's channel (or label image) as raw samples

     Read from the job's stack.ome.zarr at full resolution (level 0), for clients without
    a zstd decoder (the viewer page at `/`): row major, rows along −y as in the EXR,
    little-endian float32 expected photoelectrons for a channel, uint32 label ids for
    `label`. The headers `X-Lsfm-Width`, `X-Lsfm-Height` and `X-Lsfm-Sample-Type`
    (`float32` or `uint32`) describe it. Needs `outputs.ome_zarr` (the default).

    Args:
        id (str):
        k (int):
        layer (int | Literal['label']):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Error | str]
    """

    kwargs = _get_kwargs(
        id=id,
        k=k,
        layer=layer,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: str,
    k: int,
    layer: int | Literal["label"],
    *,
    client: AuthenticatedClient | Client,
) -> Error | str | None:
    """One finished section's channel (or label image) as raw samples

     Read from the job's stack.ome.zarr at full resolution (level 0), for clients without
    a zstd decoder (the viewer page at `/`): row major, rows along −y as in the EXR,
    little-endian float32 expected photoelectrons for a channel, uint32 label ids for
    `label`. The headers `X-Lsfm-Width`, `X-Lsfm-Height` and `X-Lsfm-Sample-Type`
    (`float32` or `uint32`) describe it. Needs `outputs.ome_zarr` (the default).

    Args:
        id (str):
        k (int):
        layer (int | Literal['label']):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Error | str
    """

    return sync_detailed(
        id=id,
        k=k,
        layer=layer,
        client=client,
    ).parsed


async def asyncio_detailed(
    id: str,
    k: int,
    layer: int | Literal["label"],
    *,
    client: AuthenticatedClient | Client,
) -> Response[Error | str]:
    """One finished section's channel (or label image) as raw samples

     Read from the job's stack.ome.zarr at full resolution (level 0), for clients without
    a zstd decoder (the viewer page at `/`): row major, rows along −y as in the EXR,
    little-endian float32 expected photoelectrons for a channel, uint32 label ids for
    `label`. The headers `X-Lsfm-Width`, `X-Lsfm-Height` and `X-Lsfm-Sample-Type`
    (`float32` or `uint32`) describe it. Needs `outputs.ome_zarr` (the default).

    Args:
        id (str):
        k (int):
        layer (int | Literal['label']):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Error | str]
    """

    kwargs = _get_kwargs(
        id=id,
        k=k,
        layer=layer,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: str,
    k: int,
    layer: int | Literal["label"],
    *,
    client: AuthenticatedClient | Client,
) -> Error | str | None:
    """One finished section's channel (or label image) as raw samples

     Read from the job's stack.ome.zarr at full resolution (level 0), for clients without
    a zstd decoder (the viewer page at `/`): row major, rows along −y as in the EXR,
    little-endian float32 expected photoelectrons for a channel, uint32 label ids for
    `label`. The headers `X-Lsfm-Width`, `X-Lsfm-Height` and `X-Lsfm-Sample-Type`
    (`float32` or `uint32`) describe it. Needs `outputs.ome_zarr` (the default).

    Args:
        id (str):
        k (int):
        layer (int | Literal['label']):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Error | str
    """

    return (
        await asyncio_detailed(
            id=id,
            k=k,
            layer=layer,
            client=client,
        )
    ).parsed
