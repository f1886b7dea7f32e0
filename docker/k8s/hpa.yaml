# Scale on CPU: solves are CPU-bound, so CPU utilisation tracks load. Utilisation is relative to the
# container's CPU request (1 core in deployment.yaml).
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: multibody
  labels:
    app.kubernetes.io/name: multibody
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: multibody
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
