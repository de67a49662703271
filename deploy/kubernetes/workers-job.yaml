# Workers as an Indexed Job: N pods for a burst (stacks submitted beforehand), on nodes
# you rent for it. Each worker exits 0 once the queue has had nothing for it for
# --exit-idle-s, so the Job completes when the queue is drained; the deadline
# (activeDeadlineSeconds) stops them (SIGTERM: what they hold is given back) otherwise.
apiVersion: batch/v1
kind: Job
metadata:
  name: lsfm-workers
  labels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: worker}
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  activeDeadlineSeconds: 14400
  backoffLimitPerIndex: 2
  template:
    metadata:
      labels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: worker}
    spec:
      restartPolicy: Never
      securityContext: {runAsUser: 10001, runAsGroup: 10001, fsGroup: 10001}
      containers:
        - name: worker
          image: registry.example.internal/lsfm:latest
          args:
            - worker
            - --metrics-addr
            - 0.0.0.0:9100
            - --exit-idle-s
            - "300"
          env:
            - name: LSFM_QUEUE
              valueFrom: {secretKeyRef: {name: lsfm-queue, key: url}}
            # where the results go: the shared volume below, or an S3-compatible bucket
            # (s3://BUCKET/PREFIX, with the lsfm-s3 Secret's credentials and AWS_REGION;
            # AWS_ENDPOINT_URL for a store other than AWS), the same on the API and workers
            - {name: LSFM_STORE, value: /data}
            - name: AWS_ACCESS_KEY_ID
              valueFrom: {secretKeyRef: {name: lsfm-s3, key: access_key_id, optional: true}}
            - name: AWS_SECRET_ACCESS_KEY
              valueFrom: {secretKeyRef: {name: lsfm-s3, key: secret_access_key, optional: true}}
            - {name: AWS_REGION, value: us-east-1}
            # the pod's index, for its logs (the queue needs none: claims are per row)
            - name: LSFM_WORKER_INDEX
              valueFrom:
                fieldRef: {fieldPath: "metadata.annotations['batch.kubernetes.io/job-completion-index']"}
          ports:
            - {name: metrics, containerPort: 9100}
          resources:
            requests: {cpu: "4", memory: 4Gi}
            limits: {memory: 8Gi}
          volumeMounts:
            - {name: store, mountPath: /data}
      volumes:
        - name: store
          persistentVolumeClaim: {claimName: lsfm-store}
