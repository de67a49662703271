"""A job's images as numpy arrays: the whole stack, or one section, from the job's
OME-Zarr store served at `/v1/jobs/{id}/zarr/` (read by zarr-python over HTTP, fsspec and
aiohttp), and a section from its EXR (`/v1/jobs/{id}/sections/{k}`, read by the OpenEXR
bindings). The layout is docs/formats.md's: §4.2 for the store, §2 for the EXR; rows run
along −y in both, columns along +x, values are expected photoelectrons per pixel."""

from __future__ import annotations

import io
from dataclasses import dataclass

import httpx
import numpy as np

from .errors import ApiError
from .generated import AuthenticatedClient, Client
from .generated.api.default import get_section
from .generated.models import GetSectionFormat

AnyClient = Client | AuthenticatedClient


def _auth_headers(http: httpx.Client) -> dict[str, str]:
    """The headers the client sends on its own (the bearer token), not httpx's defaults."""
    defaults = {"accept", "accept-encoding", "connection", "user-agent"}
    return {k: v for k, v in http.headers.items() if k.lower() not in defaults}


def open_store(client: AnyClient, job_id: str):
    """The job's stack.ome.zarr as a zarr-python group, opened by URL (read only), with
    the client's token. A chunk of a section not rendered yet reads as 0."""
    import zarr

    http = client.get_httpx_client()
    url = str(http.base_url.join(f"/v1/jobs/{job_id}/zarr"))
    return zarr.open_group(url, mode="r", storage_options={"headers": _auth_headers(http)})


@dataclass
class Stack:
    """A level of a job's stack: `image` (channels × z × y × x, float32), `labels`
    (z × y × x, uint32), the channel names in the job's order, the axes and their scale
    (`c`: 1; `z`: the z step, `y` and `x`: the pixel size × 2^level, in micrometres)."""

    image: np.ndarray
    labels: np.ndarray
    channels: list[str]
    axes: list[str]
    scale: list[float]
    level: int

    @property
    def pixel_size_um(self) -> float:
        return self.scale[self.axes.index("x")]

    @property
    def z_step_um(self) -> float:
        return self.scale[self.axes.index("z")]


def _level(group, level: int) -> tuple[str, list[str], list[float]]:
    ms = group.attrs["ome"]["multiscales"][0]
    ds = ms["datasets"][level]
    (scale,) = [t["scale"] for t in ds["coordinateTransformations"] if t["type"] == "scale"]
    return ds["path"], [a["name"] for a in ms["axes"]], [float(s) for s in scale]


def _channels(group) -> list[str]:
    return [c["label"] for c in group.attrs["ome"]["omero"]["channels"]]


def read_stack(client: AnyClient, job_id: str, level: int = 0) -> Stack:
    """The whole stack at a pyramid level (0: full resolution), with its labels."""
    g = open_store(client, job_id)
    path, axes, scale = _level(g, level)
    lpath, _, _ = _level(g["labels/label"], level)
    return Stack(
        image=np.asarray(g[path][:]),
        labels=np.asarray(g["labels/label"][lpath][0]),
        channels=_channels(g),
        axes=axes,
        scale=scale,
        level=level,
    )


def read_section_zarr(
    client: AnyClient, job_id: str, k: int, level: int = 0
) -> dict[str, np.ndarray]:
    """Section k from the OME-Zarr store: each channel's image (height × width, float32)
    by its name, and `label` (uint32)."""
    g = open_store(client, job_id)
    path, _, _ = _level(g, level)
    lpath, _, _ = _level(g["labels/label"], level)
    image = np.asarray(g[path][:, k])
    out = {name: image[c] for c, name in enumerate(_channels(g))}
    out["label"] = np.asarray(g["labels/label"][lpath][0, k])
    return out


def read_section_exr(client: AnyClient, job_id: str, k: int) -> dict[str, np.ndarray]:
    """Section k's EXR: every channel of the file by its name (each acquisition channel,
    `label`, and `counts.*` or the per-side and scattering layers where the job has them),
    as height × width arrays."""
    import OpenEXR

    r = get_section.sync_detailed(job_id, k, client=client, format_=GetSectionFormat.EXR)
    if r.status_code != 200:
        raise ApiError.from_parts(r.status_code, r.content, r.headers)
    with OpenEXR.File(io.BytesIO(r.content), separate_channels=True) as f:
        return {name: np.array(ch.pixels) for name, ch in f.channels().items()}
