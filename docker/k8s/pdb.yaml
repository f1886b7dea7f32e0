# Keep at least one pod serving through voluntary disruptions (node drains, upgrades).
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: multibody
  labels:
    app.kubernetes.io/name: multibody
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: multibody
