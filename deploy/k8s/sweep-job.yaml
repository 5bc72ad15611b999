# A `cell sweep` as a Kubernetes Indexed Job: completion index K of N runs
# `cell sweep SPEC --shard K/N` (the index from JOB_COMPLETION_INDEX, which the Job controller
# sets in each pod) into /results/shard-K on a shared volume. Then deploy/k8s/merge-job.yaml
# merges the shards:
#
#   kubectl apply -f deploy/k8s/sweep-job.yaml
#   kubectl wait --for=condition=complete job/cell-sweep --timeout=2h
#   kubectl apply -f deploy/k8s/merge-job.yaml
#
# The image: any image with the `cell` binary on its PATH, e.g. built with deploy/Dockerfile.
# Keep SHARDS equal to `completions`.
apiVersion: batch/v1
kind: Job
metadata:
  name: cell-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 4
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: pkm-cell:latest
          env:
            - name: SPEC
              value: mission
            - name: SHARDS
              value: "16"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec cell sweep "$SPEC" --shard "$JOB_COMPLETION_INDEX/$SHARDS" --jobs 2
              --out "/results/shard-$JOB_COMPLETION_INDEX" -q
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: cell-sweep-results
---
# The shared volume every shard writes its folder to (ReadWriteMany: pods on any node).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: cell-sweep-results
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
