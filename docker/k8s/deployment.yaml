# The multibody service: stateless, so replicas scale freely (see hpa.yaml) behind service.yaml.
#
# Shutdown: on SIGTERM the server stops accepting connections, lets in-flight solves finish and exits 0.
# A solve never outlives MULTIBODY_DEADLINE_MS (30 s here), so the drain takes at most ~30 s. The preStop
# sleep (5 s) first lets the endpoint removal reach the Service's proxies, so no new request is routed to a
# pod that has stopped listening. terminationGracePeriodSeconds (45) >= preStop 5 s + deadline 30 s + margin.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: multibody
  labels:
    app.kubernetes.io/name: multibody
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: multibody
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: multibody
    spec:
      terminationGracePeriodSeconds: 45
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: multibody
          image: multibody:latest
          imagePullPolicy: IfNotPresent
          args: ["serve"]
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          env:
            - name: MULTIBODY_ADDR
              value: "0.0.0.0:8080"
            # One solve per CPU of the limit below; the default (number of cores) would see the node's cores.
            - name: MULTIBODY_WORKERS
              value: "2"
            - name: MULTIBODY_QUEUE
              value: "64"
            - name: MULTIBODY_DEADLINE_MS
              value: "30000"
            - name: MULTIBODY_LOG_FORMAT
              value: json
            - name: RUST_LOG
              value: info
            # Uncomment to require `Authorization: Bearer <token>` on /v1/* (create the Secret first:
            # kubectl create secret generic multibody --from-literal=api-token=...).
            # - name: MULTIBODY_API_TOKEN
            #   valueFrom:
            #     secretKeyRef:
            #       name: multibody
            #       key: api-token
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          # Liveness: the process answers. Readiness: the solve queue has room (503 when full), so a saturated
          # pod is taken out of the Service until it catches up instead of being restarted.
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            initialDelaySeconds: 2
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 1
            failureThreshold: 30
          lifecycle:
            preStop:
              exec:
                command: ["sleep", "5"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
