-- A job is on the queue from its submission (src/queue/pg.rs, submit): 'waiting', without
-- tasks, until a `--workers` slot of the API node it was submitted to starts it (start:
-- 'running', its tasks queued), so every API node can show, watch and cancel it meanwhile.
ALTER TABLE lsfm_jobs DROP CONSTRAINT lsfm_jobs_state_check;
ALTER TABLE lsfm_jobs ADD CONSTRAINT lsfm_jobs_state_check
    CHECK (state IN ('waiting', 'running', 'done', 'failed', 'cancelled'));

-- The ids of deleted jobs (DELETE of a finished job, or the retention policy, on any API
-- node): the job's rows and objects are gone; this row tells the API nodes that held a
-- copy of it (and missed the notification) to drop theirs, and keeps the job from being
-- put back on the queue by a node that retried it meanwhile.
CREATE TABLE lsfm_deleted (
    id         text PRIMARY KEY,
    deleted_at timestamptz NOT NULL DEFAULT now()
);
