# Merges the shards of deploy/k8s/sweep-job.yaml into /results/merged (trials.csv,
# summary.json, figures: the bytes one machine would have written). Apply once that Job is
# complete (`kubectl wait --for=condition=complete job/cell-sweep`).
apiVersion: batch/v1
kind: Job
metadata:
  name: cell-sweep-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: pkm-cell:latest
          command: ["/bin/sh", "-c"]
          args:
            - exec cell sweep merge /results/shard-* --out /results/merged
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: cell-sweep-results
