from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error import Error
from ...models.job_accepted import JobAccepted
from ...models.job_spec import JobSpec
from ...types import Response


def _get_kwargs(
    *,
    body: JobSpec,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/jobs",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Error | JobAccepted | None:
    if response.status_code == 202:
        response_202 = JobAccepted.from_dict(response.json())

        return response_202

    if response.status_code == 400:
        response_400 = Error.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Error.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Error.from_dict(response.json())

        return response_403

    if response.status_code == 413:
        response_413 = Error.from_dict(response.json())

        return response_413

    if response.status_code == 415:
        response_415 = Error.from_dict(response.json())

        return response_415

    if response.status_code == 422:
        response_422 = Error.from_dict(response.json())

        return response_422

    if response.status_code == 429:
        response_429 = Error.from_dict(response.json())

        return response_429

    if response.status_code == 503:
        response_503 = Error.from_dict(response.json())

        return response_503

    if response.status_code == 507:
        response_507 = Error.from_dict(response.json())

        return response_507

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[Error | JobAccepted]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: JobSpec,
) -> Response[Error | JobAccepted]:
    """Submit a job spec

     Parses, validates and builds the job; nothing is queued unless the whole spec is
    valid. The spec and its status record are on disk before the 202. Files a spec names
    (CSV spectra and curves) are read from the server's files directory only
    (`--files`, default `DATA/files`): absolute paths and `..` are refused with a 422.

    Args:
        body (JobSpec): The whole acquisition (docs/jobspec.md). Beyond what this schema states, a
            job is refused (422, naming the field) when it breaks a rule between fields, given with
            each field here, or is over the server's limits: the specimen's voxels, pixels × samples
            per pixel × sections × channels, and the memory its build and render would take.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Error | JobAccepted]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient | Client,
    body: JobSpec,
) -> Error | JobAccepted | None:
    """Submit a job spec

     Parses, validates and builds the job; nothing is queued unless the whole spec is
    valid. The spec and its status record are on disk before the 202. Files a spec names
    (CSV spectra and curves) are read from the server's files directory only
    (`--files`, default `DATA/files`): absolute paths and `..` are refused with a 422.

    Args:
        body (JobSpec): The whole acquisition (docs/jobspec.md). Beyond what this schema states, a
            job is refused (422, naming the field) when it breaks a rule between fields, given with
            each field here, or is over the server's limits: the specimen's voxels, pixels × samples
            per pixel × sections × channels, and the memory its build and render would take.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Error | JobAccepted
    """

    return sync_detailed(
        client=client,
        body=body,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: JobSpec,
) -> Response[Error | JobAccepted]:
    """Submit a job spec

     Parses, validates and builds the job; nothing is queued unless the whole spec is
    valid. The spec and its status record are on disk before the 202. Files a spec names
    (CSV spectra and curves) are read from the server's files directory only
    (`--files`, default `DATA/files`): absolute paths and `..` are refused with a 422.

    Args:
        body (JobSpec): The whole acquisition (docs/jobspec.md). Beyond what this schema states, a
            job is refused (422, naming the field) when it breaks a rule between fields, given with
            each field here, or is over the server's limits: the specimen's voxels, pixels × samples
            per pixel × sections × channels, and the memory its build and render would take.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Error | JobAccepted]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient | Client,
    body: JobSpec,
) -> Error | JobAccepted | None:
    """Submit a job spec

     Parses, validates and builds the job; nothing is queued unless the whole spec is
    valid. The spec and its status record are on disk before the 202. Files a spec names
    (CSV spectra and curves) are read from the server's files directory only
    (`--files`, default `DATA/files`): absolute paths and `..` are refused with a 422.

    Args:
        body (JobSpec): The whole acquisition (docs/jobspec.md). Beyond what this schema states, a
            job is refused (422, naming the field) when it breaks a rule between fields, given with
            each field here, or is over the server's limits: the specimen's voxels, pixels × samples
            per pixel × sections × channels, and the memory its build and render would take.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Error | JobAccepted
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
        )
    ).parsed
