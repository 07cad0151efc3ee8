# A sharded database build as a Kubernetes Indexed Job, then the merge as a second Job.
#
#   kubectl create configmap rov-oc-deploy --from-file=deploy/shard.sh --from-file=deploy/merge.sh
#   kubectl create configmap rov-oc-grid --from-file=grid.toml=big-grid.toml
#   kubectl apply -f deploy/kubernetes/build-db.yaml
#   kubectl wait --for=condition=complete job/rov-oc-shards --timeout=24h
#   kubectl apply -f deploy/kubernetes/merge.yaml
#
# The image needs rov-oc on its PATH (e.g. `cargo install rov-oc` in a Rust image). Each pod
# builds shard $(JOB_COMPLETION_INDEX) of 16 into the shared volume; a failed pod is retried
# alone (its shard depends on nothing else; `backoffLimitPerIndex` needs Kubernetes 1.29 or
# later). Change SHARDS and `completions` together.
apiVersion: batch/v1
kind: Job
metadata:
  name: rov-oc-shards
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: rov-oc:latest
          command: ["/bin/sh", "/deploy/shard.sh"]
          args: ["$(JOB_COMPLETION_INDEX)", "$(SHARDS)", "/data/parts", "--grid", "/grid/grid.toml", "--jobs", "4"]
          env:
            - name: SHARDS
              value: "16"
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - { name: deploy, mountPath: /deploy }
            - { name: grid, mountPath: /grid }
            - { name: data, mountPath: /data }
      volumes:
        - name: deploy
          configMap: { name: rov-oc-deploy }
        - name: grid
          configMap: { name: rov-oc-grid }
        - name: data
          persistentVolumeClaim: { claimName: rov-oc-data }
