-- The shared section queue (src/queue/pg.rs): one row per job, one per task of a job
-- (each section, and the job's finish: idx -1, queued once every section is done).
CREATE TABLE lsfm_jobs (
    id             text PRIMARY KEY,
    name           text NOT NULL,
    request        text NOT NULL,
    -- where the job's files go, relative to the shared store
    out_key        text NOT NULL,
    state          text NOT NULL DEFAULT 'running'
                   CHECK (state IN ('running', 'done', 'failed', 'cancelled')),
    error          text,
    sections_total integer NOT NULL CHECK (sections_total > 0),
    sections_done  integer NOT NULL DEFAULT 0,
    created_at     timestamptz NOT NULL DEFAULT now(),
    finished_at    timestamptz
);

CREATE TABLE lsfm_tasks (
    job_id       text NOT NULL REFERENCES lsfm_jobs (id) ON DELETE CASCADE,
    idx          integer NOT NULL CHECK (idx >= -1),
    state        text NOT NULL DEFAULT 'queued'
                 CHECK (state IN ('queued', 'running', 'done', 'failed')),
    -- claims so far; a commit must name the latest
    attempts     integer NOT NULL DEFAULT 0,
    max_attempts integer NOT NULL CHECK (max_attempts > 0),
    -- on the database's clock
    lease_until  timestamptz,
    worker       text,
    seconds      double precision,
    samples      bigint,
    error        text,
    PRIMARY KEY (job_id, idx)
);

CREATE INDEX lsfm_tasks_claimable ON lsfm_tasks (state, lease_until);
