"""Drives the Python client (clients/python, imported from this checkout) against a live
`lsfm serve` for tests/python_client.rs:

    client_live.py BASE_URL TOKEN SCENE.json OUT_DIR

Submits the scene (its sampling cut down to keep the run short) with the client, follows
its events through a TCP proxy that cuts the first connection in the middle of the second
`section` event, then reads the stack from the OME-Zarr store and every section from its
EXR and from the store. Writes the arrays as raw little-endian files into OUT_DIR
(`stack.f32`: channels × z × y × x; `labels.u32`: z × y × x; `exr-K-NAME.f32|u32` and
`zarr-K-NAME.f32|u32` per section K and channel) and prints JSON: the events as the
client gave them, each with the connection it came on, what the proxy did, the job and
the stack's metadata. The Rust test compares all of it with the server's own files.
"""

import json
import socket
import sys
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "clients" / "python"))

import lsfm_client  # noqa: E402
from lsfm_client.generated.api.default import get_job  # noqa: E402

base, token, scene, out = sys.argv[1], sys.argv[2], Path(sys.argv[3]), Path(sys.argv[4])
# the code under test is this checkout's, not a copy some venv holds
assert Path(lsfm_client.__file__).resolve().is_relative_to(REPO / "clients" / "python"), (
    lsfm_client.__file__
)


class CuttingProxy:
    """Relays TCP connections to the server; the first one is cut (both sockets shut)
    after relaying the server's bytes up to the middle of the data line of the second
    `section` event, so the client sees a stream that breaks inside an event."""

    def __init__(self, upstream: tuple[str, int]):
        self.upstream = upstream
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        self.connections = 0
        self.cut = None  # what the cut connection had relayed
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            conn, _ = self.listener.accept()
            self.connections += 1
            up = socket.create_connection(self.upstream)
            first = self.connections == 1
            threading.Thread(target=self._pump, args=(conn, up, False), daemon=True).start()
            threading.Thread(target=self._pump, args=(up, conn, first), daemon=True).start()

    def _pump(self, src, dst, cutting):
        seen, sent = b"", 0
        try:
            while chunk := src.recv(65536):
                if not cutting:
                    dst.sendall(chunk)
                    continue
                seen += chunk
                first = seen.find(b"event: section")
                second = seen.find(b"event: section", first + 1) if first >= 0 else -1
                data = seen.find(b"data:", second) if second >= 0 else -1
                at = data + len(b'data: {"id') if data >= 0 else -1
                if 0 <= at <= len(seen):
                    dst.sendall(seen[sent:at])
                    self.cut = {
                        "bytes_relayed": at,
                        "section_events_begun": seen[:at].count(b"event: section"),
                        "terminal_relayed": any(
                            f"event: {t}".encode() in seen[:at] for t in lsfm_client.TERMINAL
                        ),
                    }
                    break
                # hold back from the second section event on until its data line is here
                upto = second if second >= 0 else len(seen)
                dst.sendall(seen[sent:upto])
                sent = upto
        except OSError:
            pass
        for s in (src, dst):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            s.close()


job = lsfm_client.load_job(scene)
# the bundled scene as it is, but one sample per pixel: what is checked here is the
# client, not the picture
job["name"] = "python-client"
job["sampling"]["samples_per_pixel"] = 1

direct = lsfm_client.connect(base, token=token)
host, port = base.removeprefix("http://").rsplit(":", 1)
proxy = CuttingProxy((host, int(port)))
via_proxy = lsfm_client.connect(f"http://127.0.0.1:{proxy.port}", token=token)

t0 = time.monotonic()
accepted = lsfm_client.submit(direct, job)
stream = lsfm_client.follow_events(via_proxy, accepted.id, retry_s=0.05)
events = []
for ev in stream:
    events.append({"name": ev.name, "data": ev.data, "connection": stream.reconnects})
follow_s = time.monotonic() - t0

status = get_job.sync(accepted.id, client=direct)
stack = lsfm_client.read_stack(direct, accepted.id)
stack.image.astype("<f4").tofile(out / "stack.f32")
stack.labels.astype("<u4").tofile(out / "labels.u32")
sections = {}
for k in range(stack.image.shape[1]):
    for source, section in (
        ("exr", lsfm_client.read_section_exr(direct, accepted.id, k)),
        ("zarr", lsfm_client.read_section_zarr(direct, accepted.id, k)),
    ):
        for name, a in section.items():
            ext = "u32" if a.dtype.kind == "u" else "f32"
            a.astype(f"<{ext[0]}4").tofile(out / f"{source}-{k}-{name}.{ext}")
            sections.setdefault(f"{source}-{k}", {})[name] = [str(a.dtype), list(a.shape)]

# a wrong token: the client's error, with the server's message
try:
    lsfm_client.read_section_exr(lsfm_client.connect(base, token="wrong"), accepted.id, 0)
    wrong_token = None
except lsfm_client.ApiError as e:
    wrong_token = {"status": e.status, "error": e.error}

print(
    json.dumps(
        {
            "id": accepted.id,
            "job": job,
            "status": status.status.value,
            "events": events,
            "reconnects": stream.reconnects,
    "repeats": stream.repeats,
            "proxy": {"connections": proxy.connections, "cut": proxy.cut},
            "follow_seconds": follow_s,
            "stack": {
                "shape": list(stack.image.shape),
                "dtype": str(stack.image.dtype),
                "labels_shape": list(stack.labels.shape),
                "channels": stack.channels,
                "axes": stack.axes,
                "scale": stack.scale,
                "pixel_size_um": stack.pixel_size_um,
                "z_step_um": stack.z_step_um,
            },
            "sections": sections,
            "wrong_token": wrong_token,
        }
    )
)
