"""Reads a job's stack.ome.zarr with zarr-python (an independent Zarr v3 reader) and with
ome-zarr-py's reader (the OME-Zarr library napari-ome-zarr is built on) for
tests/omezarr.rs: prints the metadata each gives as JSON and writes each one's level-0
arrays as raw little-endian bytes into OUT (zarr-python: image.f32, labels.u32;
ome-zarr-py: ome_image.f32, ome_labels.u32)."""

import importlib.metadata
import json
import sys

import numpy as np
import zarr
from ome_zarr.io import parse_url
from ome_zarr.reader import Label, Multiscales, Reader

store, out = sys.argv[1], sys.argv[2]
root = zarr.open_group(store, mode="r")
ome = root.attrs["ome"]
levels = [ds["path"] for ds in ome["multiscales"][0]["datasets"]]
arrays = [root[p] for p in levels]
labels = zarr.open_group(store + "/labels/label", mode="r")
label_arrays = [labels[p] for p in levels]
np.asarray(arrays[0][:], dtype="<f4").tofile(out + "/image.f32")
np.asarray(label_arrays[0][:], dtype="<u4").tofile(out + "/labels.u32")

# ome-zarr-py: the nodes its reader finds from the root (the image, then its label image)
location = parse_url(store, mode="r")
assert location is not None, f"ome-zarr-py does not take {store} for OME-Zarr"
nodes = []
for node in Reader(location)():
    specs = [type(s).__name__ for s in node.specs]
    is_label = any(isinstance(s, Label) for s in node.specs)
    if any(isinstance(s, Multiscales) for s in node.specs):
        level0 = np.asarray(node.data[0].compute())
        if is_label:
            level0.astype("<u4").tofile(out + "/ome_labels.u32")
        else:
            level0.astype("<f4").tofile(out + "/ome_image.f32")
    nodes.append({
        "path": node.zarr.basename(),
        "specs": specs,
        "format": node.zarr.version,
        "shapes": [list(d.shape) for d in node.data],
        "dtypes": [str(d.dtype) for d in node.data],
        "axes": node.metadata.get("axes"),
        "scales": [
            next(t["scale"] for t in level if t["type"] == "scale")
            for level in node.metadata.get("coordinateTransformations", [])
        ],
        "channel_names": node.metadata.get("channel_names"),
        "label_values": sorted(node.metadata.get("color", {})) if is_label else None,
    })

print(json.dumps({
    "ome_zarr_py": {"version": importlib.metadata.version("ome-zarr"), "nodes": nodes},
    "zarr_format": root.metadata.zarr_format,
    "ome": ome,
    "labels_ome": labels.attrs["ome"],
    "shapes": [list(a.shape) for a in arrays],
    "label_shapes": [list(a.shape) for a in label_arrays],
    "dtypes": [str(a.dtype) for a in arrays],
    "compressors": [str(c) for c in arrays[0].compressors],
    # the means of each level over x and y per channel and z, to check the pyramid
    "level_means": [np.asarray(a[:], dtype="f8").mean(axis=(2, 3)).tolist() for a in arrays],
}))
