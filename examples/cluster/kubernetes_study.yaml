# A study in 8 shards as a Kubernetes Indexed Job, then the merge as a second Job.
#
#   kubectl apply -f examples/cluster/kubernetes_study.yaml -l step=shards
#   kubectl wait --for=condition=complete job/overturn-study --timeout=2h
#   kubectl apply -f examples/cluster/kubernetes_study.yaml -l step=merge
#
# Each pod runs the cases with index mod 8 = JOB_COMPLETION_INDEX into its own
# directory on a shared volume; a pod that is evicted and restarted resumes
# (--resume computes only the missing chunks). The image holds the `overturn`
# binary and the repository's examples/ folder as /study, so that the files the
# study names relative to itself (../reference_4wd.toml, cog_reference_4wd.json)
# are found (for example built FROM debian:stable-slim with the release binary
# and examples/ copied in). The volume claim
# `overturn-study` must be ReadWriteMany.
apiVersion: batch/v1
kind: Job
metadata:
  name: overturn-study
  labels: { step: shards }
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: shard
          image: overturn:latest
          command: ["sh", "-c"]
          args:
            - >-
              overturn study /study/studies/cog_height_uncertainty.toml
              --out /results/shard-$JOB_COMPLETION_INDEX
              --shard $JOB_COMPLETION_INDEX/8 --threads 2 --resume --quiet
          resources:
            requests: { cpu: "2", memory: 512Mi }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: overturn-study }
---
apiVersion: batch/v1
kind: Job
metadata:
  name: overturn-study-merge
  labels: { step: merge }
spec:
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: merge
          image: overturn:latest
          command: ["sh", "-c"]
          args:
            - overturn study merge /results/shard-* --out /results/merged
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: overturn-study }
