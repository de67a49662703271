from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error import Error
from ...models.get_zarr_key_response_200 import GetZarrKeyResponse200
from ...types import Response


def _get_kwargs(
    id: str,
    path: str,
) -> dict[str, Any]:

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/jobs/{id}/zarr/{path}".format(
            id=quote(str(id), safe=""),
            path=quote(str(path), safe=""),
        ),
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Any | Error | GetZarrKeyResponse200 | str | None:
    if response.status_code == 200:
        response_200 = GetZarrKeyResponse200.from_dict(response.json())

        return response_200

    if response.status_code == 206:
        response_206 = cast(str, response.content)
        return response_206

    if response.status_code == 304:
        response_304 = cast(Any, None)
        return response_304

    if response.status_code == 401:
        response_401 = Error.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Error.from_dict(response.json())

        return response_403

    if response.status_code == 404:
        response_404 = Error.from_dict(response.json())

        return response_404

    if response.status_code == 416:
        response_416 = cast(Any, None)
        return response_416

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[Any | Error | GetZarrKeyResponse200 | str]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    id: str,
    path: str,
    *,
    client: AuthenticatedClient | Client,
) -> Response[Any | Error | GetZarrKeyResponse200 | str]:
    """One object of the job's OME-Zarr store, as a static Zarr v3 store

     Open `…/v1/jobs/{id}/zarr` with zarr-python, napari-ome-zarr, vizarr or Neuroglancer
    while the job runs. The store exists once the job has started rendering (before,
    even `zarr.json` is 404); a chunk of a section not rendered yet is 404, which Zarr readers
    read as the fill value. Supports one byte range (`Range: bytes=a-b`, `a-`, `-n`),
    a strong ETag (`If-None-Match` gives 304), and CORS headers for the origins given
    by `lsfm serve --cors-origin` (none by default).

    Args:
        id (str):
        path (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Any | Error | GetZarrKeyResponse200 | str]
    """

    kwargs = _get_kwargs(
        id=id,
        path=path,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: str,
    path: str,
    *,
    client: AuthenticatedClient | Client,
) -> Any | Error | GetZarrKeyResponse200 | str | None:
    """One object of the job's OME-Zarr store, as a static Zarr v3 store

     Open `…/v1/jobs/{id}/zarr` with zarr-python, napari-ome-zarr, vizarr or Neuroglancer
    while the job runs. The store exists once the job has started rendering (before,
    even `zarr.json` is 404); a chunk of a section not rendered yet is 404, which Zarr readers
    read as the fill value. Supports one byte range (`Range: bytes=a-b`, `a-`, `-n`),
    a strong ETag (`If-None-Match` gives 304), and CORS headers for the origins given
    by `lsfm serve --cors-origin` (none by default).

    Args:
        id (str):
        path (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Any | Error | GetZarrKeyResponse200 | str
    """

    return sync_detailed(
        id=id,
        path=path,
        client=client,
    ).parsed


async def asyncio_detailed(
    id: str,
    path: str,
    *,
    client: AuthenticatedClient | Client,
) -> Response[Any | Error | GetZarrKeyResponse200 | str]:
    """One object of the job's OME-Zarr store, as a static Zarr v3 store

     Open `…/v1/jobs/{id}/zarr` with zarr-python, napari-ome-zarr, vizarr or Neuroglancer
    while the job runs. The store exists once the job has started rendering (before,
    even `zarr.json` is 404); a chunk of a section not rendered yet is 404, which Zarr readers
    read as the fill value. Supports one byte range (`Range: bytes=a-b`, `a-`, `-n`),
    a strong ETag (`If-None-Match` gives 304), and CORS headers for the origins given
    by `lsfm serve --cors-origin` (none by default).

    Args:
        id (str):
        path (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Any | Error | GetZarrKeyResponse200 | str]
    """

    kwargs = _get_kwargs(
        id=id,
        path=path,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: str,
    path: str,
    *,
    client: AuthenticatedClient | Client,
) -> Any | Error | GetZarrKeyResponse200 | str | None:
    """One object of the job's OME-Zarr store, as a static Zarr v3 store

     Open `…/v1/jobs/{id}/zarr` with zarr-python, napari-ome-zarr, vizarr or Neuroglancer
    while the job runs. The store exists once the job has started rendering (before,
    even `zarr.json` is 404); a chunk of a section not rendered yet is 404, which Zarr readers
    read as the fill value. Supports one byte range (`Range: bytes=a-b`, `a-`, `-n`),
    a strong ETag (`If-None-Match` gives 304), and CORS headers for the origins given
    by `lsfm serve --cors-origin` (none by default).

    Args:
        id (str):
        path (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Any | Error | GetZarrKeyResponse200 | str
    """

    return (
        await asyncio_detailed(
            id=id,
            path=path,
            client=client,
        )
    ).parsed
