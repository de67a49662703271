"""Reads a job's stack.ome.zarr with zarr-python (an independent Zarr v3 reader) for
tests/omezarr.rs: prints its metadata as JSON and writes each level-0 array as raw
little-endian bytes (image.f32, labels.u32) into OUT."""
import json
import sys

import numpy as np
import zarr

store, out = sys.argv[1], sys.argv[2]
root = zarr.open_group(store, mode="r")
ome = root.attrs["ome"]
levels = [ds["path"] for ds in ome["multiscales"][0]["datasets"]]
arrays = [root[p] for p in levels]
labels = zarr.open_group(store + "/labels/label", mode="r")
label_arrays = [labels[p] for p in levels]
np.asarray(arrays[0][:], dtype="<f4").tofile(out + "/image.f32")
np.asarray(label_arrays[0][:], dtype="<u4").tofile(out + "/labels.u32")
print(json.dumps({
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
