# Configuration of openapi-python-client for lsfm_client/generated (generate.py passes it).
# The generator knows JSON, multipart, text and application/octet-stream bodies; the
# sections' EXR and PNG and the stack's tar are binary, so they are read as octet-stream
# (the generated call returns the bytes).
content_type_overrides:
  image/x-exr: application/octet-stream
  image/png: application/octet-stream
  application/x-tar: application/octet-stream
# ruff (pinned in tests/python/requirements.txt) formats the output; --isolated so that no
# ruff configuration around the output changes a byte of it
post_hooks:
  - "ruff check --isolated --no-cache --fix-only --extend-select=I ."
  - "ruff format --isolated --no-cache ."
