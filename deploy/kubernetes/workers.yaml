# Workers as a Deployment you scale (kubectl scale deployment lsfm-worker --replicas=N):
# each claims sections from the queue until stopped. A pod being stopped gets SIGTERM and
# gives its section back at once; one that dies is replaced when its lease lapses.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: lsfm-worker
  labels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: worker}
spec:
  replicas: 4
  selector:
    matchLabels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: worker}
  template:
    metadata:
      labels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: worker}
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9100"
        prometheus.io/path: /metrics
    spec:
      securityContext: {runAsUser: 10001, runAsGroup: 10001, fsGroup: 10001}
      # a section in flight is given back on SIGTERM: a short grace is enough
      terminationGracePeriodSeconds: 30
      containers:
        - name: worker
          image: registry.example.internal/lsfm:latest
          args:
            - worker
            - --lease-s
            - "30"
            - --metrics-addr
            - 0.0.0.0:9100
          env:
            # read by lsfm worker --queue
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
          ports:
            - {name: metrics, containerPort: 9100}
          readinessProbe:
            httpGet: {path: /healthz, port: metrics}
            periodSeconds: 10
          livenessProbe:
            httpGet: {path: /healthz, port: metrics}
            periodSeconds: 30
            # /healthz is 503 while the database is away; the worker reconnects by itself
            failureThreshold: 10
          resources:
            # one section uses every core it is given (--threads defaults to all)
            requests: {cpu: "4", memory: 4Gi}
            limits: {memory: 8Gi}
          volumeMounts:
            - {name: store, mountPath: /data}
      volumes:
        - name: store
          persistentVolumeClaim: {claimName: lsfm-store}
