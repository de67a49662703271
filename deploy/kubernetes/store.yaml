# The store the API (its --data) and every worker (their --store) share: one
# ReadWriteMany volume (NFS, CephFS, EFS, Filestore, ...). Each section is published by
# renames inside it, so the API's data and the workers' staging/ must be one file system.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: lsfm-store
  labels: {app.kubernetes.io/name: lsfm}
spec:
  accessModes: [ReadWriteMany]
  # storageClassName: nfs-client   # a class of your cluster that gives ReadWriteMany
  resources:
    requests:
      storage: 200Gi
