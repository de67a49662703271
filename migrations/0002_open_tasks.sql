-- Claims find a job's next open task through this index instead of reading every task of
-- the queue and sorting them (src/queue/pg.rs, claim): done and failed tasks leave it.
CREATE INDEX lsfm_tasks_open ON lsfm_tasks (job_id, idx) WHERE state IN ('queued', 'running');
