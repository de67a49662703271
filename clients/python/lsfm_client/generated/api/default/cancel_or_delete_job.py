from http import HTTPStatus
from typing import Any
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.deleted import Deleted
from ...models.error import Error
from ...models.job import Job
from ...types import Response


def _get_kwargs(
    id: str,
) -> dict[str, Any]:

    _kwargs: dict[str, Any] = {
        "method": "delete",
        "url": "/v1/jobs/{id}".format(
            id=quote(str(id), safe=""),
        ),
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Deleted | Job | Error | None:
    if response.status_code == 200:

        def _parse_response_200(data: object) -> Deleted | Job:
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                response_200_type_0 = Job.from_dict(data)

                return response_200_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            if not isinstance(data, dict):
                raise TypeError()
            response_200_type_1 = Deleted.from_dict(data)

            return response_200_type_1

        response_200 = _parse_response_200(response.json())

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

    if response.status_code == 409:
        response_409 = Error.from_dict(response.json())

        return response_409

    if response.status_code == 503:
        response_503 = Error.from_dict(response.json())

        return response_503

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[Deleted | Job | Error]:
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
) -> Response[Deleted | Job | Error]:
    """Cancel an unfinished job; delete a finished one

     A queued job is cancelled at once; a running render stops within a second (the
    answer comes once it has stopped). Finished sections stay available. A finished
    job (done, failed or cancelled) is deleted with its files: the answer is
    `{"id", "status", "deleted": true}` and the job is not found afterwards. On an API
    node of a shared queue (`lsfm serve --queue`) the deletion is the job's everywhere:
    its rows leave the queue and its objects the store (`--store`), and every other node
    answers 404 for it from then on.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Deleted | Job | Error]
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
) -> Deleted | Job | Error | None:
    """Cancel an unfinished job; delete a finished one

     A queued job is cancelled at once; a running render stops within a second (the
    answer comes once it has stopped). Finished sections stay available. A finished
    job (done, failed or cancelled) is deleted with its files: the answer is
    `{"id", "status", "deleted": true}` and the job is not found afterwards. On an API
    node of a shared queue (`lsfm serve --queue`) the deletion is the job's everywhere:
    its rows leave the queue and its objects the store (`--store`), and every other node
    answers 404 for it from then on.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Deleted | Job | Error
    """

    return sync_detailed(
        id=id,
        client=client,
    ).parsed


async def asyncio_detailed(
    id: str,
    *,
    client: AuthenticatedClient | Client,
) -> Response[Deleted | Job | Error]:
    """Cancel an unfinished job; delete a finished one

     A queued job is cancelled at once; a running render stops within a second (the
    answer comes once it has stopped). Finished sections stay available. A finished
    job (done, failed or cancelled) is deleted with its files: the answer is
    `{"id", "status", "deleted": true}` and the job is not found afterwards. On an API
    node of a shared queue (`lsfm serve --queue`) the deletion is the job's everywhere:
    its rows leave the queue and its objects the store (`--store`), and every other node
    answers 404 for it from then on.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Deleted | Job | Error]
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
) -> Deleted | Job | Error | None:
    """Cancel an unfinished job; delete a finished one

     A queued job is cancelled at once; a running render stops within a second (the
    answer comes once it has stopped). Finished sections stay available. A finished
    job (done, failed or cancelled) is deleted with its files: the answer is
    `{"id", "status", "deleted": true}` and the job is not found afterwards. On an API
    node of a shared queue (`lsfm serve --queue`) the deletion is the job's everywhere:
    its rows leave the queue and its objects the store (`--store`), and every other node
    answers 404 for it from then on.

    Args:
        id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Deleted | Job | Error
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
        )
    ).parsed
