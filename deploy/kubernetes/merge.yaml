# The merge of the shards of build-db.yaml, once that Job is complete: writes and verifies
# /data/database.rovdb on the shared volume.
apiVersion: batch/v1
kind: Job
metadata:
  name: rov-oc-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: rov-oc:latest
          command: ["/bin/sh", "/deploy/merge.sh"]
          args: ["$(SHARDS)", "/data/parts", "/data/database.rovdb"]
          env:
            - name: SHARDS
              value: "16"
          volumeMounts:
            - { name: deploy, mountPath: /deploy }
            - { name: data, mountPath: /data }
      volumes:
        - name: deploy
          configMap: { name: rov-oc-deploy }
        - name: data
          persistentVolumeClaim: { claimName: rov-oc-data }
