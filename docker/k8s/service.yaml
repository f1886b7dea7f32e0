apiVersion: v1
kind: Service
metadata:
  name: multibody
  labels:
    app.kubernetes.io/name: multibody
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: multibody
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
