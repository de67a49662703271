openapi: 3.1.0
info:
  title: lsfm render service
  version: 1.0.0
  summary: Queue light sheet microscopy render jobs over HTTP; fetch EXR sections, previews, spectra and the whole stack.
  description: |
    `lsfm serve` renders job specs (the document docs/jobspec.md describes, the same one
    `lsfm render` takes) on a bounded pool of workers and gives back the same bytes as
    `lsfm render` for the same job and seed. Jobs, their status and their finished sections are on disk
    before they are reported; after a crash and a restart, unfinished jobs resume.

    When the server runs with `--token` (or `LSFM_TOKEN`), every `/v1` route needs
    `Authorization: Bearer <token>`: 401 without it, 403 with a wrong one. `/healthz` and
    `/metrics` stay open.

    Every error is JSON: `{"error": "...", "issues": [{"path": "...", "message": "..."}]}`,
    where `issues` names each offending field by its JSON path (empty when no field is at
    fault).
  license:
    name: MIT OR Apache-2.0
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
paths:
  /v1/jobs:
    post:
      operationId: submitJob
      summary: Submit a job spec
      description: |
        Parses, validates and builds the job; nothing is queued unless the whole spec is
        valid. The spec and its status record are on disk before the 202. Files a spec names
        (CSV spectra and curves) are read from the server's files directory only
        (`--files`, default `DATA/files`): absolute paths and `..` are refused with a 422.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/JobSpec'
      responses:
        '202':
          description: Queued.
          headers:
            Location:
              description: The job's URL.
              schema: { type: string }
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobAccepted'
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '413':
          description: The body is over `--max-body-bytes` (the limit is named).
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '415':
          description: The Content-Type is not `application/json`.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '422':
          description: |
            Well-formed JSON that is not a valid job: an unknown field, a wrong type, a value
            out of range, or a job over a limit (`--max-voxels`, `--max-samples`,
            `--max-pixels-per-axis`, named in the message). Every offending field is listed.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '429':
          description: The queue holds `--max-queued` jobs already.
          headers:
            Retry-After:
              description: Seconds to wait before trying again (an estimate).
              schema: { type: integer }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '503':
          description: The server is shutting down.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '507':
          description: The job store's disk is full; nothing of the job was kept.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
    get:
      operationId: listJobs
      summary: List jobs, newest first
      parameters:
        - name: status
          in: query
          required: false
          schema: { $ref: '#/components/schemas/JobStatus' }
        - name: limit
          in: query
          required: false
          schema: { type: integer, minimum: 1 }
      responses:
        '200':
          description: The jobs.
          content:
            application/json:
              schema:
                type: object
                required: [jobs]
                properties:
                  jobs:
                    type: array
                    items: { $ref: '#/components/schemas/Job' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
  /v1/jobs/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      operationId: getJob
      summary: A job's status, progress, timings, error and links
      responses:
        '200':
          description: The job.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Job' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
    delete:
      operationId: cancelOrDeleteJob
      summary: Cancel an unfinished job; delete a finished one
      description: |
        A queued job is cancelled at once; a running render stops within a second (the
        answer comes once it has stopped). Finished sections stay available. A finished
        job (done, failed or cancelled) is deleted with its files: the answer is
        `{"id", "status", "deleted": true}` and the job is not found afterwards.
      responses:
        '200':
          description: The job, now cancelled; or, for a finished job, that it is deleted.
          content:
            application/json:
              schema:
                oneOf:
                  - $ref: '#/components/schemas/Job'
                  - $ref: '#/components/schemas/Deleted'
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409':
          description: The job was retried while being deleted.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
  /v1/jobs/{id}/retry:
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      operationId: retryJob
      summary: Put a failed or cancelled job back in the queue
      description: |
        A failed job stays failed, also across restarts, until it is retried: the run
        resumes, keeping the sections already finished. `failure.kind` says why it
        failed (`disk_full`: free space first).
      responses:
        '202':
          description: The job, queued again.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Job' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409':
          description: The job is queued, running or done.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '507':
          description: The store is full; the retry could not be recorded.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
  /v1/jobs/{id}/sections/{k}:
    parameters:
      - $ref: '#/components/parameters/JobId'
      - name: k
        in: path
        required: true
        description: Section index, 0-based.
        schema: { type: integer, minimum: 0 }
    get:
      operationId: getSection
      summary: The EXR of section k (or its PNG preview)
      parameters:
        - name: format
          in: query
          required: false
          schema: { type: string, enum: [exr, png], default: exr }
      responses:
        '200':
          description: |
            The section: an OpenEXR file with one float32 layer per channel (expected
            photoelectrons per pixel) and a uint32 `label` layer; or the 8-bit PNG preview.
          content:
            image/x-exr:
              schema: { type: string, contentMediaType: image/x-exr }
            image/png:
              schema: { type: string, contentMediaType: image/png }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404':
          description: No such job or section, the job does not write that format, or the job ended without rendering the section.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '409':
          description: The section is not rendered yet.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
  /v1/jobs/{id}/sections/{k}/pixels/{layer}:
    parameters:
      - $ref: '#/components/parameters/JobId'
      - name: k
        in: path
        required: true
        description: Section index, 0-based.
        schema: { type: integer, minimum: 0 }
      - name: layer
        in: path
        required: true
        description: A channel's 0-based index in the job's `channels` order, or `label`.
        schema:
          oneOf:
            - { type: integer, minimum: 0 }
            - { type: string, const: label }
    get:
      operationId: getSectionPixels
      summary: One finished section's channel (or label image) as raw samples
      description: |
        Read from the job's stack.ome.zarr at full resolution (level 0), for clients without
        a zstd decoder (the viewer page at `/`): row major, rows along −y as in the EXR,
        little-endian float32 expected photoelectrons for a channel, uint32 label ids for
        `label`. The headers `X-Lsfm-Width`, `X-Lsfm-Height` and `X-Lsfm-Sample-Type`
        (`float32` or `uint32`) describe it. Needs `outputs.ome_zarr` (the default).
      responses:
        '200':
          description: width × height samples of 4 bytes each.
          headers:
            X-Lsfm-Width: { description: Pixels per row., schema: { type: integer } }
            X-Lsfm-Height: { description: Rows., schema: { type: integer } }
            X-Lsfm-Sample-Type: { description: '`float32` or `uint32`.', schema: { type: string, enum: [float32, uint32] } }
          content:
            application/octet-stream:
              schema: { type: string, contentMediaType: application/octet-stream }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404':
          description: No such job, section or channel, the job writes no OME-Zarr, or it ended without rendering the section.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '409':
          description: The section is not rendered yet.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
  /v1/jobs/{id}/spectra:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      operationId: getSpectra
      summary: spectra.json, for the sections done so far
      responses:
        '200':
          description: The spectra document of docs/formats.md §5 (`sections_done` tells how many sections it covers).
          content:
            application/json:
              schema: { type: object }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409':
          description: No section is rendered yet.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
  /v1/jobs/{id}/stack:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      operationId: getStack
      summary: The whole stack as a tar stream, section by section as rendered
      description: |
        A ustar archive of the job's files under `<id>/`: `job.json`, then each
        `section-NNNN.exr` (and `.png`) as soon as it is on disk, then `spectra.json` and
        `summary.json` when the job ends. The archive is closed properly when the job is
        done, failed or cancelled (with the sections that exist); a server shutdown aborts
        the stream instead.
      responses:
        '200':
          description: The tar stream.
          content:
            application/x-tar:
              schema: { type: string, contentMediaType: application/x-tar }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
  /v1/jobs/{id}/zarr/{path}:
    parameters:
      - $ref: '#/components/parameters/JobId'
      - name: path
        in: path
        required: true
        description: A key of the job's stack.ome.zarr store (`zarr.json`, `0/zarr.json`, `0/c/0/3/0/0`, `labels/label/zarr.json`, …; docs/formats.md §4.2). Components of letters, digits, `.`, `_` and `-` only.
        schema: { type: string }
    get:
      operationId: getZarrKey
      summary: One object of the job's OME-Zarr store, as a static Zarr v3 store
      description: |
        Open `…/v1/jobs/{id}/zarr` with zarr-python, napari-ome-zarr, vizarr or Neuroglancer
        while the job runs: a chunk of a section not rendered yet is 404, which Zarr readers
        read as the fill value. Supports one byte range (`Range: bytes=a-b`, `a-`, `-n`),
        a strong ETag (`If-None-Match` gives 304), and CORS headers for the origins given
        by `lsfm serve --cors-origin` (none by default).
      responses:
        '200':
          description: The object.
          content:
            application/json:
              schema: { type: object }
            application/octet-stream:
              schema: { type: string, contentMediaType: application/octet-stream }
        '206':
          description: The requested byte range (`Content-Range` says which).
          content:
            application/octet-stream:
              schema: { type: string, contentMediaType: application/octet-stream }
        '304': { description: Not modified (the ETag matches). }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '416': { description: The range lies outside the object (`Content-Range` gives its size). }
  /v1/jobs/{id}/events:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      operationId: getEvents
      summary: Server-Sent Events of a job
      description: |
        Starts with a snapshot (a `progress` event, a `section` event per finished section,
        and the terminal event if the job has ended), then relays live events. Event names:
        `progress` (`{id, status, sections_done, sections_total, percent}`, about 4 per
        second while running), `section` (`{id, index, url, png_url?, sections_done,
        sections_total}`), and one terminal event, `done`, `failed` (with `error`) or
        `cancelled` (`{id, status, sections_done, sections_total, error, url}`), after which
        the stream ends.
      responses:
        '200':
          description: The event stream.
          content:
            text/event-stream:
              schema: { type: string }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
  /v1/dyes:
    get:
      operationId: listDyes
      summary: The built-in dyes
      responses:
        '200':
          description: Name, aliases, peaks, extinction coefficient, quantum yield, brightness and source of each dye.
          content:
            application/json:
              schema:
                type: object
                properties:
                  dyes: { type: array, items: { type: object } }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
  /healthz:
    get:
      operationId: healthz
      summary: Liveness (never needs the token)
      security: []
      responses:
        '200':
          description: Serving.
          content:
            application/json:
              schema:
                type: object
                properties:
                  status: { type: string, const: ok }
                  version: { type: string }
        '503':
          description: Shutting down.
  /metrics:
    get:
      operationId: metrics
      summary: Prometheus metrics (text format 0.0.4)
      security: []
      description: |
        `lsfm_queue_depth`, `lsfm_jobs{status}`, `lsfm_store_bytes` (the job store's files),
        `lsfm_jobs_deleted_total{reason="request"|"retention"}`, `lsfm_jobs_submitted_total`,
        `lsfm_jobs_rejected_total{reason}`, `lsfm_sections_rendered_total`,
        `lsfm_samples_rendered_total`, `lsfm_render_seconds_total`, `lsfm_samples_per_second`,
        `lsfm_job_panics_total`.
      responses:
        '200':
          description: The metrics.
          content:
            text/plain:
              schema: { type: string }
  /:
    get:
      operationId: viewerPage
      summary: The viewer page (HTML; never needs the token)
      security: []
      description: |
        A same-origin page that lists jobs, submits a bundled scene or a pasted job, follows
        a job's events with a progress bar, draws a section (z, channel, contrast, the label
        overlay) from `…/sections/{k}/pixels/{layer}` and plots the channel's spectra. The
        page holds no data; with `--token` it asks for the token, keeps it in the tab's
        sessionStorage and sends it as `Authorization: Bearer` on every /v1 request, the
        event stream included (read with `fetch`, since `EventSource` cannot send headers,
        so the token never goes into a URL).
      responses:
        '200':
          description: The page.
          content:
            text/html:
              schema: { type: string }
  /viewer/{asset}:
    parameters:
      - name: asset
        in: path
        required: true
        description: '`app.js`, `app.css`, or `scenes.json` (the bundled scenes/*.json as `{"scenes": [{"file", "text"}]}`).'
        schema: { type: string }
    get:
      operationId: viewerAsset
      summary: The viewer page's script, style and bundled scenes (never needs the token)
      security: []
      responses:
        '200':
          description: The asset.
          content:
            text/javascript:
              schema: { type: string }
            text/css:
              schema: { type: string }
            application/json:
              schema: { type: object }
        '404':
          description: No such asset.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    JobId:
      name: id
      in: path
      required: true
      description: A job id (16 lowercase hex digits, sorting by submission time).
      schema: { type: string, pattern: '^[0-9a-f]{16}$' }
  responses:
    BadRequest:
      description: Not JSON, or a bad query or path parameter (named in `issues`).
      content:
        application/json:
          schema: { $ref: '#/components/schemas/Error' }
    Unauthorized:
      description: The server has a token and the request has none.
      headers:
        WWW-Authenticate:
          schema: { type: string }
      content:
        application/json:
          schema: { $ref: '#/components/schemas/Error' }
    Forbidden:
      description: Wrong token.
      content:
        application/json:
          schema: { $ref: '#/components/schemas/Error' }
    NotFound:
      description: No such job.
      content:
        application/json:
          schema: { $ref: '#/components/schemas/Error' }
  schemas:
    JobSpec:
      description: The job spec, version 1 (docs/jobspec.md has every field, default and range). Unknown fields are refused.
      type: object
      required: [version, specimen, sheet, objective, channels, stack, sampling]
      properties:
        version: { type: integer, const: 1 }
        name: { type: string, default: job }
        seed: { type: integer, minimum: 0, default: 0 }
        specimen: { type: object }
        dyes: { type: array, items: { type: object } }
        sheet: { type: object }
        objective: { type: object }
        camera: { type: object }
        channels: { type: array, items: { type: object } }
        exposure_s: { type: number }
        stack: { type: object }
        acquisition:
          type: object
          description: Ground-state saturation and photobleaching (docs/jobspec.md §12.1).
          properties:
            bleaching: { type: boolean, default: false }
            saturation: { type: boolean, default: true }
            dyes: { type: object }
        sampling: { type: object }
        outputs:
          type: object
          properties:
            exr: { type: boolean, default: true }
            png: { type: boolean, default: true }
            spectra: { type: boolean, default: true }
    JobStatus:
      type: string
      enum: [queued, running, done, failed, cancelled]
    Issue:
      type: object
      required: [path, message]
      properties:
        path: { type: string, description: 'JSON path of the field at fault, e.g. sheet.thickness_um' }
        message: { type: string, description: 'What was expected and what was given' }
    Error:
      type: object
      required: [error, issues]
      properties:
        error: { type: string }
        issues:
          type: array
          items: { $ref: '#/components/schemas/Issue' }
    JobAccepted:
      type: object
      required: [id, status, status_url, events_url]
      properties:
        id: { type: string }
        status: { $ref: '#/components/schemas/JobStatus' }
        status_url: { type: string }
        events_url: { type: string }
    Deleted:
      type: object
      required: [id, status, deleted]
      properties:
        id: { type: string }
        status: { $ref: '#/components/schemas/JobStatus' }
        deleted: { type: boolean, const: true }
    Job:
      type: object
      required: [id, name, status, created_at, progress, timings, outputs, links]
      properties:
        id: { type: string }
        name: { type: string }
        status: { $ref: '#/components/schemas/JobStatus' }
        created_at: { type: string, format: date-time }
        started_at: { type: [string, 'null'], format: date-time, description: Start of the latest run. }
        finished_at: { type: [string, 'null'], format: date-time }
        error: { type: [string, 'null'], description: Why a failed job failed (failure.message). }
        failure:
          type: [object, 'null']
          description: What made a failed job fail. It stays failed until POST /v1/jobs/{id}/retry.
          properties:
            kind:
              type: string
              enum: [disk_full, io, render, input, internal]
              description: |
                disk_full: the store's disk or quota was full; io: another error of the
                store's files; render: the renderer stopped; input: a file the job names
                could not be read any more; internal: a defect of the server (a panic).
            message: { type: string }
        warnings:
          type: array
          items: { type: string }
          description: What the job's check (at submission) and build (when it starts rendering) found worth telling, each naming its JSON path (an object cropped by the block, or wholly outside it; zero SWC radii read as half a voxel).
        attempts: { type: integer, description: Runs started (2 after a restart resumed it). }
        progress:
          type: object
          properties:
            sections_done: { type: integer }
            sections_total: { type: integer }
            resumed_sections: { type: integer, description: Sections kept from earlier runs when the latest run started. }
            percent: { type: number, description: Percent of the job's samples rendered. }
        timings:
          type: object
          properties:
            queued_seconds: { type: [number, 'null'] }
            elapsed_seconds: { type: [number, 'null'], description: Wall time of the latest run. }
            render_seconds: { type: number, description: Render time of the finished sections. }
        outputs:
          type: object
          properties:
            exr: { type: boolean }
            png: { type: boolean }
            spectra: { type: boolean }
        links:
          type: object
          properties:
            self: { type: string }
            events: { type: string }
            stack: { type: string }
            spectra: { type: string }
            retry: { type: string, description: Present for a failed or cancelled job. }
            sections:
              type: array
              description: URLs of the finished sections.
              items: { type: string }
