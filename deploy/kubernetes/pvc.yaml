# The shared volume of the parts and the merged database (ReadWriteMany: every pod writes its
# own part file).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rov-oc-data
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 10Gi
