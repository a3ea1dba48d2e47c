# shearjam on Kubernetes (docs/cluster.md): `kubectl apply -k deploy/k8s/`.
# Images: docker/Dockerfile's targets `server` and `worker`, pushed where the cluster pulls from
# (edit `images:` below). Replace the token in secret.yaml before the first apply.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - secret.yaml
  - server.yaml
  - workers.yaml
images:
  - name: shearjam-server
    newTag: latest
  - name: shearjam-worker
    newTag: latest
