# A fleet of parts on Kubernetes: an Indexed Job, one pod per job file of
# jobs.txt (completions = the number of jobs), each reading and writing its
# own folder on a shared volume through run-one-job. The image is Debian 12
# with nde5d built by `scripts/setup && scripts/build` (installed as
# /opt/nde5d); the volume holds jobs.txt and each job's folder.
#
#   kubectl apply -f examples/fleet/kubernetes-job.yaml
#   kubectl get pods -l job-name=nde5d-fleet
apiVersion: batch/v1
kind: Job
metadata:
  name: nde5d-fleet
spec:
  completionMode: Indexed
  completions: 3          # the number of jobs in jobs.txt
  parallelism: 3
  backoffLimit: 2         # a crash is retried; bad input (exit 2) fails the index
  podFailurePolicy:
    rules:
      - action: FailIndex
        onExitCodes: {operator: In, values: [2, 3]}
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: nde5d
          image: registry.example.com/nde5d:latest
          command: ["/opt/nde5d/examples/fleet/run-one-job", "/data/jobs.txt"]
          env:
            - {name: NDE5D, value: /opt/nde5d/build/nde5d}
            - {name: NDE5D_MAX_MEMORY, value: 3.5GB}   # refused up front, not killed half way
            - {name: OMP_NUM_THREADS, value: "2"}      # Open3D's threads
          # docs/scaling.md: a 10M-triangle part with a 10^6-point grid peaks
          # at 1.7 GB. Requests equal to limits (Guaranteed) with whole CPUs
          # let the kubelet's static CPU manager pin the pod to its cores,
          # which TBB reads to size its threads.
          resources:
            requests: {cpu: "2", memory: 4Gi}
            limits: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: nde5d-parts}
