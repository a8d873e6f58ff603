# The merge step of k8s-sweep-job.yaml: joins /results/shard-* into /results/merged (runs.csv
# and summary.json byte for byte as one machine would write them, and the plots). Fails with
# the reason if a shard is missing, unfinished or from another sweep.
#
#   kubectl apply -f tools/cluster/k8s-merge-job.yaml
#   kubectl wait --for=condition=complete job/firedrone-sweep-merge
apiVersion: batch/v1
kind: Job
metadata:
  name: firedrone-sweep-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: firedrone-sitl:latest
          env:
            - name: RESULTS
              value: "/results"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              exec firedrone-sitl sweep-merge "$RESULTS"/shard-* --out "$RESULTS/merged"
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: firedrone-sweep-results
