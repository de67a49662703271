# The Secrets the API and the workers read. Fill them in (or create them with
# kubectl create secret generic ..., see deploy/README.md) before applying the rest:
# the values here are placeholders, not defaults to keep.
apiVersion: v1
kind: Secret
metadata:
  name: lsfm-queue
  labels: {app.kubernetes.io/name: lsfm}
type: Opaque
stringData:
  # the shared queue: any PostgreSQL the pods reach (a managed one, or your own)
  url: postgres://lsfm:CHANGE-ME@postgres.example.internal:5432/lsfm
---
apiVersion: v1
kind: Secret
metadata:
  name: lsfm-token
  labels: {app.kubernetes.io/name: lsfm}
type: Opaque
stringData:
  # the bearer token every /v1 route of the API requires
  token: CHANGE-ME
---
apiVersion: v1
kind: Secret
metadata:
  name: lsfm-s3
  labels: {app.kubernetes.io/name: lsfm}
type: Opaque
stringData:
  # only for an s3:// LSFM_STORE (api.yaml, workers*.yaml): the bucket's credentials,
  # read as AWS_ACCESS_KEY_ID and AWS_SECRET_ACCESS_KEY (optional there: a pod starts
  # without this Secret, for the shared volume)
  access_key_id: CHANGE-ME
  secret_access_key: CHANGE-ME
