# The API node: lsfm serve --queue, its jobs' sections rendered by the workers.
# One replica with the shared volume as its --data (a data directory is locked by one
# server). Several API nodes can share the queue with an s3:// LSFM_STORE, each with a
# --data of its own (an emptyDir, say): any of them answers for any job (README,
# "Several API nodes").
apiVersion: apps/v1
kind: Deployment
metadata:
  name: lsfm-api
  labels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: api}
spec:
  replicas: 1
  strategy: {type: Recreate}
  selector:
    matchLabels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: api}
  template:
    metadata:
      labels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: api}
    spec:
      securityContext: {runAsUser: 10001, runAsGroup: 10001, fsGroup: 10001}
      containers:
        - name: api
          # the image of the repository's Dockerfile, pushed where your cluster pulls from
          image: registry.example.internal/lsfm:latest
          args:
            - serve
            - --addr
            - 0.0.0.0:8080
            - --data
            - /data
            - --workers
            - "8"
          env:
            # read by lsfm serve --queue (not on the command line: it holds a password)
            - name: LSFM_QUEUE
              valueFrom: {secretKeyRef: {name: lsfm-queue, key: url}}
            - name: LSFM_TOKEN
              valueFrom: {secretKeyRef: {name: lsfm-token, key: token}}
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
            - {name: http, containerPort: 8080}
          readinessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 10
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 30
            failureThreshold: 3
          resources:
            requests: {cpu: 500m, memory: 1Gi}
          volumeMounts:
            - {name: store, mountPath: /data}
      volumes:
        - name: store
          persistentVolumeClaim: {claimName: lsfm-store}
---
apiVersion: v1
kind: Service
metadata:
  name: lsfm-api
  labels: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: api}
spec:
  selector: {app.kubernetes.io/name: lsfm, app.kubernetes.io/component: api}
  ports:
    - {name: http, port: 80, targetPort: http}
