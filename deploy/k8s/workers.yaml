# Pull workers: as many replicas as the cluster should spend (kubectl scale deployment
# shearjam-workers --replicas=N). Each takes its thread count from its CPU limit (cgroup cpu.max).
# On SIGTERM (scale-down, eviction, rollout) a worker stops its job at the next block, uploads a
# checkpoint and hands the job back without spending an attempt; the grace period covers that.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: shearjam-workers
  labels:
    app.kubernetes.io/name: shearjam
    app.kubernetes.io/component: worker
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: shearjam
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: shearjam
        app.kubernetes.io/component: worker
    spec:
      terminationGracePeriodSeconds: 120
      containers:
        - name: worker
          image: shearjam-worker
          command: ["shearjam-worker", "serve"]
          args: ["--checkpoint-interval", "300"]
          env:
            - name: SHEARJAM_SERVER
              value: http://shearjam-server:8080
            - name: SHEARJAM_TOKEN_FILE
              value: /run/secrets/shearjam/token
            - name: SHEARJAM_WORKER_NAME
              valueFrom:
                fieldRef: {fieldPath: metadata.name}
          resources:
            requests: {cpu: "2", memory: 512Mi}
            limits: {cpu: "2", memory: 2Gi}
          volumeMounts:
            - name: token
              mountPath: /run/secrets/shearjam
              readOnly: true
            - name: scratch
              mountPath: /tmp
      volumes:
        - name: token
          secret:
            secretName: shearjam-token
            items:
              - key: token
                path: token
        - name: scratch
          emptyDir: {}
