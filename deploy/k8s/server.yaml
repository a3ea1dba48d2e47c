# The server: one replica (the SQLite queue lives on one volume), its data on a persistent
# volume claimed per replica, reachable inside the cluster as http://shearjam-server:8080.
apiVersion: v1
kind: Service
metadata:
  name: shearjam-server
  labels:
    app.kubernetes.io/name: shearjam
    app.kubernetes.io/component: server
spec:
  selector:
    app.kubernetes.io/name: shearjam
    app.kubernetes.io/component: server
  ports:
    - name: http
      port: 8080
      targetPort: http
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: shearjam-server
  labels:
    app.kubernetes.io/name: shearjam
    app.kubernetes.io/component: server
spec:
  serviceName: shearjam-server
  replicas: 1  # never more: one SQLite file, one writer
  selector:
    matchLabels:
      app.kubernetes.io/name: shearjam
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: shearjam
        app.kubernetes.io/component: server
    spec:
      securityContext:
        fsGroup: 999  # the image's shearjam user may write the volume
      terminationGracePeriodSeconds: 30
      containers:
        - name: server
          image: shearjam-server
          command: ["shearjam-server"]
          args: ["--host", "0.0.0.0", "--port", "8080", "--data", "/data",
                 "--web-root", "/usr/share/shearjam/web-ui",
                 "--token-file", "/run/secrets/shearjam/token"]
          ports:
            - name: http
              containerPort: 8080
          readinessProbe:
            httpGet: {path: /api/health, port: http}
            periodSeconds: 10
          livenessProbe:
            httpGet: {path: /api/health, port: http}
            periodSeconds: 30
            failureThreshold: 4
          resources:
            requests: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - name: data
              mountPath: /data
            - name: token
              mountPath: /run/secrets/shearjam
              readOnly: true
      volumes:
        - name: token
          secret:
            secretName: shearjam-token
            items:
              - key: token
                path: token
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 20Gi
