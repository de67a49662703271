# The API node: lsfm serve --queue, its jobs' sections rendered by the workers.
# One replica: the job table lives in this process (several API nodes sharing one
# queue are not supported yet).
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
