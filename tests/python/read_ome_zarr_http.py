"""Opens a job's OME-Zarr over HTTP with zarr-python (fsspec's HTTP store) for
tests/service_zarr.rs: prints the level-0 shape, the scale and the sum of each plane."""
import json
import sys

import numpy as np
import zarr

root = zarr.open_group(sys.argv[1], mode="r")
ome = root.attrs["ome"]
a = root[ome["multiscales"][0]["datasets"][0]["path"]]
data = np.asarray(a[:], dtype="f8")
print(json.dumps({
    "shape": list(a.shape),
    "scale": ome["multiscales"][0]["datasets"][0]["coordinateTransformations"][0]["scale"],
    "plane_sums": data.sum(axis=(2, 3)).tolist(),
}))
