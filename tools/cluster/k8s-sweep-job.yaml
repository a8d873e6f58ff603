# A sweep as a Kubernetes Indexed Job: each of the `completions` pods flies one shard,
# --shard $JOB_COMPLETION_INDEX/$SHARD_COUNT, into /results/shard-$JOB_COMPLETION_INDEX on a
# shared volume. When the Job is complete, k8s-merge-job.yaml joins the shards.
#
#   kubectl apply -f tools/cluster/k8s-sweep-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/firedrone-sweep
#   kubectl apply -f tools/cluster/k8s-merge-job.yaml
#
# Needs: an image with firedrone-sitl on its PATH (tools/cluster/Dockerfile builds one) and a
# ReadWriteMany PersistentVolumeClaim named firedrone-sweep-results.
# Keep SHARD_COUNT equal to completions.
apiVersion: batch/v1
kind: Job
metadata:
  name: firedrone-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: firedrone-sitl:latest
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 512Mi
          env:
            - name: SHARD_COUNT
              value: "16"
            - name: SWEEP_SCENARIO
              value: "paper-wind"
            - name: SWEEP_RUNS
              value: "10000"
            - name: SWEEP_SEED
              value: "1"
            - name: SWEEP_VARY
              value: "SIM_WIND_SPD=values:0,4,8,12 SIM_WIND_TURB=values:1"
            - name: THREADS
              value: "2"
            - name: RESULTS
              value: "/results"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              vary=""
              for v in $SWEEP_VARY; do vary="$vary --vary $v"; done
              exec firedrone-sitl sweep "$SWEEP_SCENARIO" --runs "$SWEEP_RUNS" --seed "$SWEEP_SEED" $vary --shard "$JOB_COMPLETION_INDEX/$SHARD_COUNT" --threads "$THREADS" --out "$RESULTS/shard-$JOB_COMPLETION_INDEX"
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: firedrone-sweep-results
