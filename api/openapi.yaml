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
            examples:
              beads:
                summary: A tiny job (16 × 16 pixels, two sections), rendered in well under a second
                value:
                  version: 1
                  name: beads
                  seed: 1
                  specimen:
                    voxel_size_um: 1.0
                    size_um: [20, 20, 10]
                    objects:
                      - { type: sphere, center_um: [0, 0, 0], radius_um: 4, dye: EGFP, concentration_uM: 2.0 }
                  sheet: { thickness_um: 3.0 }
                  objective: { na: 0.5, magnification: 20, pixel_pitch_um: 6.5, pixels: [16, 16] }
                  channels:
                    - { name: GFP, excitation_nm: 488, photons: 1.0e+12, filter: { bandpass_nm: [525, 50] } }
                  stack: { start_um: -1.0, step_um: 2.0, count: 2 }
                  sampling: { samples_per_pixel: 2 }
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
          links:
            getJob:
              operationId: getJob
              parameters: { id: '$response.body#/id' }
              description: The job's status, progress and links.
            cancelOrDeleteJob:
              operationId: cancelOrDeleteJob
              parameters: { id: '$response.body#/id' }
              description: Cancel the job (or delete it once finished).
            retryJob:
              operationId: retryJob
              parameters: { id: '$response.body#/id' }
              description: Queue it again once failed or cancelled.
            getSection:
              operationId: getSection
              parameters: { id: '$response.body#/id', k: 0 }
              description: Its first section once rendered.
            getSectionPixels:
              operationId: getSectionPixels
              parameters: { id: '$response.body#/id', k: 0, layer: 0 }
              description: Its first section's first channel as raw samples.
            getSpectra:
              operationId: getSpectra
              parameters: { id: '$response.body#/id' }
            getStack:
              operationId: getStack
              parameters: { id: '$response.body#/id' }
            getEvents:
              operationId: getEvents
              parameters: { id: '$response.body#/id' }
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
          description: |
            The server is shutting down, or (on an API node of a shared queue) the queue's
            database could not be reached; nothing of the job was kept.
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
          description: The most jobs to list (the newest); default all.
          schema: { type: integer, minimum: 1, maximum: 18446744073709551615 }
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
        `{"id", "status", "deleted": true}` and the job is not found afterwards. On an API
        node of a shared queue (`lsfm serve --queue`) the deletion is the job's everywhere:
        its rows leave the queue and its objects the store (`--store`), and every other node
        answers 404 for it from then on.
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
          description: |
            The job was retried while being deleted (on a shared queue: it waits or runs
            again there, retried through another API node).
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Error' }
        '503':
          description: |
            On an API node of a shared queue: the queue's database or the results store
            could not be reached; nothing was deleted (try again).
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
        while the job runs. The store exists once the job has started rendering (before,
        even `zarr.json` is 404); a chunk of a section not rendered yet is 404, which Zarr readers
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
          description: The event stream (keep-alive comments between events).
          content:
            text/event-stream:
              schema:
                description: One event (OpenAPI 3.1 describes an event stream by its events); `data` is the event's JSON object.
                type: object
                required: [event, data]
                properties:
                  event: { type: string, enum: [progress, section, done, failed, cancelled] }
                  data: { type: string, contentMediaType: application/json }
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
    # BEGIN GENERATED by `lsfm openapi` from src/spec (schemars): edit the Rust types, not this block
    JobSpec:
      type: "object"
      additionalProperties: false
      properties:
        version:
          type: "integer"
          const: 1
        name:
          type: "string"
          default: "job"
        seed:
          type: "integer"
          default: 0
          minimum: 0
          maximum: 18446744073709551615
        specimen:
          $ref: "#/components/schemas/SpecimenSpec"
        dyes:
          type: "array"
          items:
            $ref: "#/components/schemas/DyeSpec"
          default: []
        sheet:
          $ref: "#/components/schemas/SheetSpec"
        objective:
          $ref: "#/components/schemas/ObjectiveSpec"
        camera:
          $ref: "#/components/schemas/CameraSpec"
          default:
            qe: "ideal"
        channels:
          type: "array"
          items:
            $ref: "#/components/schemas/ChannelSpec"
          minItems: 1
        exposure_s:
          type: ["number", "null"]
          maximum: 86400.0
          description: "Exposure per section, s: required with a channel's `power_w`, with dark current, and with an sCMOS camera's hot pixels or dark-current map."
          exclusiveMinimum: 0.0
        stack:
          $ref: "#/components/schemas/StackSpec"
        acquisition:
          $ref: "#/components/schemas/AcquisitionSpec"
          description: "What the exposures do to the dyes: saturation and photobleaching (docs/jobspec.md §12.1, docs/physics.md §15)."
          default:
            bleaching: false
            saturation: true
        sampling:
          $ref: "#/components/schemas/SamplingSpec"
        outputs:
          $ref: "#/components/schemas/OutputsSpec"
          default:
            exr: true
            png: true
            spectra: true
            ome_tiff: true
            ome_zarr: true
      required: ["version", "specimen", "sheet", "objective", "channels", "stack", "sampling"]
      description: "The whole acquisition (docs/jobspec.md). Beyond what this schema states, a job is refused (422, naming the field) when it breaks a rule between fields, given with each field here, or is over the server's limits: the specimen's voxels, pixels × samples per pixel × sections × channels, and the memory its build and render would take."
    SpecimenSpec:
      type: "object"
      additionalProperties: false
      properties:
        voxel_size_um:
          type: "number"
          exclusiveMinimum: 0.0
        size_um:
          type: "array"
          items:
            type: "number"
            exclusiveMinimum: 0.0
          minItems: 3
          maxItems: 3
        origin_um:
          type: ["array", "null"]
          items:
            type: "number"
          minItems: 3
          maxItems: 3
          description: "Corner of the block with the smallest coordinates; default: the block centred on 0."
          default: null
        medium:
          $ref: "#/components/schemas/MediumSpec"
          default:
            refractive_index: 1.33
            absorption_per_um: 0.0
            scattering_per_um: 0.0
            anisotropy: 0.9
            multiple_scattering: true
        boundaries:
          $ref: "#/components/schemas/BoundariesSpec"
          description: "What the block's faces do to the light that meets them (docs/physics.md §22): nothing (`\"index_matched\"`, the default), or Fresnel reflection and Snell refraction against `objective.immersion_index` (`\"fresnel\"`)."
          default: "index_matched"
        objects:
          type: "array"
          items:
            $ref: "#/components/schemas/ObjectSpec"
      required: ["voxel_size_um", "size_um", "objects"]
      description: "The annotated fluorescent volume and what fills it."
    MediumSpec:
      type: "object"
      additionalProperties: false
      properties:
        refractive_index:
          type: "number"
          maximum: 3.0
          default: 1.33
          minimum: 1.0
        absorption_per_um:
          $ref: "#/components/schemas/AbsorptionValue"
          description: "μ_a, µm⁻¹: a number, or `[[nm, value], ...]` linearly interpolated."
          default: 0.0
        scattering_per_um:
          $ref: "#/components/schemas/SpectralValue"
          description: "μ_s, µm⁻¹: removes light from the sheet and from the detected rays, and with `multiple_scattering` sends it on (docs/physics.md §19)."
          default: 0.0
        anisotropy:
          type: "number"
          exclusiveMaximum: 1.0
          description: "Henyey–Greenstein g of the scattering, within (−1, 1)."
          default: 0.9
          exclusiveMinimum: -1.0
        multiple_scattering:
          type: "boolean"
          description: "Whether scattered light goes on (multiple scattering of the sheet and of the fluorescence, docs/physics.md §19; default true) or is only removed from the ballistic paths (Beer–Lambert, the model of Abdellah et al. 2015)."
          default: true
      description: "The background medium (docs/physics.md §4, docs/jobspec.md §5)."
    AbsorptionValue:
      anyOf:
        - type: "number"
          minimum: 0.0
        - type: "array"
          items:
            type: "array"
            maxItems: 2
            minItems: 2
            prefixItems:
              - type: "number"
              - type: "number"
                minimum: 0.0
            items: false
          description: "`[[nm, value], ...]`, wavelengths increasing."
          minItems: 1
      description: "The schema of `absorption_per_um`: a [`SpectralValue`] without the power law, which is for scattering only."
    SpectralValue:
      anyOf:
        - type: "number"
          minimum: 0.0
        - type: "array"
          items:
            type: "array"
            maxItems: 2
            minItems: 2
            prefixItems:
              - type: "number"
              - type: "number"
                minimum: 0.0
            items: false
          description: "`[[nm, value], ...]`, wavelengths increasing."
          minItems: 1
        - $ref: "#/components/schemas/ReducedScattering"
      description: "A constant or a tabulated function of wavelength; for `scattering_per_um` also the tissue power law of the reduced scattering coefficient."
    ReducedScattering:
      type: "object"
      additionalProperties: false
      properties:
        a_per_um:
          type: "number"
          minimum: 0.0
          description: "μ_s′ at `ref_nm`, µm⁻¹."
        b:
          type: "number"
          maximum: 5.0
          description: "The power, ≥ 0 (about 1–2 for tissues)."
          minimum: 0.0
        ref_nm:
          type: "number"
          maximum: 800.0
          description: "The reference wavelength, nm (default 500)."
          default: 500.0
          minimum: 350.0
      required: ["a_per_um", "b"]
      description: "μ_s′(λ) = a (λ / λ_ref)^−b, the power law tissue optics fits to the reduced scattering coefficient; μ_s = μ_s′ / (1 − g) with the medium's g (docs/physics.md §4, eq. (9a))."
    BoundariesSpec:
      oneOf:
        - type: "string"
          const: "index_matched"
          description: "Light crosses the faces unchanged, as if the immersion had the block's index."
        - type: "string"
          const: "fresnel"
          description: "Fresnel reflection and Snell refraction at every face, the immersion's index outside (`objective.immersion_index`)."
      description: "The block's faces against the immersion medium around it."
    ObjectSpec:
      oneOf:
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "box"
            center_um:
              type: "array"
              items:
                type: "number"
              minItems: 3
              maxItems: 3
            size_um:
              type: "array"
              items:
                type: "number"
                exclusiveMinimum: 0.0
              minItems: 3
              maxItems: 3
            dye:
              type: "string"
              description: "A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched ignoring case."
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              minimum: 0.0
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
            medium:
              anyOf:
                - $ref: "#/components/schemas/ObjectMediumSpec"
                - type: "null"
              description: "Optical properties of the object's voxels, in place of `specimen.medium`'s (docs/physics.md §23); unset fields are the background's."
          required: ["type", "center_um", "size_um", "dye", "concentration_uM"]
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "sphere"
            center_um:
              type: "array"
              items:
                type: "number"
              minItems: 3
              maxItems: 3
            radius_um:
              type: "number"
              exclusiveMinimum: 0.0
            dye:
              type: "string"
              description: "A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched ignoring case."
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              minimum: 0.0
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
            medium:
              anyOf:
                - $ref: "#/components/schemas/ObjectMediumSpec"
                - type: "null"
              description: "Optical properties of the object's voxels, in place of `specimen.medium`'s (docs/physics.md §23); unset fields are the background's."
          required: ["type", "center_um", "radius_um", "dye", "concentration_uM"]
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "beads"
            count:
              type: "integer"
              maximum: 10000000
              minimum: 0
            radius_um:
              type: "number"
              exclusiveMinimum: 0.0
            dye:
              type: "string"
              description: "A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched ignoring case."
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              minimum: 0.0
            seed:
              type: ["integer", "null"]
              default: null
              minimum: 0
              maximum: 18446744073709551615
            region_um:
              type: ["array", "null"]
              items:
                type: "array"
                items:
                  type: "number"
                minItems: 3
                maxItems: 3
              minItems: 2
              maxItems: 2
              description: "`[[xmin, ymin, zmin], [xmax, ymax, zmax]]`; default: the whole block."
              default: null
            positions_um:
              type: ["array", "null"]
              items:
                type: "array"
                items:
                  type: "number"
                minItems: 3
                maxItems: 3
              description: "Explicit positions instead of random ones (then `count` must match their number)."
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
            medium:
              anyOf:
                - $ref: "#/components/schemas/ObjectMediumSpec"
                - type: "null"
              description: "Refused: a bead is sub-voxel, and a voxel carries one medium (docs/physics.md §23)."
          required: ["type", "count", "radius_um", "dye", "concentration_uM"]
          description: "Sub-resolution beads at uniform random positions in the block (or in `region_um`)."
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "layer"
            z_um:
              type: "number"
            thickness_um:
              type: "number"
              exclusiveMinimum: 0.0
            dye:
              type: "string"
              description: "A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched ignoring case."
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              minimum: 0.0
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
            medium:
              anyOf:
                - $ref: "#/components/schemas/ObjectMediumSpec"
                - type: "null"
              description: "Optical properties of the object's voxels, in place of `specimen.medium`'s (docs/physics.md §23); unset fields are the background's."
          required: ["type", "z_um", "thickness_um", "dye", "concentration_uM"]
          description: "A thin fluorescent layer normal to z, spanning the block in x and y."
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "swc"
            file:
              type: "string"
              description: "Path relative to the job's data directory."
            position_um:
              type: "array"
              items:
                type: "number"
              minItems: 3
              maxItems: 3
              default: [0.0, 0.0, 0.0]
            rotation_deg:
              type: "array"
              items:
                type: "number"
              minItems: 3
              maxItems: 3
              description: "Rotations about x, then y, then z (fixed axes), degrees."
              default: [0.0, 0.0, 0.0]
            scale:
              type: "number"
              exclusiveMinimum: 0.0
              default: 1.0
            dye:
              type: "string"
              description: "A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched ignoring case."
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              minimum: 0.0
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
            compartments:
              type: "array"
              items:
                $ref: "#/components/schemas/Compartment"
              minItems: 1
              default: ["soma", "axon", "basal", "apical", "other"]
            negative_radii:
              $ref: "#/components/schemas/NegativeRadii"
              default: "error"
            zero_radii:
              $ref: "#/components/schemas/ZeroRadii"
              default: "error"
          required: ["type", "file", "dye", "concentration_uM"]
          description: "A neuron from an SWC file, its soma placed at `position_um`."
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "tissue"
            files:
              type: "array"
              items:
                type: "string"
              description: "SWC files (relative to the data directory); or give `directory`."
            directory:
              type: ["string", "null"]
              description: "A directory whose `*.swc` files (sorted by name) are used."
            placement_csv:
              type: ["string", "null"]
              description: "CSV rows `file,x,y,z,rotation_deg` (rotation about y); replaces random placement."
            count:
              type: ["integer", "null"]
              maximum: 1000000
              minimum: 1
              description: "Neurons placed at random (files used in turn); default: one per file."
            region_um:
              type: ["array", "null"]
              items:
                type: "array"
                items:
                  type: "number"
                minItems: 3
                maxItems: 3
              minItems: 2
              maxItems: 2
              description: "Where somata are placed, `[[min], [max]]`; default: the block."
            orientation:
              $ref: "#/components/schemas/Orientation"
              default: "random"
            labelled_fraction:
              type: "number"
              maximum: 1.0
              description: "Fraction of the neurons that carry a dye (sparse labelling)."
              default: 1.0
              minimum: 0.0
            dyes:
              type: "array"
              items:
                type: "string"
              description: "Each labelled neuron draws one of these from the seed. Built-in dyes or the job's `dyes`, as for `dye`."
              minItems: 1
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              minimum: 0.0
            scale:
              type: "number"
              exclusiveMinimum: 0.0
              default: 1.0
            seed:
              type: ["integer", "null"]
              minimum: 0
              maximum: 18446744073709551615
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
            compartments:
              type: "array"
              items:
                $ref: "#/components/schemas/Compartment"
              minItems: 1
              default: ["soma", "axon", "basal", "apical", "other"]
            negative_radii:
              $ref: "#/components/schemas/NegativeRadii"
              default: "error"
            zero_radii:
              $ref: "#/components/schemas/ZeroRadii"
              default: "error"
          required: ["type", "dyes", "concentration_uM"]
          description: "A block of many neurons from SWC files, each with its own label (`label`, `label`+1, … in placement order), cropped at the block's faces."
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "procedural_neurons"
            count:
              type: "integer"
              maximum: 1000000
              minimum: 1
            region_um:
              type: ["array", "null"]
              items:
                type: "array"
                items:
                  type: "number"
                minItems: 3
                maxItems: 3
              minItems: 2
              maxItems: 2
            seed:
              type: ["integer", "null"]
              minimum: 0
              maximum: 18446744073709551615
            labelled_fraction:
              type: "number"
              maximum: 1.0
              default: 1.0
              minimum: 0.0
            dyes:
              type: "array"
              items:
                type: "string"
              description: "Built-in dyes or the job's `dyes`, as for `dye`."
              minItems: 1
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              minimum: 0.0
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
            compartments:
              type: "array"
              items:
                $ref: "#/components/schemas/Compartment"
              minItems: 1
              default: ["soma", "axon", "basal", "apical", "other"]
            soma_radius_um:
              type: "number"
              maximum: 50.0
              default: 6.0
              minimum: 0.5
            arbor_radius_um:
              type: "number"
              maximum: 2000.0
              description: "Reach of the basal dendrites from the soma."
              default: 120.0
              minimum: 5.0
            axon_length_um:
              type: "number"
              maximum: 5000.0
              default: 250.0
              minimum: 0.0
            orientation:
              $ref: "#/components/schemas/Orientation"
              default: "random"
          required: ["type", "count", "dyes", "concentration_uM"]
          description: "Synthetic neurons (soma, dendritic trees, an axon) generated from the seed."
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "mesh"
            file:
              type: "string"
            position_um:
              type: "array"
              items:
                type: "number"
              minItems: 3
              maxItems: 3
              default: [0.0, 0.0, 0.0]
            rotation_deg:
              type: "array"
              items:
                type: "number"
              minItems: 3
              maxItems: 3
              default: [0.0, 0.0, 0.0]
            scale:
              type: "number"
              exclusiveMinimum: 0.0
              default: 1.0
            dye:
              type: "string"
              description: "A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched ignoring case."
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              minimum: 0.0
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
          required: ["type", "file", "dye", "concentration_uM"]
          description: "A closed surface mesh (OBJ, PLY or STL, in µm × `scale`), solid-voxelized."
        - type: "object"
          additionalProperties: false
          properties:
            type:
              type: "string"
              const: "volume"
            file:
              type: "string"
            header:
              type: ["string", "null"]
              description: "For raw files: the JSON header; default: `file` + \".json\"."
            voxel_size_um:
              type: "array"
              items:
                type: "number"
                exclusiveMinimum: 0.0
              minItems: 3
              maxItems: 3
            position_um:
              type: ["array", "null"]
              items:
                type: "number"
              minItems: 3
              maxItems: 3
              description: "Corner of the volume's first voxel; default: the volume centred on 0."
            scale:
              type: "number"
              exclusiveMinimum: 0.0
              description: "Relative intensity per unit of sample value (e.g. 1/255 for 8-bit data)."
              default: 1.0
            threshold:
              type: "number"
              default: 0.0
            dye:
              type: "string"
              description: "A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the job's `dyes`, matched ignoring case."
            concentration_uM:
              type: "number"
              maximum: 1000000.0
              description: "Concentration at relative intensity 1, µM."
              minimum: 0.0
            label:
              type: ["integer", "null"]
              maximum: 16777215
              minimum: 1
              default: null
            labels_file:
              type: ["string", "null"]
              description: "A volume of the same shape whose integer values are the labels (0 = `label`)."
          required: ["type", "file", "voxel_size_um", "dye", "concentration_uM"]
          description: "An imported volume: a multi-page TIFF (8/16/32-bit) or raw samples with a JSON header. A voxel's concentration is `concentration_uM` × `scale` × value where value ≥ `threshold`, else the voxel is left empty."
      description: "A procedural object of the specimen."
    ObjectMediumSpec:
      type: "object"
      additionalProperties: false
      properties:
        absorption_per_um:
          anyOf:
            - $ref: "#/components/schemas/AbsorptionValue"
            - type: "null"
          description: "μ_a, µm⁻¹: a number, or `[[nm, value], ...]` linearly interpolated."
        scattering_per_um:
          anyOf:
            - $ref: "#/components/schemas/SpectralValue"
            - type: "null"
          description: "μ_s, µm⁻¹: a number, a table or the power law, as the background's."
        anisotropy:
          type: ["number", "null"]
          exclusiveMaximum: 1.0
          description: "Henyey–Greenstein g, within (−1, 1)."
          exclusiveMinimum: -1.0
        refractive_index:
          type: ["number", "null"]
          description: "Within [1, 3]. Where it differs from `specimen.medium.refractive_index`, light refracts at the object's voxel faces (docs/physics.md §24); refused then with a diffraction PSF, a pivot, a Bessel sheet, or an object reaching a `\"fresnel\"` face."
      description: "An object's own medium (docs/physics.md §23): the fields given replace the background's (`specimen.medium`) in the voxels the object takes; those left out are the background's (`JobSpec::fill_defaults` writes them in)."
    Compartment:
      oneOf:
        - type: "string"
          enum: ["soma", "axon", "basal", "apical"]
        - type: "string"
          const: "other"
          description: "SWC types other than 1–4."
      description: "SWC structure types a neuron object includes."
    NegativeRadii:
      type: "string"
      enum: ["error", "absolute"]
      description: "What a negative SWC radius means: an error (the default), or its absolute value (some archived NeuroMorpho.Org reconstructions carry a stray sign). Zero radii: [`ZeroRadii`]."
    ZeroRadii:
      type: "string"
      enum: ["error", "min_voxel"]
      description: "What a zero SWC radius on a neurite point or a one-point soma means: an error (the default; `\"refuse\"` is accepted for it), or half the specimen's voxel edge, in µm after `scale` (`\"min_voxel\"`), with a warning naming the file and the number of points. A soma given by several points (an outline, or a stack) needs no radii: MorphIO writes 0 there."
    Orientation:
      type: "string"
      enum: ["random", "upright"]
      description: "How placed neurons are turned: `random` (uniform over all rotations) or `upright` (about the y axis only, keeping the file's +y, the pia side in NeuroMorpho.Org files)."
    DyeSpec:
      type: "object"
      additionalProperties: false
      properties:
        name:
          type: "string"
        extinction_coefficient:
          type: "number"
          exclusiveMinimum: 0.0
          description: "ε at the excitation peak, M⁻¹ cm⁻¹."
        quantum_yield:
          type: "number"
          maximum: 1.0
          exclusiveMinimum: 0.0
        excitation:
          $ref: "#/components/schemas/SpectrumSource"
        emission:
          $ref: "#/components/schemas/SpectrumSource"
      required: ["name", "extinction_coefficient", "quantum_yield", "excitation", "emission"]
      description: "A custom dye defined in the job."
    SpectrumSource:
      anyOf:
        - type: "array"
          items:
            type: "array"
            maxItems: 2
            minItems: 2
            prefixItems:
              - type: "number"
              - type: "number"
                minimum: 0.0
            items: false
          description: "`[[nm, value], ...]`, wavelengths increasing, not zero everywhere on 350–800 nm."
          minItems: 2
        - type: "object"
          properties:
            csv:
              type: "string"
              description: "Path relative to the job's data directory."
          required: ["csv"]
      description: "Spectrum points inline, or a two-column CSV file (`wavelength_nm,value`)."
    SheetSpec:
      type: "object"
      additionalProperties: false
      properties:
        profile:
          $ref: "#/components/schemas/SheetProfileSpec"
          default: "uniform"
        thickness_um:
          type: ["number", "null"]
          exclusiveMinimum: 0.0
          description: "Uniform: slab thickness T; Gaussian: FWHM at the waist; required for both, refused for `\"bessel\"`, whose thickness follows from its pupil."
        na_outer:
          type: ["number", "null"]
          exclusiveMinimum: 0.0
          description: "Bessel only (required there): n sin θ of the annular pupil's outer edge, the outer 1/e² point of the Bessel–Gauss ring (docs/physics.md §20); below the medium's refractive index."
        na_inner:
          type: ["number", "null"]
          minimum: 0.0
          description: "Bessel only (required there): n sin θ of the ring's inner 1/e² point; below `na_outer`, by at least 10⁻³ times the medium's refractive index."
        height_um:
          type: ["number", "null"]
          exclusiveMinimum: 0.0
          description: "Height H along y; default: the specimen's size along y."
          default: null
        center_y_um:
          type: ["number", "null"]
          default: null
          description: "Centre of the sheet along y; default: the specimen's centre."
        waist_x_um:
          type: ["number", "null"]
          default: null
          description: "Gaussian and Bessel: where the waist (the focus) lies along x; default: the specimen's centre."
        from:
          $ref: "#/components/schemas/SheetFrom"
          default: "-x"
        fusion:
          anyOf:
            - $ref: "#/components/schemas/FusionSpec"
            - type: "null"
          description: "With `\"from\": \"both\"`: both sides at once (`simultaneous`, the default) or as two exposures fused per pixel (`sum`, `mean`, `contrast`; docs/physics.md §17)."
        fusion_sigma_px:
          type: ["number", "null"]
          maximum: 64.0
          description: "`\"fusion\": \"contrast\"` only: the scale σ₁ of the local-contrast weight, pixels (default 2; eq. (82))."
          minimum: 0.5
        pivot_deg:
          type: ["number", "null"]
          exclusiveMaximum: 90.0
          description: "Pivot scanning: the half-angle, degrees, over which the sheet's direction is swept in the xy plane during the exposure (docs/physics.md §18); none: no sweep."
          exclusiveMinimum: 0.0
      description: "The light sheet (docs/physics.md §5, docs/jobspec.md §8)."
    SheetProfileSpec:
      oneOf:
        - type: "string"
          enum: ["uniform", "gaussian"]
        - type: "string"
          const: "bessel"
          description: "A scanned Bessel–Gauss beam from an annular pupil (docs/physics.md §20)."
    SheetFrom:
      oneOf:
        - type: "string"
          enum: ["-x", "+x"]
        - type: "string"
          const: "both"
          description: "Two opposed sheets, one from each side (docs/physics.md §17)."
      description: "The side the sheet enters from; it then travels along the opposite direction."
    FusionSpec:
      oneOf:
        - type: "string"
          const: "simultaneous"
          description: "Both sides lit at once: one exposure."
        - type: "string"
          const: "sum"
          description: "Two exposures, one per side, added pixel by pixel."
        - type: "string"
          const: "mean"
          description: "Two exposures averaged pixel by pixel."
        - type: "string"
          const: "contrast"
          description: "Two exposures weighted per pixel by their local contrast (eq. (82))."
      description: "How a two-sided sheet's two sides make one image (docs/physics.md §17)."
    ObjectiveSpec:
      type: "object"
      additionalProperties: false
      properties:
        na:
          type: "number"
          exclusiveMinimum: 0.0
          description: "Numerical aperture: below `immersion_index`."
        immersion_index:
          type: "number"
          maximum: 3.0
          default: 1.33
          minimum: 1.0
        magnification:
          type: "number"
          exclusiveMinimum: 0.0
        pixel_pitch_um:
          type: "number"
          exclusiveMinimum: 0.0
        pixels:
          type: "array"
          items:
            type: "integer"
            maximum: 8192
            minimum: 1
          minItems: 2
          maxItems: 2
          description: "Sensor width × height in pixels."
        side:
          $ref: "#/components/schemas/ObjectiveSide"
          default: "+z"
        focus_offset_um:
          type: "number"
          default: 0.0
        center_um:
          type: "array"
          items:
            type: "number"
          minItems: 2
          maxItems: 2
          description: "Optical axis position (x, y) in the specimen frame: the centre of the image."
          default: [0.0, 0.0]
        psf:
          $ref: "#/components/schemas/PsfSpec"
          description: "The detection PSF (docs/physics.md §16): `geometric` (§7, the founding paper's model), `scalar` or `vectorial` diffraction of the circular pupil."
          default: "geometric"
        design:
          anyOf:
            - $ref: "#/components/schemas/DesignSpec"
            - type: "null"
          description: "The conditions the objective was designed for (docs/physics.md §21): with it the diffraction PSF carries the Gibson–Lanni aberration of the refractive-index mismatch and changes with the emitter's depth below the coverslip; without it the system is index-matched."
        coverslip:
          anyOf:
            - $ref: "#/components/schemas/CoverslipSpec"
            - type: "null"
          description: "The coverslip in use, on the block's face toward the objective (docs/physics.md §21); default: the one the objective was designed for (`design.coverslip`)."
      required: ["na", "magnification", "pixel_pitch_um", "pixels"]
      description: "The detection objective and camera geometry (docs/physics.md §7, docs/jobspec.md §9)."
    ObjectiveSide:
      type: "string"
      enum: ["+z", "-z"]
    PsfSpec:
      type: "string"
      enum: ["geometric", "scalar", "vectorial"]
      description: "`objective.psf`."
    DesignSpec:
      type: "object"
      additionalProperties: false
      properties:
        immersion_index:
          type: ["number", "null"]
          maximum: 3.0
          description: "The immersion index the objective was designed for; default: `objective.immersion_index`."
          minimum: 1.0
        coverslip:
          anyOf:
            - $ref: "#/components/schemas/CoverslipSpec"
            - type: "null"
          description: "The coverslip the objective was designed for; none: a dipping objective."
        working_distance_um:
          type: "number"
          maximum: 100000.0
          description: "The design working distance (immersion layer), µm: matters only where the immersion in use differs from the design's."
          default: 150.0
          minimum: 0.0
      description: "`objective.design`: the immersion, coverslip and working distance the objective is corrected for (Gibson & Lanni 1991)."
    CoverslipSpec:
      type: "object"
      additionalProperties: false
      properties:
        index:
          type: ["number", "null"]
          maximum: 3.0
          minimum: 1.0
        thickness_um:
          type: ["number", "null"]
          maximum: 10000.0
          description: "µm."
          exclusiveMinimum: 0.0
      description: "A coverslip: its refractive index and thickness (both required)."
    CameraSpec:
      type: "object"
      additionalProperties: false
      properties:
        qe:
          $ref: "#/components/schemas/CurveSpec"
          default: "ideal"
        model:
          anyOf:
            - $ref: "#/components/schemas/CameraModelSpec"
            - type: "null"
          description: "The sensor (docs/jobspec.md §10): `ideal` (expected photoelectrons only), `ccd`, `scmos` or `emccd`. Default: `ccd` when `noise` is given, else `ideal`."
        noise:
          anyOf:
            - $ref: "#/components/schemas/NoiseSpec"
            - type: "null"
          description: "The sensor's noise parameters; with any model but `ideal`, sections also get a `counts.<channel>` layer of simulated camera counts."
      description: "Camera properties beyond the geometry: quantum efficiency, the sensor model and its noise parameters."
    CurveSpec:
      oneOf:
        - type: "string"
          enum: ["ideal"]
        - type: "object"
          properties:
            tabulated:
              type: "array"
              items:
                type: "array"
                maxItems: 2
                minItems: 2
                prefixItems:
                  - type: "number"
                  - type: "number"
                    maximum: 1.0
                    minimum: 0.0
                items: false
              minItems: 2
          required: ["tabulated"]
          additionalProperties: false
          description: "`[[nm, value], ...]`, wavelengths increasing, values within 0–1."
        - type: "object"
          properties:
            csv:
              type: "string"
          required: ["csv"]
          additionalProperties: false
      description: "A curve over wavelength in 0..1: ideal (1 everywhere), inline points, or a CSV file."
    CameraModelSpec:
      oneOf:
        - type: "string"
          const: "ideal"
          description: "Expected photoelectrons, no counts."
        - type: "string"
          const: "ccd"
          description: "One offset, gain and read noise for every pixel (eq. (29))."
        - type: "string"
          const: "scmos"
          description: "Per-pixel offset, gain, read noise and dark maps, the camera's fixed pattern."
        - type: "string"
          const: "emccd"
          description: "An electron-multiplying register before the read-out."
      description: "The camera's sensor (docs/physics.md §8)."
    NoiseSpec:
      type: "object"
      additionalProperties: false
      properties:
        read_noise_e:
          type: "number"
          minimum: 0.0
          default: 1.6
        dark_current_e_per_s:
          type: "number"
          minimum: 0.0
          default: 0.0
        gain_adu_per_e:
          type: "number"
          maximum: 1000000.0
          default: 1.0
          exclusiveMinimum: 0.0
        offset_adu:
          type: "number"
          minimum: 0.0
          default: 100.0
        bit_depth:
          type: "integer"
          maximum: 32
          minimum: 8
          default: 16
        seed:
          type: ["integer", "null"]
          default: null
          minimum: 0
          description: "Seed of the noise; default: the job's seed."
          maximum: 18446744073709551615
        full_well_e:
          type: ["number", "null"]
          maximum: 1000000000.0
          description: "Electrons a pixel holds before it saturates; default: no limit."
          exclusiveMinimum: 0.0
        em_gain:
          type: ["number", "null"]
          maximum: 10000.0
          description: "EMCCD only: the mean gain of the electron-multiplying register (default 300)."
          minimum: 1.0
        clock_induced_charge_e:
          type: ["number", "null"]
          maximum: 10.0
          description: "EMCCD only: clock-induced charge, electrons per pixel and frame (default 0.005)."
          minimum: 0.0
        maps:
          anyOf:
            - $ref: "#/components/schemas/PixelMapsSpec"
            - type: "null"
          description: "sCMOS only: the per-pixel maps (default: drawn with the default spreads)."
      description: "sCMOS/CCD noise: shot noise always; read, dark, gain, offset and bit depth as given."
    PixelMapsSpec:
      type: "object"
      additionalProperties: false
      properties:
        seed:
          type: "integer"
          default: 0
          minimum: 0
          maximum: 18446744073709551615
        offset_spread_adu:
          type: "number"
          minimum: 0.0
          description: "Standard deviation of the pixels' offsets around `offset_adu`."
          default: 1.5
        gain_spread:
          type: "number"
          maximum: 1.0
          description: "Relative standard deviation of the pixels' gains around `gain_adu_per_e`."
          default: 0.015
          minimum: 0.0
        read_noise_spread_e:
          type: "number"
          minimum: 0.0
          description: "Standard deviation of the pixels' read noise around `read_noise_e` (log-normal)."
          default: 0.5
        hot_pixel_fraction:
          type: "number"
          maximum: 1.0
          description: "Fraction of hot pixels, and the extra dark current each has."
          default: 0.0
          minimum: 0.0
        hot_pixel_dark_e_per_s:
          type: "number"
          minimum: 0.0
          default: 0.0
        offset_file:
          type: ["string", "null"]
          description: "A measured camera's maps, each a sensor-sized image (TIFF, or raw with a JSON header as for volumes): offsets in ADU, gains in ADU/e⁻, read noise in e⁻ rms, dark current in e⁻/s. A map given replaces the drawn one."
        gain_file:
          type: ["string", "null"]
        read_noise_file:
          type: ["string", "null"]
        dark_current_file:
          type: ["string", "null"]
      description: "An sCMOS camera's fixed pattern, drawn once per camera from `seed` (not the job's seed: the same camera gives the same maps in every job)."
    ChannelSpec:
      type: "object"
      additionalProperties: false
      properties:
        name:
          type: "string"
          description: "Unique among the channels: printable ASCII without slashes or surrounding spaces, and not `label`, `counts.…` or a name ending in `.from_minus_x`, `.from_plus_x`, `.ballistic`, `.scattered_excitation` or `.scattered_emission` (the EXR's other layers)."
          minLength: 1
          maxLength: 64
        excitation_nm:
          type: "number"
          maximum: 800.0
          minimum: 350.0
        power_w:
          type: ["number", "null"]
          maximum: 10000.0
          description: "Laser power, W, with `exposure_s`; give either this or `photons`."
          exclusiveMinimum: 0.0
        photons:
          type: ["number", "null"]
          maximum: 1.0e+26
          description: "Total photons of the sheet over the exposure (instead of `power_w`)."
          exclusiveMinimum: 0.0
        filter:
          $ref: "#/components/schemas/FilterSpec"
          default: "none"
      required: ["name", "excitation_nm"]
      description: "One detection channel: an excitation line, its power and an emission filter."
    FilterSpec:
      oneOf:
        - type: "string"
          enum: ["none"]
        - type: "object"
          properties:
            bandpass_nm:
              type: "array"
              maxItems: 2
              minItems: 2
              prefixItems:
                - type: "number"
                  maximum: 800.0
                  minimum: 350.0
                - type: "number"
                  exclusiveMinimum: 0.0
              items: false
          required: ["bandpass_nm"]
          additionalProperties: false
          description: "`[centre, width]`, ideal edges."
        - type: "object"
          properties:
            longpass_nm:
              type: "number"
              maximum: 800.0
              minimum: 350.0
          required: ["longpass_nm"]
          additionalProperties: false
          description: "Transmits λ ≥ edge."
        - type: "object"
          properties:
            shortpass_nm:
              type: "number"
              maximum: 800.0
              minimum: 350.0
          required: ["shortpass_nm"]
          additionalProperties: false
          description: "Transmits λ ≤ edge."
        - type: "object"
          properties:
            tabulated:
              type: "array"
              items:
                type: "array"
                maxItems: 2
                minItems: 2
                prefixItems:
                  - type: "number"
                  - type: "number"
                    maximum: 1.0
                    minimum: 0.0
                items: false
              minItems: 2
          required: ["tabulated"]
          additionalProperties: false
          description: "`[[nm, transmission], ...]`, wavelengths increasing, values within 0–1."
        - type: "object"
          properties:
            csv:
              type: "string"
          required: ["csv"]
          additionalProperties: false
          description: "A two-column CSV, path relative to the job's data directory."
      description: "Emission filter transmission."
    StackSpec:
      type: "object"
      additionalProperties: false
      properties:
        start_um:
          type: ["number", "null"]
        step_um:
          type: ["number", "null"]
        count:
          type: ["integer", "null"]
          maximum: 10000
          minimum: 1
        z_um:
          type: ["array", "null"]
          items:
            type: "number"
          minItems: 1
          maxItems: 10000
        order:
          anyOf:
            - $ref: "#/components/schemas/StackOrderSpec"
            - type: "null"
          description: "The order the sections are acquired in (default ascending index)."
      description: "The z of the sheet (and focal plane) of each section: either `z_um`, or `start_um` and `count` (with `step_um` when `count` > 1)."
    StackOrderSpec:
      anyOf:
        - $ref: "#/components/schemas/StackOrderName"
        - type: "array"
          items:
            type: "integer"
            minimum: 0
            maximum: 4294967295
      description: "`stack.order`: `\"ascending\"`, `\"descending\"`, or every section index once, in order (each index below the number of sections)."
    StackOrderName:
      type: "string"
      enum: ["ascending", "descending"]
    AcquisitionSpec:
      type: "object"
      additionalProperties: false
      properties:
        bleaching:
          type: "boolean"
          description: "Whether each exposure bleaches the dye it excites, so that later exposures see fewer molecules (default false)."
          default: false
        saturation:
          type: "boolean"
          description: "Whether the emission saturates as the ground state empties (default true; needs `exposure_s` and the dye's lifetime)."
          default: true
        dyes:
          type: "object"
          additionalProperties:
            $ref: "#/components/schemas/DyePhotophysicsSpec"
          description: "Per dye name (built-in or custom): lifetime and bleaching yield, over the table's."
      description: "Ground-state saturation and photobleaching, and the per-dye constants they need."
    DyePhotophysicsSpec:
      type: "object"
      additionalProperties: false
      properties:
        lifetime_ns:
          type: ["number", "null"]
          maximum: 1000.0
          description: "Excited-state lifetime, ns."
          exclusiveMinimum: 0.0
        bleaching_quantum_yield:
          type: ["number", "null"]
          maximum: 1.0
          description: "Molecules destroyed per excitation."
          minimum: 0.0
      description: "One dye's photophysical constants, given in the job."
    SamplingSpec:
      type: "object"
      additionalProperties: false
      properties:
        samples_per_pixel:
          type: "integer"
          maximum: 1048576
          minimum: 1
          description: "The most samples a pixel takes (all of them without a target noise)."
        sampler:
          $ref: "#/components/schemas/SamplerSpec"
          description: "Where the camera samples' random numbers come from (docs/jobspec.md §13)."
          default: "sobol"
        target_relative_noise:
          type: ["number", "null"]
          exclusiveMaximum: 1.0
          description: "Adaptive sampling: each tile stops once its estimated relative noise is at most this (0 < x < 1), within `samples_per_pixel`."
          exclusiveMinimum: 0.0
        scattering_photons:
          type: "integer"
          maximum: 1000000000
          minimum: 1000
          description: "Sheet photons traced per exposure, channel and side for the multiple-scattering pass (docs/physics.md §19), where the medium scatters."
          default: 200000
      required: ["samples_per_pixel"]
    SamplerSpec:
      type: "string"
      enum: ["independent", "sobol"]
      description: "The camera samples' random numbers: `\"independent\"` (a hash per dimension, the output of jobs before samplers existed) or `\"sobol\"` (Owen-scrambled Sobol points per dimension group, docs/physics.md §10.1)."
    OutputsSpec:
      type: "object"
      additionalProperties: false
      properties:
        exr:
          type: "boolean"
          default: true
        png:
          type: "boolean"
          default: true
        spectra:
          type: "boolean"
          default: true
        ome_tiff:
          type: "boolean"
          description: "The whole z-stack as one `stack.ome.tif` (channels × z, float32)."
          default: true
        ome_zarr:
          type: "boolean"
          description: "The z-stack as OME-Zarr 0.5, `stack.ome.zarr`, written as sections finish (with a pyramid and the label image; docs/formats.md §4.2)."
          default: true
    # END GENERATED
