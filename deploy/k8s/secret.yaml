# The API token. The server requires it on state-changing endpoints; workers send it. Replace the
# value (e.g. `openssl rand -hex 32`) or create the Secret yourself:
#   kubectl create secret generic shearjam-token --from-file=token=./token
apiVersion: v1
kind: Secret
metadata:
  name: shearjam-token
  labels:
    app.kubernetes.io/name: shearjam
type: Opaque
stringData:
  token: change-me-before-deploying
