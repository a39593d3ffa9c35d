# The 100 vase variants as a Kubernetes Indexed Job of 4 pods: pod I (JOB_COMPLETION_INDEX,
# from 0) runs every 4th variant. Kubernetes gives no shard count to the pods, so --shards must
# equal `completions`.
#
#   kubectl apply -f examples/batch/vase-indexed-job.yaml
#   kubectl wait --for=condition=complete job/tessera-vase --timeout=30m
#   # then, in any pod with the volume: tessera batch merge /out/batch
#
# /out must be a volume all pods share (ReadWriteMany). The image holds the `tessera` binary
# and this repository's examples/ at /work. A pod that fails (evicted, OOM-killed, node lost)
# is retried; the retry skips the variants whose files match its manifest.
# --allow-failures: a variant with a bad row fails the same way on every retry, so the pod
# exits 0 and the failure is left to the manifest (and `tessera batch merge`, which exits 1).
apiVersion: batch/v1
kind: Job
metadata:
  name: tessera-vase
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: tessera
          image: tessera:latest
          workingDir: /work
          command:
            - tessera
            - batch
            - examples/batch/vase.toml
            - examples/batch/variants.csv
            - --output
            - /out/batch
            - --shards
            - "4"
            - --jobs
            - "2"
            - --allow-failures
            - --quiet
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              memory: 1Gi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: tessera-out
